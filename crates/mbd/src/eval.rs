//! The one evaluation of a model: from a state to the anchors' heights, the groups'
//! measures and forces, the generalized forces and the accelerations, walking the
//! model's flat lists (`model.rs`). Everything else reads it: the right-hand side runs
//! it without records; the outputs, energy, switching functions, the Jacobian's inputs
//! and the static solve run it with every element's record kept. Generated code
//! (`jounce-jit`) translates these same lists and is checked against this function,
//! bitwise.
//!
//! Every sum starts from −0.0, which is exactly the identity of floating-point
//! addition (`−0 + x = x` for every `x`, zeros included), so a sum of one term is that
//! term bit for bit, as straight-line code that stores the first term computes it.

use crate::control::Actuation;
use crate::ids::ElementId;
use crate::law::{ForceLaw, LawEval};
use crate::model::{CompiledRhs, Energy, Member, Model};
use crate::workspace::{ElementRecord, Workspace};

/// What an evaluation keeps and how it sees the road.
trait Mode {
    /// Keep every element's record (extension, rate, force, tangents).
    const RECORD: bool;
    /// At rest for the static solve: the road frozen at its height (no road velocity),
    /// `Origin::Static` elements left out.
    const AT_REST: bool;
}

/// The right-hand side: summed forces only.
struct Rhs;
/// Outputs, energy, switches, the Jacobian's inputs.
struct Record;
/// The static solve.
struct AtRest;

impl Mode for Rhs {
    const RECORD: bool = false;
    const AT_REST: bool = false;
}
impl Mode for Record {
    const RECORD: bool = true;
    const AT_REST: bool = false;
}
impl Mode for AtRest {
    const RECORD: bool = true;
    const AT_REST: bool = true;
}

impl Model {
    /// The evaluation: every derived quantity at `(t, x)` into `ws`, the generalized
    /// accelerations into `qdd`. Without records the laws' tangents and the
    /// per-element stores are dead code, which the compiler drops.
    #[inline(always)]
    fn run<M: Mode>(&self, ws: &mut Workspace, t: f64, x: &[f64], qdd: &mut [f64]) {
        let n = self.ndof;
        assert!(
            x.len() == 2 * n && qdd.len() == n && ws.anchors.len() == self.n_anchors && ws.gen_force.len() == n,
            "state, derivative or workspace of another model"
        );
        let (q, qd) = x.split_at(n);
        let t_branch = ws.branch_time(t);
        let Workspace { anchors, jac, trig, records, gen_force, driven, road_input, road_t0, held, actual, .. } = ws;
        // The commands' actual values at t: each held value through its lag.
        for ((u, &[start, target, t0]), c) in actual.iter_mut().zip(held.iter()).zip(&self.commands) {
            *u = c.command.actual(start, target, t0, t);
        }
        for ((a, &z), &zd) in anchors.iter_mut().zip(q).zip(qd) {
            *a = [z, zd];
        }
        for &b in &self.rotating {
            let def = &self.bodies[b];
            trig[b] = def.body.trig(&q[def.offset..]);
        }
        // The moving points' slots follow the coordinates', the contacts' follow theirs.
        let (points, roads) = anchors[n..].split_at_mut(self.moving.len());
        for (a, p) in points.iter_mut().zip(&self.moving) {
            let o = p.offset;
            let s = p.kind.point_with(&trig[p.body], p.x, p.y, &q[o..], &qd[o..]);
            *a = [s.z, s.z_dot];
            // A planar body's third entry is 0 and lands in the zero slot.
            jac[p.slots[0]] = s.jac[1];
            jac[p.slots[1]] = s.jac[2];
        }
        let speed = self.speed;
        if *driven {
            // Heights from outside, linear over the step they were given for.
            for (a, &[z0, zd]) in roads.iter_mut().zip(road_input.iter()) {
                *a = [z0 + zd * (t - *road_t0), if M::AT_REST { 0.0 } else { zd }];
            }
        } else {
            for (a, c) in roads.iter_mut().zip(&self.contacts) {
                let (z, slope) = self.tracks[c.track].eval(c.x0 + speed * t, c.x0 + speed * t_branch);
                *a = [z, if M::AT_REST { 0.0 } else { slope * speed }];
            }
        }
        gen_force.fill(-0.0);
        for g in &self.groups {
            let (mut raw, mut v) = (-0.0, -0.0);
            if let Some([(a0, c0), (a1, c1)]) = g.pair {
                // The same sums as the loop below, in the same order.
                let ([z0, zd0], [z1, zd1]) = (anchors[a0], anchors[a1]);
                raw = raw + c0 * z0 + c1 * z1;
                v = v + c0 * zd0 + c1 * zd1;
            } else {
                for term in &self.terms[g.terms.0..g.terms.1] {
                    let [z, zd] = anchors[term.anchor];
                    raw += term.coeff * z;
                    v += term.coeff * zd;
                }
            }
            let mut f_sum = -0.0;
            for m in &self.members[g.members.0..g.members.1] {
                let e = raw - m.e_ref;
                if !M::RECORD {
                    // The right-hand side needs the force alone (`ForceLaw::force`: the
                    // law's `eval(e, v).force`, bit for bit), through the same products.
                    let mut force = m.law.force(e, v);
                    if let Some(k) = m.command {
                        force *= actual[k];
                    }
                    f_sum += m.scale * force;
                    continue;
                }
                let mut l = if M::AT_REST && m.from_static { LawEval::default() } else { m.law.eval(e, v) };
                if let Some(k) = m.command {
                    // A commanded element: its unit law times the command's actual value.
                    let u = actual[k];
                    l = LawEval { force: u * l.force, d_extension: u * l.d_extension, d_rate: u * l.d_rate };
                }
                let s = m.scale;
                let f = s * l.force;
                if M::RECORD {
                    records[m.element] =
                        ElementRecord { ext: e, rate: v, force: f, d_ext: s * l.d_extension, d_rate: s * l.d_rate };
                }
                f_sum += f;
            }
            for s in &self.scatter[g.scatter.0..g.scatter.1] {
                gen_force[s.dof] += f_sum * s.coeff * jac[s.slot];
            }
        }
        for (b, tr) in self.bodies.iter().zip(trig.iter()) {
            let r = b.offset..b.offset + b.body.ndof();
            b.body.accelerations_with(tr, self.gravity, &qd[r.clone()], &gen_force[r.clone()], &mut qdd[r]);
        }
    }

    /// A recording evaluation, the accelerations into the workspace.
    fn run_recorded<M: Mode>(&self, ws: &mut Workspace, t: f64, x: &[f64]) {
        // Taking the buffer out (and back) moves a pointer; nothing is allocated.
        let mut qdd = std::mem::take(&mut ws.qdd);
        self.run::<M>(ws, t, x, &mut qdd);
        ws.qdd = qdd;
    }

    /// Computes every derived quantity at time `t` \[s\] and state `x` into `ws`: what
    /// the outputs, the energy, the switching functions and the Jacobian read. Does not
    /// allocate.
    pub fn evaluate(&self, ws: &mut Workspace, t: f64, x: &[f64]) {
        self.run_recorded::<Record>(ws, t, x);
    }

    /// The static solve's evaluation at `(t = 0, x)`: the road frozen at its height,
    /// `Origin::Static` elements left out.
    pub(crate) fn evaluate_at_rest(&self, ws: &mut Workspace, x: &[f64]) {
        self.run_recorded::<AtRest>(ws, 0.0, x);
    }

    /// The right-hand side `ẋ = f(t, x)`. Does not allocate, cannot fail. It leaves the
    /// generalized forces in the workspace ([`Model::generalized_forces`]) but not the
    /// per-element records or [`Model::accelerations`]: read those after
    /// [`Model::evaluate`]. It panics if `x`, `dx` or `ws` belong to a model of other
    /// sizes.
    ///
    /// It runs generated code where some is installed ([`Model::install_compiled`],
    /// `jounce-jit`), the evaluation otherwise ([`Model::rhs_interpreted`]); the two
    /// agree bitwise.
    #[inline]
    pub fn rhs(&self, ws: &mut Workspace, t: f64, x: &[f64], dx: &mut [f64]) {
        // Only the compiled branch is inlined into callers: with the evaluation inlined
        // too, every caller (a solver's `OdeSystem::rhs`) would set up the evaluation's
        // large frame to run only the compiled code.
        if let Some(code) = self.compiled_with(ws) {
            let tb = ws.branch_time(t);
            code.rhs(self, t, tb, x, dx, &mut ws.gen_force, &mut ws.road_memo);
            return;
        }
        self.rhs_interpreted(ws, t, x, dx);
    }

    /// The installed compiled code where it runs with `ws`: it reads the tracks, so not
    /// while `ws` has driven roads (those are the evaluation's). Panics for a workspace of
    /// another model, whose road memo the code would read as this model's.
    #[inline]
    fn compiled_with(&self, ws: &Workspace) -> Option<&dyn CompiledRhs> {
        let code = self.compiled.get().filter(|_| !ws.driven)?;
        assert_eq!(ws.owner, self.id, "a workspace of another model");
        Some(code.as_ref())
    }

    /// One classical RK4 step from `(t, x)` in place by the installed compiled code,
    /// where it has a step of its own (`jounce-jit`'s): bitwise the four [`Model::rhs`]
    /// calls and the stage sums `jounce_solvers::Rk4Stepper` makes, in one call instead
    /// of four, the stage sums straight-line. `c` is the stepper's weights and stage
    /// times, `[½h, h, h/6, t, t + ½h, t + h]` (its own arithmetic, computed once there);
    /// `k` is its buffers (`k1, k2, k3, k4`, the stage state: `5·x.len()`), `k1` already
    /// in place when `k1_given`. Returns `false`, having touched nothing, where no such
    /// code runs (none installed, or driven roads): then the stepper runs the stages.
    #[inline]
    pub fn rk4_step(&self, ws: &mut Workspace, c: &[f64; 6], x: &mut [f64], k1_given: bool, k: &mut [f64]) -> bool {
        let Some(code) = self.compiled_with(ws) else { return false };
        // Each stage time's branch time, as each of the stepper's `rhs` calls takes it.
        let tb = |t: f64| ws.branch_time(t);
        let times = [c[0], c[1], c[2], c[3], c[4], c[5], tb(c[3]), tb(c[4]), tb(c[5])];
        code.rk4_step(self, &times, k1_given, x, k, &mut ws.gen_force, &mut ws.road_memo)
    }

    /// Drives the road contacts from outside over the step `[t0, t0 + h]` \[s\]: their
    /// heights go linearly from `from` at `t0` to `to` at `t0 + h` \[m\] (one per contact,
    /// in [`Model::contacts`] order), read by every evaluation with `ws` instead of the
    /// tracks until [`Model::release_roads`]. What a real-time loop feeds in, a sample
    /// per step (first-order hold); compiled code is not used meanwhile.
    ///
    /// Panics if `from` or `to` is not one height per contact (the caller's buffers,
    /// sized once: `jounce_solvers::RealTime` owns them).
    pub fn drive_roads(&self, ws: &mut Workspace, t0: f64, h: f64, from: &[f64], to: &[f64]) {
        assert!(
            from.len() == self.contacts.len() && to.len() == self.contacts.len() && ws.road_input.len() == from.len(),
            "one road height per contact"
        );
        for ((r, &a), &b) in ws.road_input.iter_mut().zip(from).zip(to) {
            *r = [a, (b - a) / h];
        }
        ws.road_t0 = t0;
        ws.driven = true;
    }

    /// Returns `ws`'s road contacts to the tracks.
    pub fn release_roads(&self, ws: &mut Workspace) {
        ws.driven = false;
    }

    /// The right-hand side by the evaluation, also where generated code is installed:
    /// that code's oracle.
    #[inline(never)]
    pub fn rhs_interpreted(&self, ws: &mut Workspace, t: f64, x: &[f64], dx: &mut [f64]) {
        let n = self.ndof;
        assert!(x.len() == 2 * n && dx.len() == 2 * n, "state, derivative or workspace of another model");
        let (dq, dqd) = dx.split_at_mut(n);
        dq.copy_from_slice(&x[n..]);
        self.run::<Rhs>(ws, t, x, dqd);
    }

    /// Element `i`'s entry in the member list.
    pub(crate) fn member(&self, i: usize) -> &Member {
        &self.members[self.elements[i].member]
    }

    /// An element's law at extension `e` \[m\] and rate `v` [m/s], its scale included:
    /// the force the element exerts there.
    pub fn law_eval(&self, element: ElementId, e: f64, v: f64) -> LawEval {
        let m = self.member(element.0);
        let (s, l) = (m.scale, m.law.eval(e, v));
        LawEval { force: s * l.force, d_extension: s * l.d_extension, d_rate: s * l.d_rate }
    }

    /// The generalized direction `∂e/∂q` of `element` at state `x` into `out`
    /// (length `ndof`): its force contributes `f·∂e/∂q` to the generalized forces.
    /// Call after [`Model::evaluate`] at the same state (it reads the point rows).
    pub fn element_direction(&self, ws: &Workspace, element: ElementId, out: &mut [f64]) {
        out.iter_mut().for_each(|v| *v = 0.0);
        let g = &self.groups[self.elements[element.0].group];
        for s in &self.scatter[g.scatter.0..g.scatter.1] {
            out[s.dof] += s.coeff * ws.jac[s.slot];
        }
    }

    /// Number of switching functions of all elements (see [`ForceLaw::switches`]).
    pub fn n_switches(&self) -> usize {
        self.members.iter().map(|m| m.law.n_switches()).sum()
    }

    /// The element that owns switching function `k`.
    pub fn switch_owner(&self, mut k: usize) -> Option<ElementId> {
        for i in 0..self.elements.len() {
            let n = self.member(i).law.n_switches();
            if k < n {
                return Some(ElementId(i));
            }
            k -= n;
        }
        None
    }

    /// All switching functions at `(t, x)` into `out` (length [`Model::n_switches`]).
    /// Does not allocate.
    pub fn switches(&self, ws: &mut Workspace, t: f64, x: &[f64], out: &mut [f64]) {
        self.evaluate(ws, t, x);
        let mut k = 0;
        for (i, r) in ws.records.iter().enumerate() {
            let law = &self.member(i).law;
            let n = law.n_switches();
            law.switches(r.ext, r.rate, &mut out[k..k + n]);
            k += n;
        }
    }

    /// Energy bookkeeping at `(t, x)`; see [`Energy`].
    pub fn energy(&self, ws: &mut Workspace, t: f64, x: &[f64]) -> Energy {
        self.evaluate(ws, t, x);
        let (q, qd) = x.split_at(self.ndof);
        let mut en = Energy::default();
        for b in &self.bodies {
            let r = b.offset..b.offset + b.body.ndof();
            en.kinetic += b.body.kinetic_energy(&q[r.clone()], &qd[r.clone()]);
            en.gravity += b.body.gravity_energy(self.gravity, &q[r]);
        }
        for (el, st) in self.elements.iter().zip(&ws.records) {
            let m = &self.members[el.member];
            match m.command.map(|k| (k, self.commands[k].command.actuation)) {
                None => {
                    en.elastic += m.scale * m.law.potential(st.ext);
                    en.dissipation += m.scale * m.law.dissipation(st.ext, st.rate);
                }
                // A valve's coefficient is never negative: its unit damper's dissipation,
                // scaled, stays ≥ 0.
                Some((k, Actuation::Valve(_))) => {
                    en.dissipation += m.scale * ws.actual[k] * m.law.dissipation(st.ext, st.rate);
                }
                // An actuator's force varies with its command, so it stores nothing: its
                // power f·v is work put in.
                Some((_, Actuation::Force)) => en.actuator_power += st.force * st.rate,
            }
            // Power the road puts in: −f·(∂e/∂t from the road terms).
            let g = &self.groups[el.group];
            for term in &self.terms[g.terms.0..g.terms.1] {
                if let crate::element::Anchor::Road(_) = term.at {
                    en.road_power -= st.force * term.coeff * ws.anchors[term.anchor][1];
                }
            }
        }
        en
    }
}
