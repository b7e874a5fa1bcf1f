//! The conduction rate ∇·(k∇T) of a particle set under either thermal model.

use swarf_kernel::{NeighbourList, Par, Vector, for_each_mut};
use swarf_ops::{
    FmfsCorrection, Renormalisation, brookshaw_div_k_grad_merged, corrected_gradient, fmfs_laplacian,
    surface_indicator, surface_refined,
};

/// Which Laplacian a particle set uses (`docs/model.md`); in a case file `thermal.model`,
/// spelt `"reference"` or `"enhanced"`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ThermalModel {
    /// Brookshaw's heat-flux form everywhere (harmonic-mean k).
    Reference,
    /// FMFS at interior particles (λ ≥ λ_s, and a well-conditioned correction),
    /// Brookshaw at surface particles.
    Enhanced,
}

impl ThermalModel {
    /// The model's name in case files and outputs.
    pub fn name(self) -> &'static str {
        match self {
            ThermalModel::Reference => "reference",
            ThermalModel::Enhanced => "enhanced",
        }
    }
}

/// The explicit stability limit Δt_th = 0.1 ρ c_p h² / k \[s\], the smallest over particles
/// with `rho_cp[i]` = ρ c_p [J m⁻³ K⁻¹] and `k[i]` [W m⁻¹ K⁻¹].
pub fn thermal_step_limit(rho_cp: &[f64], k: &[f64], h: f64) -> f64 {
    rho_cp.iter().zip(k).filter(|(_, k)| **k > 0.0).map(|(c, k)| 0.1 * c * h * h / k).fold(f64::INFINITY, f64::min)
}

/// Work arrays and the surface detection of one particle set.
#[derive(Clone, Debug)]
pub struct Conduction<const D: usize> {
    /// Surface threshold λ_s.
    pub lambda_s: f64,
    /// With `Some(h)` (the default), candidates λ < λ_s are refined by Marrone's
    /// scan-region test with smoothing length h \[m\]; with `None`, λ < λ_s alone decides
    /// (for comparison in the verification).
    pub refine_with_h: Option<f64>,
    rl: Renormalisation<D>,
    fm: FmfsCorrection<D>,
    lambda: Vec<f64>,
    surface: Vec<bool>,
    /// Surface particles whose temperature is held (Dirichlet): they are no seam.
    held: Vec<bool>,
    /// Particles where FMFS could stand (step one of the band), and where it does.
    fmfs_eligible: Vec<bool>,
    fmfs_used: Vec<bool>,
    /// The inner seam: FMFS particles beside a Brookshaw one, away from held particles.
    seam: Vec<bool>,
    grad: Vec<Vector<D>>,
    lap: Vec<f64>,
    /// A list with no pairs, for one body.
    no_pairs: NeighbourList<D>,
}

impl<const D: usize> Conduction<D> {
    /// Empty work arrays with surface threshold `lambda_s` (0.75 in `docs/model.md`) and
    /// the scan-region refinement at smoothing length `h` \[m\].
    pub fn new(lambda_s: f64, h: f64) -> Self {
        Self {
            lambda_s,
            refine_with_h: Some(h),
            rl: Renormalisation::new(),
            fm: FmfsCorrection::new(),
            lambda: Vec::new(),
            surface: Vec::new(),
            held: Vec::new(),
            fmfs_eligible: Vec::new(),
            fmfs_used: Vec::new(),
            seam: Vec::new(),
            grad: Vec::new(),
            lap: Vec::new(),
            no_pairs: NeighbourList::new(),
        }
    }

    /// Randles–Libersky matrices, λ and the surface flags from `nl`, which must hold
    /// neighbours of the same body only; with `fmfs` also the FMFS corrections.
    pub fn update_geometry(&mut self, vol: &[f64], nl: &NeighbourList<D>, fmfs: bool, par: Par) {
        let n = nl.len();
        self.rl.compute(vol, nl, par);
        self.lambda.resize(n, 0.0);
        surface_indicator(&self.rl, par, &mut self.lambda);
        self.surface.clear();
        self.surface.extend(self.lambda.iter().map(|&l| l < self.lambda_s));
        if let Some(h) = self.refine_with_h {
            surface_refined(&self.rl, &self.lambda, self.lambda_s, vol, nl, h, par, &mut self.surface);
        }
        if fmfs {
            self.fm.compute(vol, nl, &self.rl, par);
        }
        self.grad.resize(n, Vector::<D>::zeros());
        self.lap.resize(n, 0.0);
    }

    /// Marks the particles whose temperature is prescribed (Dirichlet). A held surface
    /// particle is a boundary value, not an open surface: its neighbours may use FMFS.
    pub fn set_held(&mut self, held: &[bool]) {
        self.held.clear();
        self.held.extend_from_slice(held);
    }

    /// λ of every particle (after [`update_geometry`](Self::update_geometry)).
    pub fn lambda(&self) -> &[f64] {
        &self.lambda
    }
    /// Surface flags: λ < λ_s, refined by the scan region.
    pub fn surface(&self) -> &[bool] {
        &self.surface
    }

    /// True where the last enhanced evaluation used FMFS (outside the Brookshaw band).
    #[inline]
    pub fn uses_fmfs(&self, i: usize) -> bool {
        self.fmfs_used.get(i).copied().unwrap_or(false)
    }

    /// Sets where the last enhanced evaluation used FMFS, as [`uses_fmfs`](Self::uses_fmfs)
    /// reports it: for a state read back from a checkpoint, so that what a run reports
    /// before its next evaluation is what it would have reported without the restart.
    pub fn restore_fmfs_used(&mut self, used: &[bool]) {
        self.fmfs_used.clear();
        self.fmfs_used.extend_from_slice(used);
    }

    /// Writes ∇·(k∇T) [W m⁻³] of every particle of one body into `out`.
    pub fn div_k_grad(
        &mut self,
        model: ThermalModel,
        t: &[f64],
        k: &[f64],
        vol: &[f64],
        nl: &NeighbourList<D>,
        par: Par,
        out: &mut [f64],
    ) {
        let mut none = std::mem::take(&mut self.no_pairs);
        if none.len() != nl.len() {
            none = NeighbourList::empty(nl.positions());
        }
        self.div_k_grad_bodies(model, t, k, vol, nl, &none, par, out);
        self.no_pairs = none;
    }

    /// Writes ∇·(k∇T) [W m⁻³] into `out` for particles of several bodies: `nl_body` holds
    /// the pairs within one body (λ, and FMFS, which is used only at particles with no
    /// neighbour in another body), `nl_cross` the pairs between bodies (heat crosses through
    /// Brookshaw's harmonic-mean form, summed with the body pairs in neighbour order).
    /// [`update_geometry`](Self::update_geometry) must have been given `nl_body`.
    #[allow(clippy::too_many_arguments)]
    pub fn div_k_grad_bodies(
        &mut self,
        model: ThermalModel,
        t: &[f64],
        k: &[f64],
        vol: &[f64],
        nl_body: &NeighbourList<D>,
        nl_cross: &NeighbourList<D>,
        par: Par,
        out: &mut [f64],
    ) {
        brookshaw_div_k_grad_merged(t, k, vol, nl_body, nl_cross, par, out);
        // Below, every row read is of a particle with no pair in `nl_cross`.
        let nl = nl_body;
        if model == ThermalModel::Enhanced {
            corrected_gradient(t, vol, nl_body, &self.rl, par, &mut self.grad);
            fmfs_laplacian(t, &self.grad, vol, nl_body, &self.fm, par, &mut self.lap);
            let (surface, held) = (&self.surface, &self.held);
            let open = |j: usize| surface[j] && !held.get(j).copied().unwrap_or(false);
            // FMFS of T times k_i holds where k is uniform over the support; next to another
            // material the harmonic-mean flux form keeps the interface. A particle with an
            // open-surface neighbour keeps Brookshaw too, so that open surfaces exchange heat
            // only through the pairwise-conservative form. These particles have a truncated
            // support, where Brookshaw is inaccurate; so that the seam with FMFS lies against
            // Brookshaw particles of complete support (where Brookshaw is second order on a
            // regular lattice), the band also takes every particle with a neighbour in it.
            let n = out.len();
            let (fm, eligible, used, seam) = (&self.fm, &mut self.fmfs_eligible, &mut self.fmfs_used, &mut self.seam);
            eligible.resize(n, false);
            for_each_mut(eligible, par, |i, e| {
                *e = fm.is_well_conditioned(i)
                    && !surface[i]
                    && nl_cross.neighbours(i).is_empty()
                    && nl.neighbours(i).iter().all(|p| k[p.j()] == k[i] && !open(p.j()));
            });
            // Held (Dirichlet) particles do not widen the band: their temperature is given,
            // and FMFS beside them keeps its second order.
            let is_held = |j: usize| held.get(j).copied().unwrap_or(false);
            used.resize(n, false);
            let elig = &*eligible;
            for_each_mut(used, par, |i, u| {
                *u = elig[i] && nl.neighbours(i).iter().all(|p| elig[p.j()] || is_held(p.j()));
            });
            // FMFS is not in flux form: where it replaces Brookshaw (which conserves heat
            // pairwise) the total Σ V_i ∇·(k∇T)_i picks up Σ V_i (F_i − B_i), a leak of the
            // order of the truncation error. Return it through the FMFS particles that border
            // Brookshaw ones (the inner seam), in proportion to their volume, so that
            // conduction conserves heat to round-off. Particles next to a held (Dirichlet)
            // particle take no part: the heat a Dirichlet layer removes is counted by its
            // reset, and Brookshaw's value there is the inaccurate one.
            let used = &*used;
            // `counted` (in the eligibility buffer, no longer needed): FMFS particles away
            // from held ones; the seam: those of them with a Brookshaw neighbour.
            let counted = eligible;
            for_each_mut(counted, par, |i, c| *c = used[i] && !nl.neighbours(i).iter().any(|p| is_held(p.j())));
            let counted = &*counted;
            seam.resize(n, false);
            for_each_mut(seam, par, |i, s| *s = counted[i] && nl.neighbours(i).iter().any(|p| !used[p.j()]));
            // The sums in index order, serially.
            let mut imbalance = 0.0;
            let mut seam_vol = 0.0;
            for i in 0..n {
                if used[i] {
                    let f = k[i] * self.lap[i];
                    if counted[i] {
                        imbalance += vol[i] * (f - out[i]);
                        if seam[i] {
                            seam_vol += vol[i];
                        }
                    }
                    out[i] = f;
                }
            }
            if seam_vol > 0.0 {
                let c = imbalance / seam_vol;
                for i in 0..out.len() {
                    if self.seam[i] {
                        out[i] -= c;
                    }
                }
            }
        }
    }
}
