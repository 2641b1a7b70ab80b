//! The `linear` command(s).

use std::io::{self, Write};

use anyhow::Result;

use crate::args::*;
use crate::solver::setting;
use crate::BadInput;

/// `jounce modes`: natural and damped frequencies, damping ratios and shapes.
pub(crate) fn modes(case: CaseArgs) -> Result<()> {
    let model = case.model()?;
    let mut out = io::stdout().lock();
    let about = if model.pins().is_empty() {
        "static equilibrium, attitude from gravity"
    } else {
        "static equilibrium at the design position"
    };
    writeln!(out, "# modes linearised about {about}; quadratic dampers have no linear part at rest")?;
    writeln!(out, "# f_n = |λ|/2π undamped natural frequency, f_d = Im λ/2π damped natural frequency")?;
    writeln!(
        out,
        "{:>10} {:>10} {:>10}  shape (position part, largest = 1; magnitude∠phase°)",
        "f_n [Hz]", "f_d [Hz]", "zeta"
    )?;
    for m in jounce_linear::modes(&model) {
        let shape: Vec<String> = m
            .shape
            .iter()
            .filter(|(_, v)| v.norm() > 1e-3)
            .map(|(n, v)| format!("{n} {:.3}∠{:.0}", v.norm(), v.im.atan2(v.re).to_degrees()))
            .collect();
        writeln!(
            out,
            "{:>10.4} {:>10.4} {:>10.4}  {}",
            m.frequency_hz,
            m.damped_frequency_hz,
            m.damping_ratio,
            shape.join(", ")
        )?;
    }
    Ok(())
}

/// `jounce frf`: frequency responses as CSV on stdout (magnitude and phase of each output
/// per metre of road, units in the header), and the Bode diagram with `--plot`.
pub(crate) fn frf(
    case: CaseArgs,
    (f_min, f_max, points): (f64, f64, usize),
    input: &str,
    outputs: Vec<String>,
    seats: Vec<jounce_ride::Seat>,
    plot: Option<std::path::PathBuf>,
    allow_undamped: bool,
) -> Result<()> {
    use jounce_linear::frf::{log_spaced, phase_deg, unit, Frf, Output, RoadInput};
    if !(f_min.is_finite() && f_min > 0.0) {
        return Err(setting("f_min", f_min, "must be a positive, finite frequency [Hz]"));
    }
    if !(f_max.is_finite() && f_max > f_min) {
        return Err(setting("f_max", f_max, &format!("must be finite and above f_min = {f_min} Hz")));
    }
    if points < 2 {
        return Err(setting("points", points, "needs at least 2 frequencies"));
    }
    let road = RoadInput::parse(input).ok_or_else(|| {
        let known: Vec<&str> = RoadInput::ALL.iter().map(|r| r.name()).collect();
        setting("input", input, &format!("one of {}", known.join(", ")))
    })?;
    let car = case.model()?;
    let mut note = None;
    if let Some(reason) = jounce_ride::spectral::undamped_at_rest(&car) {
        if !allow_undamped {
            return Err(BadInput(format!("{reason}; --allow-undamped gives its response anyway")).into());
        }
        crate::warn(&format!("{reason}: its response is given undamped (--allow-undamped)"));
        note = Some("UNDAMPED: the dampers' damping at rest is zero".to_string());
    }
    let frf = Frf::new(&car).with_sides(car.contact_sides());
    // A bicycle or quarter car has one track: its in-phase input is its left track's.
    let road = if frf.tracks() < 2 && road == RoadInput::InPhase { RoadInput::Left } else { road };
    let named = jounce_ride::spectral::frf_outputs(&car, &outputs, &seats).map_err(|e| {
        let f = e.fields();
        BadInput(if f.key == "output" { format!("--output {}: {}", f.value, f.reason) } else { e.to_string() })
    })?;
    let list: Vec<Output> = named.iter().map(|n| n.1).collect();
    for (name, o) in &named {
        frf.check_output(*o).map_err(|e| BadInput(format!("--output {name}: {e}")))?;
    }
    let freqs = log_spaced(f_min, f_max, points);
    let h = frf.responses(road, &list, &freqs).map_err(|e| BadInput(format!("--input {input}: {e}")))?;
    let mut text = format!(
        "# frequency responses per metre of road height, input {} ({}), linearised about static equilibrium{}\n",
        road.name(),
        case.case_name(),
        note.as_ref().map_or_else(String::new, |n| format!("; {n}"))
    );
    text += "f [Hz]";
    for (name, o) in &named {
        text += &format!(",{name} |H| [{}],{name} phase [deg]", unit(&car, *o));
    }
    text += "\n";
    for (f, row) in freqs.iter().zip(&h) {
        text += &format!("{f:e}");
        for v in row {
            text += &format!(",{:e},{:e}", v.norm(), phase_deg(*v));
        }
        text += "\n";
    }
    crate::output::stdout(&text)?;
    if let Some(p) = plot {
        let bode = jounce_figures::Bode {
            title: format!("frequency response to the road, input {}", road.name()),
            caption: format!(
                "{}: {}, linearised about static equilibrium{}",
                case.case_name(),
                case.layout(),
                note.map_or_else(String::new, |n| format!("; {n}"))
            ),
            freqs: freqs.clone(),
            lines: named
                .iter()
                .enumerate()
                .map(|(k, (name, o))| jounce_figures::BodeLine {
                    label: name.clone(),
                    unit: unit(&car, *o),
                    magnitude: h.iter().map(|r| r[k].norm()).collect(),
                    phase_deg: h.iter().map(|r| phase_deg(r[k])).collect(),
                })
                .collect(),
        };
        let png = p.extension().is_some_and(|e| e == "png");
        let bytes = if png { bode.png()? } else { bode.svg()?.into_bytes() };
        crate::output::write_output(&p, |w| Ok(w.write_all(&bytes)?))?;
    }
    Ok(())
}
