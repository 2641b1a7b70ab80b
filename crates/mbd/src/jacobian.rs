//! The analytic Jacobian ∂ẋ/∂x of the right-hand side, assembled from the same
//! parts as the right-hand side: each element contributes through its geometry
//! (the Jacobian rows and Hessians of its anchor points) and its law's tangents
//! (∂f/∂e, ∂f/∂v); each body through its mass matrix and velocity terms.
//!
//! With `G = ∂e/∂q` (the element's generalized direction) and `w = ∂v/∂q =
//! Σ cᵢ·Hᵢ·q̇` (Hᵢ the Hessian of anchor point i's height), an element with force
//! `f(e, v)` adds to `Q = f·G`:
//! `∂Q/∂q += f_e·G·Gᵀ + f_v·G·wᵀ + f·Σ cᵢ·Hᵢ` and `∂Q/∂q̇ += f_v·G·Gᵀ`.
//! Each body then maps `q̈ᵢ = (Qᵢ − hᵢ)/Mᵢᵢ − g·δᵢ₀` through the quotient rule.

use crate::element::Anchor;
use crate::model::Model;
use crate::workspace::Workspace;

impl Model {
    /// The Jacobian `J = ∂ẋ/∂x` at `(t, x)`, written column-major into `jac`
    /// (length `nstates²`: `jac[i + j·nstates] = ∂ẋᵢ/∂xⱼ`). Does not allocate.
    ///
    /// At the kinks of a law (a tire lifting off, a bump stop engaging) it uses the
    /// law's own one-sided tangent.
    // Index loops mirror the block formulas above (rows and columns of dense blocks).
    #[allow(clippy::needless_range_loop)]
    pub fn jacobian(&self, ws: &mut Workspace, t: f64, x: &[f64], jac: &mut [f64]) {
        let n = self.ndof;
        let ns = 2 * n;
        assert_eq!(jac.len(), ns * ns, "Jacobian length");
        self.evaluate(ws, t, x);
        let (q, qd) = x.split_at(n);
        let Workspace { jac: slots, records, jacobian: s, .. } = ws;
        for (h, p) in s.hess.iter_mut().zip(&self.points) {
            let b = &self.bodies[p.body.0];
            *h = b.body.point_hessian(p.x, p.y, &q[b.offset..b.offset + b.body.ndof()]);
        }
        s.dq.iter_mut().for_each(|v| *v = 0.0);
        s.dqd.iter_mut().for_each(|v| *v = 0.0);
        for (el, r) in self.elements.iter().zip(records.iter()) {
            let (fe, fv, f) = (r.d_ext, r.d_rate, r.force);
            if fe == 0.0 && fv == 0.0 && f == 0.0 {
                continue;
            }
            s.g.iter_mut().for_each(|v| *v = 0.0);
            s.w.iter_mut().for_each(|v| *v = 0.0);
            let g = &self.groups[el.group];
            for term in &self.terms[g.terms.0..g.terms.1] {
                if let Anchor::Point(p) = term.at {
                    let (pd, coeff) = (&self.points[p.0], term.coeff);
                    let (o, nb) = (pd.offset, self.bodies[pd.body.0].body.ndof());
                    let h = &s.hess[p.0];
                    for j in 0..nb {
                        s.g[o + j] += coeff * slots[pd.slots[j]];
                        let hq: f64 = (0..nb).map(|k| h[j][k] * qd[o + k]).sum();
                        s.w[o + j] += coeff * hq;
                        if f != 0.0 {
                            for k in 0..nb {
                                s.dq[(o + j) * n + o + k] += f * coeff * h[j][k];
                            }
                        }
                    }
                }
            }
            for r in 0..n {
                let gr = s.g[r];
                if gr == 0.0 {
                    continue;
                }
                for c in 0..n {
                    s.dq[r * n + c] += gr * (fe * s.g[c] + fv * s.w[c]);
                    s.dqd[r * n + c] += fv * gr * s.g[c];
                }
            }
        }
        jac.iter_mut().for_each(|v| *v = 0.0);
        for i in 0..n {
            jac[i + (n + i) * ns] = 1.0; // ∂q̇/∂q̇
        }
        for b in &self.bodies {
            let (o, nb) = (b.offset, b.body.ndof());
            let inertia = b.body.inertia(&q[o..o + nb], &qd[o..o + nb]);
            for i in 0..nb {
                let row = o + i;
                let m = inertia.m[i];
                let net = ws.gen_force[row] - inertia.h[i]; // M_ii·(q̈_i + g·δ_i0)
                for c in 0..n {
                    let mut dq = s.dq[row * n + c];
                    let mut dqd = s.dqd[row * n + c];
                    let mut dm = 0.0;
                    if (o..o + nb).contains(&c) {
                        let k = c - o;
                        dq -= inertia.dh_dq[i][k];
                        dqd -= inertia.dh_dqd[i][k];
                        dm = inertia.dm_dq[i][k];
                    }
                    jac[(n + row) + c * ns] = dq / m - net * dm / (m * m);
                    jac[(n + row) + (n + c) * ns] = dqd / m;
                }
            }
        }
    }
}

impl Model {
    /// The input matrices of the road: `b_height[i + c·nstates] = ∂ẋᵢ/∂z_road,c` and
    /// `b_rate[i + c·nstates] = ∂ẋᵢ/∂ż_road,c` at `(t, x)`, from the same law tangents
    /// and geometry as the Jacobian (column-major, `nstates × ncontacts`).
    pub fn road_input_matrices(&self, ws: &mut Workspace, t: f64, x: &[f64], b_height: &mut [f64], b_rate: &mut [f64]) {
        let n = self.ndof;
        let ns = 2 * n;
        self.evaluate(ws, t, x);
        b_height.iter_mut().for_each(|v| *v = 0.0);
        b_rate.iter_mut().for_each(|v| *v = 0.0);
        let (q, qd) = x.split_at(n);
        for (el, r) in self.elements.iter().zip(&ws.records) {
            let (fe, fv) = (r.d_ext, r.d_rate);
            let g = &self.groups[el.group];
            let terms = &self.terms[g.terms.0..g.terms.1];
            for road in terms {
                let Anchor::Road(contact) = road.at else { continue };
                for term in terms {
                    let Anchor::Point(p) = term.at else { continue };
                    let pd = &self.points[p.0];
                    let b = &self.bodies[pd.body.0];
                    let nb = b.body.ndof();
                    let m = b.body.inertia(&q[b.offset..b.offset + nb], &qd[b.offset..b.offset + nb]).m;
                    for (j, &slot) in pd.slots[..nb].iter().enumerate() {
                        let (gj, col) = (ws.jac[slot], contact.0 * ns);
                        let row = n + b.offset + j;
                        b_height[row + col] += fe * road.coeff * term.coeff * gj / m[j];
                        b_rate[row + col] += fv * road.coeff * term.coeff * gj / m[j];
                    }
                }
            }
        }
    }
}
