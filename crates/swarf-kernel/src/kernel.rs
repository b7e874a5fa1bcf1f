//! Radially symmetric smoothing kernels with compact support.
//!
//! A kernel is a small `Copy` value that carries its smoothing length `h` and the
//! normalisation σ_d / h^d, so that the hot loops evaluate `W(r)` and `F(r) = −W'(r)/r`
//! with a handful of multiplications. Both kernels here vanish for r ≥ 2h.

use std::f64::consts::PI;

use wide::f64x4;

use crate::Vector;

/// A radially symmetric kernel W(r, h) in `D` dimensions, normalised so that ∫W dV = 1.
pub trait Kernel<const D: usize>: Copy + Send + Sync + 'static {
    /// The smoothing length h \[m\].
    fn h(&self) -> f64;
    /// The radius beyond which W and all its derivatives vanish \[m\].
    fn support_radius(&self) -> f64;
    /// W(r) [m⁻ᵈ].
    fn w(&self, r: f64) -> f64;
    /// W'(r) = dW/dr [m⁻ᵈ⁻¹]; zero at r = 0 and never positive.
    fn dw(&self, r: f64) -> f64;
    /// F(r) = −W'(r)/r ≥ 0 [m⁻ᵈ⁻²], finite at r = 0 (its limit there). With it the
    /// gradient with respect to particle i is ∇W_ij = F(r) r_ji, r_ji = x_j − x_i.
    fn f(&self, r: f64) -> f64;

    /// ∇_x W(|x|): the gradient at offset `x` from the kernel centre, zero at `x = 0`.
    fn gradient(&self, x: Vector<D>) -> Vector<D> {
        -x * self.f(x.norm())
    }
}

/// A kernel evaluated for four pairs at once, as the neighbour search and the pair pass
/// do. The lanes are an evaluation strategy, not part of the kernel's definition: the
/// default takes [`Kernel::w`] and [`Kernel::f`] lane by lane, and a kernel may give a
/// vectorised body with the same bits.
pub trait LaneKernel<const D: usize>: Kernel<D> {
    /// (W, F) at the four distances of `r`, lane by lane the bits of [`Kernel::w`] and
    /// [`Kernel::f`].
    #[inline]
    fn w_f_x4(&self, r: f64x4) -> (f64x4, f64x4) {
        let r = r.to_array();
        (f64x4::new(r.map(|r| self.w(r))), f64x4::new(r.map(|r| self.f(r))))
    }
}

/// Normalisation σ_d of the cubic B-spline in d = 1, 2, 3.
const fn cubic_sigma(d: usize) -> f64 {
    match d {
        1 => 2.0 / 3.0,
        2 => 10.0 / (7.0 * PI),
        3 => 1.0 / PI,
        _ => panic!("kernels are defined for 1, 2 and 3 dimensions only"),
    }
}

/// The cubic B-spline of Monaghan & Lattanzio (1985), support 2h, q = r/h:
///
/// W = σ_d / h^d · { 1 − 1.5 q² + 0.75 q³ (q < 1); 0.25 (2 − q)³ (1 ≤ q < 2); 0 },
/// σ_1 = 2/3, σ_2 = 10/(7π), σ_3 = 1/π.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CubicSpline<const D: usize> {
    h: f64,
    inv_h: f64,
    /// σ_d / h^d.
    norm: f64,
}

impl<const D: usize> CubicSpline<D> {
    const SIGMA: f64 = cubic_sigma(D);

    /// The kernel with smoothing length `h` > 0 \[m\].
    pub fn new(h: f64) -> Self {
        assert!(h > 0.0 && h.is_finite(), "smoothing length must be positive and finite, got {h}");
        Self { h, inv_h: 1.0 / h, norm: Self::SIGMA / h.powi(D as i32) }
    }
}

impl<const D: usize> Kernel<D> for CubicSpline<D> {
    fn h(&self) -> f64 {
        self.h
    }
    fn support_radius(&self) -> f64 {
        2.0 * self.h
    }
    #[inline]
    fn w(&self, r: f64) -> f64 {
        // Both pieces are computed and one is selected: no branch to mispredict in the
        // pair loops, where q is spread over [0, 2).
        let q = r * self.inv_h;
        let inner = self.norm * (1.0 - 1.5 * q * q + 0.75 * q * q * q);
        let t = 2.0 - q;
        let outer = self.norm * 0.25 * t * t * t;
        let w = if q < 1.0 { inner } else { outer };
        if q < 2.0 { w } else { 0.0 }
    }
    #[inline]
    fn dw(&self, r: f64) -> f64 {
        let q = r * self.inv_h;
        let s = self.norm * self.inv_h;
        if q < 1.0 {
            s * (-3.0 * q + 2.25 * q * q)
        } else if q < 2.0 {
            let t = 2.0 - q;
            -s * 0.75 * t * t
        } else {
            0.0
        }
    }
    #[inline]
    fn f(&self, r: f64) -> f64 {
        let q = r * self.inv_h;
        let s = self.norm * self.inv_h * self.inv_h;
        let inner = s * (3.0 - 2.25 * q);
        let t = 2.0 - q;
        let outer = s * 0.75 * t * t / q;
        let f = if q < 1.0 { inner } else { outer };
        if q < 2.0 { f } else { 0.0 }
    }
}

impl<const D: usize> LaneKernel<D> for CubicSpline<D> {
    #[inline]
    fn w_f_x4(&self, r: f64x4) -> (f64x4, f64x4) {
        // The operations of `w` and `f` in the same order, in four lanes.
        let splat = f64x4::splat;
        let (one, two, zero) = (splat(1.0), splat(2.0), splat(0.0));
        let q = r * splat(self.inv_h);
        let (inner_near, far) = (q.simd_lt(one), q.simd_lt(two));
        let norm = splat(self.norm);
        let inner = norm * (one - splat(1.5) * q * q + splat(0.75) * q * q * q);
        let t = two - q;
        let outer = norm * splat(0.25) * t * t * t;
        let w = far.bitselect(inner_near.bitselect(inner, outer), zero);
        let s = splat(self.norm * self.inv_h * self.inv_h);
        let inner = s * (splat(3.0) - splat(2.25) * q);
        let outer = s * splat(0.75) * t * t / q;
        let f = far.bitselect(inner_near.bitselect(inner, outer), zero);
        (w, f)
    }
}

/// Normalisation of the Wendland C2 kernel in d = 1, 2, 3.
const fn wendland_sigma(d: usize) -> f64 {
    match d {
        1 => 5.0 / 8.0,
        2 => 7.0 / (4.0 * PI),
        3 => 21.0 / (16.0 * PI),
        _ => panic!("kernels are defined for 1, 2 and 3 dimensions only"),
    }
}

/// The Wendland C2 kernel (Wendland 1995; Dehnen & Aly 2012), support 2h, q = r/h:
///
/// - d = 1: W = 5/8 / h · (1 − q/2)³ (1.5 q + 1);
/// - d = 2, 3: W = σ_d / h^d · (1 − q/2)⁴ (2q + 1), σ_2 = 7/(4π), σ_3 = 21/(16π).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WendlandC2<const D: usize> {
    h: f64,
    inv_h: f64,
    norm: f64,
}

impl<const D: usize> WendlandC2<D> {
    const SIGMA: f64 = wendland_sigma(D);

    /// The kernel with smoothing length `h` > 0 \[m\].
    pub fn new(h: f64) -> Self {
        assert!(h > 0.0 && h.is_finite(), "smoothing length must be positive and finite, got {h}");
        Self { h, inv_h: 1.0 / h, norm: Self::SIGMA / h.powi(D as i32) }
    }
}

impl<const D: usize> LaneKernel<D> for WendlandC2<D> {}

impl<const D: usize> Kernel<D> for WendlandC2<D> {
    fn h(&self) -> f64 {
        self.h
    }
    fn support_radius(&self) -> f64 {
        2.0 * self.h
    }
    #[inline]
    fn w(&self, r: f64) -> f64 {
        let q = r * self.inv_h;
        if q >= 2.0 {
            return 0.0;
        }
        let t = 1.0 - 0.5 * q;
        if D == 1 { self.norm * t * t * t * (1.5 * q + 1.0) } else { self.norm * t * t * t * t * (2.0 * q + 1.0) }
    }
    #[inline]
    fn dw(&self, r: f64) -> f64 {
        let q = r * self.inv_h;
        if q >= 2.0 {
            return 0.0;
        }
        let t = 1.0 - 0.5 * q;
        let s = self.norm * self.inv_h;
        if D == 1 { -3.0 * s * q * t * t } else { -5.0 * s * q * t * t * t }
    }
    #[inline]
    fn f(&self, r: f64) -> f64 {
        let q = r * self.inv_h;
        if q >= 2.0 {
            return 0.0;
        }
        let t = 1.0 - 0.5 * q;
        let s = self.norm * self.inv_h * self.inv_h;
        if D == 1 { 3.0 * s * t * t } else { 5.0 * s * t * t * t }
    }
}

#[cfg(test)]
mod tests {
    //! One battery for every kernel: unit integral, zero first moment, gradient moment −I,
    //! compact support, W' and F against finite differences, r = 0 well defined.
    use super::*;
    use crate::Matrix;

    /// The four-lane (W, F) has the bits of the scalar W and F, lane by lane, on both sides
    /// of the break points q = 1 and q = 2, at r = 0 and beyond the support.
    #[test]
    fn four_lanes_have_the_scalar_bits() {
        fn check<const D: usize, K: LaneKernel<D>>(k: &K) {
            let h = k.h();
            let mut rs: Vec<f64> = (0..=2500).map(|n| n as f64 * 1e-3 * h).collect();
            for q in [1.0f64, 2.0] {
                let r = q * h;
                rs.extend([r, r.next_up(), r.next_down(), r.next_up().next_up()]);
            }
            for four in rs.windows(4) {
                let (w, f) = k.w_f_x4(f64x4::new([four[0], four[1], four[2], four[3]]));
                let (w, f) = (w.to_array(), f.to_array());
                for l in 0..4 {
                    assert_eq!(w[l].to_bits(), k.w(four[l]).to_bits(), "W at r = {:e}", four[l]);
                    assert_eq!(f[l].to_bits(), k.f(four[l]).to_bits(), "F at r = {:e}", four[l]);
                }
            }
        }
        check(&CubicSpline::<1>::new(0.7));
        check(&CubicSpline::<2>::new(1.3e-5));
        check(&CubicSpline::<3>::new(2.0));
        check(&WendlandC2::<2>::new(1.3e-5));
    }

    /// Midpoint-rule lattice sums over a cube of side 4h with `n` cells per h.
    fn lattice_moments<const D: usize, K: Kernel<D>>(k: &K, n: usize) -> (f64, Vector<D>, Matrix<D>) {
        let h = k.h();
        let d = h / n as f64;
        let m = 4 * n; // cells per side
        let dv = d.powi(D as i32);
        let mut integral = 0.0;
        let mut first = Vector::<D>::zeros();
        let mut grad_moment = Matrix::<D>::zeros();
        let total = m.pow(D as u32);
        for idx in 0..total {
            let mut x = Vector::<D>::zeros();
            let mut rest = idx;
            for c in 0..D {
                x[c] = -2.0 * h + (rest % m) as f64 * d + 0.5 * d;
                rest /= m;
            }
            integral += k.w(x.norm()) * dv;
            first += x * k.w(x.norm()) * dv;
            grad_moment += x * k.gradient(x).transpose() * dv;
        }
        (integral, first, grad_moment)
    }

    fn battery<const D: usize, K: Kernel<D>>(k: K, n: usize, tol: f64) {
        let (integral, first, gm) = lattice_moments(&k, n);
        assert!((integral - 1.0).abs() < tol, "∫W = {integral}");
        assert!(first.norm() < 1e-12 * k.h(), "first moment {first}");
        // ∫ x ⊗ ∇W dV = −I (integration by parts).
        let err = (gm + Matrix::<D>::identity()).abs().max();
        assert!(err < tol, "∫ x ⊗ ∇W = {gm}");

        let h = k.h();
        let rs = k.support_radius();
        assert_eq!(rs, 2.0 * h);
        for r in [rs, 1.0001 * rs, 3.0 * rs] {
            assert_eq!(k.w(r), 0.0);
            assert_eq!(k.dw(r), 0.0);
            assert_eq!(k.f(r), 0.0);
        }
        assert_eq!(k.dw(0.0), 0.0);
        assert!(k.f(0.0).is_finite() && k.f(0.0) > 0.0);
        assert_eq!(k.gradient(Vector::<D>::zeros()), Vector::<D>::zeros());
        // W' and F against central differences of W, away from the knots.
        for i in 1..400 {
            let r = rs * i as f64 / 400.0;
            if (r - h).abs() < 1e-3 * h || (r - rs).abs() < 1e-3 * h {
                continue;
            }
            let e = 1e-6 * h;
            let fd = (k.w(r + e) - k.w(r - e)) / (2.0 * e);
            let scale = k.w(0.0) / h;
            assert!((k.dw(r) - fd).abs() < 1e-7 * scale, "W'({r}) = {} but FD gives {fd}", k.dw(r));
            assert!((k.f(r) + k.dw(r) / r).abs() < 1e-12 * scale / h * (1.0 + h / r));
            assert!(k.dw(r) <= 0.0 && k.w(r) >= 0.0);
        }
        // F is continuous at r → 0.
        let small = 1e-9 * h;
        assert!((k.f(small) - k.f(0.0)).abs() < 1e-6 * k.f(0.0));
    }

    #[test]
    fn cubic_spline_battery() {
        battery(CubicSpline::<1>::new(0.7), 400, 1e-6);
        battery(CubicSpline::<2>::new(1.3), 100, 1e-4);
        battery(CubicSpline::<3>::new(0.02), 24, 2e-3);
    }

    #[test]
    fn wendland_c2_battery() {
        battery(WendlandC2::<1>::new(0.7), 400, 1e-6);
        battery(WendlandC2::<2>::new(1.3), 100, 1e-4);
        battery(WendlandC2::<3>::new(0.02), 24, 2e-3);
    }

    #[test]
    fn cubic_spline_values_at_the_knots() {
        // W(0) = σ/h^d, W(h) = σ/(4 h^d): the textbook values.
        let h = 2.0;
        let k = CubicSpline::<2>::new(h);
        let s = 10.0 / (7.0 * PI) / (h * h);
        assert!((k.w(0.0) - s).abs() < 1e-15);
        assert!((k.w(h) - 0.25 * s).abs() < 1e-15);
        // Continuity of W and W' across q = 1.
        let e = 1e-12;
        assert!((k.w(h - e) - k.w(h + e)).abs() < 1e-10 * s);
        assert!((k.dw(h - e) - k.dw(h + e)).abs() < 1e-10 * s);
    }
}
