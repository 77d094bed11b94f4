//! Direct construction per query with the default base set (Bouguer included), beside a
//! brute-force octant scan of the same set, in the same run: the index should make a query at
//! most 2 us on one core, at least 20x faster than the scan.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use tetraspec::construct::{Search, Upsampler, random_in_hull_colours};

fn construct(c: &mut Criterion) {
    let up = Upsampler::default_d65();
    up.prepare();
    let colours = random_in_hull_colours(&up, 4096, 7);
    let mut group = c.benchmark_group("construct");
    let mut i = 0;
    group.bench_function("indexed", |b| {
        b.iter(|| {
            i = (i + 1) % colours.len();
            black_box(up.upsample_xyz(colours[i]).ok())
        })
    });
    group.bench_function("brute_force_scan", |b| {
        b.iter(|| {
            i = (i + 1) % colours.len();
            black_box(up.upsample_xyz_with(colours[i], Search::Scan).ok())
        })
    });
    group.bench_function("octant_search_only", |b| {
        b.iter(|| {
            i = (i + 1) % colours.len();
            black_box(up.octant_neighbours(colours[i], Search::Index))
        })
    });
    group.finish();
}

criterion_group!(benches, construct);
criterion_main!(benches);
