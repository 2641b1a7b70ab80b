//! Static equilibrium under gravity: Newton on the unbalanced generalized forces at
//! rest, `M·q̈(q, q̇ = 0) = 0`, with a central-difference Jacobian (the stiffness
//! matrix) and a small dense LU solve (nalgebra).
//!
//! With a design position the same Newton solves a different square system: the
//! pinned coordinates are held at their values and the offsets of the
//! `Origin::Installed` elements (a spring's installed length) become unknowns in their
//! place, with the ties as extra conditions. A car is then built the way Adams Car's
//! ride-height installation and CarSim's design load build it: at its design attitude,
//! with the preloads that hold it there. The residual is in force units so
//! that a light, stiffly mounted body (a 1 kg strut mount on a 1e9 N/m bushing) does
//! not dominate the line search: in accelerations its rows are 1e9 times louder.
//! Spring and tire preloads are what comes out; nothing is hand-set. Elements
//! measured from static equilibrium (bump stops) are left out of the solve and then
//! referenced to its result. The road is frozen at its t = 0 height: at rest, the
//! road's own velocity at t = 0 (the sine starts with a slope) is not part of the
//! static state.

use nalgebra::{DMatrix, DVector};

use crate::element::Origin;
use crate::error::BuildError;
use crate::model::Model;
use crate::workspace::Workspace;

/// Step of the central differences [m or rad]: truncation ~h²·|q̈'''| and round-off
/// ~1e-16·|q̈|/h balance near 1e-6 for coordinates of order 0.1–1.
const FD_STEP: f64 = 1e-6;
/// Newton stops when the update is below this [m or rad] (a few ulps of a 1 m coordinate).
const STEP_TOL: f64 = 1e-13;
const MAX_ITER: usize = 100;

pub(crate) fn settle(model: &mut Model) -> Result<(), BuildError> {
    let n = model.ndof;
    let mut ws = model.workspace();
    let mut x = vec![0.0; 2 * n];
    // Initial guess: the free configuration lowered onto the lowest road point under
    // any contact, so that no tire starts in the air (a wheel hanging above the road
    // has no stiffness and would make the first Jacobian singular).
    model.evaluate_at_rest(&mut ws, &x);
    let lowest = model.contacts.iter().map(|c| ws.anchors[c.anchor][0]).fold(f64::INFINITY, f64::min);
    if lowest.is_finite() {
        for b in &model.bodies {
            x[b.offset] = lowest;
        }
    }
    // The unknowns: every coordinate that is not pinned, then the offset of every
    // installed element (its installed length). The conditions: every coordinate's
    // force balance, then the ties. `build` has checked that they are as many.
    for p in &model.pins {
        x[p.coord] = p.value;
    }
    let unknowns: Vec<Unknown> = (0..n)
        .filter(|i| !model.pins.iter().any(|p| p.coord == *i))
        .map(Unknown::Coord)
        .chain(
            model
                .elements
                .iter()
                .enumerate()
                .filter(|(_, e)| e.options.origin == Origin::Installed)
                .map(|(i, _)| Unknown::Offset(i)),
        )
        .collect();
    let m = n + model.ties.len();
    debug_assert_eq!(unknowns.len(), m, "checked in build");
    let mut u: Vec<f64> = unknowns.iter().map(|k| get(model, &x, *k)).collect();
    let mut r = vec![0.0; m];
    residual(model, &mut ws, &unknowns, &u, &mut x, &mut r);
    let mut norm = inf_norm(&r);
    let mut converged = false;
    let mut rp = vec![0.0; m];
    let mut rm = vec![0.0; m];
    for _ in 0..MAX_ITER {
        let mut jac = DMatrix::<f64>::zeros(m, m);
        for j in 0..m {
            let u0 = u[j];
            u[j] = u0 + FD_STEP;
            residual(model, &mut ws, &unknowns, &u, &mut x, &mut rp);
            u[j] = u0 - FD_STEP;
            residual(model, &mut ws, &unknowns, &u, &mut x, &mut rm);
            u[j] = u0;
            for i in 0..m {
                jac[(i, j)] = (rp[i] - rm[i]) / (2.0 * FD_STEP);
            }
        }
        let lu = jac.clone().lu();
        let Some(du) = lu.solve(&DVector::from_column_slice(&r)) else {
            return Err(singular(model, &unknowns, &jac));
        };
        if du.iter().any(|v| !v.is_finite()) {
            return Err(singular(model, &unknowns, &jac));
        }
        // Backtracking: halve the step until the residual decreases (tire lift-off and
        // bump stops make the residual only piecewise smooth).
        let mut lambda = 1.0;
        let u_old = u.clone();
        loop {
            for i in 0..m {
                u[i] = u_old[i] - lambda * du[i];
            }
            residual(model, &mut ws, &unknowns, &u, &mut x, &mut r);
            let new_norm = inf_norm(&r);
            if new_norm <= norm || lambda < 1e-6 {
                norm = new_norm;
                break;
            }
            lambda *= 0.5;
        }
        if lambda * du.amax() < STEP_TOL {
            converged = true;
            break;
        }
    }
    if !converged || !norm.is_finite() {
        // Name the likely culprit: the stiffest element against the softest, whose
        // ratio sets the conditioning of the stiffness matrix.
        let (mut stiff, mut soft) = ((f64::NEG_INFINITY, ""), (f64::INFINITY, ""));
        for (st, el) in ws.records.iter().zip(&model.elements) {
            let k = st.d_ext.abs();
            if k > stiff.0 {
                stiff = (k, el.name.as_str());
            }
            if k > 0.0 && k < soft.0 {
                soft = (k, el.name.as_str());
            }
        }
        let culprit = if stiff.0.is_finite() && soft.0.is_finite() {
            format!(
                "; the stiffest element is `{}` ({:.3e} N/m) and the softest `{}` ({:.3e} N/m): a ratio of {:.1e} \
                 leaves the force balance to round-off (join so stiff a part rigidly, or soften it)",
                stiff.1,
                stiff.0,
                soft.1,
                soft.0,
                stiff.0 / soft.0
            )
        } else {
            String::new()
        };
        return Err(BuildError::Equilibrium {
            reason: format!("Newton did not converge in {MAX_ITER} iterations (residual {norm:.3e} N){culprit}"),
        });
    }
    // Residual bound: 1e-10 of the total weight (round-off of sums of preloads of
    // that size is ~1e-16 of it).
    if norm > 1e-10 * model.weight().max(1.0) {
        return Err(BuildError::Equilibrium {
            reason: format!("residual {norm:.3e} N after convergence (a singular or discontinuous support?)"),
        });
    }
    // The last residual call (the accepted Newton step) left the solution in `x`, the
    // offsets and `ws`; pinned coordinates were never touched, so they hold their
    // values exactly.
    model.q_static = x[..n].to_vec();
    for m in &mut model.members {
        if m.from_static {
            m.e_ref += ws.records[m.element].ext;
        }
    }
    // The reported static values, still on the frozen road (the road velocity at
    // t = 0 belongs to the first instant of the run, not to the static state);
    // the static-origin elements now see zero extension and exert no force.
    model.evaluate_at_rest(&mut ws, &x);
    model.e_static = ws.records.iter().map(|s| s.ext).collect();
    model.f_static = ws.records.iter().map(|s| s.force).collect();
    Ok(())
}

/// One unknown of the static solve.
#[derive(Clone, Copy, Debug)]
enum Unknown {
    /// A generalized coordinate that is not pinned.
    Coord(usize),
    /// The offset (installed length) of an `Origin::Installed` element.
    Offset(usize),
}

fn get(model: &Model, x: &[f64], k: Unknown) -> f64 {
    match k {
        Unknown::Coord(i) => x[i],
        Unknown::Offset(e) => model.members[model.elements[e].member].e_ref,
    }
}

/// The static solve's residual at unknowns `u` into `r`: each coordinate's
/// unbalanced force (force units: see the module docs), then each tie's imbalance
/// \[N\]. Writes `u` into the state `x` and the installed elements' offsets.
fn residual(model: &mut Model, ws: &mut Workspace, unknowns: &[Unknown], u: &[f64], x: &mut [f64], r: &mut [f64]) {
    for (k, v) in unknowns.iter().zip(u) {
        match *k {
            Unknown::Coord(i) => x[i] = *v,
            Unknown::Offset(e) => model.members[model.elements[e].member].e_ref = *v,
        }
    }
    let n = model.ndof;
    model.unbalanced_forces(ws, x, &mut r[..n]);
    for (out, tie) in r[n..].iter_mut().zip(&model.ties) {
        *out = tie.terms.iter().map(|(e, c)| c * ws.records[e.0].force).sum::<f64>() - tie.value;
    }
}

fn inf_norm(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

fn singular(model: &Model, unknowns: &[Unknown], jac: &DMatrix<f64>) -> BuildError {
    // Name an unknown that nothing stiffens: its column is (numerically) zero.
    let mut coords = vec![];
    for (_, name, body) in model.bodies() {
        for dof in body.dof_names() {
            coords.push(format!("{name}.{dof}"));
        }
    }
    let unsupported: Vec<String> = unknowns
        .iter()
        .enumerate()
        .filter(|(j, _)| jac.column(*j).amax() == 0.0)
        .map(|(_, k)| match *k {
            Unknown::Coord(i) => coords[i].clone(),
            Unknown::Offset(e) => format!("the installed length of `{}`", model.elements[e].name),
        })
        .collect();
    let reason = if unsupported.is_empty() {
        if model.pins.is_empty() {
            "the stiffness matrix is singular".to_string()
        } else {
            "the stiffness matrix is singular: the installed elements cannot hold the pinned coordinates \
             independently"
                .to_string()
        }
    } else {
        format!("nothing supports {} (the stiffness matrix is singular)", unsupported.join(", "))
    };
    BuildError::Equilibrium { reason }
}

impl Model {
    /// Largest unbalanced generalized force |M_ii·q̈_i| [N or N·m] at the static state,
    /// at rest on the road frozen at its t = 0 heights: the residual of the equilibrium
    /// solve, in force units so that a light, stiffly mounted body does not dominate.
    pub fn equilibrium_residual(&self) -> f64 {
        let mut ws = self.workspace();
        let mut r = vec![0.0; self.ndof];
        self.unbalanced_forces(&mut ws, &self.static_state(), &mut r);
        inf_norm(&r)
    }

    /// The unbalanced generalized forces `M_ii·q̈_i` [N or N·m] at rest at `(t = 0, x)`
    /// into `out`: the residual of the static solve.
    fn unbalanced_forces(&self, ws: &mut Workspace, x: &[f64], out: &mut [f64]) {
        self.evaluate_at_rest(ws, x);
        let (q, qd) = x.split_at(self.ndof);
        for b in &self.bodies {
            let r = b.offset..b.offset + b.body.ndof();
            let m = b.body.inertia(&q[r.clone()], &qd[r.clone()]).m;
            for (k, i) in r.enumerate() {
                out[i] = m[k] * ws.qdd[i];
            }
        }
    }
}
