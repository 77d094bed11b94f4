//! Writes `scenes/textures/colour-checker.png`, the texture of `scenes/fig4a-texture.toml`:
//! the 24 patches of the X-Rite ColorChecker Classic (their published sRGB values, BabelColor
//! averages) in a 6 x 4 grid on a dark border, above a band of fully saturated hues.
//!
//! `cargo run --release -p tetraspec-render --example checker_texture [OUT.png]`

const PATCHES: [[u8; 3]; 24] = [
    [115, 82, 68],
    [194, 150, 130],
    [98, 122, 157],
    [87, 108, 67],
    [133, 128, 177],
    [103, 189, 170],
    [214, 126, 44],
    [80, 91, 166],
    [193, 90, 99],
    [94, 60, 108],
    [157, 188, 64],
    [224, 163, 46],
    [56, 61, 150],
    [70, 148, 73],
    [175, 54, 60],
    [231, 199, 31],
    [187, 86, 149],
    [8, 133, 161],
    [243, 243, 242],
    [200, 200, 200],
    [160, 160, 160],
    [122, 122, 121],
    [85, 85, 85],
    [52, 52, 52],
];

fn hue(h: f32) -> [u8; 3] {
    // A fully saturated, full-value hue h in [0, 1).
    let k = |n: f32| {
        let k = (n + h * 6.0) % 6.0;
        let v = 1.0 - (k.min(4.0 - k).clamp(0.0, 1.0));
        (v * 255.0).round() as u8
    };
    [k(5.0), k(3.0), k(1.0)]
}

fn main() {
    let out = std::env::args().nth(1).unwrap_or_else(|| "scenes/textures/colour-checker.png".into());
    let (cell, border) = (40u32, 6u32);
    let (w, grid_h) = (6 * cell + 2 * border, 4 * cell + 2 * border);
    let band = 32;
    let h = grid_h + band;
    let img = image::RgbImage::from_fn(w, h, |x, y| {
        if y >= grid_h {
            return image::Rgb(hue(x as f32 / w as f32));
        }
        let (gx, gy) = (x.wrapping_sub(border), y.wrapping_sub(border));
        let (cx, cy) = (gx / cell, gy / cell);
        let (ix, iy) = (gx % cell, gy % cell);
        let inside =
            gx < 6 * cell && gy < 4 * cell && (3..cell - 3).contains(&ix) && (3..cell - 3).contains(&iy);
        if inside { image::Rgb(PATCHES[(cy * 6 + cx) as usize]) } else { image::Rgb([20, 20, 20]) }
    });
    img.save(&out).unwrap_or_else(|e| panic!("{out}: {e}"));
    println!("wrote {out} ({w} x {h})");
}
