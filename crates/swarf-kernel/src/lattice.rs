//! Regular particle arrangements, and reproducible random perturbations of them.

use crate::Vector;

/// The points `origin + dx · (i_0, …, i_{d−1})` for `0 ≤ i_c < counts[c]`, the first
/// coordinate running fastest.
pub fn lattice<const D: usize>(counts: [usize; D], dx: f64, origin: Vector<D>) -> Vec<Vector<D>> {
    let total: usize = counts.iter().product();
    (0..total)
        .map(|k| {
            let mut rest = k;
            Vector::<D>::from_fn(|c, _| {
                let i = rest % counts[c];
                rest /= counts[c];
                origin[c] + dx * i as f64
            })
        })
        .collect()
}

/// SplitMix64 (Steele, Lea & Flood 2014): a small, fast, reproducible generator.
#[derive(Clone, Debug)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// A generator started from `seed`.
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }
    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// A uniform number in [−1, 1).
    pub fn symmetric(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

/// Moves every point by an independent uniform offset in [−amplitude, amplitude) along each
/// axis, reproducibly for a given `seed`.
pub fn perturb<const D: usize>(x: &mut [Vector<D>], amplitude: f64, seed: u64) {
    let mut rng = SplitMix64::new(seed);
    for p in x.iter_mut() {
        for c in 0..D {
            p[c] += amplitude * rng.symmetric();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lattice_layout_and_perturbation_bounds() {
        let x = lattice([3, 2], 0.5, Vector::<2>::new(1.0, -1.0));
        assert_eq!(x.len(), 6);
        assert_eq!(x[1], Vector::<2>::new(1.5, -1.0));
        assert_eq!(x[3], Vector::<2>::new(1.0, -0.5));
        let mut y = x.clone();
        perturb(&mut y, 0.1, 3);
        let mut z = x.clone();
        perturb(&mut z, 0.1, 3);
        assert_eq!(y, z);
        assert!(x.iter().zip(&y).all(|(a, b)| (a - b).abs().max() <= 0.1 && a != b));
        let mut rng = SplitMix64::new(1);
        let mean: f64 = (0..100_000).map(|_| rng.symmetric()).sum::<f64>() / 1e5;
        assert!(mean.abs() < 0.01);
    }
}
