//! The bicycle model of the reference case typed out straight-line: the baseline the
//! generic core is measured against (issue "benchmarks"). Same laws (linear spring,
//! quadratic damper, bump stops from static, lift-off tire), same road (sine from
//! station 0, rear a wheelbase behind), same RK4 with the step split at the rear
//! road's kink. `tests/handwritten.rs` checks it equals the generic model to round-off.
#![allow(dead_code)]

use std::f64::consts::PI;

use jounce::solvers::{difference_jacobian, DifferenceWork, OdeSystem};

/// Reference-case parameters, each axle lumped (two corners).
#[derive(Clone, Copy, Debug)]
pub struct Bicycle {
    m: f64,
    i: f64,
    a: f64,
    b: f64,
    g: f64,
    v: f64,
    mw: [f64; 2],
    k: [f64; 2],
    c: [f64; 2],
    kt: [f64; 2],
    ct: [f64; 2],
    /// Strut extension `z_point − z_wheel` at static (bump stops are measured from it) \[m\].
    e0: [f64; 2],
    /// Strut extension at which the spring is at its free length \[m\]: the installed
    /// length that holds the body level at z = 0 (the design position).
    e_free: [f64; 2],
    amp: f64,
    wavenumber: f64,
}

impl Bicycle {
    /// The reference case of reference-case.md, lumped axles.
    pub fn reference() -> Self {
        let (m, a, wb) = (1276.0, 1.016, 2.578);
        let b = wb - a;
        let g = 9.81;
        let k = 2.0 * 30570.0;
        let v = 60.0 / 3.6;
        let (mw, kt) = ([2.0 * 31.5, 2.0 * 30.0], 2.0 * 228000.0);
        // Design position: body level at z = 0; each spring carries its lever-rule load,
        // each tire that plus its wheel's weight, so the strut's static extension is the
        // wheel's sag below zero and the spring's free length lies load/k beyond it.
        let load = [m * g * b / wb, m * g * a / wb];
        let e0 = [(load[0] + mw[0] * g) / kt, (load[1] + mw[1] * g) / kt];
        Bicycle {
            m,
            i: 1523.0,
            a,
            b,
            g,
            v,
            mw,
            k: [k, k],
            c: [2.0 * 3000.0; 2],
            kt: [kt; 2],
            ct: [2.0 * 100.0; 2],
            e0,
            e_free: [e0[0] + load[0] / k, e0[1] + load[1] / k],
            amp: 0.03,
            wavenumber: 2.0 * PI * 3.0 / v,
        }
    }

    /// The same car with every suspension spring scaled (a negative control).
    pub fn with_spring_scale(mut self, f: f64) -> Self {
        self.k = [f * self.k[0], f * self.k[1]];
        self
    }

    /// Time the rear wheel reaches the start of the sine \[s\].
    pub fn rear_kink(&self) -> f64 {
        (self.a + self.b) / self.v
    }

    /// ẋ for x = [z, α, z_f, z_r, ż, α̇, ż_f, ż_r]; `tb` picks the road piece (the
    /// midpoint of the current step, as the generic model does).
    #[inline(always)]
    pub fn rhs(&self, t: f64, tb: f64, x: &[f64; 8], dx: &mut [f64; 8]) {
        let (s, c) = x[1].sin_cos();
        let zp = [x[0] + self.a * s, x[0] - self.b * s];
        let vp = [x[4] + self.a * c * x[5], x[4] - self.b * c * x[5]];
        let x0 = [0.0, -(self.a + self.b)];
        let mut f = [0.0; 2];
        let mut tire = [0.0; 2];
        for k in 0..2 {
            let e = zp[k] - x[2 + k];
            let v = vp[k] - x[6 + k];
            let d = e - self.e0[k];
            let jounce = 2.0 * 300000.0 * (-d - 0.06).max(0.0);
            let rebound = -2.0 * 300000.0 * (d - 0.08).max(0.0);
            f[k] = -self.k[k] * (e - self.e_free[k]) - self.c[k] * v * v.abs() + jounce + rebound;
            let (zr, vr) = if x0[k] + self.v * tb < 0.0 {
                (0.0, 0.0)
            } else {
                let (sr, cr) = (self.wavenumber * (x0[k] + self.v * t)).sin_cos();
                (self.amp * sr, self.amp * self.wavenumber * cr * self.v)
            };
            let et = x[2 + k] - zr;
            let ft = -self.kt[k] * et - self.ct[k] * (x[6 + k] - vr);
            tire[k] = if et < 0.0 && ft > 0.0 { ft } else { 0.0 };
        }
        dx[0] = x[4];
        dx[1] = x[5];
        dx[2] = x[6];
        dx[3] = x[7];
        dx[4] = (f[0] + f[1]) / self.m - self.g;
        dx[5] = (self.a * f[0] - self.b * f[1]) * c / self.i;
        dx[6] = (tire[0] - f[0]) / self.mw[0] - self.g;
        dx[7] = (tire[1] - f[1]) / self.mw[1] - self.g;
    }

    #[inline(always)]
    fn step(&self, t: f64, h: f64, x: &mut [f64; 8]) {
        let tb = t + 0.5 * h;
        let (mut k1, mut k2, mut k3, mut k4) = ([0.0; 8], [0.0; 8], [0.0; 8], [0.0; 8]);
        let mut y = [0.0; 8];
        self.rhs(t, tb, x, &mut k1);
        for i in 0..8 {
            y[i] = x[i] + 0.5 * h * k1[i];
        }
        self.rhs(t + 0.5 * h, tb, &y, &mut k2);
        for i in 0..8 {
            y[i] = x[i] + 0.5 * h * k2[i];
        }
        self.rhs(t + 0.5 * h, tb, &y, &mut k3);
        for i in 0..8 {
            y[i] = x[i] + h * k3[i];
        }
        self.rhs(t + h, tb, &y, &mut k4);
        for i in 0..8 {
            x[i] += h / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
        }
    }

    /// Plain RK4 from `x` over `[0, t_end]` at `dt`, splitting the step that contains
    /// the rear kink; calls `out` after every step.
    pub fn run(&self, dt: f64, t_end: f64, x: &mut [f64; 8], mut out: impl FnMut(f64, &[f64; 8])) {
        let n = ((t_end / dt) - 1e-9).ceil() as usize;
        let kink = self.rear_kink();
        for k in 0..n {
            let a = k as f64 * dt;
            let b = if k + 1 == n { t_end } else { (k + 1) as f64 * dt };
            if kink > a + 1e-9 * dt && kink < b - 1e-9 * dt {
                self.step(a, kink - a, x);
                self.step(kink, b - kink, x);
            } else {
                self.step(a, b - a, x);
            }
            out(b, x);
        }
    }
}

/// The hand-written bicycle as a system for diffsol: its right-hand side, and a
/// central-difference Jacobian (diffsol asks for ~80 Jacobians in 5 s, so their cost,
/// 16 right-hand sides each, is negligible next to the ~6000 right-hand sides).
pub struct HandSystem {
    hand: Bicycle,
    kink: [f64; 1],
    mid: Option<f64>,
    work: DifferenceWork,
}

impl HandSystem {
    /// The system of `hand`, its rear kink as the one breakpoint.
    pub fn new(hand: Bicycle) -> Self {
        HandSystem { hand, kink: [hand.rear_kink()], mid: None, work: DifferenceWork::new(8) }
    }
}

impl OdeSystem for HandSystem {
    fn dim(&self) -> usize {
        8
    }
    fn rhs(&mut self, t: f64, x: &[f64], dx: &mut [f64]) {
        let mut xa = [0.0; 8];
        xa.copy_from_slice(x);
        let mut d = [0.0; 8];
        self.hand.rhs(t, self.mid.unwrap_or(t), &xa, &mut d);
        dx.copy_from_slice(&d);
    }
    fn jacobian(&mut self, t: f64, x: &[f64], jac: &mut [f64]) {
        let mut work = std::mem::take(&mut self.work);
        difference_jacobian(self, t, x, 1e-7, jac, &mut work);
        self.work = work;
    }
    fn set_segment(&mut self, segment: Option<(f64, f64)>) {
        self.mid = segment.map(|(a, b)| 0.5 * (a + b));
    }
    fn breakpoints(&self) -> &[f64] {
        &self.kink
    }
}
