//! Static equilibrium under gravity: Newton on the unbalanced generalized forces at
//! rest, `M·q̈(q, q̇ = 0) = 0`, with a central-difference Jacobian (the stiffness
//! matrix) and a small dense LU solve (nalgebra). The residual is in force units so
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

/// Step of the central differences [m or rad]: truncation ~h²·|q̈'''| and round-off
/// ~1e-16·|q̈|/h balance near 1e-6 for coordinates of order 0.1–1.
const FD_STEP: f64 = 1e-6;
/// Newton stops when the update is below this [m or rad] (a few ulps of a 1 m coordinate).
const STEP_TOL: f64 = 1e-13;
const MAX_ITER: usize = 100;

pub(crate) fn settle(model: &mut Model) -> Result<(), BuildError> {
    let n = model.ndof;
    let mut ws = model.workspace();
    ws.equilibrium = true;
    let mut x = vec![0.0; 2 * n];
    // Initial guess: the free configuration lowered onto the lowest road point under
    // any contact, so that no tire starts in the air (a wheel hanging above the road
    // has no stiffness and would make the first Jacobian singular).
    model.evaluate(&mut ws, 0.0, &x);
    let lowest = ws.road.iter().map(|r| r.0).fold(f64::INFINITY, f64::min);
    if lowest.is_finite() {
        for b in &model.bodies {
            x[b.offset] = lowest;
        }
    }
    let mut r = vec![0.0; n];
    let residual = |ws: &mut crate::Workspace, x: &[f64], r: &mut [f64]| model.unbalanced_forces(ws, x, r);
    residual(&mut ws, &x, &mut r);
    let mut norm = inf_norm(&r);
    let mut converged = false;
    for _ in 0..MAX_ITER {
        let mut jac = DMatrix::<f64>::zeros(n, n);
        let mut rp = vec![0.0; n];
        let mut rm = vec![0.0; n];
        for j in 0..n {
            let q0 = x[j];
            x[j] = q0 + FD_STEP;
            residual(&mut ws, &x, &mut rp);
            x[j] = q0 - FD_STEP;
            residual(&mut ws, &x, &mut rm);
            x[j] = q0;
            for i in 0..n {
                jac[(i, j)] = (rp[i] - rm[i]) / (2.0 * FD_STEP);
            }
        }
        let lu = jac.clone().lu();
        let Some(dq) = lu.solve(&DVector::from_column_slice(&r)) else {
            return Err(singular(model, &jac));
        };
        if dq.iter().any(|v| !v.is_finite()) {
            return Err(singular(model, &jac));
        }
        // Backtracking: halve the step until the residual decreases (tire lift-off and
        // bump stops make the residual only piecewise smooth).
        let mut lambda = 1.0;
        let q_old: Vec<f64> = x[..n].to_vec();
        loop {
            for i in 0..n {
                x[i] = q_old[i] - lambda * dq[i];
            }
            residual(&mut ws, &x, &mut r);
            let new_norm = inf_norm(&r);
            if new_norm <= norm || lambda < 1e-6 {
                norm = new_norm;
                break;
            }
            lambda *= 0.5;
        }
        if lambda * dq.amax() < STEP_TOL {
            converged = true;
            break;
        }
    }
    if !converged || !norm.is_finite() {
        return Err(BuildError::Equilibrium {
            reason: format!("Newton did not converge in {MAX_ITER} iterations (residual {norm:.3e} N)"),
        });
    }
    // Residual bound: 1e-10 of the total weight (round-off of sums of preloads of
    // that size is ~1e-16 of it).
    if norm > 1e-10 * model.weight().max(1.0) {
        return Err(BuildError::Equilibrium {
            reason: format!("residual {norm:.3e} N after convergence (a singular or discontinuous support?)"),
        });
    }
    model.q_static = x[..n].to_vec();
    let e_raw: Vec<f64> = ws.el.iter().map(|s| s.ext).collect();
    for (el, e) in model.elements.iter_mut().zip(&e_raw) {
        if el.options.origin == Origin::Static {
            el.e_ref = *e;
        }
    }
    // The reported static values, still on the frozen road (the road velocity at
    // t = 0 belongs to the first instant of the run, not to the static state);
    // the static-origin elements now see zero extension and exert no force.
    model.evaluate(&mut ws, 0.0, &x);
    model.e_static = ws.el.iter().map(|s| s.ext).collect();
    model.f_static = ws.el.iter().map(|s| s.force).collect();
    Ok(())
}

fn inf_norm(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

fn singular(model: &Model, jac: &DMatrix<f64>) -> BuildError {
    // Name a coordinate that nothing stiffens: its column is (numerically) zero.
    let mut unsupported = vec![];
    for (id, name, body) in model.bodies() {
        let o = model.body_offset(id);
        for (k, dof) in body.dof_names().iter().enumerate() {
            if jac.column(o + k).amax() == 0.0 {
                unsupported.push(format!("{name}.{dof}"));
            }
        }
    }
    let reason = if unsupported.is_empty() {
        "the stiffness matrix is singular".to_string()
    } else {
        format!("nothing supports {} (the stiffness matrix is singular)", unsupported.join(", "))
    };
    BuildError::Equilibrium { reason }
}
