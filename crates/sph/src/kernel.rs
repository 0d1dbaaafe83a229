//! SPH kernels (2-D), both with support 2h.
//!
//! Each kernel precomputes its constants and returns `W(r)` and
//! `F(r) = (1/r) dW/dr`, so that `∇_a W_ab = r_ab F(|r_ab|)` with
//! `r_ab = r_a − r_b` (F ≤ 0).
//!
//! ```text
//! cubic spline:  W = σ_c { 1 − 3/2 q² + 3/4 q³      0 ≤ q < 1
//!                        { 1/4 (2 − q)³            1 ≤ q < 2,   σ_c = 10/(7π h²)   (K.1)
//! Wendland C2:   W = σ_w (1 − q/2)⁴ (2q + 1),      0 ≤ q < 2,   σ_w = 7/(4π h²)    (K.2)
//! ```

use std::f64::consts::PI;

use crate::lanes::Lanes;

/// A radially symmetric 2-D kernel with compact support `2h`.
pub trait Kernel: Copy + Send + Sync + 'static {
    /// Kernel with smoothing length `h` (m).
    fn new(h: f64) -> Self;
    /// W(r) (1/m²).
    fn w(&self, r: f64) -> f64;
    /// F(r) = (1/r) dW/dr (1/m⁴); finite at r = 0.
    fn f(&self, r: f64) -> f64;
    /// Support radius 2h (m).
    fn support(&self) -> f64;
    /// F on four lanes for 0 < r < 2h (other lanes are masked by the
    /// caller: their value is unspecified).
    fn f_lanes<S: Lanes>(&self, s: S, r: S::V) -> S::V;
    /// W on four lanes, 0 beyond 2h (r = 0 unspecified, masked by the caller).
    fn w_lanes<S: Lanes>(&self, s: S, r: S::V) -> S::V;
}

/// Cubic B-spline (Monaghan & Lattanzio 1985), eq (K.1).
#[derive(Debug, Clone, Copy)]
pub struct CubicSpline {
    inv_h: f64,
    sigma: f64,
    h: f64,
}

impl Kernel for CubicSpline {
    fn new(h: f64) -> Self {
        CubicSpline {
            inv_h: 1.0 / h,
            sigma: 10.0 / (7.0 * PI * h * h),
            h,
        }
    }
    #[inline(always)]
    fn w(&self, r: f64) -> f64 {
        let q = r * self.inv_h;
        if q < 1.0 {
            self.sigma * (1.0 - 1.5 * q * q + 0.75 * q * q * q)
        } else if q < 2.0 {
            let t = 2.0 - q;
            self.sigma * 0.25 * t * t * t
        } else {
            0.0
        }
    }
    #[inline(always)]
    fn f(&self, r: f64) -> f64 {
        // branch-free: W = σ (¼ t2³ − t1³), t2 = (2 − q)₊, t1 = (1 − q)₊,
        // dW/dq = σ (−¾ t2² + 3 t1²), F = dW/dq / (h² q)
        let q = r * self.inv_h;
        let t2 = (2.0 - q).max(0.0);
        let t1 = (1.0 - q).max(0.0);
        if q <= 0.0 {
            return -3.0 * self.sigma * self.inv_h * self.inv_h;
        }
        self.sigma * self.inv_h * self.inv_h * (3.0 * t1 * t1 - 0.75 * t2 * t2) / q
    }
    fn support(&self) -> f64 {
        2.0 * self.h
    }
    #[inline(always)]
    fn f_lanes<S: Lanes>(&self, s: S, r: S::V) -> S::V {
        let q = s.mul(r, s.splat(self.inv_h));
        let zero = s.splat(0.0);
        let t2 = s.max(s.sub(s.splat(2.0), q), zero);
        let t1 = s.max(s.sub(s.splat(1.0), q), zero);
        let c = s.splat(self.sigma * self.inv_h * self.inv_h);
        let poly = s.sub(
            s.mul(s.mul(s.splat(3.0), t1), t1),
            s.mul(s.mul(s.splat(0.75), t2), t2),
        );
        s.div(s.mul(c, poly), q)
    }
    #[inline(always)]
    fn w_lanes<S: Lanes>(&self, s: S, r: S::V) -> S::V {
        // W = σ (¼ t2³ − t1³), t2 = (2 − q)₊, t1 = (1 − q)₊
        let q = s.mul(r, s.splat(self.inv_h));
        let zero = s.splat(0.0);
        let t2 = s.max(s.sub(s.splat(2.0), q), zero);
        let t1 = s.max(s.sub(s.splat(1.0), q), zero);
        let a = s.mul(s.mul(s.mul(s.splat(0.25), t2), t2), t2);
        let b = s.mul(s.mul(t1, t1), t1);
        s.mul(s.splat(self.sigma), s.sub(a, b))
    }
}

/// Wendland C2 (Wendland 1995), eq (K.2).
#[derive(Debug, Clone, Copy)]
pub struct WendlandC2 {
    inv_h: f64,
    sigma: f64,
    h: f64,
}

impl Kernel for WendlandC2 {
    fn new(h: f64) -> Self {
        WendlandC2 {
            inv_h: 1.0 / h,
            sigma: 7.0 / (4.0 * PI * h * h),
            h,
        }
    }
    #[inline(always)]
    fn w(&self, r: f64) -> f64 {
        let q = r * self.inv_h;
        if q < 2.0 {
            let t = 1.0 - 0.5 * q;
            let t2 = t * t;
            self.sigma * t2 * t2 * (2.0 * q + 1.0)
        } else {
            0.0
        }
    }
    #[inline(always)]
    fn f(&self, r: f64) -> f64 {
        let q = r * self.inv_h;
        // dW/dq = −5 σ q (1 − q/2)³; F = dW/dr / r = −5 σ/h² (1 − q/2)³
        let t = (1.0 - 0.5 * q).max(0.0);
        -5.0 * self.sigma * self.inv_h * self.inv_h * t * t * t
    }
    fn support(&self) -> f64 {
        2.0 * self.h
    }
    #[inline(always)]
    fn f_lanes<S: Lanes>(&self, s: S, r: S::V) -> S::V {
        // the same products in the same order as `f`
        let q = s.mul(r, s.splat(self.inv_h));
        let t = s.max(s.sub(s.splat(1.0), s.mul(s.splat(0.5), q)), s.splat(0.0));
        let c = s.splat(-5.0 * self.sigma * self.inv_h * self.inv_h);
        s.mul(s.mul(s.mul(c, t), t), t)
    }
    #[inline(always)]
    fn w_lanes<S: Lanes>(&self, s: S, r: S::V) -> S::V {
        let q = s.mul(r, s.splat(self.inv_h));
        let t = s.max(s.sub(s.splat(1.0), s.mul(s.splat(0.5), q)), s.splat(0.0));
        let t2 = s.mul(t, t);
        let poly = s.add(s.mul(s.splat(2.0), q), s.splat(1.0));
        s.mul(s.mul(s.mul(s.splat(self.sigma), t2), t2), poly)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ∫W dA and ∫∇W dA over a fine lattice with an offset centre.
    fn moments<K: Kernel>(k: K, h: f64) -> (f64, f64, f64) {
        let n = 400;
        let d = 4.0 * h / n as f64;
        let (cx, cz) = (0.123 * d, -0.377 * d);
        let (mut s, mut gx, mut gz) = (0.0, 0.0, 0.0);
        for i in 0..=n {
            for j in 0..=n {
                let x = -2.0 * h + i as f64 * d - cx;
                let z = -2.0 * h + j as f64 * d - cz;
                let r = (x * x + z * z).sqrt();
                s += k.w(r) * d * d;
                gx += x * k.f(r) * d * d;
                gz += z * k.f(r) * d * d;
            }
        }
        (s, gx * h, gz * h)
    }

    fn check<K: Kernel>(h: f64) {
        let k = K::new(h);
        let (s, gx, gz) = moments(k, h);
        assert!((s - 1.0).abs() < 1e-4, "∫W = {s}");
        assert!(gx.abs() < 1e-4 && gz.abs() < 1e-4, "∫∇W = ({gx}, {gz})");
        // F vs finite difference of W
        for i in 1..40 {
            let r = i as f64 * 0.05 * h;
            let e = 1e-7 * h;
            let fd = (k.w(r + e) - k.w(r - e)) / (2.0 * e) / r;
            let scale = k.w(0.0) / (h * h);
            assert!(
                (k.f(r) - fd).abs() < 1e-5 * scale,
                "r/h = {}: F = {} fd = {}",
                r / h,
                k.f(r),
                fd
            );
        }
        assert_eq!(k.w(2.0 * h), 0.0);
        assert_eq!(k.f(2.0 * h), 0.0);
    }

    /// The four-lane kernels agree with the scalar ones (Wendland F to the
    /// bit: the same products in the same order).
    fn lanes_agree<K: Kernel>(h: f64, exact_f: bool) {
        let k = K::new(h);
        let s = crate::lanes::Portable;
        for i in 1..80 {
            let r = i as f64 * 0.025 * h;
            let rs = [r, r * 0.999, r * 1.001, 0.5 * r];
            let (f, w) = (k.f_lanes(s, rs), k.w_lanes(s, rs));
            for l in 0..4 {
                let scale = k.w(0.0) / (h * h);
                if exact_f {
                    assert_eq!(f[l].to_bits(), k.f(rs[l]).to_bits());
                } else {
                    assert!((f[l] - k.f(rs[l])).abs() < 1e-12 * scale);
                }
                assert!(
                    (w[l] - k.w(rs[l])).abs() < 1e-12 * k.w(0.0),
                    "W at r/h = {}",
                    rs[l] / h
                );
            }
        }
    }

    #[test]
    fn lane_kernels_agree_with_scalar() {
        lanes_agree::<WendlandC2>(0.008, true);
        lanes_agree::<CubicSpline>(0.0052, false);
    }

    #[test]
    fn cubic_normalised_and_gradient_consistent() {
        check::<CubicSpline>(0.0052);
    }

    #[test]
    fn wendland_normalised_and_gradient_consistent() {
        check::<WendlandC2>(0.008);
    }
}
