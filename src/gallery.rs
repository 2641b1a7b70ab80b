//! The figure gallery (docs/figures.md): every kind of figure jounce draws, the ones made
//! here from one case each — the paper's figures for the full car on an ISO 8608 class-C
//! road, and Bode diagrams of the linear full car under in-phase and anti-phase roads —
//! and the ones other pages commit (the bicycle on the sine, the ride plots, a study's,
//! the damper comparison, the work-precision diagrams), shown beside them.
//!
//! `cargo run --release --example gallery` writes it; `tests/docs.rs` draws it again and
//! compares, so the page cannot fall behind the code.

use std::fmt::Write as _;
use std::path::Path;

use jounce_case::{CaseSpec, Record};
use jounce_figures::{Bode, BodeLine, NUMBERS};
use jounce_linear::frf::{phase_deg, unit, Frf, RoadInput};
use jounce_vehicles::spec::{DamperSpec, ProfileSpec};
use jounce_vehicles::{reference_case, VehicleSpec};

/// The folder of the gallery's own figures, below the repository root.
pub const DIR: &str = "docs/figures/gallery";

/// The gallery's files: `(path below the repository root, bytes)` — its figures and the
/// page, docs/figures.md.
pub fn files() -> Result<Vec<(String, Vec<u8>)>, String> {
    let mut out = vec![];
    let mut page = String::from(HEAD);
    // The paper's figures for the full car on class C at 80 km/h, RK4 at 1 ms.
    let mut rough = reference_case();
    rough.speed_kmh = 80.0;
    rough.road.left = ProfileSpec::iso8608_class("C", 300.0, 1);
    let spec = CaseSpec { model: "full".into(), t_end: 5.0, ..CaseSpec::default() };
    let case = spec.case(rough, Record::All).map_err(|e| e.to_string())?;
    let car = case.model().map_err(|e| e.to_string())?;
    let (mut run, _) = case.start(&car, true, jounce_case::Allow::default()).map_err(|e| e.to_string())?;
    let trace = run.record(&car, case.t_end, |_| {}).map_err(|e| e.to_string())?;
    let caption = format!("the reference car on class C: {}", case.describe());
    let _ = writeln!(page, "\n## The paper's figures on a rough road\n\n{caption}.\n");
    for n in NUMBERS {
        let f = jounce_figures::figure(&car, &trace, i64::from(n)).map_err(|e| e.to_string())?;
        let f = f.with_caption(caption.clone());
        let name = format!("{DIR}/full_class_c/{}.png", f.stem());
        let _ = writeln!(page, "![Fig. {n}, full car, class C]({})\n", name.trim_start_matches("docs/"));
        out.push((name, jounce_figures::render_png(&f).map_err(|e| e.to_string())?));
    }
    // Bode diagrams of the linear full car (linear dampers: the reference car's quadratic
    // ones have no damping at rest), in phase and in anti-phase.
    let linear = linear_full_car();
    let car = jounce_vehicles::build(&linear, jounce_vehicles::Layout::Full).map_err(|e| e.to_string())?;
    let frf = Frf::new(&car).with_sides(car.contact_sides());
    let seats = [jounce_ride::Seat::floor("driver", 0.5, 0.35)];
    let freqs: Vec<f64> = (0..=240).map(|k| 0.3 * (100f64).powf(k as f64 / 240.0)).collect();
    let _ = writeln!(page, "\n## Frequency responses (`jounce frf --plot`)\n");
    for (road, channels) in [
        (RoadInput::InPhase, vec!["body.z", "body.pitch", "spring.front_left.deflection", "tire.front_left.load"]),
        (RoadInput::AntiPhase, vec!["body.roll", "spring.front_left.deflection", "tire.front_left.load"]),
    ] {
        let channels: Vec<String> = channels.into_iter().map(String::from).collect();
        let named = jounce_ride::spectral::frf_outputs(&car, &channels, &seats).map_err(|e| e.to_string())?;
        let list: Vec<_> = named.iter().map(|n| n.1).collect();
        let h = frf.responses(road, &list, &freqs).map_err(|e| e.to_string())?;
        let bode = Bode {
            title: format!("frequency response to the road, input {}", road.name()),
            caption: "the reference full car with linear dampers (1500 N*s/m), linearised about static equilibrium"
                .into(),
            freqs: freqs.clone(),
            lines: named
                .iter()
                .enumerate()
                .map(|(k, (name, o))| BodeLine {
                    label: name.clone(),
                    unit: unit(&car, *o),
                    magnitude: h.iter().map(|r| r[k].norm()).collect(),
                    phase_deg: h.iter().map(|r| phase_deg(r[k])).collect(),
                })
                .collect(),
        };
        let name = format!("{DIR}/bode_{}.png", road.name().replace('-', "_"));
        let _ = writeln!(page, "![Bode diagram, {}]({})\n", road.name(), name.trim_start_matches("docs/"));
        out.push((name, bode.png().map_err(|e| e.to_string())?));
    }
    page += TAIL;
    out.push(("docs/figures.md".into(), page.into_bytes()));
    Ok(out)
}

/// The reference full car with linear dampers on two flat tracks (a left and a right side
/// for the anti-phase input).
fn linear_full_car() -> VehicleSpec {
    let mut s = reference_case();
    for c in [&mut s.front, &mut s.rear] {
        c.damper = DamperSpec::Linear { c: 1500.0 };
    }
    s
}

/// Writes the gallery below `root` (the repository).
pub fn write(root: &Path) -> Result<Vec<String>, String> {
    let files = files()?;
    for (name, bytes) in &files {
        let p = root.join(name);
        if let Some(d) = p.parent() {
            std::fs::create_dir_all(d).map_err(|e| format!("{}: {e}", d.display()))?;
        }
        std::fs::write(&p, bytes).map_err(|e| format!("{}: {e}", p.display()))?;
    }
    Ok(files.into_iter().map(|f| f.0).collect())
}

const HEAD: &str = "# Figures

Every kind of figure jounce draws, as a reader of a paper or a thesis sees it. The first two
sections are drawn by `cargo run --release --example gallery` (and checked by
`tests/docs.rs`, which draws them again); the rest are the figures other pages commit, each
regenerated by its own page's command.

Conventions on every figure: SI units with the prefix the data need (`m/s²`, `kN`, `pN`), plain
tick labels (powers of ten as 10ⁿ on log axes), traces named by their channels (`jounce
channels`), and a caption with the case, the road and the solver. A figure's data are in its
CSV (`jounce plot --data`).
";

const TAIL: &str = "
## The paper's figures on the sine (README)

The bicycle: `docs/figures/bicycle/`; the full car: `docs/figures/full/`.

![Fig. 3, bicycle](figures/bicycle/fig03_displacements.png)

![Fig. 11, full car](figures/full/fig11_damping_law.png)

Fig. 11 is drawn in the damper-dyno convention: one damper (the bicycle's lumped axle
element divided by its two), force positive in rebound against the extension rate
positive in rebound — the channel `damper.*.force` has the opposite sign (+ pushes the
anchors apart), which the data's `damper.*.dyno_force` column undoes.

## Ride (docs/ride.md, `jounce ride --plot-dir`)

![road PSD](figures/ride/road_psd.png)

![weightings](figures/ride/weightings.png)

![seat PSD](figures/ride/seat_psd.png)

## A study (docs/studies.md, `jounce study plot`)

![trade-off](figures/studies/pareto.png)

![carpet](figures/studies/carpet.png)

![main effects](figures/studies/effects.png)

## Damper families (docs/dampers.md, `jounce study dampers`)

![damper fronts, class C](figures/dampers/pareto_class_c.png)

## Work-precision (docs/solvers.md, `jounce bench work-precision`)

![work-precision, reference](performance/work_precision_reference.png)

(Drawn before this page's tick-label rule: it is regenerated with its benchmark, `jounce bench work-precision`.)
";
