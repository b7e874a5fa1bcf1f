//! Neighbour search on 10⁵ particles in 2D (a 316 × 316 lattice, h = 1.5 Δx), reported as
//! pair interactions per second.
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use swarf_kernel::{CubicSpline, Kernel, NeighbourList, NeighbourSearch, Par, Vector};

fn lattice(n_side: usize, dx: f64) -> Vec<Vector<2>> {
    (0..n_side * n_side)
        .map(|k| {
            // A small deterministic jitter so that the lattice is not perfectly regular.
            let j = ((k * 2654435761) % 1000) as f64 / 1000.0 - 0.5;
            Vector::<2>::new((k % n_side) as f64 * dx + 0.1 * j * dx, (k / n_side) as f64 * dx - 0.1 * j * dx)
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let dx = 1.0e-5;
    let x = lattice(316, dx);
    let kernel = CubicSpline::<2>::new(1.5 * dx);
    let mut search = NeighbourSearch::new(kernel.support_radius(), 0.0);
    let mut nl = NeighbourList::new();
    search.update(&x, &kernel, Par::Rayon, &mut nl);
    let mut g = c.benchmark_group("neighbour_search_2d");
    g.throughput(Throughput::Elements(nl.num_pairs() as u64));
    g.bench_function("rebuild_100k", |b| b.iter(|| search.update(&x, &kernel, Par::Rayon, &mut nl)));
    let mut skinned = NeighbourSearch::new(kernel.support_radius(), 0.3 * dx);
    skinned.update(&x, &kernel, Par::Rayon, &mut nl);
    g.bench_function("reuse_with_skin_100k", |b| b.iter(|| skinned.update(&x, &kernel, Par::Rayon, &mut nl)));
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
