//! Quintic spline kernel (Morris, Fox & Zhu 1997; Asai 2012, Eq. (2.16)).
//!
//! `W(q, h) = α_d · { (3−q)⁵ − 6(2−q)⁵ + 15(1−q)⁵ ; (3−q)⁵ − 6(2−q)⁵ ; (3−q)⁵ ; 0 }` on
//! `[0,1) ; [1,2) ; [2,3) ; [3,∞)`, `q = r/h`, support radius `3h`.
//!
//! Normalisation (spec §3.2): `α_1 = 1/(120h)`, `α_2 = 7/(478πh²)` and the exact
//! `α_3 = 1/(120πh³)` (the textbook `3/(359πh³)` does not normalise the kernel).

use std::f64::consts::PI;

/// The quintic spline kernel for a fixed smoothing length `h` in `D` dimensions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuinticSpline {
    h: f64,
    alpha_d: f64,
    /// 1/h (1/m): the kernel is evaluated with products, not quotients.
    inv_h: f64,
    /// α_d/h, the factor of dW/dr.
    alpha_d_over_h: f64,
}

impl QuinticSpline {
    /// Kernel of smoothing length `h` (m) in dimension `dim` (1, 2 or 3).
    ///
    /// # Panics
    /// Panics when `dim` is not 1, 2 or 3 (a programming error: the solver is
    /// instantiated only for 2 and 3).
    pub fn new(h: f64, dim: usize) -> Self {
        let alpha_d = match dim {
            1 => 1.0 / (120.0 * h),
            2 => 7.0 / (478.0 * PI * h * h),
            3 => 1.0 / (120.0 * PI * h * h * h),
            _ => panic!("quintic spline defined for 1, 2 or 3 dimensions, not {dim}"),
        };
        Self {
            h,
            alpha_d,
            inv_h: 1.0 / h,
            alpha_d_over_h: alpha_d / h,
        }
    }

    /// Smoothing length `h` (m).
    pub fn h(&self) -> f64 {
        self.h
    }

    /// Support radius `3h` (m).
    pub fn support(&self) -> f64 {
        3.0 * self.h
    }

    /// Kernel value `W(r)` (1/m^D).
    ///
    /// Branch-free: each term `(k − q)⁵` enters as `max(k − q, 0)⁵`, which is the
    /// piecewise form above bit for bit (a vanishing term adds an exact zero), without
    /// the mispredicted branches of a piecewise evaluation over random pair distances.
    #[inline]
    pub fn w(&self, r: f64) -> f64 {
        let [(_, f3), (_, f2), (_, f1)] = terms(r * self.inv_h);
        self.alpha_d * (f3 - 6.0 * f2 + 15.0 * f1)
    }

    /// Radial derivative `dW/dr` (1/m^(D+1)); non-positive everywhere. Branch-free as
    /// [`Self::w`].
    #[inline]
    pub fn dw_dr(&self, r: f64) -> f64 {
        let [(b3, _), (b2, _), (b1, _)] = terms(r * self.inv_h);
        self.alpha_d_over_h * (-5.0 * b3 + 30.0 * b2 - 75.0 * b1)
    }

    /// `W(r)` and the gradient factor `F(r)` of [`Self::grad_factor`] together (F = 0
    /// at r = 0): one `q`, the powers shared and one quotient (1/r), as the neighbour
    /// search stores both for every pair.
    #[inline]
    pub fn w_and_grad_factor(&self, r: f64) -> (f64, f64) {
        let [(b3, f3), (b2, f2), (b1, f1)] = terms(r * self.inv_h);
        let w = self.alpha_d * (f3 - 6.0 * f2 + 15.0 * f1);
        let dw = self.alpha_d_over_h * (-5.0 * b3 + 30.0 * b2 - 75.0 * b1);
        (w, if r > 0.0 { dw / r } else { 0.0 })
    }

    /// Gradient factor `F(r) = (dW/dr)/r`, so that `∇_i W_ij = F(r_ij) (x_i − x_j)`.
    /// Returns 0 at `r = 0` (the self-contribution has no gradient).
    #[inline]
    pub fn grad_factor(&self, r: f64) -> f64 {
        if r <= 0.0 {
            0.0
        } else {
            self.dw_dr(r) / r
        }
    }
}

/// The spline's terms at q: `(max(k − q, 0)⁴, max(k − q, 0)⁵)` for k = 3, 2, 1, each
/// power formed the same way for W, dW/dr and the fused evaluation, so that they
/// agree bit for bit. A NaN q gives zeros (`f64::max`); positions are checked finite
/// before any kernel evaluation (`SolverError::NonFinite`).
#[inline]
fn terms(q: f64) -> [(f64, f64); 3] {
    [3.0, 2.0, 1.0].map(|k: f64| {
        let a = (k - q).max(0.0);
        let s = a * a;
        let a4 = s * s;
        (a4, a4 * a)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Radial quadrature of the kernel: ∫ W dV over the support.
    fn integral(dim: usize) -> f64 {
        let k = QuinticSpline::new(0.7, dim);
        let n = 200_000;
        let dr = k.support() / n as f64;
        (0..n)
            .map(|i| {
                let r = (i as f64 + 0.5) * dr;
                let shell = match dim {
                    1 => 2.0,
                    2 => 2.0 * PI * r,
                    _ => 4.0 * PI * r * r,
                };
                k.w(r) * shell * dr
            })
            .sum()
    }

    #[test]
    fn normalised_in_1d_2d_3d() {
        for dim in 1..=3 {
            let i = integral(dim);
            assert!((i - 1.0).abs() < 1e-6, "dim {dim}: ∫W = {i}");
        }
    }

    #[test]
    fn derivative_matches_finite_difference() {
        let k = QuinticSpline::new(0.013, 2);
        for i in 1..300 {
            let r = i as f64 * 0.0001;
            let e = 1e-8;
            let fd = (k.w(r + e) - k.w(r - e)) / (2.0 * e);
            let a = k.dw_dr(r);
            assert!(
                (fd - a).abs() <= 1e-5 * (1.0 + a.abs()),
                "r={r}: {fd} vs {a}"
            );
            assert!(a <= 0.0);
        }
        assert_eq!(k.w(k.support()), 0.0);
        for i in 1..300 {
            let r = i as f64 * 0.0001;
            let (w, f) = k.w_and_grad_factor(r);
            assert!(
                (w - k.w(r)).abs() <= 1e-12 * k.w(0.0),
                "r={r}: W {w} vs {}",
                k.w(r)
            );
            let g = k.grad_factor(r);
            assert!(
                (f - g).abs() <= 1e-12 * g.abs().max(1.0),
                "r={r}: F {f} vs {g}"
            );
        }
        assert_eq!(k.dw_dr(k.support() * 1.01), 0.0);
    }
}
