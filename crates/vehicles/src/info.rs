//! A plain-text summary of a model at static equilibrium (`jounce info`).

use std::fmt::Write;

use jounce_mbd::{Model, Origin};

/// DOFs, static coordinates, and each element's static extension and preload;
/// tire preloads are the static wheel loads.
pub fn info(model: &Model) -> String {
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
    for (id, name) in model.element_names() {
        if let Some(corner) = name.strip_prefix("tire.") {
            let f = model.static_force(id);
            total += f;
            let _ = writeln!(s, "  {corner:<12} {f:>18.9} N  ({:.3} kg)", f / g);
        }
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
