//! The Rust side of `bench/bench.py`: the library's batch path on the same colours the Python
//! side answers, one timed run per invocation, so that the script can take turns with it.
//!
//! - `batch_baseline construct XYZ_FILE`: `XYZ_FILE` holds n XYZ colours (3 n little-endian
//!   f64); the default upsampler, readied for the batch as the command line readies it (not
//!   timed), answers them into a new `(n, 81)` block, rows spread over rayon's threads.
//! - `batch_baseline lookup RGB_FILE TABLE_FILE`: `RGB_FILE` holds m linear sRGB colours (3 m
//!   little-endian f32); the table file's one-wavelength lookup (550 nm) of each into a new
//!   block of m values, over the same threads.
//!
//! Prints JSON: the threads, the colours, and the nanoseconds per colour of the timed run.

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

/// Nanoseconds per colour of one run of `f` over `n` colours.
fn time(n: usize, f: impl FnOnce()) -> f64 {
    let start = Instant::now();
    f();
    start.elapsed().as_secs_f64() * 1e9 / n as f64
}

fn construct(xyz_file: &str) -> (usize, f64) {
    let xyz: Vec<Xyz> = read(xyz_file)
        .chunks_exact(24)
        .map(|c| {
            let v = |k: usize| f64::from_le_bytes(c[8 * k..8 * k + 8].try_into().expect("8 bytes"));
            Xyz::new(v(0), v(1), v(2))
        })
        .collect();
    let up: Arc<dyn Method> = Arc::new(Upsampler::default_d65());
    up.prepare(xyz.len());
    let ns = time(xyz.len(), || {
        let mut out = vec![0.0f64; xyz.len() * SAMPLES];
        out.par_chunks_mut(256 * SAMPLES).zip(xyz.par_chunks(256)).for_each(|(o, c)| {
            for (o, &c) in o.chunks_exact_mut(SAMPLES).zip(c) {
                o.copy_from_slice(up.answer_xyz(c).expect("finite colours").spectrum.values());
            }
        });
        std::hint::black_box(&out);
    });
    (xyz.len(), ns)
}

fn lookup(rgb_file: &str, table_file: &str) -> (usize, f64) {
    let rgb: Vec<[f32; 3]> = read(rgb_file)
        .chunks_exact(12)
        .map(|c| {
            std::array::from_fn(|k| f32::from_le_bytes(c[4 * k..4 * k + 4].try_into().expect("4 bytes")))
        })
        .collect();
    let table =
        tables::read(table_file.as_ref(), &Colorimeter::default(), &Expected::default()).expect("table");
    let lookup = table.into_method().lookup(RgbSpace::Srgb).expect("an sRGB table");
    let ns = time(rgb.len(), || {
        let mut values = vec![0f32; rgb.len()];
        values.par_chunks_mut(4096).zip(rgb.par_chunks(4096)).for_each(|(o, c)| {
            for (o, c) in o.iter_mut().zip(c) {
                *o = lookup.value(*c, 550.0);
            }
        });
        std::hint::black_box(&values);
    });
    (rgb.len(), ns)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let (n, ns) = match args.iter().map(String::as_str).collect::<Vec<_>>().as_slice() {
        [_, "construct", xyz] => construct(xyz),
        [_, "lookup", rgb, table] => lookup(rgb, table),
        _ => panic!("usage: batch_baseline construct XYZ_FILE | lookup RGB_FILE TABLE_FILE"),
    };
    println!("{{\"threads\": {}, \"colours\": {n}, \"ns_per_colour\": {ns}}}", rayon::current_num_threads());
}
