//! The workspace: every buffer an evaluation writes, allocated once per model
//! ([`Model::workspace`](crate::Model::workspace)), so that the right-hand side, the
//! outputs, the energy and the Jacobian never allocate.

use crate::body::Trig;

/// Jacobian slot that always holds 1.0 (`∂z/∂z` of every point).
pub(crate) const ONE: usize = 0;
/// Jacobian slot that always holds 0.0 (the angle rows of a point at a body's origin).
pub(crate) const ZERO: usize = 1;

/// What one element's law saw and gave in the last recording evaluation.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct ElementRecord {
    /// Extension as the law sees it (raw minus the element's offset) \[m\].
    pub ext: f64,
    /// Rate [m/s].
    pub rate: f64,
    /// Force, the element's scale included \[N\].
    pub force: f64,
    /// ∂f/∂e [N/m].
    pub d_ext: f64,
    /// ∂f/∂v [N·s/m].
    pub d_rate: f64,
}

/// Buffers of the analytic Jacobian.
#[derive(Clone, Debug)]
pub(crate) struct JacobianScratch {
    pub g: Vec<f64>,
    pub w: Vec<f64>,
    /// ∂Q/∂q and ∂Q/∂q̇, row-major ndof × ndof.
    pub dq: Vec<f64>,
    pub dqd: Vec<f64>,
    /// Per model point: its height's Hessian in its body's coordinates.
    pub hess: Vec<[[f64; 3]; 3]>,
}

/// Everything derived from a state, preallocated once per model.
#[derive(Clone, Debug)]
pub struct Workspace {
    /// Per anchor slot (coordinates, points off a body's origin, road contacts): `[z, ż]`.
    pub(crate) anchors: Vec<[f64; 2]>,
    /// Jacobian entries ∂z/∂q of the points off a body's origin; slot [`ONE`] holds 1
    /// and slot [`ZERO`] 0.
    pub(crate) jac: Vec<f64>,
    /// Per body: the sines and cosines of its angles.
    pub(crate) trig: Vec<Trig>,
    /// Per element: what its law saw and gave (recording evaluations only).
    pub(crate) records: Vec<ElementRecord>,
    pub(crate) gen_force: Vec<f64>,
    pub(crate) qdd: Vec<f64>,
    /// What compiled outputs write (`CompiledRhs::outputs`): `ẋ`, each element's
    /// extension, rate and force, each contact's road height and rate.
    pub(crate) out_dx: Vec<f64>,
    pub(crate) out_fields: Vec<[f64; 3]>,
    pub(crate) out_roads: Vec<[f64; 2]>,
    /// The model it is for ([`Model::id`](crate::Model::id)).
    pub(crate) owner: u64,
    /// Compiled code's memo of the roads at the last times (`CompiledRhs::rhs`).
    pub(crate) road_memo: Vec<f64>,
    pub(crate) jacobian: JacobianScratch,
    /// The midpoint of the current solver interval \[s\], which picks road pieces at
    /// breakpoints, and whether there is one. Kept as a plain number (0 when there is
    /// no interval) rather than an `Option`: the compiler computes both arms of the
    /// choice, and an `Option`'s unset payload can hold subnormal garbage, whose
    /// arithmetic costs a microcode assist (docs/performance.md).
    pub(crate) branch_mid: f64,
    pub(crate) in_segment: bool,
    /// Road heights given from outside instead of the tracks ([`Model::drive_roads`]):
    /// per contact `[z at road_t0, ż]`, while `driven`.
    pub(crate) driven: bool,
    pub(crate) road_input: Vec<[f64; 2]>,
    pub(crate) road_t0: f64,
    /// Per command: `[start, target, t0]`, the value it started from at `t0` \[s\] and
    /// the value held since (`crate::control`).
    pub(crate) held: Vec<[f64; 3]>,
    /// Per command: its actual value at the last evaluation's time.
    pub(crate) actual: Vec<f64>,
    /// The controllers' memory.
    pub(crate) memory: Vec<f64>,
    /// Per controller: `k` of its next sample time `k·period`.
    pub(crate) next_sample: Vec<u64>,
    /// A row of channels, each controller's inputs and commands: the sampling's scratch.
    pub(crate) row: Vec<f64>,
    pub(crate) sensed: Vec<f64>,
    pub(crate) commanded: Vec<f64>,
}

impl Workspace {
    /// The time \[s\] whose road pieces an evaluation at time `t` uses.
    #[inline(always)]
    pub(crate) fn branch_time(&self, t: f64) -> f64 {
        if self.in_segment {
            self.branch_mid
        } else {
            t
        }
    }

    /// Buffers of the given sizes.
    pub(crate) fn new(
        ndof: usize,
        bodies: usize,
        points: usize,
        anchors: usize,
        jac: usize,
        elements: usize,
        contacts: usize,
    ) -> Self {
        let mut j = vec![0.0; jac.max(2)];
        j[ONE] = 1.0;
        Workspace {
            anchors: vec![[0.0; 2]; anchors],
            jac: j,
            trig: vec![Trig::default(); bodies],
            records: vec![ElementRecord::default(); elements],
            gen_force: vec![0.0; ndof],
            qdd: vec![0.0; ndof],
            out_dx: vec![0.0; 2 * ndof],
            out_fields: vec![[0.0; 3]; elements],
            out_roads: vec![[0.0; 2]; contacts],
            owner: u64::MAX,
            road_memo: vec![],
            jacobian: JacobianScratch {
                g: vec![0.0; ndof],
                w: vec![0.0; ndof],
                dq: vec![0.0; ndof * ndof],
                dqd: vec![0.0; ndof * ndof],
                hess: vec![[[0.0; 3]; 3]; points],
            },
            branch_mid: 0.0,
            in_segment: false,
            driven: false,
            road_input: vec![[0.0; 2]; contacts],
            road_t0: 0.0,
            held: vec![],
            actual: vec![],
            memory: vec![],
            next_sample: vec![],
            row: vec![],
            sensed: vec![],
            commanded: vec![],
        }
    }
}
