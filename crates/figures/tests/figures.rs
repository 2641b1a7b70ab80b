//! Every figure for every model: produced (or refused where the model lacks what it
//! shows), drawn at its stated size, and built from the simulated channels.

use jounce_figures::{figure, render_png, render_svg, Figure, FigureError, Source, NUMBERS};
use jounce_solvers::{Rk4, Trace};
use jounce_vehicles::spec::DamperSpec;
use jounce_vehicles::{build, reference_case, Axle, CarModel, Layout, VehicleSpec};

const LAYOUTS: [Layout; 4] = [Layout::Quarter(Axle::Front), Layout::Quarter(Axle::Rear), Layout::Bicycle, Layout::Full];

/// 1.2 s of the reference case: past the rear wheel's road start (A/v = 0.155 s), with
/// both damper directions visited; RK4 at 1 ms as in the paper.
fn run(spec: &VehicleSpec, layout: Layout) -> (CarModel, Trace) {
    let model = build(spec, layout).unwrap();
    let trace = Trace::record(&model, &mut Rk4::new(1e-3), 1.2).unwrap();
    (model, trace)
}

/// Which figures a layout cannot show: the quarter car has no pitch, and one axle.
fn not_applicable(layout: Layout) -> Vec<u8> {
    match layout {
        Layout::Quarter(Axle::Front) => vec![5, 6, 8],
        Layout::Quarter(Axle::Rear) => vec![5, 6, 7],
        _ => vec![],
    }
}

fn png_size(png: &[u8]) -> (u32, u32) {
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "PNG signature");
    assert_eq!(&png[12..16], b"IHDR");
    let be = |i: usize| u32::from_be_bytes(png[i..i + 4].try_into().unwrap());
    (be(16), be(20))
}

fn svg_size(svg: &str) -> (u32, u32) {
    let head = &svg[svg.find("<svg").expect("an <svg> element")..];
    let attr = |name: &str| -> u32 {
        let k = head.find(&format!("{name}=\"")).unwrap() + name.len() + 2;
        head[k..k + head[k..].find('"').unwrap()].parse().unwrap()
    };
    (attr("width"), attr("height"))
}

fn channel(trace: &Trace, name: &str) -> Vec<f64> {
    trace.column(name)
}

#[test]
fn every_figure_is_drawn_for_every_model_at_its_size() {
    let spec = reference_case();
    for layout in LAYOUTS {
        let (model, trace) = run(&spec, layout);
        for n in NUMBERS {
            let r = figure(&model, &trace, i64::from(n));
            if not_applicable(layout).contains(&n) {
                assert!(
                    matches!(r, Err(FigureError::NotApplicable { number, .. }) if number == n),
                    "{layout:?} fig {n}: {r:?}"
                );
                continue;
            }
            let f = r.unwrap_or_else(|e| panic!("{layout:?} fig {n}: {e}"));
            let (w, h) = f.size();
            // One panel column, or one per side of the full car; 340 px a row, 480 a lone row,
            // under a 64-px strip of title and caption.
            let cols = if matches!(layout, Layout::Full) { 2 } else { 1 };
            assert_eq!(f.grid.1, cols, "{layout:?} fig {n}");
            assert_eq!(w, if cols == 1 { 1100 } else { 1500 });
            assert_eq!(h, 64 + if f.grid.0 == 1 { 480 } else { 340 * f.grid.0 as u32 });
            assert!(f.panels.len() <= f.grid.0 * f.grid.1 && f.panels.len() > (f.grid.0 - 1) * f.grid.1);
            let svg = render_svg(&f).unwrap();
            assert_eq!(svg_size(&svg), (w, h), "{layout:?} fig {n}");
            let png = render_png(&f).unwrap();
            assert_eq!(png_size(&png), (w, h), "{layout:?} fig {n}");
            // Every series is drawn, with its legend entry, and its text is real text.
            for p in &f.panels {
                assert!(!p.series.is_empty(), "{layout:?} fig {n}: empty panel {}", p.title);
                assert!(p.y_label.contains('[') && p.x_label.contains('['), "axis labels carry units");
                for s in &p.series {
                    assert!(svg.contains(&s.label.replace('&', "&amp;")), "{layout:?} fig {n}: legend {}", s.label);
                }
            }
        }
    }
}

#[test]
fn figure_data_are_the_simulated_channels() {
    let spec = reference_case();
    for layout in LAYOUTS {
        let (model, trace) = run(&spec, layout);
        for n in NUMBERS {
            let Ok(f) = figure(&model, &trace, i64::from(n)) else { continue };
            assert_eq!(f.columns[0].values, channel(&trace, "t"));
            for c in &f.columns {
                assert_eq!(c.values.len(), trace.rows.len());
                if let Source::Channel { name, scale } = &c.source {
                    // A unit conversion only: the same product of the same numbers.
                    let want: Vec<f64> = channel(&trace, name).iter().map(|v| v * scale).collect();
                    assert_eq!(c.values, want, "{layout:?} fig {n} column {}", c.name);
                    // The data stay in SI (the renderer picks a prefix per panel); angles in degrees.
                    let expected = match c.unit {
                        "°" | "°/s" => 180.0 / std::f64::consts::PI,
                        _ => 1.0,
                    };
                    assert_eq!(*scale, expected, "{} [{}]", c.name, c.unit);
                }
            }
            // The CSV round-trips the columns exactly ({:e} prints the shortest exact form).
            let csv = f.csv();
            let mut lines = csv.lines();
            let head: Vec<&str> = lines.next().unwrap().split(',').collect();
            assert_eq!(head.len(), f.columns.len());
            assert_eq!(head[0], "t [s]");
            let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
            assert_eq!(rows.len(), trace.rows.len());
            for (j, c) in f.columns.iter().enumerate() {
                assert!(rows.iter().map(|r| r[j]).eq(c.values.iter().copied()), "{} round-trips", c.name);
            }
        }
    }
}

fn column<'f>(f: &'f Figure, name: &str) -> &'f [f64] {
    &f.columns.iter().find(|c| c.name == name).unwrap_or_else(|| panic!("no column {name}")).values
}

fn peak(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

#[test]
fn the_force_balance_panel_shows_a_zero_difference_and_fails_a_wrong_mass() {
    let spec = reference_case();
    let (model, trace) = run(&spec, Layout::Bicycle);
    for (n, wheel) in [(7, "wheel.front"), (8, "wheel.rear")] {
        let f = figure(&model, &trace, n).unwrap();
        let m_zdd = column(&f, &format!("{wheel}.m_zddot"));
        let sum = column(&f, &format!("{wheel}.sum_forces"));
        let diff = column(&f, &format!("{wheel}.balance_difference"));
        // Round-off of sums of ~5 forces of up to 1e4 N (static loads included): < 1e-10 N.
        assert!(peak(diff) < 1e-10, "fig {n}: {}", peak(diff));
        // The dynamic force is kN-sized, so the panel is not trivially zero.
        assert!(peak(sum) > 500.0, "fig {n}: {}", peak(sum));
        let d: Vec<f64> = m_zdd.iter().zip(sum).map(|(a, b)| a - b).collect();
        assert!(peak(&d) < 1e-10);
        // The tire, damper and spring are on the forces panel (the stops never engage).
        let labels: Vec<&str> = f.panels[0].series.iter().map(|s| s.label.as_str()).collect();
        let corner = wheel.trim_start_matches("wheel.");
        assert_eq!(labels, [format!("spring.{corner}"), format!("damper.{corner}"), format!("tire.{corner}")]);
    }
    // Negative control: the same trace read by a model whose wheels are 1 % heavier.
    let mut heavy = spec.clone();
    heavy.front.unsprung_mass *= 1.01;
    let model_heavy = build(&heavy, Layout::Bicycle).unwrap();
    let f = figure(&model_heavy, &trace, 7).unwrap();
    let diff = column(&f, "wheel.front.balance_difference");
    // 1 % of 63 kg · 9.81 m/s² ≈ 6 N at least (the weight alone).
    assert!(peak(diff) > 5.0, "a 1 % mass error must show: {}", peak(diff));
}

#[test]
fn the_damping_points_lie_on_the_law_and_a_wrong_law_shows() {
    let spec = reference_case();
    let (model, trace) = run(&spec, Layout::Full);
    let f = figure(&model, &trace, 11).unwrap();
    assert_eq!(f.panels.len(), 4, "one panel per damper of the full car");
    for corner in ["front_left", "front_right", "rear_left", "rear_right"] {
        let force = column(&f, &format!("damper.{corner}.force"));
        let law = column(&f, &format!("damper.{corner}.law_force"));
        let rate = column(&f, &format!("damper.{corner}.rate"));
        let d: Vec<f64> = force.iter().zip(law).map(|(a, b)| a - b).collect();
        assert!(peak(&d) <= 1e-12 * peak(force), "{corner}: {}", peak(&d));
        // Both directions visited: compression and rebound points.
        assert!(rate.iter().any(|v| *v < -0.1) && rate.iter().any(|v| *v > 0.1));
        // The drawn law in the damper-dyno convention is +c·v·|v| with the preset's c (one
        // damper, + in rebound): the element's force is −c·v|v| (+ pushes apart).
        let p = f.panels.iter().find(|p| p.title.starts_with(&format!("damper.{corner}:"))).unwrap();
        let DamperSpec::Quadratic { c } = spec.front.damper else { panic!("the reference damper is quadratic") };
        for &(v, f_dyno) in &p.curves[0].points {
            assert!((f_dyno - c * v * v.abs()).abs() <= 1e-9 * (1.0 + c * v * v), "{corner} at {v} m/s");
        }
        // The points drawn are the recorded force, sign-flipped: rebound (v > 0) is + force.
        let dyno = column(&f, &format!("damper.{corner}.dyno_force"));
        assert!(force.iter().zip(dyno).all(|(a, b)| *b == -*a));
        assert!(rate.iter().zip(dyno).filter(|(v, _)| v.abs() > 0.05).all(|(v, f)| v.signum() == f.signum()));
    }
    // Negative control: the trace read with 10 % more damping is off the law.
    let mut stiffer = spec.clone();
    let DamperSpec::Quadratic { c } = spec.front.damper else { panic!() };
    stiffer.front.damper = DamperSpec::Quadratic { c: 1.1 * c };
    let m2 = build(&stiffer, Layout::Full).unwrap();
    let f2 = figure(&m2, &trace, 11).unwrap();
    let force = column(&f2, "damper.front_left.force");
    let law = column(&f2, "damper.front_left.law_force");
    let d: Vec<f64> = force.iter().zip(law).map(|(a, b)| a - b).collect();
    assert!(peak(&d) > 0.05 * peak(force), "{}", peak(&d));
}

#[test]
fn the_rear_road_starts_a_wheelbase_later_on_fig_3() {
    let spec = reference_case();
    let (model, trace) = run(&spec, Layout::Bicycle);
    let f = figure(&model, &trace, 3).unwrap();
    let t = &f.columns[0].values;
    let rear = column(&f, "road.rear.z");
    let front = column(&f, "road.front.z");
    // A/v = 2.578 m / (60 km/h) = 0.15468 s (reference-case.md).
    let delay = 2.578 / (60.0 / 3.6);
    assert_eq!(model.speed(), 60.0 / 3.6);
    for (k, &tk) in t.iter().enumerate() {
        if tk <= delay {
            assert_eq!(rear[k], 0.0, "flat before A/v at t = {tk}");
        } else {
            // z02(t) = z01(t − A/v): 30 mm · sin(2π·3·(t − A/v)) [m].
            let want = 0.03 * (2.0 * std::f64::consts::PI * 3.0 * (tk - delay)).sin();
            assert!((rear[k] - want).abs() < 1e-12, "t = {tk}: {} vs {want}", rear[k]);
        }
        let want = 0.03 * (2.0 * std::f64::consts::PI * 3.0 * tk).sin();
        assert!((front[k] - want).abs() < 1e-12);
    }
}

#[test]
fn bad_figure_numbers_and_foreign_traces_are_refused() {
    let spec = reference_case();
    let (model, trace) = run(&spec, Layout::Bicycle);
    for n in [-1, 0, 2, 12, 300] {
        let e = figure(&model, &trace, n).unwrap_err();
        assert_eq!(e, FigureError::Unknown { number: n });
        assert!(e.to_string().contains("3–11"), "{e}");
    }
    // A full-car model reading a bicycle trace names the channel it cannot find.
    let full = build(&spec, Layout::Full).unwrap();
    let e = figure(&full, &trace, 3).unwrap_err();
    assert!(matches!(&e, FigureError::MissingChannel { channel, .. } if channel.contains("front_left")), "{e}");
    let empty = Trace { rows: vec![], states: vec![], ..trace.clone() };
    assert_eq!(figure(&model, &empty, 3).unwrap_err(), FigureError::Empty { number: 3 });
}

/// The outline of every figure of the reference bicycle and full car — size, panels,
/// axis labels, legends, and each column's source and range (4 significant digits;
/// round-off columns shown only as below 1e-10) — pinned so
/// that a change to what a figure shows appears in review. Correctness is checked by
/// the tests above, not by this snapshot.
#[test]
fn figure_outlines_of_the_reference_case() {
    use jounce_testkit::snapshot::round_sig;
    use std::fmt::Write;
    let spec = reference_case();
    let mut text = String::new();
    for layout in [Layout::Bicycle, Layout::Full] {
        let model = build(&spec, layout).unwrap();
        let trace = Trace::record(&model, &mut Rk4::new(1e-3), 5.0).unwrap();
        for n in NUMBERS {
            let f = figure(&model, &trace, i64::from(n)).unwrap();
            let (w, h) = f.size();
            let _ = writeln!(text, "{layout:?} {} {w}x{h} grid {:?}", f.stem(), f.grid);
            for p in &f.panels {
                let labels: Vec<&str> = p.series.iter().map(|s| s.label.as_str()).collect();
                let _ = writeln!(text, "  panel {:?} x {:?} y {:?} series {labels:?}", p.title, p.x_label, p.y_label);
            }
            for c in &f.columns {
                let src = match &c.source {
                    Source::Channel { name, scale } => format!("{name} x {scale:e}"),
                    Source::Derived(_) => "derived".into(),
                };
                // Round-off columns (balance difference, the symmetric car's roll) are
                // noise in every digit: only their bound is pinned.
                let range = if peak(&c.values) < 1e-10 {
                    "|x| < 1e-10".to_string()
                } else {
                    let lo = c.values.iter().copied().fold(f64::INFINITY, f64::min);
                    let hi = c.values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                    format!("[{}, {}]", round_sig(lo, 4), round_sig(hi, 4))
                };
                let _ = writeln!(text, "  column {} [{}] <- {src} {range}", c.name, c.unit);
            }
        }
    }
    insta::assert_snapshot!(text);
}

#[test]
fn log_log_plots_skip_unplottable_points_and_keep_their_size() {
    use jounce_figures::{LogLog, LOGLOG_SIZE};
    let p = LogLog {
        title: "work-precision".into(),
        x_label: "error [m]".into(),
        y_label: "time [s]".into(),
        lines: vec![
            ("bdf".into(), vec![(1e-6, 2e-3), (1e-9, 5e-3)]),
            // A failed run (NaN) and a zero error cannot sit on log axes: left out, not drawn at 0.
            ("rk4".into(), vec![(f64::NAN, 1e-3), (0.0, 1e-3), (1e-8, 1e-3)]),
            ("never".into(), vec![]),
        ],
    };
    let svg = p.svg().unwrap();
    assert_eq!(svg_size(&svg), LOGLOG_SIZE);
    assert!(svg.contains("bdf") && svg.contains("rk4"));
    assert!(svg.contains("never (no successful run)"), "a series with no point says so in the legend");
    assert!(!svg.contains("NaN"));
    assert_eq!(png_size(&p.png().unwrap()), LOGLOG_SIZE);
}

#[test]
fn applicability_is_decided_from_the_model_alone() {
    use jounce_figures::applies;
    let spec = reference_case();
    for layout in LAYOUTS {
        let model = build(&spec, layout).unwrap();
        for n in NUMBERS {
            let r = applies(&model, i64::from(n));
            assert_eq!(r.is_err(), not_applicable(layout).contains(&n), "{layout:?} fig {n}: {r:?}");
        }
        assert_eq!(applies(&model, 2), Err(FigureError::Unknown { number: 2 }));
    }
}

/// The text of an SVG's `<text>` elements (tick labels, axis labels, titles, legends).
fn texts(svg: &str) -> Vec<String> {
    let mut out = vec![];
    let mut rest = svg;
    while let Some(i) = rest.find("<text") {
        let after = &rest[i..];
        let (Some(a), Some(b)) = (after.find('>'), after.find("</text>")) else { break };
        out.push(after[a + 1..b].trim().to_string());
        rest = &after[b..];
    }
    out
}

/// A number in exponent notation (`8.0e4`, `1e-1`, `3E+2`) anywhere in `s`.
fn has_exponent(s: &str) -> bool {
    let c: Vec<char> = s.chars().collect();
    (1..c.len().saturating_sub(1)).any(|i| {
        let next = if matches!(c[i + 1], '-' | '+') { c.get(i + 2) } else { Some(&c[i + 1]) };
        matches!(c[i], 'e' | 'E') && c[i - 1].is_ascii_digit() && next.is_some_and(|d| d.is_ascii_digit())
    })
}

/// Every figure kind, for the quarter car, the bicycle and the full car, on the paper's
/// sine and on an ISO 8608 class-C road at 80 km/h (where a wheel's acceleration is tens
/// of m/s² and the body's a tenth of it): every text the SVG holds is free of exponent
/// notation (the renderer picks a prefixed unit per axis, and log axes write 10⁻⁶), and
/// every axis label carries its unit.
#[test]
fn every_figure_kind_has_plain_ticks_and_units_on_the_sine_and_on_class_c() {
    let mut rough = reference_case();
    rough.speed_kmh = 80.0;
    rough.road.left = jounce_vehicles::spec::ProfileSpec::iso8608_class("C", 300.0, 1);
    let layouts = [Layout::Quarter(Axle::Front), Layout::Bicycle, Layout::Full];
    let mut drawn = 0;
    for (road, spec) in [("sine", reference_case()), ("class C", rough)] {
        for layout in layouts {
            let model = build(&spec, layout).unwrap();
            let trace = Trace::record(&model, &mut Rk4::new(1e-3), 3.0).unwrap();
            for n in NUMBERS {
                let Ok(f) = figure(&model, &trace, i64::from(n)) else { continue };
                let svg = render_svg(&f.clone().with_caption("a caption")).unwrap();
                for t in texts(&svg) {
                    assert!(!has_exponent(&t), "{road} {layout:?} fig {n}: `{t}`");
                }
                for p in &f.panels {
                    assert!(
                        p.x_label.contains('[') && p.y_label.contains('['),
                        "{road} {layout:?} fig {n}: {}",
                        p.title
                    );
                }
                drawn += 1;
            }
        }
    }
    assert_eq!(drawn, 2 * (6 + 9 + 9), "every figure that applies, twice");
    // The renderer's units: a class-C wheel acceleration of ~30 m/s² is drawn in m/s²,
    // a force-balance residual of ~1e-12 N in pN — plain numbers either way.
    let (model, trace) = run(&reference_case(), Layout::Bicycle);
    let svg = render_svg(&figure(&model, &trace, 7).unwrap()).unwrap();
    let t = texts(&svg);
    assert!(t.iter().any(|s| s.contains("[pN]") || s.contains("[fN]") || s.contains("[nN]")), "{t:?}");
    // The negative control: the detector finds what the old tick labels wrote.
    assert!(has_exponent("8.0e4") && has_exponent("1e-1") && !has_exponent("10⁻⁶") && !has_exponent("base"));
}

/// Bode diagrams and log–log plots write powers of ten as 10ⁿ, and their axes carry units.
#[test]
fn log_axes_write_powers_of_ten_without_exponents() {
    let freqs: Vec<f64> = (0..40).map(|k| 0.1 * 1.2f64.powi(k)).collect();
    let b = jounce_figures::Bode {
        title: "t".into(),
        caption: "c".into(),
        freqs: freqs.clone(),
        lines: vec![jounce_figures::BodeLine {
            label: "body.z".into(),
            unit: "m/m".into(),
            magnitude: freqs.iter().map(|f| 1e-7 / f).collect(),
            phase_deg: freqs.iter().map(|f| -90.0 + f).collect(),
        }],
    };
    let t = texts(&b.svg().unwrap());
    assert!(t.iter().all(|s| !has_exponent(s)), "{t:?}");
    assert!(t.iter().any(|s| s == "magnitude [m/m]") && t.iter().any(|s| s == "phase [deg]"), "{t:?}");
    assert!(t.iter().any(|s| s.starts_with("10⁻")), "{t:?}");
}

/// A study's plots of small outputs (metres of strut travel, 1e-5-sized values) on a log
/// factor write plain numbers too: their axes, colour bars and log factor axes.
#[test]
fn study_plots_write_plain_numbers() {
    use jounce_figures::study::{Carpet, Effects, Scatter};
    let pts: Vec<(f64, f64, f64)> =
        (0..16).map(|i| (1e-5 * (1.0 + i as f64), 2e-3 + 1e-4 * (i % 4) as f64, 100.0 * 1.5f64.powi(i))).collect();
    let s = Scatter {
        title: "t".into(),
        x_label: "a [m]".into(),
        y_label: "b [m]".into(),
        colour_label: "c".into(),
        points: pts.clone(),
        colour_log: true,
        front: vec![],
    };
    let c = Carpet {
        title: "t".into(),
        x_label: "c".into(),
        y_label: "d".into(),
        value_label: "a [m]".into(),
        points: pts.iter().map(|&(a, b, c)| (c, b, a)).collect(),
        x_log: true,
        y_log: false,
    };
    let e = Effects {
        title: "t".into(),
        factors: vec!["c".into()],
        outputs: vec!["a [m]".into()],
        curves: vec![vec![pts.iter().map(|&(a, _, c)| (c, a)).collect()]],
        factor_log: vec![true],
    };
    for svg in [s.svg().unwrap(), c.svg().unwrap(), e.svg().unwrap()] {
        let t = texts(&svg);
        assert!(t.iter().all(|x| !has_exponent(x)), "{t:?}");
    }
}
