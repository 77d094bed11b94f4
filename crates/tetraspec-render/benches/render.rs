//! Samples per second on the Cornell box (Mitsuba 3's `cornell_box()`, scenes/cornell-box.toml),
//! one thread, against a baseline measured in the same run: the same render testing every
//! primitive for every ray instead of using the BVH. `tetraspec bench render` prints the same
//! figures at 1, 2 and all threads (and Mitsuba 3's figures for this machine).

use std::path::Path;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use tetraspec_render::render::render;
use tetraspec_render::scene::file;

fn cornell(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/cornell-box.toml");
    let mut scene = file::read(&path).unwrap();
    scene.set_camera(scene.camera().with_resolution(64, 64));
    scene.settings_mut().spp = 8;
    let samples = 64 * 64 * 8;
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let mut group = c.benchmark_group("cornell_box_64x64_8spp");
    group.throughput(Throughput::Elements(samples));
    group.sample_size(10);
    group.bench_function("bvh", |b| b.iter(|| one.install(|| render(&scene, None, &|_| {}))));
    let mut brute = scene.clone();
    brute.set_brute_force(true);
    group
        .bench_function("brute_force_baseline", |b| b.iter(|| one.install(|| render(&brute, None, &|_| {}))));
    group.finish();
}

criterion_group!(benches, cornell);
criterion_main!(benches);
