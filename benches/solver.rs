//! Solver benchmarks (criterion): filled in by the performance work of issue 6.
use criterion::{criterion_group, criterion_main, Criterion};

fn placeholder(c: &mut Criterion) {
    c.bench_function("spatula_build", |b| {
        b.iter(|| cgcm::geometry::spatula::SpatulaGeometry::default().build().unwrap())
    });
}

criterion_group!(benches, placeholder);
criterion_main!(benches);
