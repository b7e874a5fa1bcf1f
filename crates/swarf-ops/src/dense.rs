//! Tiny dense linear algebra on the stack: LU with partial pivoting for n ≤ 6 and the
//! eigenvalues of a small symmetric matrix. These run once per particle per step, so they
//! avoid the heap and any generic-dimension bounds.

/// Largest system handled: the 6 unknowns of the FMFS correction in 3D.
pub(crate) const NMAX: usize = 6;

/// An LU factorisation with partial pivoting of an n × n matrix, n ≤ [`NMAX`].
pub(crate) struct SmallLu {
    lu: [[f64; NMAX]; NMAX],
    piv: [usize; NMAX],
    n: usize,
    singular: bool,
    norm1: f64,
}

impl SmallLu {
    pub(crate) fn new(a: &[[f64; NMAX]; NMAX], n: usize) -> Self {
        debug_assert!(n <= NMAX);
        let mut lu = *a;
        let mut piv = [0usize; NMAX];
        let mut norm1: f64 = 0.0;
        for c in 0..n {
            norm1 = norm1.max((0..n).map(|r| a[r][c].abs()).sum());
        }
        let mut singular = !norm1.is_finite() || norm1 == 0.0;
        for k in 0..n {
            let mut p = k;
            for r in k + 1..n {
                if lu[r][k].abs() > lu[p][k].abs() {
                    p = r;
                }
            }
            piv[k] = p;
            lu.swap(k, p);
            let d = lu[k][k];
            if d == 0.0 || !d.is_finite() {
                singular = true;
                continue;
            }
            for r in k + 1..n {
                let l = lu[r][k] / d;
                lu[r][k] = l;
                for c in k + 1..n {
                    lu[r][c] -= l * lu[k][c];
                }
            }
        }
        Self { lu, piv, n, singular, norm1 }
    }

    /// Solves A x = b in place.
    pub(crate) fn solve(&self, b: &mut [f64; NMAX]) {
        let n = self.n;
        for k in 0..n {
            b.swap(k, self.piv[k]);
        }
        for r in 0..n {
            for c in 0..r {
                b[r] -= self.lu[r][c] * b[c];
            }
        }
        for r in (0..n).rev() {
            for c in r + 1..n {
                b[r] -= self.lu[r][c] * b[c];
            }
            b[r] /= self.lu[r][r];
        }
    }

    /// The inverse (columns solved one by one) and the reciprocal condition number in the
    /// 1-norm, 1 / (‖A‖₁ ‖A⁻¹‖₁); 0 for a singular or non-finite matrix.
    pub(crate) fn inverse_and_rcond(&self) -> ([[f64; NMAX]; NMAX], f64) {
        let n = self.n;
        let mut inv = [[0.0; NMAX]; NMAX];
        if self.singular {
            return (inv, 0.0);
        }
        let mut inv_norm1: f64 = 0.0;
        for c in 0..n {
            let mut e = [0.0; NMAX];
            e[c] = 1.0;
            self.solve(&mut e);
            let mut s = 0.0;
            for r in 0..n {
                inv[r][c] = e[r];
                s += e[r].abs();
            }
            inv_norm1 = inv_norm1.max(s);
        }
        let rcond = 1.0 / (self.norm1 * inv_norm1);
        if rcond.is_finite() { (inv, rcond) } else { (inv, 0.0) }
    }
}

/// The smallest eigenvalue of a symmetric n × n matrix (n ≤ 3 in practice) by cyclic Jacobi
/// rotations; closed forms for n = 1 and 2.
pub(crate) fn min_eigenvalue_sym<const D: usize>(m: &[[f64; D]; D]) -> f64 {
    match D {
        1 => m[0][0],
        2 => {
            let (a, b, d) = (m[0][0], 0.5 * (m[0][1] + m[1][0]), m[1][1]);
            let mean = 0.5 * (a + d);
            let rad = (0.25 * (a - d) * (a - d) + b * b).sqrt();
            mean - rad
        }
        _ => {
            let mut a = *m;
            for r in 0..D {
                for c in r + 1..D {
                    let s = 0.5 * (a[r][c] + a[c][r]);
                    a[r][c] = s;
                    a[c][r] = s;
                }
            }
            for _sweep in 0..32 {
                let mut off = 0.0;
                let mut diag = 0.0;
                for r in 0..D {
                    diag += a[r][r] * a[r][r];
                    for c in r + 1..D {
                        off += a[r][c] * a[r][c];
                    }
                }
                if off <= 1e-32 * diag || off == 0.0 {
                    break;
                }
                for p in 0..D {
                    for q in p + 1..D {
                        if a[p][q] == 0.0 {
                            continue;
                        }
                        // Rotation that zeroes a[p][q] (Golub & Van Loan, Alg. 8.4.1).
                        let tau = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
                        let t = tau.signum() / (tau.abs() + (1.0 + tau * tau).sqrt());
                        let t = if tau == 0.0 { 1.0 } else { t };
                        let c = 1.0 / (1.0 + t * t).sqrt();
                        let s = t * c;
                        for k in 0..D {
                            let (akp, akq) = (a[k][p], a[k][q]);
                            a[k][p] = c * akp - s * akq;
                            a[k][q] = s * akp + c * akq;
                        }
                        for k in 0..D {
                            let (apk, aqk) = (a[p][k], a[q][k]);
                            a[p][k] = c * apk - s * aqk;
                            a[q][k] = s * apk + c * aqk;
                        }
                    }
                }
            }
            (0..D).map(|k| a[k][k]).fold(f64::INFINITY, f64::min)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lu_solves_and_inverts() {
        let mut a = [[0.0; NMAX]; NMAX];
        for r in 0..NMAX {
            for c in 0..NMAX {
                a[r][c] = 1.0 / (1.0 + r as f64 + c as f64) + if r == c { 2.0 } else { 0.0 };
            }
        }
        let x_true = [1.0, -2.0, 3.0, 0.5, -0.25, 4.0];
        let mut b = [0.0; NMAX];
        for r in 0..NMAX {
            b[r] = (0..NMAX).map(|c| a[r][c] * x_true[c]).sum();
        }
        let lu = SmallLu::new(&a, NMAX);
        lu.solve(&mut b);
        for r in 0..NMAX {
            assert!((b[r] - x_true[r]).abs() < 1e-13);
        }
        let (inv, rcond) = lu.inverse_and_rcond();
        assert!(rcond > 0.1 && rcond <= 1.0);
        for r in 0..NMAX {
            for c in 0..NMAX {
                let p: f64 = (0..NMAX).map(|k| a[r][k] * inv[k][c]).sum();
                assert!((p - if r == c { 1.0 } else { 0.0 }).abs() < 1e-13);
            }
        }
    }

    #[test]
    fn singular_matrix_has_zero_rcond() {
        let mut a = [[0.0; NMAX]; NMAX];
        a[0] = [1.0, 2.0, 0.0, 0.0, 0.0, 0.0];
        a[1] = [2.0, 4.0, 0.0, 0.0, 0.0, 0.0];
        let (_, rcond) = SmallLu::new(&a, 2).inverse_and_rcond();
        assert!(rcond < 1e-15);
    }

    #[test]
    fn jacobi_eigenvalues() {
        // diag(1, 2, 3) rotated: eigenvalues are kept.
        let (c, s) = (0.6f64, 0.8f64);
        let q = [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]];
        let d = [1.0, 2.0, 3.0];
        let mut m = [[0.0; 3]; 3];
        for r in 0..3 {
            for k in 0..3 {
                m[r][k] = (0..3).map(|l| q[r][l] * d[l] * q[k][l]).sum();
            }
        }
        m.swap(0, 2);
        for row in m.iter_mut() {
            row.swap(0, 2);
        }
        assert!((min_eigenvalue_sym(&m) - 1.0).abs() < 1e-14);
        assert!((min_eigenvalue_sym(&[[2.0, 1.0], [1.0, 2.0]]) - 1.0).abs() < 1e-15);
        assert_eq!(min_eigenvalue_sym(&[[0.3]]), 0.3);
    }
}
