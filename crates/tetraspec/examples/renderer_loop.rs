//! A renderer's inner loop: reflectances of RGB texels at a path's four wavelengths, from a
//! grid table, in constant time and without allocating. The loop below "renders" a texture
//! under D65 by Monte Carlo over wavelengths and prints each texel beside the colour it came
//! back as.
//!
//! ```text
//! cargo run --release -p tetraspec --example renderer_loop
//! ```

use tetraspec::cie::{Colorimeter, Observer};
use tetraspec::color::RgbSpace;
use tetraspec::methods::RgbToSpectrum;
use tetraspec::random::SplitMix64;
use tetraspec::spectrum::{LAMBDA_MAX, LAMBDA_MIN};

fn main() {
    // A 16^3 grid of constructions over linear sRGB, baked on first use (about 0.3 s). A
    // renderer would rather `tetraspec bake` it once and `Grid::read` the file.
    let grid = &*tetraspec::tables::grid::DEFAULT_SRGB;
    let colorimeter = Colorimeter::default();
    let cmfs = Observer::Cie1931.cmfs();
    let d65 = colorimeter.illuminant().spd();
    let texture = [[0.8f32, 0.3, 0.1], [0.1, 0.5, 0.2], [0.2, 0.3, 0.7], [0.5, 0.5, 0.5]];
    let mut rng = SplitMix64::new(7);
    let paths = 20_000;
    for texel in texture {
        let mut xyz = [0.0f64; 3];
        let mut white = 0.0f64;
        for _ in 0..paths {
            // Four hero wavelengths, evenly spaced from one random offset.
            let span = (LAMBDA_MAX - LAMBDA_MIN) as f32;
            let u = rng.next_f64() as f32;
            let hero: [f32; 4] =
                std::array::from_fn(|k| LAMBDA_MIN as f32 + (u + k as f32 / 4.0).fract() * span);
            let mut r = [0.0f32; 4];
            grid.values(texel, &hero, &mut r);
            for (l, r) in hero.iter().zip(r) {
                let l = f64::from(*l);
                let s = d65.value_at(l);
                for (c, cmf) in xyz.iter_mut().zip(cmfs) {
                    *c += f64::from(r) * s * cmf.value_at(l);
                }
                white += s * cmfs[1].value_at(l);
            }
        }
        let xyz = xyz.map(|c| c / white);
        let rgb = colorimeter.xyz_to_rgb(RgbSpace::Srgb) * glam::DVec3::from(xyz);
        println!("texel {texel:?} -> rendered linear sRGB [{:.3}, {:.3}, {:.3}]", rgb.x, rgb.y, rgb.z);
    }
}
