//! ISO 2631-1:1997 frequency weightings (Annex A).
//!
//! Each weighting is the product of
//! - a band limit: a high-pass `1/(1 + √2·ω₁/s + (ω₁/s)²)` and a low-pass
//!   `1/(1 + √2·s/ω₂ + (s/ω₂)²)` (second-order Butterworth);
//! - an acceleration–velocity transition `(1 + s/ω₃)/(1 + s/(Q₄·ω₄) + (s/ω₄)²)`;
//! - an upward step `(1 + s/(Q₅·ω₅) + (s/ω₅)²)/(1 + s/(Q₆·ω₆) + (s/ω₆)²)·(ω₅/ω₆)²`,
//!
//! `ωᵢ = 2π·fᵢ`, with the standard's parameters (its Table A.2; an infinite `f` drops
//! that term, and `f3 = f4 = INFINITY` drops the transition). [`Weighting::apply`]
//! multiplies a signal's spectrum by this transfer function (FFT, zero-padded to at
//! least twice its length so that the filter's response does not wrap around): exact to
//! the definition at any sample rate, where a bilinear digital filter would warp it near
//! the Nyquist frequency.

use rustfft::num_complex::Complex64;

/// The weighted signals a metric is computed from: each is an FFT of the whole window
/// ([`crate::Weighting::apply`]), the largest part of a design's metrics, so a study
/// weights only the signals its outputs read ([`crate::RideAccumulator::finish_weighing`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub struct Weighs {
    /// The seats' Wk-weighted accelerations.
    pub seats: bool,
    /// The floors' under the seats on cushions (the SEAT value's denominator).
    pub floors: bool,
    /// The body's We-weighted angular accelerations.
    pub rotations: bool,
}

impl Weighs {
    /// No weighted signal (an unweighted, tire or strut metric).
    pub const NOTHING: Weighs = Weighs { seats: false, floors: false, rotations: false };
    /// Every weighted signal: what [`crate::RideAccumulator::finish`] computes.
    pub const ALL: Weighs = Weighs { seats: true, floors: true, rotations: true };
    pub(crate) const SEATS: Weighs = Weighs { seats: true, floors: false, rotations: false };

    /// What either needs.
    pub fn and(self, other: Weighs) -> Weighs {
        Weighs {
            seats: self.seats || other.seats,
            floors: self.floors || other.floors,
            rotations: self.rotations || other.rotations,
        }
    }
}

/// A frequency weighting of ISO 2631-1.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Weighting {
    /// Name (`Wk`, …).
    pub name: &'static str,
    /// High-pass corner f₁ \[Hz\].
    pub f1: f64,
    /// Low-pass corner f₂ \[Hz\].
    pub f2: f64,
    /// Transition numerator f₃ \[Hz\] (`INFINITY`: no numerator term).
    pub f3: f64,
    /// Transition denominator f₄ \[Hz\] and its quality factor Q₄ \[-\].
    pub f4: f64,
    /// Q₄.
    pub q4: f64,
    /// Upward step f₅, Q₅, f₆, Q₆ (`f5 = INFINITY`: no step).
    pub f5: f64,
    /// Q₅.
    pub q5: f64,
    /// f₆ \[Hz\].
    pub f6: f64,
    /// Q₆.
    pub q6: f64,
}

const INF: f64 = f64::INFINITY;

impl Weighting {
    /// Wk: vertical (z) acceleration of a seated, standing or recumbent person (health,
    /// comfort, perception).
    pub const WK: Weighting = Weighting {
        name: "Wk",
        f1: 0.4,
        f2: 100.0,
        f3: 12.5,
        f4: 12.5,
        q4: 0.63,
        f5: 2.37,
        q5: 0.91,
        f6: 3.35,
        q6: 0.91,
    };
    /// Wd: horizontal (x, y) acceleration.
    pub const WD: Weighting =
        Weighting { name: "Wd", f1: 0.4, f2: 100.0, f3: 2.0, f4: 2.0, q4: 0.63, f5: INF, q5: 1.0, f6: INF, q6: 1.0 };
    /// We: rotational (roll, pitch, yaw) acceleration.
    pub const WE: Weighting =
        Weighting { name: "We", f1: 0.4, f2: 100.0, f3: 1.0, f4: 1.0, q4: 0.63, f5: INF, q5: 1.0, f6: INF, q6: 1.0 };
    /// Wc: fore-and-aft (x) acceleration at the seat back.
    pub const WC: Weighting =
        Weighting { name: "Wc", f1: 0.4, f2: 100.0, f3: 8.0, f4: 8.0, q4: 0.63, f5: INF, q5: 1.0, f6: INF, q6: 1.0 };
    /// Wj: vertical acceleration under the head of a recumbent person (no a–v transition:
    /// `f3 = f4 = INFINITY` make that factor 1).
    pub const WJ: Weighting =
        Weighting { name: "Wj", f1: 0.4, f2: 100.0, f3: INF, f4: INF, q4: 1.0, f5: 3.75, q5: 0.91, f6: 5.32, q6: 0.91 };
    /// Wf: vertical acceleration, for motion sickness.
    pub const WF: Weighting = Weighting {
        name: "Wf",
        f1: 0.08,
        f2: 0.63,
        f3: INF,
        f4: 0.25,
        q4: 0.86,
        f5: 0.0625,
        q5: 0.80,
        f6: 0.1,
        q6: 0.80,
    };

    /// The weighting's transfer function at frequency `f` \[Hz\] (`f > 0`).
    pub fn response(&self, f: f64) -> Complex64 {
        let w = |x: f64| 2.0 * std::f64::consts::PI * x;
        let s = Complex64::new(0.0, w(f));
        let one = Complex64::new(1.0, 0.0);
        let sqrt2 = std::f64::consts::SQRT_2;
        let high = one / (one + sqrt2 * w(self.f1) / s + (w(self.f1) / s).powi(2));
        let low = one / (one + sqrt2 * s / w(self.f2) + (s / w(self.f2)).powi(2));
        let numerator = if self.f3.is_finite() { one + s / w(self.f3) } else { one };
        let transition = numerator / (one + s / (self.q4 * w(self.f4)) + (s / w(self.f4)).powi(2));
        let step = if self.f5.is_finite() {
            let (w5, w6) = (w(self.f5), w(self.f6));
            (one + s / (self.q5 * w5) + (s / w5).powi(2)) / (one + s / (self.q6 * w6) + (s / w6).powi(2))
                * (w5 / w6).powi(2)
        } else {
            one
        };
        high * low * transition * step
    }

    /// The weighting factor `|H(f)|` \[-\].
    pub fn factor(&self, f: f64) -> f64 {
        self.response(f).norm()
    }

    /// The weighted signal of `x` sampled every `dt` \[s\].
    ///
    /// The transform's buffer and rustfft's scratch are the thread's, reused from call to
    /// call (a study's thousands of equal windows allocate and zero them once): the same
    /// algorithm on the same input, so the same bits as fresh buffers give.
    pub fn apply(&self, x: &[f64], dt: f64) -> Vec<f64> {
        let n = fast_length(2 * x.len().max(1));
        let zero = Complex64::new(0.0, 0.0);
        PLANS.with(|p| {
            let mut p = p.borrow_mut();
            let (forward, inverse, h) = p.get(self, n, dt);
            let Plans { buf, scratch, .. } = &mut *p;
            buf.clear();
            buf.extend(x.iter().map(|&v| Complex64::new(v, 0.0)));
            buf.resize(n, zero);
            let scratch_len = forward.get_inplace_scratch_len().max(inverse.get_inplace_scratch_len());
            if scratch.len() < scratch_len {
                scratch.resize(scratch_len, zero);
            }
            forward.process_with_scratch(buf, &mut scratch[..forward.get_inplace_scratch_len()]);
            buf[0] = zero;
            for k in 1..=n / 2 {
                buf[k] *= h[k - 1];
                if k != n - k {
                    buf[n - k] *= h[k - 1].conj();
                }
            }
            inverse.process_with_scratch(buf, &mut scratch[..inverse.get_inplace_scratch_len()]);
            let out = buf[..x.len()].iter().map(|c| c.re / n as f64).collect();
            // A run's windows are kept for the next; an hour's signal is not held on to.
            if buf.capacity() > KEEP {
                *buf = Vec::new();
            }
            if scratch.capacity() > KEEP {
                *scratch = Vec::new();
            }
            out
        })
    }
}

/// The largest transform buffer a thread keeps between calls \[complex values\]: 2²¹
/// (32 MiB), a weighted signal of ~17 minutes at 1 kHz.
const KEEP: usize = 1 << 21;

/// The smallest `2^a·3^b·5^c ≥ n`: an FFT length rustfft does with its fast radices
/// (a length of 2·prime, as 2·4001 for a 4-s window at 1 kHz, would send it to
/// Bluestein's algorithm, ~10× slower), and at most 25 % above `n` where the next power
/// of two can be 100 %.
fn fast_length(n: usize) -> usize {
    let smooth = |mut m: usize| {
        for p in [2, 3, 5] {
            while m.is_multiple_of(p) {
                m /= p;
            }
        }
        m == 1
    };
    (n.max(1)..).find(|&m| smooth(m)).expect("a 5-smooth number follows every n")
}

type Plan = std::sync::Arc<dyn rustfft::Fft<f64>>;

/// A response grid: the weighting, the FFT length and the sample interval's bits.
type ResponseKey = (Weighting, usize, u64);

/// Per thread: the FFT plans (twiddle tables) by length, and each weighting's response
/// on the grid `k/(n·dt)`, `k = 1..=n/2`, by (weighting, n, dt): a study's thousands of
/// equal windows plan and evaluate the filter once.
#[derive(Default)]
struct Plans {
    planner: Option<rustfft::FftPlannerScalar<f64>>,
    responses: Vec<(ResponseKey, std::rc::Rc<Vec<Complex64>>)>,
    /// The transform's buffer, reused.
    buf: Vec<Complex64>,
    /// rustfft's scratch, reused.
    scratch: Vec<Complex64>,
}

impl Plans {
    fn get(&mut self, w: &Weighting, n: usize, dt: f64) -> (Plan, Plan, std::rc::Rc<Vec<Complex64>>) {
        let planner = self.planner.get_or_insert_with(rustfft::FftPlannerScalar::new);
        let (f, i) = (planner.plan_fft_forward(n), planner.plan_fft_inverse(n));
        let key = (*w, n, dt.to_bits());
        let h = match self.responses.iter().find(|(k, _)| *k == key) {
            Some((_, h)) => h.clone(),
            None => {
                let df = 1.0 / (n as f64 * dt);
                let h = std::rc::Rc::new((1..=n / 2).map(|k| w.response(k as f64 * df)).collect::<Vec<_>>());
                // A few windows' worth: a run's weightings, not every length ever seen.
                if self.responses.len() >= 16 {
                    self.responses.remove(0);
                }
                self.responses.push((key, h.clone()));
                h
            }
        };
        (f, i, h)
    }
}

thread_local! {
    static PLANS: std::cell::RefCell<Plans> = std::cell::RefCell::new(Plans::default());
}
