//! Coulomb friction with an elastic stick predictor (penalty regularisation), as in
//! `shared/spec/mechanics.md`:
//!
//! f_t* = f_t,old − κ m v_t / Δt;  f_t = f_t* if |f_t*| ≤ μ |f_N| (stick),
//! else f_t = μ |f_N| f_t* / |f_t*| (slip).

/// The friction force on a particle after one step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrictionState<const D: usize> {
    /// The tangential force [N per unit depth in 2D].
    pub force: [f64; D],
    /// True when the Coulomb limit was reached (the particle slips and friction heats).
    pub slipping: bool,
}

/// One step of the stick predictor and Coulomb return. `f_old`: the particle's friction
/// force of the previous step (zero on first contact) \[N\]; `v_t`: the tangential slip
/// velocity relative to the tool [m s⁻¹]; `f_n`: the magnitude of the normal contact force
/// \[N\]; `mu` ≥ 0: the friction coefficient; `kappa`: the penalty factor; `mass` \[kg\];
/// `dt` \[s\].
#[inline]
pub fn coulomb_friction<const D: usize>(
    f_old: [f64; D],
    v_t: [f64; D],
    f_n: f64,
    mu: f64,
    kappa: f64,
    mass: f64,
    dt: f64,
) -> FrictionState<D> {
    let k = kappa * mass / dt;
    let trial: [f64; D] = std::array::from_fn(|c| f_old[c] - k * v_t[c]);
    let mag = trial.iter().map(|v| v * v).sum::<f64>().sqrt();
    let limit = mu * f_n.abs();
    if mag > limit {
        let s = if mag > 0.0 { limit / mag } else { 0.0 };
        FrictionState { force: std::array::from_fn(|c| trial[c] * s), slipping: true }
    } else {
        FrictionState { force: trial, slipping: false }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stick_then_slip() {
        // Small slip velocity: the predictor stays inside the cone and opposes the slip.
        let s = coulomb_friction([0.0, 0.0], [1e-3, 0.0], 10.0, 0.5, 0.1, 1e-6, 1e-9);
        assert!(!s.slipping);
        assert!((s.force[0] + 0.1 * 1e-6 / 1e-9 * 1e-3).abs() < 1e-12);
        // Large slip: the force sits on the cone |f_t| = μ |f_N|, against the slip.
        let s = coulomb_friction([0.0, 0.0], [10.0, 0.0], -10.0, 0.5, 0.1, 1e-6, 1e-9);
        assert!(s.slipping);
        assert!((s.force[0] + 5.0).abs() < 1e-12 && s.force[1] == 0.0);
        // Frictionless contact carries no tangential force.
        let s = coulomb_friction([1.0, 2.0], [0.0, 0.0], 10.0, 0.0, 0.1, 1e-6, 1e-9);
        assert_eq!(s.force, [0.0, 0.0]);
        // Memory: the old force is kept when the particle stops slipping.
        let s = coulomb_friction([0.3, 0.0], [0.0, 0.0], 10.0, 0.5, 0.1, 1e-6, 1e-9);
        assert_eq!(s.force, [0.3, 0.0]);
        assert!(!s.slipping);
    }
}
