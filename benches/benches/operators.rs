//! Operators on 10⁵ particles in 2D (a perturbed 316 × 316 lattice, h = 1.5 Δx), reported as
//! pair interactions per second.
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use swarf_kernel::lattice::{lattice, perturb};
use swarf_kernel::{Par, Vector};
use swarf_ops::{brookshaw_laplacian, corrected_gradient, fmfs_laplacian};
use swarf_tests::cloud::Cloud;

fn bench(c: &mut Criterion) {
    let n = 316;
    let dx = 1.0e-5;
    let mut x = lattice([n, n], dx, Vector::<2>::zeros());
    perturb(&mut x, 0.1 * dx, 1);
    let Cloud { x, vol, nl, mut rl, mut fm, .. } = Cloud::new(x, dx);
    let phi: Vec<f64> = x.iter().map(|p| (p.x / dx).sin() + p.y / dx).collect();
    let mut grad = vec![Vector::<2>::zeros(); x.len()];
    let mut lap = vec![0.0; x.len()];

    let mut g = c.benchmark_group("operators_2d");
    g.throughput(Throughput::Elements(nl.num_pairs() as u64));
    g.bench_function("rl_matrices_100k", |b| b.iter(|| rl.compute(&vol, &nl, Par::Rayon)));
    g.bench_function("fmfs_correction_100k", |b| b.iter(|| fm.compute(&vol, &nl, &rl, Par::Rayon)));
    g.bench_function("fmfs_laplacian_100k", |b| {
        b.iter(|| {
            corrected_gradient(&phi, &vol, &nl, &rl, Par::Rayon, &mut grad);
            fmfs_laplacian(&phi, &grad, &vol, &nl, &fm, Par::Rayon, &mut lap);
        })
    });
    g.bench_function("brookshaw_laplacian_100k", |b| {
        b.iter(|| brookshaw_laplacian(&phi, &vol, &nl, Par::Rayon, &mut lap))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
