//! The heat equation coupled to the solid: temperatures advanced in the same
//! predictor–corrector step as the mechanics, the surface flags recomputed every step from
//! λ, plastic and frictional heat as sources, the boundary conditions of the chosen
//! thermal model, and the energy audit of `docs/model.md`.

use nalgebra::Vector2;
use rayon::prelude::*;
use swarf_kernel::{CubicSpline, Kernel, NeighbourList, NeighbourSearch, Par, fixed_sum};
use swarf_thermal::{Convection, HeatStep, Radiation, STEFAN_BOLTZMANN, SurfaceLaw, ThermalModel};

use crate::particles::{Particles, flags};

/// What a thermal run does at its boundaries; physical values from the case.
#[derive(Clone, Debug, PartialEq)]
pub struct ThermalSetup {
    /// The Laplacian and boundary treatment.
    pub model: ThermalModel,
    /// Clamped particles held at the ambient temperature (Dirichlet).
    pub dirichlet_clamped: bool,
    /// The laws by which open surfaces lose heat, summed in list order (none: insulated).
    pub surfaces: Vec<SurfaceLaw>,
    /// Ambient and initial temperature T∞ \[K\].
    pub ambient: f64,
    /// Surface threshold λ_s [–].
    pub lambda_s: f64,
    /// Conduction, surface detection and boundary fluxes are evaluated every this many
    /// mechanical steps and held in between; the heat sources enter every step. Capped
    /// so that the conduction interval stays below the thermal step limit.
    pub conduction_every: u32,
}

impl ThermalSetup {
    /// `model` with open surfaces losing heat by `surfaces` (none: insulated), around
    /// `ambient` \[K\]: the enhanced model holds clamped layers at T∞, the reference model
    /// none; λ_s = 0.75 and conduction every [`CONDUCTION_EVERY`] steps.
    pub fn new(model: ThermalModel, ambient: f64, surfaces: Vec<SurfaceLaw>) -> Self {
        Self {
            model,
            dirichlet_clamped: model == ThermalModel::Enhanced,
            surfaces,
            ambient,
            lambda_s: 0.75,
            conduction_every: CONDUCTION_EVERY,
        }
    }

    /// The model of `docs/model.md` with the constants of `cases/`: the reference model
    /// is insulated (no Dirichlet, no losses), the enhanced one holds clamped layers at T∞
    /// and loses heat by convection (h_c = 50 W m⁻² K⁻¹) and radiation (ε = 0.3).
    pub fn standard(model: ThermalModel, ambient: f64) -> Self {
        let enhanced = model == ThermalModel::Enhanced;
        Self::new(model, ambient, if enhanced { Self::open_surfaces(50.0, 0.3, ambient) } else { Vec::new() })
    }

    /// Convection at h_c [W m⁻² K⁻¹] and radiation at emissivity ε [–] to `ambient` \[K\]:
    /// the enhanced model's open surfaces.
    pub fn open_surfaces(convection: f64, emissivity: f64, ambient: f64) -> Vec<SurfaceLaw> {
        vec![
            SurfaceLaw::Convection(Convection { h: convection, ambient }),
            SurfaceLaw::Radiation(Radiation { emissivity, sigma: STEFAN_BOLTZMANN, ambient }),
        ]
    }
}

/// The conduction interval k of [`ThermalSetup::standard`], in mechanical steps. The
/// thermal step limit is about 10³ mechanical steps in the cases of `cases/`; the
/// verification suite (`thermal_subcycling`) measures what k changes in a short cut.
pub const CONDUCTION_EVERY: u32 = 50;

/// A rigid, heat-conducting body moving at constant velocity (the tool): particles that
/// carry temperature only.
#[derive(Clone, Debug, PartialEq)]
pub struct RigidBody {
    /// Positions at t = 0 \[m\].
    pub x0: Vec<Vector2<f64>>,
    /// Velocity [m s⁻¹].
    pub velocity: Vector2<f64>,
    /// Temperatures \[K\].
    pub temp: Vec<f64>,
    /// Particles held at the ambient temperature (the faces in the holder) when the
    /// model has Dirichlet layers.
    pub held: Vec<bool>,
    /// Density [kg m⁻³].
    pub density: f64,
    /// Conductivity [W m⁻¹ K⁻¹].
    pub conductivity: f64,
    /// Specific heat [J kg⁻¹ K⁻¹].
    pub specific_heat: f64,
}

impl RigidBody {
    /// Position of particle `i` at time `t` \[m\].
    #[inline]
    pub fn position(&self, i: usize, t: f64) -> Vector2<f64> {
        self.x0[i] + self.velocity * t
    }
}

crate::checkpointed_struct! {
/// Cumulative heat flows since t = 0 [J per metre of depth].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ThermalAudit {
    /// Plastic work turned into heat, ∫ Σ V χ σ_y ε̇_p dt.
    pub plastic_heat: f64,
    /// Frictional work turned into heat.
    pub frictional_heat: f64,
    /// Heat lost through open surfaces.
    pub surface_loss: f64,
    /// Heat removed by Dirichlet layers.
    pub dirichlet_removed: f64,
    /// Σ m c_p T at t = 0.
    pub initial_thermal: f64,
    /// Σ m c_p T now.
    pub thermal: f64,
}
}

impl ThermalAudit {
    /// Heat generated (plastic + frictional).
    pub fn generated(&self) -> f64 {
        self.plastic_heat + self.frictional_heat
    }
    /// (ΔΣ m c_p T − generated + lost + removed) / generated; 0 before any heat.
    pub fn imbalance_rel(&self) -> f64 {
        let residual =
            self.thermal - self.initial_thermal - self.generated() + self.surface_loss + self.dirichlet_removed;
        let scale = self.generated().abs().max(self.surface_loss.abs()).max(self.dirichlet_removed.abs());
        if scale > 0.0 { residual / scale } else { 0.0 }
    }
}

/// The thermal state and work arrays of one body coupled to the solid solver.
pub struct Thermal {
    /// Boundary treatment and constants, as built (the heat step holds the model and the
    /// surface laws from it).
    setup: ThermalSetup,
    /// Heat flows so far (the thermal energy is formed on demand by [`audit`](Self::audit)).
    audit: ThermalAudit,
    /// The tool, if one conducts heat with the workpiece.
    pub tool: Option<RigidBody>,
    conductivity: f64,
    specific_heat: f64,
    /// The heat step over the workpiece's particles followed by the tool's.
    heat: HeatStep<2>,
    dx: f64,
    n_work: usize,
    /// Volumes and ρ c_p of the last refresh, workpiece then tool.
    rho_cp: Vec<f64>,
    vol: Vec<f64>,
    /// The tool's particles' positions at the last refresh \[m\] (the workpiece's are the
    /// solid's half-step positions, which its list keeps).
    tool_x: Vec<Vector2<f64>>,
    /// The search for the pairs between the bodies, and the search over the tool alone.
    search: Option<NeighbourSearch<2>>,
    tool_search: Option<NeighbourSearch<2>>,
    kernel: CubicSpline<2>,
    /// The pairs between the bodies (the few near the contact). The workpiece's own pairs
    /// are the solid's list; a refresh appends the tool's rows to it.
    nl_cross: NeighbourList<2>,
    /// How the loops over particles run (the solid's).
    pub(crate) par: Par,
}

impl Thermal {
    /// Coupling for the particles `p` of one material with conductivity `k`
    /// [W m⁻¹ K⁻¹] and specific heat `cp` [J kg⁻¹ K⁻¹] at spacing `dx` \[m\] and smoothing
    /// length `h` \[m\], its loops run as `par`. Held (Dirichlet) particles are set to the
    /// ambient temperature.
    pub fn new(setup: ThermalSetup, p: &mut Particles, k: f64, cp: f64, dx: f64, h: f64, par: Par) -> Self {
        let n = p.len();
        let held: Vec<bool> = (0..n).map(|i| setup.dirichlet_clamped && p.flags[i] & flags::CLAMPED != 0).collect();
        for i in 0..n {
            if held[i] {
                p.temp[i] = setup.ambient;
            }
        }
        let (surfaces, lambda_s) = (setup.surfaces.clone(), setup.lambda_s);
        let heat = HeatStep::new(setup.model, surfaces, lambda_s, h, vec![k; n], held, vec![dx; n], &p.temp);
        let mut s = Self {
            setup,
            audit: ThermalAudit::default(),
            tool: None,
            conductivity: k,
            specific_heat: cp,
            heat,
            dx,
            n_work: n,
            rho_cp: vec![0.0; n],
            vol: vec![0.0; n],
            tool_x: Vec::new(),
            search: None,
            tool_search: None,
            kernel: CubicSpline::new(h),
            nl_cross: NeighbourList::new(),
            par,
        };
        s.audit.initial_thermal = s.thermal_energy(p);
        s.audit.thermal = s.audit.initial_thermal;
        s
    }

    /// Adds a rigid body that exchanges heat with the workpiece where their supports
    /// overlap. Its particles have volume Δx² and the spacing of the workpiece.
    pub fn with_tool(mut self, p: &Particles, mut tool: RigidBody, skin: f64) -> Self {
        let nt = tool.x0.len();
        let held: Vec<bool> = tool.held.iter().map(|&h| h && self.setup.dirichlet_clamped).collect();
        for k in 0..nt {
            if held[k] {
                tool.temp[k] = self.setup.ambient;
            }
        }
        self.heat.push_body(&vec![tool.conductivity; nt], &held, &vec![self.dx; nt], &tool.temp);
        self.rho_cp.extend(std::iter::repeat_n(tool.density * tool.specific_heat, nt));
        self.vol.extend(std::iter::repeat_n(self.dx * self.dx, nt));
        self.tool_x = tool.x0.clone();
        self.search = Some(NeighbourSearch::new(self.kernel.support_radius(), skin));
        self.tool_search = Some(NeighbourSearch::new(self.kernel.support_radius(), skin));
        self.tool = Some(tool);
        self.audit.initial_thermal = self.thermal_energy(p);
        self.audit.thermal = self.audit.initial_thermal;
        self
    }

    /// The explicit conduction step's limit over the workpiece (at ρ0) and the tool:
    /// `swarf_thermal::thermal_step_limit`, 0.1 ρ c_p h² / k at the smallest \[s\].
    pub fn step_limit(&self, rho0: f64) -> f64 {
        let (mut rho_cp, mut k) = (vec![rho0 * self.specific_heat], vec![self.conductivity]);
        if let Some(t) = &self.tool {
            rho_cp.push(t.density * t.specific_heat);
            k.push(t.conductivity);
        }
        swarf_thermal::thermal_step_limit(&rho_cp, &k, self.kernel.h())
    }

    /// Σ m c_p T of workpiece and tool [J m⁻¹].
    pub fn thermal_energy(&self, p: &Particles) -> f64 {
        let [work] = fixed_sum(p.len(), self.par, |i| [p.mass[i] * self.specific_heat * p.temp[i]]);
        let tool: f64 = self.tool.as_ref().map_or(0.0, |t| {
            let m = t.density * self.dx * self.dx;
            fixed_sum(t.temp.len(), self.par, |i| [m * t.specific_heat * t.temp[i]])[0]
        });
        work + tool
    }

    /// The surface flags of the last conduction evaluation, workpiece then tool.
    pub fn surface(&self) -> &[bool] {
        &self.heat.surface
    }

    /// The setup it was built with.
    pub fn setup(&self) -> &ThermalSetup {
        &self.setup
    }

    /// True where the last conduction evaluation used FMFS at particle `i` (workpiece then
    /// tool); false everywhere under the reference model.
    pub fn uses_fmfs(&self, i: usize) -> bool {
        self.heat.conduction().uses_fmfs(i)
    }

    /// λ of the last step.
    pub fn lambda(&self) -> &[f64] {
        self.heat.conduction().lambda()
    }

    /// Predicts the half-step temperatures.
    pub(crate) fn predict(&mut self, p: &Particles, half: f64) {
        let n = self.n_work;
        let tool = self.tool.as_ref().map_or(&[][..], |t| &t.temp[..]);
        self.heat.predict(|i| if i < n { p.temp[i] } else { tool[i - n] }, half, self.par);
    }

    /// dT/dt at the half step (time `t`) from the half-step positions `xh`, volumes `vol`,
    /// densities `rho` and the workpiece's neighbour list `nl` (with a tool, a refresh
    /// appends the tool's own rows to it); returns (surface power,
    /// held power) [W m⁻¹]. With `refresh` the conduction term, the surface flags and the
    /// surface losses are evaluated anew; otherwise those of the last refresh are reused
    /// and only the sources and the held power follow the current state.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn rates(
        &mut self,
        p: &Particles,
        xh: &[Vector2<f64>],
        vol: &[f64],
        rho: &[f64],
        nl: &mut NeighbourList<2>,
        t: f64,
        refresh: bool,
    ) -> (f64, f64) {
        let n = self.n_work;
        let cp = self.specific_heat;
        if refresh {
            // The workpiece's half-step volumes and ρ c_p beside the tool's, for the
            // conduction and the surface losses (between refreshes the passes below read
            // the solid's arrays directly, the same values).
            (&mut self.vol[..n], &mut self.rho_cp[..n])
                .into_par_iter()
                .enumerate()
                .with_min_len(self.par.min_len(4096))
                .for_each(|(i, (v, rc))| {
                    *v = vol[i];
                    *rc = rho[i] * cp;
                });
            self.refresh_conduction(p, xh, nl, t);
        }
        // The workpiece's sources and ρ c_p follow the current state; the tool has no
        // sources.
        let (tool_vol, tool_rho_cp) = (&self.vol, &self.rho_cp);
        let at = |i: usize| {
            if i < n { (p.q_plastic[i] + p.q_fric[i], rho[i] * cp, vol[i]) } else { (0.0, tool_rho_cp[i], tool_vol[i]) }
        };
        self.heat.assemble(at, self.par)
    }

    /// Conduction ∇·(k∇T) at the half-step temperatures, the surface flags, and the
    /// surface losses of the open particles.
    fn refresh_conduction(&mut self, p: &Particles, xh: &[Vector2<f64>], nl: &mut NeighbourList<2>, t: f64) {
        let n = self.n_work;
        if let (Some(tool), Some(search), Some(tool_search)) =
            (&self.tool, self.search.as_mut(), self.tool_search.as_mut())
        {
            for (k, x) in self.tool_x.iter_mut().enumerate() {
                *x = tool.position(k, t);
            }
            // The pairs within the tool, after the workpiece's rows of the solid's list
            // (the same positions, so the same pairs and bits as a search over both). The
            // list then holds the positions of both bodies.
            tool_search.prepare(&self.tool_x, self.par);
            tool_search.append_to(&self.tool_x, &self.kernel, self.par, nl);
            // Candidates only between the bodies: the search holds none within either.
            let between = |i: usize, j: usize| (i < n) != (j < n);
            let x = nl.positions();
            search.prepare_where(x, self.par, &between);
            search.fill_where(x, &self.kernel, self.par, &between, &mut self.nl_cross);
        } else if self.nl_cross.len() != n {
            self.nl_cross = NeighbourList::empty(xh);
        }
        let (nl_body, nl_cross) = (&*nl, &self.nl_cross);
        // Open: a surface particle that is neither held nor touching the other body.
        let touching = |i: usize| (i < n && p.f_ext[i] != Vector2::zeros()) || !nl_cross.neighbours(i).is_empty();
        self.heat.refresh(&self.vol, &self.rho_cp, nl_body, nl_cross, true, touching, self.par);
    }

    /// Writes the thermal state into a checkpoint.
    pub(crate) fn save_state(&self, p: &Particles, w: &mut crate::checkpoint::Writer) {
        // Every field named, as in `Solid::save_state`: the heat step's restart arrays, the
        // tool's temperatures and the audit (below) are state; the rest is configuration or
        // is formed anew at each refresh.
        let Thermal {
            setup: _,
            audit: _,
            tool,
            conductivity: _,
            specific_heat: _,
            heat: h,
            dx: _,
            n_work: _,
            rho_cp: _,
            vol: _,
            tool_x: _,
            search: _,
            tool_search: _,
            kernel: _,
            nl_cross: _,
            par: _,
        } = self;
        w.slice(&h.rate);
        w.slice(&h.cond_rate);
        w.slice(&h.loss_rate);
        w.f64(h.loss_power);
        w.slice(&h.surface);
        // Where the last evaluation used FMFS: what the frames and the summary report until
        // the next one.
        let used: Vec<bool> = (0..h.rate.len()).map(|i| h.conduction().uses_fmfs(i)).collect();
        w.slice(&used);
        w.slice(tool.as_ref().map_or(&[][..], |t| &t.temp[..]));
        // The flows so far, with Σ m c_p T of the current state.
        self.audit(p).save_fields(w);
    }

    /// Restores what [`save_state`](Self::save_state) wrote.
    pub(crate) fn restore_state(
        &mut self,
        r: &mut crate::checkpoint::Reader,
    ) -> Result<(), crate::checkpoint::CheckpointError> {
        let h = &mut self.heat;
        r.slice_into(&mut h.rate, "thermal rate")?;
        r.slice_into(&mut h.cond_rate, "conduction rate")?;
        r.slice_into(&mut h.loss_rate, "surface-loss rate")?;
        h.loss_power = r.f64()?;
        h.surface.resize(h.rate.len(), false);
        r.slice_into(&mut h.surface, "surface flags")?;
        let mut used = vec![false; h.rate.len()];
        r.slice_into(&mut used, "FMFS flags")?;
        h.conduction_mut().restore_fmfs_used(&used);
        let mut empty = Vec::new();
        let tool_temp = self.tool.as_mut().map_or(&mut empty, |t| &mut t.temp);
        r.slice_into(tool_temp, "tool temperature")?;
        self.audit.load_fields(r)?;
        Ok(())
    }

    /// The conduction interval in mechanical steps for step `dt` \[s\]: the setup's k,
    /// capped so that k Δt stays within the thermal step limit.
    pub fn conduction_interval(&self, rho0: f64, dt: f64) -> u64 {
        let cap = (self.step_limit(rho0) / dt).floor().max(1.0) as u64;
        u64::from(self.setup.conduction_every.max(1)).min(cap)
    }

    /// Adds the step's heat sources (the ones the rates saw: call it before the plastic
    /// update replaces them) and boundary flows to the audit.
    pub(crate) fn audit_sources(&mut self, p: &Particles, vol: &[f64], dt: f64, flows: (f64, f64)) {
        let [plastic, friction] = fixed_sum(p.len(), self.par, |i| [vol[i] * p.q_plastic[i], vol[i] * p.q_fric[i]]);
        self.audit.plastic_heat += plastic * dt;
        self.audit.frictional_heat += friction * dt;
        self.audit.surface_loss += flows.0 * dt;
        self.audit.dirichlet_removed += flows.1 * dt;
    }

    /// dT/dt of the workpiece's particles at the half step [K s⁻¹]: the corrector of the
    /// solid applies T += Δt dT/dt in its own loop.
    pub(crate) fn work_rates(&self) -> &[f64] {
        &self.heat.rate[..self.n_work]
    }

    /// The tool's corrector, after the workpiece's temperatures were corrected.
    pub(crate) fn finish_correct(&mut self, dt: f64) {
        if let Some(t) = self.tool.as_mut() {
            let rate = &self.heat.rate[self.n_work..];
            let grain = self.par.min_len(4096);
            t.temp.par_iter_mut().zip(rate).with_min_len(grain).for_each(|(tt, r)| *tt += dt * r);
        }
    }

    /// The energy audit now: the heat flows so far and Σ m c_p T of the current state.
    pub fn audit(&self, p: &Particles) -> ThermalAudit {
        ThermalAudit { thermal: self.thermal_energy(p), ..self.audit }
    }
}
