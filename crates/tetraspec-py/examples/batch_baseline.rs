//! The Rust side of `bench/bench.py`: the library's batch path on the same colours the Python
//! side answers, timed in the same run.
//!
//! `batch_baseline XYZ_FILE RGB_FILE TABLE_FILE`: `XYZ_FILE` holds n XYZ colours (3 n
//! little-endian f64), `RGB_FILE` m linear sRGB colours (3 m little-endian f32), `TABLE_FILE` a
//! table file. Prints JSON: nanoseconds per colour of the construction over `XYZ_FILE` (the
//! default upsampler, readied for the batch as the command line does, its spectra written
//! into one `(n, 81)` block, rows spread over rayon's threads), and of the table's one-
//! wavelength lookup over `RGB_FILE` (the same threads), best of three runs each.

use std::sync::Arc;
use std::time::Instant;

use rayon::prelude::*;
use tetraspec::cie::Colorimeter;
use tetraspec::color::{RgbSpace, Xyz};
use tetraspec::construct::Upsampler;
use tetraspec::methods::Method;
use tetraspec::spectrum::SAMPLES;
use tetraspec::tables::{self, Expected};

fn read(path: &str) -> Vec<u8> {
    std::fs::read(path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

fn best_of_three(mut f: impl FnMut()) -> f64 {
    (0..3)
        .map(|_| {
            let start = Instant::now();
            f();
            start.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let [_, xyz_file, rgb_file, table_file] = args.as_slice() else {
        panic!("usage: batch_baseline XYZ_FILE RGB_FILE TABLE_FILE");
    };
    let xyz: Vec<Xyz> = read(xyz_file)
        .chunks_exact(24)
        .map(|c| {
            let v = |k: usize| f64::from_le_bytes(c[8 * k..8 * k + 8].try_into().expect("8 bytes"));
            Xyz::new(v(0), v(1), v(2))
        })
        .collect();
    let rgb: Vec<[f32; 3]> = read(rgb_file)
        .chunks_exact(12)
        .map(|c| {
            std::array::from_fn(|k| f32::from_le_bytes(c[4 * k..4 * k + 4].try_into().expect("4 bytes")))
        })
        .collect();

    let up: Arc<dyn Method> = Arc::new(Upsampler::default_d65());
    let start = Instant::now();
    up.prepare(xyz.len());
    let prepare_s = start.elapsed().as_secs_f64();
    let mut out = vec![0.0f64; xyz.len() * SAMPLES];
    let construct_s = best_of_three(|| {
        out.par_chunks_mut(256 * SAMPLES).zip(xyz.par_chunks(256)).for_each(|(o, c)| {
            for (o, &c) in o.chunks_exact_mut(SAMPLES).zip(c) {
                o.copy_from_slice(up.answer_xyz(c).expect("finite colours").spectrum.values());
            }
        });
    });
    std::hint::black_box(&out);

    let table =
        tables::read(table_file.as_ref(), &Colorimeter::default(), &Expected::default()).expect("table");
    let lookup = table.into_method().lookup(RgbSpace::Srgb).expect("an sRGB table");
    let mut values = vec![0f32; rgb.len()];
    let lookup_s = best_of_three(|| {
        values.par_chunks_mut(4096).zip(rgb.par_chunks(4096)).for_each(|(o, c)| {
            for (o, c) in o.iter_mut().zip(c) {
                *o = lookup.value(*c, 550.0);
            }
        });
    });
    std::hint::black_box(&values);
    println!(
        "{{\"threads\": {}, \"colours\": {}, \"prepare_s\": {prepare_s}, \"construct_ns_per_colour\": {}, \"lookups\": {}, \"lookup_ns_per_colour\": {}}}",
        rayon::current_num_threads(),
        xyz.len(),
        construct_s * 1e9 / xyz.len() as f64,
        rgb.len(),
        lookup_s * 1e9 / rgb.len() as f64
    );
}
