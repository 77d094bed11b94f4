//! Build the construction from your own measured reflectances.
//!
//! ```text
//! cargo run --release -p tetraspec --example custom_base -- my_paints.csv
//! ```
//!
//! The CSV holds a `wavelength` column and one column per spectrum, on any wavelength grid
//! (resampled to 380-780 nm by 5 nm). Without an argument a tiny built-in set is used.

use tetraspec::base::{BaseSet, Bouguer, SurfaceSpectra};
use tetraspec::cie::Colorimeter;
use tetraspec::color::RgbSpace;
use tetraspec::construct::{Options, Upsampler};
use tetraspec::spectrum::parse_spectra_csv;

const SAMPLE: &str = "wavelength,paint a,paint b,paint c,paint d,paint e\n\
                      400,0.05,0.60,0.10,0.30,0.90\n\
                      550,0.10,0.20,0.70,0.35,0.90\n\
                      700,0.80,0.10,0.15,0.40,0.90\n";

fn main() {
    let mut base = match std::env::args().nth(1) {
        Some(path) => BaseSet::from_csv(path.as_ref()).unwrap_or_else(|e| {
            eprintln!("{e}");
            std::process::exit(2);
        }),
        None => {
            let mut base = BaseSet::new();
            base.add_measured("my paints", &parse_spectra_csv(SAMPLE, "sample").expect("valid CSV"));
            base
        }
    };
    // The default Bouguer generation makes more saturated spectra from yours; the synthetic
    // surface spectra fill octants your set leaves empty (used only where nothing else is).
    base = base.with_bouguer(&Bouguer::default());
    let colorimeter = Colorimeter::default();
    base.add_synthetic("surface", SurfaceSpectra::default().spectra(colorimeter.observer()));
    let up = Upsampler::new(base, colorimeter, Options::default()).unwrap_or_else(|e| {
        eprintln!("{e}");
        std::process::exit(2);
    });
    for rgb in [[0.3, 0.3, 0.3], [0.5, 0.2, 0.1], [0.1, 0.3, 0.6]] {
        let c = up.upsample_rgb(RgbSpace::Srgb, rgb).expect("a finite colour");
        let sources: Vec<String> = c
            .blend()
            .iter()
            .map(|v| {
                format!("{:.2} {} [{}]", v.weight, up.base().name(v.index), up.base().source(v.index).name)
            })
            .collect();
        println!("{rgb:?}: {} ({}) from {}", c.status.name(), c.step.name(), sources.join(", "));
    }
}
