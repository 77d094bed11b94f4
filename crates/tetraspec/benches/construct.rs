//! Direct construction per query with the default base set (Bouguer included), beside a
//! brute-force octant scan of the same set, in the same run: the index should make a query at
//! most 2 us on one core, at least 20x faster than the scan. The maximum-entropy blend on the
//! same colours, and both methods on uniform random colours of the linear sRGB cube (fallback
//! steps included), with its target of 10 us per query. `tetraspec bench construct --json`
//! prints the same figures.

use std::hint::black_box;

use std::sync::Arc;

use criterion::{Criterion, criterion_group, criterion_main};
use tetraspec::color::{RgbSpace, Xyz};
use tetraspec::construct::{Search, Upsampler, random_in_hull_colours};
use tetraspec::maxent::{Maxent, Options};
use tetraspec::methods::Method;
use tetraspec::random::SplitMix64;

fn construct(c: &mut Criterion) {
    let up = Arc::new(Upsampler::default_d65());
    up.prepare();
    let maxent = Maxent::new(Arc::clone(&up), Options::default()).unwrap();
    let colours = random_in_hull_colours(&up, 4096, 7);
    let mut rng = SplitMix64::new(11);
    let uniform: Vec<Xyz> = (0..4096)
        .map(|_| up.colorimeter().rgb_to_xyz_color(RgbSpace::Srgb, [0; 3].map(|_| rng.next_f64())))
        .collect();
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
    group.bench_function("maxent", |b| {
        b.iter(|| {
            i = (i + 1) % colours.len();
            black_box(maxent.answer_xyz(colours[i]).ok())
        })
    });
    group.bench_function("indexed_uniform", |b| {
        b.iter(|| {
            i = (i + 1) % uniform.len();
            black_box(up.upsample_xyz(uniform[i]).ok())
        })
    });
    group.bench_function("maxent_uniform", |b| {
        b.iter(|| {
            i = (i + 1) % uniform.len();
            black_box(maxent.answer_xyz(uniform[i]).ok())
        })
    });
    group.finish();
}

criterion_group!(benches, construct);
criterion_main!(benches);
