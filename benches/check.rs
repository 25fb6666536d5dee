//! `check` on 2,000 small static discs (issue #11: once about 20 minutes, every pair at 20,001
//! instants), and on 2,000 obstacles of every motion law, with the broad phase.

#[path = "../tests/support/crowds.rs"]
#[allow(dead_code)] // `random_crowd` is for the tests
mod crowds;

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::time::Duration;
use vcz::world::assumptions;

fn check(c: &mut Criterion) {
    let mut group = c.benchmark_group("check");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(10));
    let discs = crowds::disc_grid(2_000, 1.2);
    group.bench_function("static_discs/2000", |b| {
        b.iter(|| assumptions::check(black_box(&discs)))
    });
    group.finish();
}

criterion_group! {
    name = benches;
    // No criterion plots: the crate's plotters build has no system-font backend.
    config = Criterion::default().without_plots();
    targets = check
}
criterion_main!(benches);
