//! Whole renders with known answers: furnaces, the grating equation, textures, determinism,
//! and the Cornell box against Mitsuba 3.

use std::path::Path;

use tetraspec::color::{Lab, delta_e2000};
use tetraspec_render::film::{Bands, Image};
use tetraspec_render::render::render;
use tetraspec_render::scene::{Scene, file};

fn scene(text: &str) -> Scene {
    file::parse(text, Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/inline.toml").as_path()).unwrap()
}

fn mean_y(img: &Image) -> f64 {
    img.xyz.iter().map(|p| f64::from(p[1])).sum::<f64>() / img.xyz.len() as f64
}

/// Standard error of the per-pixel Y values' mean.
fn stderr_y(img: &Image) -> f64 {
    let m = mean_y(img);
    let n = img.xyz.len() as f64;
    let var = img.xyz.iter().map(|p| (f64::from(p[1]) - m).powi(2)).sum::<f64>() / (n - 1.0);
    (var / n).sqrt()
}

#[test]
fn white_furnace_a_white_sphere_under_uniform_light_disappears() {
    // Albedo 1 under a uniform sky of radiance 1: every pixel, sphere or sky, has Y = 1.
    let s = scene(
        r#"
        [render]
        width = 32
        height = 32
        spp = 64
        [camera]
        position = [0, 0, 3]
        look_at = [0, 0, 0]
        fov = 30
        [materials.white]
        type = "diffuse"
        reflectance = 1.0
        [[shapes]]
        type = "sphere"
        center = [0, 0, 0]
        radius = 0.8
        material = "white"
        [background]
        illuminant = "E"
        "#,
    );
    let img = render(&s, None, &|_| {});
    let (m, e) = (mean_y(&img), stderr_y(&img));
    assert!((m - 1.0).abs() < 4.0 * e + 1e-4, "mean Y {m} +- {e}");
    // The sphere's pixels alone (centre block) too.
    let centre: f64 = (12..20)
        .flat_map(|y| (12..20).map(move |x| y * 32 + x))
        .map(|i| f64::from(img.xyz[i][1]))
        .sum::<f64>()
        / 64.0;
    assert!((centre - 1.0).abs() < 0.03, "sphere Y {centre}");
}

/// Inside a closed emitting sphere of reflectance rho, a path of at most N segments gathers
/// `Le (1 + rho + ... + rho^(N-1))`: nothing gained, nothing lost.
fn enclosure(rho: f64, max_depth: u32) -> (f64, f64) {
    let s = scene(&format!(
        r#"
        [render]
        width = 24
        height = 24
        spp = 96
        max_depth = {max_depth}
        [camera]
        position = [0.2, -0.1, 0.3]
        look_at = [0, 0, -1]
        fov = 90
        [materials.grey]
        type = "diffuse"
        reflectance = {rho}
        [[shapes]]
        type = "sphere"
        center = [0, 0, 0]
        radius = 1
        material = "grey"
        emission = {{ illuminant = "E", two_sided = true }}
        "#
    ));
    let img = render(&s, None, &|_| {});
    (mean_y(&img), stderr_y(&img))
}

#[test]
fn furnace_enclosures_conserve_energy() {
    for (rho, n) in [(1.0f64, 5u32), (0.5, 8), (0.8, 3)] {
        let expected: f64 = (0..n).map(|k| rho.powi(k as i32)).sum();
        let (m, e) = enclosure(rho, n);
        assert!(
            (m - expected).abs() < 4.0 * e + 2e-3 * expected,
            "rho {rho}, depth {n}: {m} +- {e}, expected {expected}"
        );
    }
}

#[test]
fn grating_sends_each_wavelength_where_the_grating_equation_says() {
    // The camera sees point P = (0.5, 0, 0) of a grating in the z = 0 plane (tracks around the
    // origin, so the grating vector at P is +x) at 20 degrees; a small lamp sits along the
    // direction of order 1 for 550 nm. Only wavelengths near 550 nm may reach the camera.
    let (d, lambda, theta) = (1600.0f64, 550.0f64, 20f64.to_radians());
    let sin_o = theta.sin() + lambda / d;
    let cos_o = (1.0 - sin_o * sin_o).sqrt();
    let p = [0.5, 0.0, 0.0];
    let cam = [p[0] - 2.0 * theta.sin(), 0.0, 2.0 * theta.cos()];
    let lamp = [p[0] + 20.0 * sin_o, 0.0, 20.0 * cos_o];
    let s = scene(&format!(
        r#"
        [render]
        width = 1
        height = 1
        spp = 4000
        max_depth = 3
        [camera]
        position = [{}, {}, {}]
        look_at = [{}, {}, {}]
        fov = 0.001
        [materials.cd]
        type = "grating"
        pitch_um = {}
        [[shapes]]
        type = "disk"
        center = [0, 0, 0]
        normal = [0, 0, 1]
        radius = 2
        material = "cd"
        [[shapes]]
        type = "disk"
        center = [{}, {}, {}]
        normal = [{}, 0, {}]
        radius = 0.05
        emission = {{ illuminant = "E", scale = 1000 }}
        "#,
        cam[0],
        cam[1],
        cam[2],
        p[0],
        p[1],
        p[2],
        d / 1000.0,
        lamp[0],
        lamp[1],
        lamp[2],
        -sin_o,
        -cos_o
    ));
    let img = render(&s, Some(Bands { count: 400 }), &|_| {});
    let (bands, data) = img.spectral.as_ref().unwrap();
    let total: f64 = data.iter().map(|&v| f64::from(v)).sum();
    assert!(total > 0.0, "no light reached the camera");
    let mean: f64 =
        data.iter().enumerate().map(|(i, &v)| f64::from(bands.centre(i)) * f64::from(v)).sum::<f64>() / total;
    assert!((mean - lambda).abs() < 1.0, "mean wavelength {mean}");
    // The lamp subtends +-0.0025 rad: d cos(theta_o) dtheta = +-3 nm around 550.
    for (i, &v) in data.iter().enumerate() {
        let c = f64::from(bands.centre(i));
        if (c - lambda).abs() > 5.0 {
            assert_eq!(v, 0.0, "light at {c} nm");
        }
    }
}

#[test]
fn a_textured_rectangle_under_uniform_light_renders_its_texture_back() {
    // A texture of four linear sRGB colours on a rectangle filling the view, lit by a uniform
    // D65 sky of luminance 1: each quarter's radiance is its reflectance times 1, so its linear
    // sRGB is the texel's.
    let dir = tempfile::tempdir().unwrap();
    let texels = [[0.6f32, 0.2, 0.1], [0.1, 0.5, 0.2], [0.15, 0.2, 0.7], [0.8, 0.8, 0.75]];
    // Each quarter is 2 x 2 texels of one colour, so bilinear filtering inside it is exact.
    let img = image::Rgb32FImage::from_fn(4, 4, |x, y| image::Rgb(texels[((y / 2) * 2 + x / 2) as usize]));
    let tex = dir.path().join("t.exr");
    image::DynamicImage::ImageRgb32F(img).save(&tex).unwrap();
    let text = format!(
        r#"
        [render]
        width = 40
        height = 40
        spp = 256
        max_depth = 2
        [camera]
        position = [0, 0, 1]
        look_at = [0, 0, 0]
        fov = 90
        [materials.t]
        type = "diffuse"
        texture = "{}"
        [[shapes]]
        type = "rectangle"
        material = "t"
        [background]
        illuminant = "D65"
        "#,
        tex.display()
    );
    let s = file::parse(&text, &dir.path().join("s.toml")).unwrap();
    let out = render(&s, None, &|_| {});
    let rgb = out.linear_srgb();
    let to_lab = |c: [f64; 3]| {
        let m = tetraspec::color::RgbSpace::Srgb.nominal_rgb_to_xyz();
        let xyz = m * glam::DVec3::from(c);
        Lab::from_xyz(
            tetraspec::color::Xyz::new(xyz.x, xyz.y, xyz.z),
            tetraspec::color::Xyz::new(0.95047, 1.0, 1.08883),
        )
    };
    for (q, (x0, y0)) in [(0, 0), (20, 0), (0, 20), (20, 20)].into_iter().enumerate() {
        let mut m = [0f64; 3];
        for y in y0 + 5..y0 + 15 {
            for x in x0 + 5..x0 + 15 {
                for a in 0..3 {
                    m[a] += f64::from(rgb[y * 40 + x][a]) / 100.0;
                }
            }
        }
        // Texture v runs up: the image's top row is the texture's top row.
        let want = texels[q].map(f64::from);
        let de = delta_e2000(to_lab(m), to_lab(want));
        assert!(de < 1.0, "quarter {q}: rendered {m:?}, texel {want:?}, dE2000 {de}");
    }
}

#[test]
fn renders_depend_only_on_the_seed() {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenes/cornell-box.toml"))
        .unwrap();
    let mut s = file::parse(&text, Path::new("cornell-box.toml")).unwrap();
    s.set_camera(s.camera().with_resolution(32, 32));
    s.settings_mut().spp = 4;
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let two = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
    let a = one.install(|| render(&s, None, &|_| {}));
    let b = two.install(|| render(&s, None, &|_| {}));
    assert_eq!(a, b, "same seed, other thread count");
    s.settings_mut().seed = 7;
    let c = render(&s, None, &|_| {});
    assert_ne!(a, c, "another seed");
}

#[test]
fn cornell_box_agrees_with_mitsuba() {
    // Mitsuba 3.9.1, scalar_spectral, 256 x 256 at 256 spp, mean linear sRGB of its own
    // `cornell_box()` (the scene of ../shared/reference/mitsuba3-cornell-box.json).
    const MITSUBA: [f64; 3] = [0.23455, 0.14054, 0.058209];
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenes/cornell-box.toml");
    let mut s = file::read(Path::new(path)).unwrap();
    // The mean does not depend on the pixel count: a quarter of the pixels, same samples each.
    s.set_camera(s.camera().with_resolution(128, 128));
    s.settings_mut().spp = 256;
    let img = render(&s, None, &|_| {});
    let ours = img.mean_linear_srgb();
    for c in 0..3 {
        let rel = ours[c] / MITSUBA[c] - 1.0;
        assert!(
            rel.abs() < 0.02,
            "channel {c}: {} vs Mitsuba {} ({:+.2}%)",
            ours[c],
            MITSUBA[c],
            100.0 * rel
        );
    }
}

#[test]
fn mirrors_and_metals_under_a_uniform_sky_show_their_reflectance() {
    // Seen in a perfect mirror, a uniform sky of radiance 1 is still 1; in aluminium, its
    // Fresnel reflectance (about 0.9, more at grazing angles); in a named Munsell chip (a
    // diffuse surface), the chip's luminous reflectance under E.
    let centre_y = |material: &str| {
        let s = scene(&format!(
            r#"
            [render]
            width = 16
            height = 16
            spp = 64
            [camera]
            position = [0, 0, 4]
            look_at = [0, 0, 0]
            fov = 8
            [materials.m]
            {material}
            [[shapes]]
            type = "sphere"
            center = [0, 0, 0]
            radius = 1
            material = "m"
            [background]
            illuminant = "E"
            "#
        ));
        mean_y(&render(&s, None, &|_| {}))
    };
    let mirror = centre_y("type = \"mirror\"");
    assert!((mirror - 1.0).abs() < 1e-3, "mirror {mirror}");
    let al = centre_y("type = \"conductor\"\nmetal = \"aluminium\"");
    assert!((0.88..0.94).contains(&al), "aluminium {al}");
    let ag = centre_y("type = \"conductor\"\nmetal = \"silver\"");
    assert!(ag > al && ag < 0.995, "silver {ag}");
    let chip = file::named_reflectance("5R 4/14").unwrap();
    let cmf = tetraspec::cie::Observer::Cie1931.cmfs();
    let expected: f64 = chip.values().iter().zip(cmf[1].values()).map(|(r, y)| r * y).sum::<f64>()
        / cmf[1].values().iter().sum::<f64>();
    let munsell = centre_y("type = \"diffuse\"\nnamed = \"5R 4/14\"");
    assert!((munsell - expected).abs() < 0.02 * expected, "Munsell 5R 4/14: {munsell}, expected {expected}");
}

#[test]
fn light_gathered_before_a_diffraction_keeps_its_colour() {
    // A white patch lit by a small lamp through the hole of a large CD hanging above it, face
    // down. Paths from the patch that reach the disc pick an order other than 0 with a
    // probability that depends strongly on the hero wavelength (pits of 200 nm: no diffraction
    // at 400 nm, the most at 800 nm), and with `max_depth = 3` nothing they find afterwards
    // can add light (the lamp faces down, above the disc). So the patch's colour and
    // brightness must be the same whether the disc diffracts or simply absorbs: light
    // gathered before a diffraction keeps the weights it had.
    let render_with = |disc: &str| {
        let s = scene(&format!(
            r#"
            [render]
            width = 16
            height = 16
            spp = 256
            max_depth = 3
            [camera]
            position = [0, 0.5, 0.001]
            look_at = [0, 0, 0]
            fov = 30
            [materials.white]
            type = "diffuse"
            reflectance = 1.0
            [materials.disc]
            {disc}
            [[shapes]]
            type = "rectangle"
            material = "white"
            rotate_x = -90
            scale = 0.3
            [[shapes]]
            type = "disk"
            center = [0, 1.2, 0]
            normal = [0, -1, 0]
            radius = 0.1
            emission = {{ illuminant = "E", scale = 100 }}
            [[shapes]]
            type = "disk"
            center = [0, 0.8, 0]
            normal = [0, -1, 0]
            radius = 1.5
            inner_radius = 0.15
            material = "disc"
            "#
        ));
        let img = render(&s, None, &|_| {});
        let n = img.xyz.len() as f64;
        let m = [0, 1, 2].map(|c| img.xyz.iter().map(|p| f64::from(p[c])).sum::<f64>() / n);
        (m[0] / (m[0] + m[1] + m[2]), m[1] / (m[0] + m[1] + m[2]), m[1])
    };
    let (xg, yg, lum_g) = render_with("type = \"grating\"\npit_depth_nm = 200");
    let (xb, yb, lum_b) = render_with("type = \"black\"");
    assert!((xg - xb).abs() < 0.002 && (yg - yb).abs() < 0.002, "chromaticity ({xg}, {yg}) vs ({xb}, {yb})");
    assert!((lum_g / lum_b - 1.0).abs() < 0.02, "luminance {lum_g} vs {lum_b}");
}

#[test]
fn tiles_and_sample_passes_reproduce_the_full_render() {
    use std::sync::atomic::AtomicBool;
    use tetraspec_render::film::PixelBounds;
    use tetraspec_render::render::{Part, render_part};

    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenes/cornell-box.toml");
    let mut s = file::read(Path::new(path)).unwrap();
    // Sides that are no multiple of the tile, so that tiles of the parts differ from the full's.
    s.set_camera(s.camera().with_resolution(37, 21));
    s.settings_mut().spp = 6;
    let bands = Some(Bands { count: 8 });
    let never = AtomicBool::new(false);
    let full = render(&s, bands, &|_| {});
    let band = |img: &Image, i: usize| img.spectral.as_ref().unwrap().1[i * 8..(i + 1) * 8].to_vec();

    let crops = [[0.0, 0.5, 0.0, 0.5], [0.5, 1.0, 0.0, 0.5], [0.0, 0.5, 0.5, 1.0], [0.5, 1.0, 0.5, 1.0]];
    let mut covered = vec![0; 37 * 21];
    for crop in crops {
        let pixels = PixelBounds::from_crop(37, 21, crop);
        let tile = render_part(&s, bands, &Part { pixels, samples: 0..6 }, &never, &|_| {});
        assert_eq!(
            (tile.width, tile.height, tile.bounds, tile.full),
            (pixels.width(), pixels.height(), pixels, (37, 21))
        );
        for y in pixels.y0..pixels.y1 {
            for x in pixels.x0..pixels.x1 {
                let (i, j) = (y * 37 + x, (y - pixels.y0) * pixels.width() + x - pixels.x0);
                assert_eq!(tile.xyz[j], full.xyz[i], "pixel ({x}, {y}) of tile {crop:?}");
                assert_eq!(band(&tile, j), band(&full, i));
                covered[i] += 1;
            }
        }
    }
    assert!(covered.iter().all(|&c| c == 1), "the crops tile the image");

    let whole = PixelBounds::full(37, 21);
    let a = render_part(&s, bands, &Part { pixels: whole, samples: 0..2 }, &never, &|_| {});
    let b = render_part(&s, bands, &Part { pixels: whole, samples: 2..6 }, &never, &|_| {});
    assert_eq!((a.samples.clone(), b.samples.clone()), (0..2, 2..6));
    let mut worst = 0f64;
    for i in 0..37 * 21 {
        for c in 0..3 {
            let merged = (2.0 * f64::from(a.xyz[i][c]) + 4.0 * f64::from(b.xyz[i][c])) / 6.0;
            let want = f64::from(full.xyz[i][c]);
            worst = worst.max((merged - want).abs() / want.abs().max(1e-3));
        }
    }
    assert!(worst < 1e-6, "passes merged differ from the full render by {worst:e} (relative)");
    assert_ne!(a.xyz, full.xyz, "a pass alone is not the full render");
}

#[test]
fn a_stopped_render_says_which_pixels_it_finished() {
    use std::sync::atomic::AtomicBool;
    use tetraspec_render::render::{Part, render_part};

    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenes/cornell-box.toml");
    let mut s = file::read(Path::new(path)).unwrap();
    s.set_camera(s.camera().with_resolution(40, 40));
    s.settings_mut().spp = 2;
    let full = render(&s, None, &|_| {});
    let stop = AtomicBool::new(false);
    // Stop once the first tile is done: the tiles started after that are left.
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let img = one.install(|| {
        render_part(&s, None, &Part::whole(&s), &stop, &|_| {
            stop.store(true, std::sync::atomic::Ordering::Relaxed)
        })
    });
    let finished = img.finished.as_ref().expect("a stopped render is partial");
    let n = finished.iter().filter(|&&f| f).count();
    assert_eq!(n, 16 * 16, "one tile finished");
    for (i, &f) in finished.iter().enumerate() {
        if f {
            assert_eq!(img.xyz[i], full.xyz[i]);
        } else {
            assert_eq!(img.xyz[i], [0.0; 3]);
        }
    }
    assert!(full.finished.is_none());
}

#[test]
fn the_brute_force_reference_renders_the_image_the_bvh_does() {
    for name in ["cornell-box", "fig4c-cd-sphere"] {
        let path = format!("{}/../../scenes/{name}.toml", env!("CARGO_MANIFEST_DIR"));
        let mut s = file::read(Path::new(&path)).unwrap();
        s.set_camera(s.camera().with_resolution(24, 18));
        s.settings_mut().spp = 2;
        let fast = render(&s, None, &|_| {});
        s.set_brute_force(true);
        let reference = render(&s, None, &|_| {});
        assert_eq!(fast, reference, "{name}");
    }
}
