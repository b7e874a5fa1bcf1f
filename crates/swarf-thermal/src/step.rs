//! The heat step: conduction, open-surface losses, Dirichlet-held particles and volumetric
//! sources assembled into dT/dt over one or more bodies, advanced by the midpoint rule
//! (`docs/model.md`). The cut runs it coupled to the solid (`swarf_solid::thermal`), and
//! [`HeatSolver`](crate::HeatSolver) drives it on a fixed cloud for the verification, so
//! that the suites test the arithmetic the cut does.
//!
//! One step of size Δt, with the rates r of the last step:
//!
//! 1. [`predict`](HeatStep::predict): T½ = T + ½Δt r;
//! 2. [`refresh`](HeatStep::refresh) (every step, or every k steps when the conduction is
//!    held in between): ∇·(k∇T½), the surface flags, which particles are open, their loss;
//! 3. [`assemble`](HeatStep::assemble): r = (∇·(k∇T½) + q)/(ρ c_p) + loss on free
//!    particles, r = 0 on held ones, and the power the held particles take;
//! 4. the owner corrects T += Δt r.

use rayon::prelude::*;
use swarf_kernel::{NeighbourList, Par, fixed_sum_mut};

use crate::boundary::{SurfaceLaw, add_surface_loss};
use crate::conduction::{Conduction, ThermalModel};

/// The work arrays and boundary data of the heat step over all bodies, indexed as the
/// neighbour lists it is given.
#[derive(Clone, Debug)]
pub struct HeatStep<const D: usize> {
    /// Which Laplacian.
    pub model: ThermalModel,
    /// The laws by which open surface particles lose heat, summed in list order (none:
    /// insulated).
    pub surfaces: Vec<SurfaceLaw>,
    cond: Conduction<D>,
    k: Vec<f64>,
    held: Vec<bool>,
    area: Vec<f64>,
    open: Vec<bool>,
    /// dT/dt of the last step [K s⁻¹] (restart state).
    pub rate: Vec<f64>,
    /// ∇·(k∇T) of the last refresh [W m⁻³] (restart state).
    pub cond_rate: Vec<f64>,
    /// The surface-loss part of dT/dt of the last refresh [K s⁻¹] (restart state).
    pub loss_rate: Vec<f64>,
    /// The surface-loss power of the last refresh [W per metre of depth in 2D] (restart
    /// state).
    pub loss_power: f64,
    /// The surface flags of the last refresh (restart state).
    pub surface: Vec<bool>,
    /// Temperatures at the half step \[K\].
    pub t_half: Vec<f64>,
}

impl<const D: usize> HeatStep<D> {
    /// One body at temperatures `t0` \[K\] with conductivity `k` [W m⁻¹ K⁻¹], the particles
    /// `held[i]` at their temperature (Dirichlet), surface area `area` per particle
    /// [m^(d−1)], surface threshold `lambda_s` and smoothing length `h` \[m\] of the
    /// surface test, Laplacian `model`, open surfaces losing heat by `surfaces`.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        model: ThermalModel,
        surfaces: Vec<SurfaceLaw>,
        lambda_s: f64,
        h: f64,
        k: Vec<f64>,
        held: Vec<bool>,
        area: Vec<f64>,
        t0: &[f64],
    ) -> Self {
        let mut s = Self {
            model,
            surfaces,
            cond: Conduction::new(lambda_s, h),
            k: Vec::new(),
            held: Vec::new(),
            area: Vec::new(),
            open: Vec::new(),
            rate: Vec::new(),
            cond_rate: Vec::new(),
            loss_rate: Vec::new(),
            loss_power: 0.0,
            surface: Vec::new(),
            t_half: Vec::new(),
        };
        s.push_body(&k, &held, &area, t0);
        s
    }

    /// Appends a body's particles after those already there (the same arguments as
    /// [`new`](Self::new)).
    pub fn push_body(&mut self, k: &[f64], held: &[bool], area: &[f64], t0: &[f64]) {
        let n = k.len();
        assert!(held.len() == n && area.len() == n && t0.len() == n, "one entry per particle");
        self.k.extend_from_slice(k);
        self.held.extend_from_slice(held);
        self.cond.set_held(&self.held);
        self.area.extend_from_slice(area);
        self.open.extend(std::iter::repeat_n(false, n));
        self.rate.extend(std::iter::repeat_n(0.0, n));
        self.cond_rate.extend(std::iter::repeat_n(0.0, n));
        self.loss_rate.extend(std::iter::repeat_n(0.0, n));
        self.t_half.extend_from_slice(t0);
    }

    /// Holds the particles with `held[i]` at their temperature (one entry per particle).
    pub fn set_held(&mut self, held: &[bool]) {
        self.held.copy_from_slice(held);
        self.cond.set_held(&self.held);
    }

    /// Per-particle conductivity [W m⁻¹ K⁻¹] (one entry per particle).
    pub fn set_conductivity(&mut self, k: &[f64]) {
        self.k.copy_from_slice(k);
    }

    /// Number of particles over all bodies.
    pub fn len(&self) -> usize {
        self.k.len()
    }
    /// True with no particles.
    pub fn is_empty(&self) -> bool {
        self.k.is_empty()
    }
    /// The particles held at their temperature.
    pub fn held(&self) -> &[bool] {
        &self.held
    }
    /// The open surface particles of the last refresh: on the surface, not held, not
    /// touching another body.
    pub fn open(&self) -> &[bool] {
        &self.open
    }
    /// The conduction work arrays (λ, surface flags, FMFS use).
    pub fn conduction(&self) -> &Conduction<D> {
        &self.cond
    }
    /// The conduction work arrays, to change the surface threshold or the refinement.
    pub fn conduction_mut(&mut self) -> &mut Conduction<D> {
        &mut self.cond
    }

    /// T½ = T + `half` · r of the last step, with `t(i)` the temperature of particle i
    /// at the start of the step \[K\].
    pub fn predict(&mut self, t: impl Fn(usize) -> f64 + Sync, half: f64, par: Par) {
        let rate = &self.rate;
        self.t_half.par_iter_mut().enumerate().with_min_len(par.min_len(4096)).for_each(|(i, th)| {
            *th = t(i) + half * rate[i];
        });
    }

    /// Conduction ∇·(k∇T½) from the pairs within each body `nl_body` and between bodies
    /// `nl_cross` with volumes `vol` \[m^d\]; the surface flags (and, with `geometry`, the
    /// λ, Randles–Libersky and FMFS geometry anew from `nl_body`, else those of the last
    /// refresh); open = surface ∧ ¬held ∧ ¬`touching(i)`; the open particles' losses with
    /// volumetric heat capacity `rho_cp` [J m⁻³ K⁻¹].
    #[allow(clippy::too_many_arguments)]
    pub fn refresh(
        &mut self,
        vol: &[f64],
        rho_cp: &[f64],
        nl_body: &NeighbourList<D>,
        nl_cross: &NeighbourList<D>,
        geometry: bool,
        touching: impl Fn(usize) -> bool,
        par: Par,
    ) {
        let model = self.model;
        if geometry {
            self.cond.update_geometry(vol, nl_body, model == ThermalModel::Enhanced, par);
        }
        self.cond.div_k_grad_bodies(model, &self.t_half, &self.k, vol, nl_body, nl_cross, par, &mut self.cond_rate);
        self.surface.clear();
        self.surface.extend_from_slice(self.cond.surface());
        for i in 0..self.open.len() {
            self.open[i] = self.surface[i] && !self.held[i] && !touching(i);
        }
        self.loss_rate.iter_mut().for_each(|r| *r = 0.0);
        self.loss_power = 0.0;
        if !self.surfaces.is_empty() {
            self.loss_power = add_surface_loss(
                &self.surfaces[..],
                &self.open,
                &self.area,
                vol,
                rho_cp,
                &self.t_half,
                &mut self.loss_rate,
            );
        }
    }

    /// r = (∇·(k∇T½) + q)/(ρ c_p) + loss on free particles and 0 on held ones, with
    /// `at(i)` = (q [W m⁻³], ρ c_p [J m⁻³ K⁻¹], V \[m^d\]) of particle i now, and the
    /// conduction and losses of the last refresh. Returns (surface-loss power, held
    /// power): what a Dirichlet layer takes is what conduction carries out of the free
    /// particles, −Σ_free V ∇·(k∇T) (conduction among free particles conserves heat),
    /// plus the heat generated inside held particles, Σ_held V q.
    pub fn assemble(&mut self, at: impl Fn(usize) -> (f64, f64, f64) + Sync, par: Par) -> (f64, f64) {
        let (held, cond, loss) = (&self.held, &self.cond_rate, &self.loss_rate);
        let [power] = fixed_sum_mut(&mut self.rate, par, |i, r| {
            let (source, rho_cp, vol) = at(i);
            if held[i] {
                *r = 0.0;
                [vol * source]
            } else {
                *r = (cond[i] + source) / rho_cp + loss[i];
                [-vol * cond[i]]
            }
        });
        (self.loss_power, power)
    }
}
