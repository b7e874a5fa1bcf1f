//! One full solver step (neighbours, both passes, integration, radial return, watchdog)
//! on 2·10⁴ and 10⁵ particles of Ti6Al4V, reported as particle-steps per second.
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use nalgebra::Vector2;
use swarf::{Particles, Solid, SolidParams};
use swarf_material::presets;

fn block(nx: usize, ny: usize, dx: f64) -> Solid {
    let mat = presets::ti6al4v();
    let mut p = Particles::default();
    p.add_lattice(Vector2::zeros(), [nx, ny], dx, mat.elastic.density, 300.0, |_| true);
    // A shear flow, so that stresses grow and the radial return works.
    for i in 0..p.len() {
        p.v[i] = Vector2::new(2.0 * (p.x[i].y / (ny as f64 * dx) - 0.5), 0.0);
    }
    let mut solid = Solid::new(p, mat, SolidParams::standard(dx));
    for _ in 0..20 {
        solid.step().expect("a stable warm-up");
    }
    solid
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("solver_step");
    g.sample_size(10);
    for (name, nx, ny) in [("20k", 200, 100), ("100k", 400, 250)] {
        let mut solid = block(nx, ny, 7.5e-6);
        g.throughput(Throughput::Elements(solid.p.len() as u64));
        g.bench_function(name, |b| b.iter(|| solid.step().expect("a stable step")));
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
