//! A short, coarse orthogonal cut of Ti6Al4V: the solver, the tool contact and the
//! coupled heat equation together. `cargo run --release -p swarf --example short_cut`.
use nalgebra::Vector2;
use swarf::particles::flags;
use swarf::tool::{ToolContact, ToolGeometry};
use swarf::{Particles, RigidBody, Solid, SolidParams, ThermalSetup};
use swarf_material::presets;
use swarf_thermal::ThermalModel;

fn main() {
    let n_over_height = 11;
    let (lx, ly, tu) = (1.0e-3, 0.3e-3, 0.1e-3);
    let dx = ly / (n_over_height - 1) as f64;
    let mat = presets::ti6al4v();
    let wc = presets::tungsten_carbide();
    let mut p = Particles::default();
    let nx = (lx / dx).round() as usize + 1;
    p.add_lattice(Vector2::zeros(), [nx, n_over_height], dx, mat.elastic.density, 300.0, |_| true);
    for i in 0..p.len() {
        if p.x[i].y < 0.5 * dx || p.x[i].x > lx - 0.5 * dx {
            p.flags[i] |= flags::CLAMPED;
        }
    }
    let vc = 318.5 / 60.0;
    let edge_radius = 2.8e-6;
    let geometry = ToolGeometry {
        rake: 0.0,
        clearance: 7f64.to_radians(),
        edge_radius,
        size: 0.4e-3,
        edge: Vector2::new(-0.5 * dx - edge_radius, ly - tu),
    };
    let mut contact = ToolContact {
        geometry,
        velocity: Vector2::new(vc, 0.0),
        kappa: 0.1,
        friction: 0.35,
        heat_fraction: 1.0,
        force: Vector2::zeros(),
        max_penetration: 0.0,
        in_contact: 0,
    };
    let tool_x = geometry.sample(dx, Vector2::zeros());
    let top = tool_x.iter().map(|x| x.y).fold(f64::NEG_INFINITY, f64::max);
    let back = tool_x.iter().map(|x| x.x).fold(f64::INFINITY, f64::min);
    let tool = RigidBody {
        held: tool_x.iter().map(|x| x.y > top - 0.5 * dx || x.x < back + 0.5 * dx).collect(),
        temp: vec![300.0; tool_x.len()],
        x0: tool_x,
        velocity: Vector2::new(vc, 0.0),
        density: wc.density,
        conductivity: wc.conductivity,
        specific_heat: wc.specific_heat,
    };
    let mut params = SolidParams::standard(dx);
    params.speed_ref = vc;
    params.domain_min = Vector2::new(-1e-3, -1e-3);
    params.domain_max = Vector2::new(lx + 1e-3, ly + 1e-3);
    let model =
        if std::env::args().any(|a| a == "--reference") { ThermalModel::Reference } else { ThermalModel::Enhanced };
    let mut solid = Solid::new(p, mat, params).with_thermal_and_tool(ThermalSetup::standard(model, 300.0), Some(tool));
    let cut = 0.3e-3;
    let t_end = cut / vc;
    let start = std::time::Instant::now();
    let mut next = 0.0;
    let (mut fc_sum, mut ft_sum, mut n_avg) = (0.0, 0.0, 0usize);
    while solid.time < t_end {
        if let Err(e) = solid.step_with(&mut contact) {
            eprintln!("{e}");
            break;
        }
        let (fc, ft) = (-contact.force.x * 1e-3, contact.force.y * 1e-3);
        if solid.time > 0.1 * t_end {
            fc_sum += fc;
            ft_sum += ft;
            n_avg += 1;
        }
        if solid.time >= next {
            let tmax = solid.p.temp.iter().cloned().fold(0.0, f64::max);
            println!(
                "t {:.3e} s  cut {:.3} mm  Fc {:7.1} N/mm  Ft {:7.1} N/mm  contact {:3}  pen/dx {:.3}  Tmax {:6.1} K  audit {:.2e}",
                solid.time,
                solid.time * vc * 1e3,
                fc,
                ft,
                contact.in_contact,
                contact.max_penetration / dx,
                tmax,
                solid.thermal.as_ref().unwrap().audit.imbalance_rel()
            );
            next += t_end / 20.0;
        }
    }
    let secs = start.elapsed().as_secs_f64();
    println!(
        "mean Fc {:.1} N/mm, Ft {:.1} N/mm over the last 90 %; {} steps, {:.1} s, {:.3e} particle-steps/s",
        fc_sum / n_avg.max(1) as f64,
        ft_sum / n_avg.max(1) as f64,
        solid.step,
        secs,
        solid.step as f64 * solid.p.len() as f64 / secs
    );
}
