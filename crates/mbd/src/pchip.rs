//! Monotone piecewise-cubic interpolation (PCHIP, Fritsch–Carlson slopes), with
//! linear extrapolation and an exact running integral. Used by the table spring
//! (force against extension) and the table damper (force against rate): a
//! monotone table stays monotone between its points, so a table damper never
//! produces energy between two dissipative points.

use crate::error::ParamError;

/// A monotone cubic Hermite interpolant through `(x[i], y[i])`.
#[derive(Clone, Debug, PartialEq)]
pub struct Pchip {
    x: Vec<f64>,
    y: Vec<f64>,
    /// Slopes dy/dx at the knots.
    m: Vec<f64>,
    /// ∫ y dx from x[0] to x[i].
    cum: Vec<f64>,
}

impl Pchip {
    /// Builds the interpolant. `x` must be strictly increasing, with at least two
    /// points, and every value finite. `names` names the two columns in errors.
    pub fn new(x: Vec<f64>, y: Vec<f64>, names: (&str, &str)) -> Result<Self, ParamError> {
        if x.len() != y.len() {
            return Err(ParamError::new(
                names.1,
                format!("{} values", y.len()),
                format!("must have as many values as `{}` ({})", names.0, x.len()),
            ));
        }
        if x.len() < 2 {
            return Err(ParamError::new(names.0, format!("{} values", x.len()), "a table needs at least two points"));
        }
        for (col, v) in [(names.0, &x), (names.1, &y)] {
            if let Some(bad) = v.iter().find(|v| !v.is_finite()) {
                return Err(ParamError::new(col, bad, "must be a finite number"));
            }
        }
        if let Some(w) = x.windows(2).find(|w| w[1] <= w[0]) {
            return Err(ParamError::new(names.0, w[1], format!("must be strictly increasing (follows {})", w[0])));
        }
        let n = x.len();
        let h: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
        let d: Vec<f64> = (0..n - 1).map(|i| (y[i + 1] - y[i]) / h[i]).collect();
        let mut m = vec![0.0; n];
        if n == 2 {
            m[0] = d[0];
            m[1] = d[0];
        } else {
            for k in 1..n - 1 {
                if d[k - 1] * d[k] > 0.0 {
                    let w1 = 2.0 * h[k] + h[k - 1];
                    let w2 = h[k] + 2.0 * h[k - 1];
                    m[k] = (w1 + w2) / (w1 / d[k - 1] + w2 / d[k]);
                }
            }
            m[0] = end_slope(h[0], h[1], d[0], d[1]);
            m[n - 1] = end_slope(h[n - 2], h[n - 3], d[n - 2], d[n - 3]);
        }
        let mut cum = vec![0.0; n];
        for i in 0..n - 1 {
            cum[i + 1] = cum[i] + h[i] * (0.5 * (y[i] + y[i + 1]) + h[i] * (m[i] - m[i + 1]) / 12.0);
        }
        Ok(Pchip { x, y, m, cum })
    }

    /// Knots.
    pub fn x(&self) -> &[f64] {
        &self.x
    }

    /// Values at the knots.
    pub fn y(&self) -> &[f64] {
        &self.y
    }

    /// Whether the values never increase (a positive-stiffness spring or a
    /// dissipative damper in jounce's push convention).
    pub fn is_non_increasing(&self) -> bool {
        self.y.windows(2).all(|w| w[1] <= w[0])
    }

    /// Segment index containing `x` (clamped to the first/last segment).
    #[inline]
    fn segment(&self, x: f64) -> usize {
        let n = self.x.len();
        // partition_point: first knot > x; allocation-free binary search.
        let p = self.x.partition_point(|&k| k <= x);
        p.clamp(1, n - 1) - 1
    }

    /// Value and slope at `x`.
    #[inline]
    pub fn eval(&self, x: f64) -> (f64, f64) {
        let n = self.x.len();
        if x <= self.x[0] {
            return (self.y[0] + self.m[0] * (x - self.x[0]), self.m[0]);
        }
        if x >= self.x[n - 1] {
            return (self.y[n - 1] + self.m[n - 1] * (x - self.x[n - 1]), self.m[n - 1]);
        }
        let i = self.segment(x);
        let h = self.x[i + 1] - self.x[i];
        let t = (x - self.x[i]) / h;
        let (y0, y1, m0, m1) = (self.y[i], self.y[i + 1], self.m[i], self.m[i + 1]);
        let t2 = t * t;
        let t3 = t2 * t;
        let v = (2.0 * t3 - 3.0 * t2 + 1.0) * y0
            + (t3 - 2.0 * t2 + t) * h * m0
            + (-2.0 * t3 + 3.0 * t2) * y1
            + (t3 - t2) * h * m1;
        let dv = ((6.0 * t2 - 6.0 * t) * y0
            + (3.0 * t2 - 4.0 * t + 1.0) * h * m0
            + (-6.0 * t2 + 6.0 * t) * y1
            + (3.0 * t2 - 2.0 * t) * h * m1)
            / h;
        (v, dv)
    }

    /// ∫ y dx from `x[0]` to `x` (negative for `x < x[0]`), exact for the interpolant.
    pub fn integral(&self, x: f64) -> f64 {
        let n = self.x.len();
        if x <= self.x[0] {
            let s = x - self.x[0];
            return self.y[0] * s + 0.5 * self.m[0] * s * s;
        }
        if x >= self.x[n - 1] {
            let s = x - self.x[n - 1];
            return self.cum[n - 1] + self.y[n - 1] * s + 0.5 * self.m[n - 1] * s * s;
        }
        let i = self.segment(x);
        let h = self.x[i + 1] - self.x[i];
        let t = (x - self.x[i]) / h;
        let (t2, t3, t4) = (t * t, t * t * t, t * t * t * t);
        let a00 = 0.5 * t4 - t3 + t;
        let a10 = 0.25 * t4 - 2.0 * t3 / 3.0 + 0.5 * t2;
        let a01 = -0.5 * t4 + t3;
        let a11 = 0.25 * t4 - t3 / 3.0;
        self.cum[i] + h * (a00 * self.y[i] + a10 * h * self.m[i] + a01 * self.y[i + 1] + a11 * h * self.m[i + 1])
    }
}

/// Shape-preserving three-point end slope (as in Fritsch–Carlson / SciPy's PCHIP).
fn end_slope(h0: f64, h1: f64, d0: f64, d1: f64) -> f64 {
    let m = ((2.0 * h0 + h1) * d0 - h0 * d1) / (h0 + h1);
    if m.signum() != d0.signum() || d0 == 0.0 {
        0.0
    } else if d0.signum() != d1.signum() && m.abs() > 3.0 * d0.abs() {
        3.0 * d0
    } else {
        m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reproduces_linear_data_exactly() {
        // PCHIP is exact for linear data: every secant slope equals the line's slope.
        let t = Pchip::new(vec![-1.0, 0.0, 0.5, 2.0], vec![3.0, 1.0, 0.0, -3.0], ("x", "y")).unwrap();
        for &x in &[-2.0, -0.3, 0.2, 1.7, 3.0] {
            let (v, d) = t.eval(x);
            assert!((v - (1.0 - 2.0 * x)).abs() < 1e-14, "x={x} v={v}");
            assert!((d + 2.0).abs() < 1e-14);
            // ∫_{-1}^{x} (1 - 2s) ds = (x - x²) - (-1 - 1)
            assert!((t.integral(x) - (x - x * x + 2.0)).abs() < 1e-13);
        }
    }

    #[test]
    fn stays_monotone_and_integral_matches_quadrature() {
        let t =
            Pchip::new(vec![-1.0, -0.1, 0.0, 0.1, 1.0], vec![4000.0, 900.0, 0.0, -500.0, -1500.0], ("v", "f")).unwrap();
        let mut prev = f64::INFINITY;
        let mut quad = 0.0;
        let n = 20000;
        let dx = 2.0 / n as f64;
        for i in 0..=n {
            let x = -1.0 + i as f64 * dx;
            let (v, d) = t.eval(x);
            assert!(v <= prev + 1e-9, "not monotone at {x}");
            assert!(d <= 1e-9);
            prev = v;
            if i > 0 {
                // Simpson on each small interval: error O(dx^4), far below the tolerance.
                let xm = x - 0.5 * dx;
                quad += dx / 6.0 * (t.eval(x - dx).0 + 4.0 * t.eval(xm).0 + v);
            }
        }
        assert!((quad - t.integral(1.0)).abs() < 1e-9 * 4000.0, "{quad} vs {}", t.integral(1.0));
        // The derivative is the slope of the value (central difference, step 1e-6 → error ~1e-6·f''').
        for &x in &[-0.7, -0.05, 0.03, 0.6] {
            let fd = (t.eval(x + 1e-6).0 - t.eval(x - 1e-6).0) / 2e-6;
            assert!((fd - t.eval(x).1).abs() < 1e-3, "x={x}");
        }
    }

    #[test]
    fn rejects_bad_tables() {
        assert!(Pchip::new(vec![0.0, 0.0], vec![1.0, 2.0], ("x", "y")).is_err());
        assert!(Pchip::new(vec![0.0], vec![1.0], ("x", "y")).is_err());
        assert!(Pchip::new(vec![0.0, 1.0], vec![1.0], ("x", "y")).is_err());
        assert!(Pchip::new(vec![0.0, f64::NAN], vec![1.0, 2.0], ("x", "y")).is_err());
    }
}
