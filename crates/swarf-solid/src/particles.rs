//! Particle state as structure-of-arrays.
//!
//! Every per-particle field is declared once, in `particle_fields!` (below); the struct, its
//! length check and the permutation that re-sorts particles are generated from that one
//! list, so a field cannot be forgotten when particles are reordered.

use nalgebra::Vector2;
use swarf_material::Deviator;

/// Bit flags of a particle.
pub mod flags {
    /// Position and velocity held at their initial values (a clamped layer).
    pub const CLAMPED: u8 = 1;
    /// A particle of the external body's wall (a layer of the tool's own particles): it
    /// moves with that body ([`ExternalForces::body_velocity`](crate::ExternalForces)),
    /// feels no external force, and takes part in every pair pass like any other
    /// particle, so that the kernels of the particles beside the wall reach across it.
    /// Its pair forces are forces on the external body
    /// ([`Solid::pair_force`](crate::Solid::pair_force)).
    pub const WALL: u8 = 2;
}

macro_rules! particle_fields {
    ($( $(#[$doc:meta])* $name:ident : $ty:ty = $default:expr ),* $(,)?) => {
        /// The state of every particle of a solid body, one `Vec` per field.
        #[derive(Clone, Debug, Default, PartialEq)]
        pub struct Particles {
            $( $(#[$doc])* pub $name: Vec<$ty>, )*
        }

        impl Particles {
            /// Appends one particle with every field at its default except those given.
            fn push_defaults(&mut self) {
                $( self.$name.push($default); )*
            }

            /// Panics unless every field has the same length (a caller mistake).
            pub fn check_lengths(&self) {
                let n = self.x.len();
                $( assert_eq!(self.$name.len(), n, concat!("field ", stringify!($name), " has the wrong length")); )*
            }

            /// Reorders every field: particle `k` after the call is particle `perm[k]` before.
            pub fn permute(&mut self, perm: &[usize]) {
                self.check_lengths();
                assert_eq!(perm.len(), self.len(), "permutation of the wrong length");
                $( self.$name = perm.iter().map(|&i| self.$name[i].clone()).collect(); )*
            }

            /// Heap bytes held by the particle arrays.
            pub fn heap_bytes(&self) -> usize {
                0 $( + self.$name.capacity() * std::mem::size_of::<$ty>() )*
            }

            /// Appends every field to a checkpoint, in declaration order.
            pub fn save(&self, w: &mut crate::checkpoint::Writer) {
                $( w.slice(&self.$name); )*
            }

            /// Reads every field back from a checkpoint into particles of the same count.
            pub fn restore(&mut self, r: &mut crate::checkpoint::Reader) -> Result<(), crate::checkpoint::CheckpointError> {
                $( r.slice_into(&mut self.$name, stringify!($name))?; )*
                Ok(())
            }

            /// Names of every field, in declaration order.
            pub const FIELDS: &'static [&'static str] = &[$( stringify!($name) ),*];
        }
    };
}

particle_fields! {
    /// Position x \[m\].
    x: Vector2<f64> = Vector2::zeros(),
    /// Velocity v [m s⁻¹].
    v: Vector2<f64> = Vector2::zeros(),
    /// Density ρ [kg m⁻³].
    rho: f64 = 0.0,
    /// Mass m [kg per metre of depth].
    mass: f64 = 0.0,
    /// Stress deviator S \[Pa\].
    s: Deviator = Deviator::default(),
    /// Equivalent plastic strain ε_p [–].
    eps_p: f64 = 0.0,
    /// Equivalent plastic strain rate ε̇_p of the last step [s⁻¹].
    eps_dot: f64 = 0.0,
    /// Temperature T \[K\].
    temp: f64 = 0.0,
    /// Plastic heat source of the last step, χ σ_y ε̇_p [W m⁻³].
    q_plastic: f64 = 0.0,
    /// Frictional heat source of the last step, η ρ |f_t| |v_t| / m [W m⁻³].
    q_fric: f64 = 0.0,
    /// External force on the particle (contact, friction, loads) [N per metre of depth].
    f_ext: Vector2<f64> = Vector2::zeros(),
    /// Tangential friction force of the previous step (stick predictor memory) [N m⁻¹].
    f_fric: Vector2<f64> = Vector2::zeros(),
    /// The tool feature touched at the last contact evaluation, with the slipping bit
    /// (`tool::CONTACT_FEATURE`, `tool::CONTACT_SLIPPING`); 0 out of contact.
    contact: u8 = 0,
    /// Steps of the particle's current contact episode (0 out of contact; during a
    /// contact evaluation, minus the length of an episode that has just ended).
    contact_steps: i32 = 0,
    /// Steps since the particle last touched the tool (its friction force is kept for a
    /// few, see `ToolContact::keep_history`).
    apart_steps: u16 = 0,
    /// Initial position \[m\]; clamped particles are held there.
    x0: Vector2<f64> = Vector2::zeros(),
    /// Bit flags, see [`flags`].
    flags: u8 = 0,
    /// Index of the particle at creation: stable through re-sorting.
    id: u32 = 0,
}

impl Particles {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.x.len()
    }
    /// True when there are none.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Appends a particle at rest at `x` with density `rho`, mass `mass` and temperature
    /// `temp`; returns its index.
    pub fn push(&mut self, x: Vector2<f64>, rho: f64, mass: f64, temp: f64) -> usize {
        let i = self.len();
        self.push_defaults();
        self.x[i] = x;
        self.x0[i] = x;
        self.rho[i] = rho;
        self.mass[i] = mass;
        self.temp[i] = temp;
        self.id[i] = i as u32;
        i
    }

    /// Appends the points of a square lattice of spacing `dx` \[m\] with `count` points along
    /// x and y from `origin` that satisfy `keep`, each with mass ρ Δx² (per metre of depth).
    /// Returns the index range added.
    pub fn add_lattice(
        &mut self,
        origin: Vector2<f64>,
        count: [usize; 2],
        dx: f64,
        rho: f64,
        temp: f64,
        keep: impl Fn(Vector2<f64>) -> bool,
    ) -> std::ops::Range<usize> {
        let start = self.len();
        for iy in 0..count[1] {
            for ix in 0..count[0] {
                let x = origin + Vector2::new(ix as f64 * dx, iy as f64 * dx);
                if keep(x) {
                    self.push(x, rho, rho * dx * dx, temp);
                }
            }
        }
        start..self.len()
    }

    /// True when particle `i` is clamped.
    #[inline]
    pub fn is_clamped(&self, i: usize) -> bool {
        self.flags[i] & flags::CLAMPED != 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn permute_moves_every_field() {
        let mut p = Particles::default();
        for k in 0..5 {
            let f = k as f64;
            let i = p.push(Vector2::new(f, -f), 1.0 + f, 2.0 + f, 3.0 + f);
            p.v[i] = Vector2::new(10.0 + f, 0.0);
            p.s[i] = Deviator { xx: f, yy: -f, zz: 0.0, xy: 0.5 * f };
            p.eps_p[i] = 0.1 * f;
            p.eps_dot[i] = 100.0 * f;
            p.q_plastic[i] = 7.0 * f;
            p.q_fric[i] = 8.0 * f;
            p.f_ext[i] = Vector2::new(0.0, f);
            p.f_fric[i] = Vector2::new(f, f);
            p.x0[i] = Vector2::new(-f, f);
            p.flags[i] = k as u8;
            p.contact[i] = 2 * k as u8;
            p.contact_steps[i] = -k;
            p.apart_steps[i] = 3 * k as u16;
        }
        let before = p.clone();
        let perm = [3, 0, 4, 1, 2];
        p.permute(&perm);
        p.check_lengths();
        // Each field must be a pure permutation of its old values; a field left in place
        // would fail, since every field holds distinct values per particle.
        for (k, &old) in perm.iter().enumerate() {
            assert_eq!(p.id[k], before.id[old]);
            assert_eq!(p.x[k], before.x[old]);
            assert_eq!(p.v[k], before.v[old]);
            assert_eq!(p.rho[k], before.rho[old]);
            assert_eq!(p.mass[k], before.mass[old]);
            assert_eq!(p.s[k], before.s[old]);
            assert_eq!(p.eps_p[k], before.eps_p[old]);
            assert_eq!(p.eps_dot[k], before.eps_dot[old]);
            assert_eq!(p.temp[k], before.temp[old]);
            assert_eq!(p.q_plastic[k], before.q_plastic[old]);
            assert_eq!(p.q_fric[k], before.q_fric[old]);
            assert_eq!(p.f_ext[k], before.f_ext[old]);
            assert_eq!(p.f_fric[k], before.f_fric[old]);
            assert_eq!(p.x0[k], before.x0[old]);
            assert_eq!(p.flags[k], before.flags[old]);
            assert_eq!(p.contact[k], before.contact[old]);
            assert_eq!(p.contact_steps[k], before.contact_steps[old]);
            assert_eq!(p.apart_steps[k], before.apart_steps[old]);
        }
        assert_eq!(Particles::FIELDS.len(), 18, "a new field needs a line in this test");
    }
}
