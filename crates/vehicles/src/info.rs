//! A plain-text summary of a model at static equilibrium (`jounce info`).

use std::fmt::Write;

use jounce_mbd::{Law, Model, Origin};

use crate::{CarModel, ConfigError, Layout, VehicleSpec};

/// DOFs, static coordinates, and each element's static extension and preload;
/// tire preloads are the static wheel loads.
pub fn info(car: &CarModel) -> String {
    let model = &car.model;
    let mut s = String::new();
    let g = model.gravity();
    let _ = writeln!(s, "degrees of freedom: {} (states: {})", model.ndof(), model.nstates());
    let _ = writeln!(s, "speed: {:.6} m/s ({:.3} km/h), gravity {g} m/s^2", model.speed(), model.speed() * 3.6);
    if model.pins().is_empty() {
        let _ = writeln!(s, "static position: from gravity (every spring at its free length at zero; nothing held)");
    } else {
        let held: Vec<String> = model.pins().iter().map(|p| format!("{} = {:+.6e}", p.name, p.value)).collect();
        let ties: Vec<&str> = model.ties().iter().map(|t| t.name.as_str()).collect();
        let _ = writeln!(
            s,
            "static position: design position, held at {}{}; installed lengths (preloads) solved",
            held.join(", "),
            if ties.is_empty() { String::new() } else { format!(" with {}", ties.join(", ")) }
        );
    }
    for (id, name, body) in model.bodies() {
        let o = model.body_offset(id);
        let angles: Vec<String> = body
            .dof_names()
            .iter()
            .enumerate()
            .filter(|(_, d)| **d != "z")
            .map(|(k, d)| format!("{d} {:+.9}°", model.q_static()[o + k].to_degrees()))
            .collect();
        if !angles.is_empty() {
            let _ = writeln!(s, "static attitude of {name}: {}", angles.join(", "));
        }
    }
    let _ = writeln!(s, "\nbodies (static coordinates, absolute: zero is the body's design position):");
    for (id, name, body) in model.bodies() {
        let o = model.body_offset(id);
        let coords: Vec<String> = body
            .dof_names()
            .iter()
            .enumerate()
            .map(|(k, d)| format!("{d} = {:+.6e} {}", model.q_static()[o + k], body.dof_unit(k)))
            .collect();
        let _ = writeln!(s, "  {name:<22} mass {:>9.3} kg  {}", body.mass(), coords.join(", "));
    }
    let _ = writeln!(
        s,
        "\nelements at static equilibrium (extension as the law sees it; preload = force, + pushes apart;\n\
         offset = the measure at which the law sees zero extension: solved for installed springs):"
    );
    for (id, name) in model.element_names() {
        let origin = match model.origin(id) {
            Origin::Free => "free",
            Origin::Static => "static",
            Origin::Installed => "installed",
            Origin::Given => "fitted",
        };
        let _ = writeln!(
            s,
            "  {name:<26} {origin:<9} extension {:+.9e} m   preload {:+18.9} N   offset {:+.9e} m",
            model.static_extension(id),
            model.static_force(id) + 0.0, // prints −0 as 0
            model.extension_offset(id) + 0.0
        );
    }
    let _ = writeln!(s, "\nstatic wheel loads (tire normal force):");
    let mut total = 0.0;
    for c in &car.handles.corners {
        let f = model.static_force(c.tire);
        total += f;
        let _ = writeln!(s, "  {:<12} {f:>18.9} N  ({:.3} kg)", c.name, f / g);
    }
    let _ = writeln!(s, "  {:<12} {total:>18.9} N  ({:.3} kg)", "total", total / g);
    if !model.commands().is_empty() {
        let _ = writeln!(s, "\ncommanded elements (force = actual command × unit law):");
        for c in model.commands() {
            let cmd = &c.command;
            let by = match c.controller {
                Some(j) => {
                    let ctl = &model.controllers()[j];
                    format!("controller sampling at {:.6} Hz", 1.0 / ctl.period)
                }
                None => "set from outside".into(),
            };
            let lag = if cmd.lag > 0.0 {
                format!("lag {:.6e} s ({:.3} Hz)", cmd.lag, 1.0 / (2.0 * std::f64::consts::PI * cmd.lag))
            } else {
                "no lag".into()
            };
            let _ = writeln!(
                s,
                "  {:<26} {:?} in [{}, {}] {}, {lag}, {by}",
                c.name,
                cmd.actuation,
                cmd.min,
                cmd.max,
                cmd.actuation.unit()
            );
        }
    }
    if !model.breakpoint_times().is_empty() {
        let t: Vec<String> = model.breakpoint_times().iter().take(8).map(|t| format!("{t:.6}")).collect();
        let _ = writeln!(s, "\nroad breakpoints [s]: {}", t.join(", "));
    }
    s
}

/// What a user should know of a model's static state that is not an error: the bump
/// stops it rests on (a load case heavy enough to close a stop's gap at rest).
pub fn static_warnings(model: &Model) -> Vec<String> {
    model
        .element_names()
        .filter(|(id, _)| matches!(model.law(*id), Law::Bumper(_) | Law::ProgressiveBumper(_)))
        .filter(|(id, _)| model.static_force(*id) != 0.0)
        .map(|(id, name)| {
            format!(
                "the car rests on `{name}` at static equilibrium (static force {:.3} N, extension {:+.6e} m past its \
                 zero): the load closes the stop's gap",
                model.static_force(id),
                model.static_extension(id)
            )
        })
        .collect()
}

/// A load case's static state against the design position: how far the car sank and
/// pitched under the load case's masses, with its hardware fixed.
#[derive(Clone, Debug, PartialEq)]
pub struct LoadCaseStatics {
    /// The load case's name.
    pub name: String,
    /// The mass it adds \[kg\].
    pub added_mass: f64,
    /// Height change of the body's datum (the empty body's CG) \[m\], up positive.
    pub z: f64,
    /// Pitch change \[rad\], nose-up positive (0 for the quarter car).
    pub pitch: f64,
    /// Roll change \[rad\], left side up positive (0 but for the full car).
    pub roll: f64,
    /// Per corner (axle, for the bicycle and the quarter car).
    pub corners: Vec<CornerStatics>,
}

/// One corner of [`LoadCaseStatics`].
#[derive(Clone, Debug, PartialEq)]
pub struct CornerStatics {
    /// `front`, `rear_left`, …
    pub name: String,
    /// Change of the strut's length \[m\] (negative: compressed further, the sag).
    pub strut: f64,
    /// Static tire load \[N\] with the load case aboard (the axle's, for the bicycle).
    pub tire_load: f64,
    /// The same at the design load \[N\].
    pub design_tire_load: f64,
}

/// The static state of the load case `spec.load` selects against the design position,
/// or `None` at the design load.
pub fn load_case_statics(spec: &VehicleSpec, layout: Layout) -> Result<Option<LoadCaseStatics>, ConfigError> {
    let Some((_, lc)) = spec.selected_load_case()? else {
        return Ok(None);
    };
    let design = crate::assembly::build_design(spec, layout)?;
    let loaded = crate::assembly::assemble_loaded(spec, layout, &design.model)?.build()?;
    // The same assembly code made both, so a handle of one is the other's.
    let (body, corners) = (design.handles.body, &design.handles.corners);
    let datum_z = |m: &Model| {
        let b = m.body(body);
        let (o, nb) = (m.body_offset(body), b.ndof());
        let x = m.static_state();
        let [dx, dy] = m.datum(body);
        b.point(dx, dy, &x[o..o + nb], &x[m.ndof() + o..m.ndof() + o + nb]).z
    };
    let angle = |m: &Model, k: usize| {
        let b = m.body(body);
        if k < b.ndof() {
            m.q_static()[m.body_offset(body) + k]
        } else {
            0.0
        }
    };
    Ok(Some(LoadCaseStatics {
        name: lc.name.clone(),
        added_mass: lc.payload.iter().map(|p| p.mass).sum(),
        z: datum_z(&loaded) - datum_z(&design),
        pitch: angle(&loaded, 1) - angle(&design, 1),
        roll: angle(&loaded, 2) - angle(&design, 2),
        corners: corners
            .iter()
            .map(|c| CornerStatics {
                name: c.name.clone(),
                strut: loaded.static_extension(c.spring) - design.static_extension(c.spring),
                tire_load: loaded.static_force(c.tire),
                design_tire_load: design.static_force(c.tire),
            })
            .collect(),
    }))
}

/// [`load_case_statics`] as text for `jounce info` (empty at the design load).
pub fn load_case_info(spec: &VehicleSpec, layout: Layout) -> Result<String, ConfigError> {
    let Some(l) = load_case_statics(spec, layout)? else {
        return Ok(String::new());
    };
    let mut s = String::new();
    let _ = writeln!(
        s,
        "\nload case `{}` (+{} kg), hardware fitted at the design position; its static state from the design \
         position:",
        l.name, l.added_mass
    );
    let _ = writeln!(
        s,
        "  body datum (the empty body's CG): z {:+.12e} m, pitch {:+.12e} rad ({:+.6}°), roll {:+.12e} rad ({:+.6}°)",
        l.z,
        l.pitch,
        l.pitch.to_degrees(),
        l.roll,
        l.roll.to_degrees()
    );
    let _ = writeln!(s, "  corner        strut sag [m] (− compressed)   tire load [N]       at design load [N]");
    for c in &l.corners {
        let _ = writeln!(
            s,
            "  {:<12} {:+.12e}          {:>18.9} {:>18.9}",
            c.name, c.strut, c.tire_load, c.design_tire_load
        );
    }
    Ok(s)
}
