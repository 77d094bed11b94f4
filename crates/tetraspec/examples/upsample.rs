//! Upsample one colour and print how the spectrum was made.
//!
//! ```text
//! cargo run --release -p tetraspec --example upsample -- '#c0392b'
//! ```

use tetraspec::color::{RgbSpace, hex_to_linear_srgb};
use tetraspec::construct::Upsampler;
use tetraspec::spectrum::wavelengths;

fn main() {
    let hex = std::env::args().nth(1).unwrap_or_else(|| "#c0392b".to_string());
    let rgb = match hex_to_linear_srgb(&hex) {
        Ok(rgb) => rgb,
        Err(e) => {
            eprintln!("{hex}: {e}");
            std::process::exit(2);
        }
    };
    // The embedded Munsell + TM-30 base with its Bouguer spectra, D65, CIE 1931 2 degree.
    let up = Upsampler::default_d65();
    let c = up.upsample_rgb(RgbSpace::Srgb, rgb).expect("a finite colour");
    println!("{hex}: {} ({}), round-trip dE2000 {:.1e}", c.status.name(), c.step.name(), c.delta_e2000());
    for v in c.blend() {
        let corner = v.corner.map_or(String::from("-"), |c| format!("{c:?}"));
        println!(
            "  {corner} weight {:.3}  {} [{}]",
            v.weight,
            up.base().name(v.index),
            up.base().source(v.index).name
        );
    }
    for (l, r) in wavelengths().iter().zip(c.spectrum.values()).step_by(4) {
        println!("{l:>5} nm  {r:.4}");
    }
}
