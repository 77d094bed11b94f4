//! Table lookups on the same random linear sRGB inputs, one thread: our grid of constructions
//! against the Jakob-Hanika sigmoid table, which the grid should match or beat on each of the
//! three lookups (`tetraspec bench lookup --json` prints the same figures); bakes of a 16^3 grid
//! of each direct method.

use std::hint::black_box;
use std::sync::Arc;

use criterion::{Criterion, criterion_group, criterion_main};
use tetraspec::color::RgbSpace;
use tetraspec::construct::Upsampler;
use tetraspec::maxent::{Maxent, Options};
use tetraspec::methods::RgbToSpectrum;
use tetraspec::random::SplitMix64;
use tetraspec::spectrum::SAMPLES;
use tetraspec::tables::grid::DEFAULT_RESOLUTION;
use tetraspec::tables::{Grid, SigmoidTable};

fn lookups(c: &mut Criterion) {
    let up = Upsampler::default_d65();
    let grid = Grid::bake(&up, RgbSpace::Srgb, DEFAULT_RESOLUTION, &|_, _| {}).unwrap();
    let sigmoid =
        SigmoidTable::bake(up.colorimeter(), RgbSpace::Srgb, SigmoidTable::DEFAULT_RESOLUTION, &|_, _| {})
            .unwrap();
    let mut rng = SplitMix64::new(3);
    let inputs: Vec<([f32; 3], [f32; 4])> = (0..65536)
        .map(|_| {
            let rgb = [0; 3].map(|_| rng.next_f64() as f32);
            let l = 380.0 + 100.0 * rng.next_f64() as f32;
            (rgb, [l, l + 100.0, l + 200.0, l + 300.0])
        })
        .collect();
    let tables: [(&str, &dyn RgbToSpectrum); 2] = [("grid", &grid), ("sigmoid", &sigmoid)];
    let mut group = c.benchmark_group("lookup");
    for (name, table) in tables {
        let mut i = 0;
        group.bench_function(format!("{name}_1wl"), |b| {
            b.iter(|| {
                i = (i + 1) & 65535;
                black_box(table.value(inputs[i].0, inputs[i].1[0]))
            })
        });
        group.bench_function(format!("{name}_4wl"), |b| {
            b.iter(|| {
                i = (i + 1) & 65535;
                let mut out = [0f32; 4];
                table.values(inputs[i].0, &inputs[i].1, &mut out);
                black_box(out)
            })
        });
        group.bench_function(format!("{name}_spectrum"), |b| {
            b.iter(|| {
                i = (i + 1) & 65535;
                let mut out = [0f32; SAMPLES];
                table.spectrum(inputs[i].0, &mut out);
                black_box(out)
            })
        });
    }
    group.finish();
    let mut bake = c.benchmark_group("bake");
    bake.sample_size(10);
    bake.bench_function("grid_16", |b| b.iter(|| Grid::bake(&up, RgbSpace::Srgb, 16, &|_, _| {}).unwrap()));
    // The maximum-entropy blend's target: a 16^3 grid of it in under a second.
    let maxent = Maxent::new(Arc::new(up), Options::default()).unwrap();
    bake.bench_function("grid_16_maxent", |b| {
        b.iter(|| Grid::bake(&maxent, RgbSpace::Srgb, 16, &|_, _| {}).unwrap())
    });
    bake.finish();
}

criterion_group!(benches, lookups);
criterion_main!(benches);
