//! Bidirectional path tracing against known answers and against the path tracer: furnaces,
//! closed enclosures, the grating equation through a light path, the same image as `path`
//! on the Cornell box and on Figure 4(c), and splats that do not depend on the threads.

use std::path::Path;

use tetraspec_render::film::{Bands, Image};
use tetraspec_render::integrator::Integrator;
use tetraspec_render::render::{Part, render, render_part};
use tetraspec_render::scene::{Scene, file};

fn scene(text: &str) -> Scene {
    file::parse(text, Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/inline.toml").as_path()).unwrap()
}

fn shipped(name: &str, width: u32, height: u32, spp: u32, integrator: Integrator) -> Scene {
    let path = format!("{}/../../scenes/{name}", env!("CARGO_MANIFEST_DIR"));
    let mut s = file::read(Path::new(&path)).unwrap();
    s.set_camera(s.camera().with_resolution(width, height));
    s.settings_mut().spp = spp;
    s.settings_mut().integrator = integrator;
    s
}

/// Mean Y over the pixels `x0..x1` x `y0..y1` and the standard error of that mean from the
/// pixels' spread (an overestimate where the image varies inside the region).
fn region_y(img: &Image, x0: usize, x1: usize, y0: usize, y1: usize) -> (f64, f64) {
    let v: Vec<f64> = (y0..y1)
        .flat_map(|y| (x0..x1).map(move |x| (x, y)))
        .map(|(x, y)| f64::from(img.xyz[y * img.width + x][1]))
        .collect();
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|a| (a - m).powi(2)).sum::<f64>() / (n - 1.0);
    (m, (var / n).sqrt())
}

fn whole_y(img: &Image) -> (f64, f64) {
    region_y(img, 0, img.width, 0, img.height)
}

#[test]
fn white_furnace_disappears_for_both_integrators() {
    // Albedo 1 under a uniform sky of radiance 1: every pixel has Y = 1. With `bdpt` the sky is
    // also a light that light subpaths start from, so light tracing and every connection to
    // the sky must agree with it.
    for integrator in Integrator::ALL {
        let s = scene(&format!(
            r#"
            [render]
            width = 24
            height = 24
            spp = 48
            integrator = "{integrator}"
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
            "#
        ));
        let img = render(&s, None, &|_| {});
        let (m, e) = whole_y(&img);
        assert!((m - 1.0).abs() < 4.0 * e + 1e-3, "{integrator}: mean Y {m} +- {e}");
        let (c, ce) = region_y(&img, 9, 15, 9, 15);
        assert!((c - 1.0).abs() < 4.0 * ce + 0.01, "{integrator}: sphere Y {c} +- {ce}");
    }
}

#[test]
fn closed_enclosures_conserve_energy_for_both_integrators() {
    // Inside a closed emitting sphere of reflectance rho, paths of at most N segments gather
    // Le (1 + rho + ... + rho^(N-1)), whichever end they are traced from.
    for integrator in Integrator::ALL {
        for (rho, n) in [(1.0f64, 4u32), (0.5, 6), (0.8, 2)] {
            let s = scene(&format!(
                r#"
                [render]
                width = 16
                height = 16
                spp = 64
                max_depth = {n}
                integrator = "{integrator}"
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
            let expected: f64 = (0..n).map(|k| rho.powi(k as i32)).sum();
            let (m, e) = whole_y(&render(&s, None, &|_| {}));
            assert!(
                (m - expected).abs() < 4.0 * e + 2e-3 * expected,
                "{integrator}, rho {rho}, depth {n}: {m} +- {e}, expected {expected}"
            );
        }
    }
}

#[test]
fn a_light_path_through_the_grating_obeys_the_grating_equation() {
    // A small lamp 1 away from point P = (0.5, 0, 0) of a grating (tracks around the origin, so
    // the grating vector at P is +x), at 20 degrees incidence, shines through a 3 cm hole in a
    // black mask onto it; a white screen 10 away along the direction of order 1 for 550 nm
    // catches the diffracted light, and the camera sees the whole screen. The lamp faces P
    // and the screen lies behind its plane, so the screen is lit only by the grating, and a
    // camera path finds the lamp only through the hole: the light reaches the camera by light
    // tracing (lamp -> grating -> screen -> camera). Only the wavelengths that the grating
    // equation sends from the lamp's and the hole's points onto the screen may arrive; a light
    // path that diffracted the wrong way would miss the screen.
    let (d, lambda, theta) = (1600.0f64, 550.0f64, 20f64.to_radians());
    let (sin_i, cos_i) = theta.sin_cos();
    let sin_o = sin_i + lambda / d;
    let cos_o = (1.0 - sin_o * sin_o).sqrt();
    let p = [0.5f64, 0.0, 0.0];
    let lamp = [p[0] - sin_i, 0.0, cos_i];
    let screen = [p[0] + 10.0 * sin_o, 0.0, 10.0 * cos_o];
    let cam = [p[0] + 5.0 * sin_o, 0.0, 5.0 * cos_o];
    let (hole, lamp_r, screen_r) = (0.015f64, 0.01f64, 0.3f64);
    // The mask: four black rectangles in z = 0.001 around the hole, x in [xa, xb], y in [ya, yb].
    let rect = |xa: f64, xb: f64, ya: f64, yb: f64| {
        let (cx, cy, hx, hy) = (0.5 * (xa + xb), 0.5 * (ya + yb), 0.5 * (xb - xa), 0.5 * (yb - ya));
        format!(
            "[[shapes]]\ntype = \"rectangle\"\nmaterial = \"mask\"\nscale = [{hx}, {hy}, 1]\ntranslate = [{cx}, {cy}, 0.001]\n"
        )
    };
    let mask = [
        rect(-2.5, p[0] - hole, -2.5, 2.5),
        rect(p[0] + hole, 2.5, -2.5, 2.5),
        rect(p[0] - hole, p[0] + hole, hole, 2.5),
        rect(p[0] - hole, p[0] + hole, -2.5, -hole),
    ]
    .concat();
    let s = scene(&format!(
        r#"
        [render]
        width = 8
        height = 8
        spp = 20000
        max_depth = 3
        integrator = "bdpt"
        [camera]
        position = [{}, 0, {}]
        look_at = [{}, 0, {}]
        fov = 8
        [materials.cd]
        type = "grating"
        pitch_um = {}
        [materials.mask]
        type = "black"
        [materials.white]
        type = "diffuse"
        reflectance = 1.0
        [[shapes]]
        type = "disk"
        center = [0, 0, 0]
        normal = [0, 0, 1]
        radius = 2
        material = "cd"
        [[shapes]]
        type = "disk"
        center = [{}, 0, {}]
        normal = [{}, 0, {}]
        radius = {screen_r}
        material = "white"
        [[shapes]]
        type = "disk"
        center = [{}, 0, {}]
        normal = [{}, 0, {}]
        radius = {lamp_r}
        emission = {{ illuminant = "E", scale = 100000 }}
        {mask}
        "#,
        cam[0],
        cam[2],
        screen[0],
        screen[2],
        d / 1000.0,
        screen[0],
        screen[2],
        -sin_o,
        -cos_o,
        lamp[0],
        lamp[2],
        sin_i,
        -cos_i,
    ));
    let img = render(&s, Some(Bands { count: 400 }), &|_| {});
    let (bands, data) = img.spectral.as_ref().unwrap();
    let mut per_nm = vec![0f64; bands.count];
    for (i, &v) in data.iter().enumerate() {
        per_nm[i % bands.count] += f64::from(v);
    }
    let total: f64 = per_nm.iter().sum();
    assert!(total > 0.0, "no light reached the camera");
    // Order 1 from lamp point l through hole point g onto screen point q (offsets in the plane
    // of incidence): lambda = d (sin_out - sin_in), the tangential parts along +x.
    let mut range = (f64::INFINITY, f64::NEG_INFINITY);
    for g in [-hole, hole] {
        for l in [-lamp_r, lamp_r] {
            for q in [-screen_r, screen_r] {
                let gx = p[0] + g;
                let (lx, lz) = (lamp[0] + l * cos_i, lamp[2] + l * sin_i);
                let (qx, qz) = (screen[0] + q * cos_o, screen[2] - q * sin_o);
                let out = (qx - gx) / ((qx - gx).powi(2) + qz.powi(2)).sqrt();
                let inc = (gx - lx) / ((gx - lx).powi(2) + lz.powi(2)).sqrt();
                let lam = d * (out - inc);
                range = (range.0.min(lam), range.1.max(lam));
            }
        }
    }
    for (i, &v) in per_nm.iter().enumerate() {
        let c = f64::from(bands.centre(i));
        if c < range.0 - 3.0 || c > range.1 + 3.0 {
            assert_eq!(v, 0.0, "light at {c} nm, outside {range:?}");
        }
    }
    let mean: f64 =
        per_nm.iter().enumerate().map(|(i, v)| f64::from(bands.centre(i)) * v).sum::<f64>() / total;
    let half = 0.5 * (range.1 - range.0);
    assert!((mean - lambda).abs() < 0.25 * half, "mean wavelength {mean} nm, range {range:?}");
}

/// The mean Y over the pixels of a region given as fractions `[x0, x1, y0, y1]` of the image.
fn region_mean(img: &Image, r: [f64; 4]) -> f64 {
    let px = |f: f64, n: usize| (f * n as f64) as usize;
    region_y(img, px(r[0], img.width), px(r[1], img.width), px(r[2], img.height), px(r[3], img.height)).0
}

/// Independent renders (seeds 0, 1, ...) of each scene that a comparison averages.
const SEEDS: u64 = 8;

/// The mean over [`SEEDS`] renders of each region's mean Y, and its standard error from the
/// spread between the seeds.
fn seeded_means(mut s: Scene, regions: &[[f64; 4]]) -> Vec<(f64, f64)> {
    let per_seed: Vec<Vec<f64>> = (0..SEEDS)
        .map(|seed| {
            s.settings_mut().seed = seed;
            let img = render(&s, None, &|_| {});
            regions.iter().map(|&r| region_mean(&img, r)).collect()
        })
        .collect();
    (0..regions.len())
        .map(|i| {
            let v: Vec<f64> = per_seed.iter().map(|m| m[i]).collect();
            let n = v.len() as f64;
            let m = v.iter().sum::<f64>() / n;
            let var = v.iter().map(|a| (a - m).powi(2)).sum::<f64>() / (n - 1.0);
            (m, (var / n).sqrt())
        })
        .collect()
}

/// Asserts that `path` and `bdpt` renders of the same scene agree over the whole image and in
/// fixed regions (fractions of the image) within 4.5 combined standard errors, measured from
/// the spread of independent seeds (a Student t with 7 degrees of freedom passes 4.5 with
/// probability 0.997 per region).
fn assert_same_image(name: &str, path: Scene, bdpt: Scene, regions: &[[f64; 4]]) {
    let all: Vec<[f64; 4]> = std::iter::once([0.0, 1.0, 0.0, 1.0]).chain(regions.iter().copied()).collect();
    let a = seeded_means(path, &all);
    let b = seeded_means(bdpt, &all);
    for ((r, (ma, ea)), (mb, eb)) in all.iter().zip(a).zip(b) {
        let e = (ea * ea + eb * eb).sqrt();
        assert!(e > 0.0, "{name}, region {r:?}: no noise measured");
        assert!((ma - mb).abs() < 4.5 * e, "{name}, region {r:?}: path {ma} +- {ea}, bdpt {mb} +- {eb}");
    }
}

#[test]
fn both_integrators_render_the_cornell_box_alike() {
    let path = shipped("cornell-box.toml", 48, 48, 32, Integrator::Path);
    let bdpt = shipped("cornell-box.toml", 48, 48, 16, Integrator::Bdpt);
    // The ceiling light, the left (red) wall, the right (green) wall, the floor, the back.
    let regions = [
        [0.4, 0.6, 0.0, 0.08],
        [0.02, 0.15, 0.3, 0.7],
        [0.85, 0.98, 0.3, 0.7],
        [0.3, 0.7, 0.85, 0.98],
        [0.35, 0.65, 0.35, 0.6],
    ];
    assert_same_image("Cornell box", path, bdpt, &regions);
}

#[test]
fn both_integrators_render_figure_4c_alike() {
    let path = shipped("fig4c-cd-sphere.toml", 40, 30, 384, Integrator::Path);
    let bdpt = shipped("fig4c-cd-sphere.toml", 40, 30, 128, Integrator::Bdpt);
    // The sphere, the disc, the table in front.
    let regions = [[0.1, 0.45, 0.05, 0.45], [0.35, 0.9, 0.45, 0.9], [0.0, 1.0, 0.9, 1.0]];
    assert_same_image("fig4c", path, bdpt, &regions);
}

#[test]
fn both_integrators_render_a_mirror_caustic_alike() {
    // A small lamp above a mirror sphere and a silver one on a white floor: the floor catches
    // the lamp's light through the mirrors (a caustic, where the densities are taken across
    // the delta vertices), and the camera sees the lamp in them.
    let text = |integrator: &str, spp: u32| {
        format!(
            r#"
            [render]
            width = 32
            height = 24
            spp = {spp}
            max_depth = 5
            integrator = "{integrator}"
            [camera]
            position = [0, 1.2, 3]
            look_at = [0, 0.3, 0]
            fov = 45
            [materials.white]
            type = "diffuse"
            reflectance = 0.8
            [materials.mirror]
            type = "mirror"
            [materials.silver]
            type = "conductor"
            metal = "silver"
            [[shapes]]
            type = "rectangle"
            material = "white"
            rotate_x = -90
            scale = 2
            [[shapes]]
            type = "sphere"
            center = [-0.5, 0.4, 0]
            radius = 0.4
            material = "mirror"
            [[shapes]]
            type = "sphere"
            center = [0.5, 0.3, 0.3]
            radius = 0.3
            material = "silver"
            [[shapes]]
            type = "rectangle"
            rotate_x = 90
            scale = 0.1
            translate = [0, 1.5, 0]
            emission = {{ illuminant = "D65", scale = 40 }}
            "#
        )
    };
    let path = scene(&text("path", 128));
    let bdpt = scene(&text("bdpt", 32));
    // The mirror sphere, the silver one, the floor between and in front of them.
    let regions =
        [[0.15, 0.45, 0.2, 0.6], [0.55, 0.8, 0.35, 0.7], [0.3, 0.7, 0.7, 1.0], [0.0, 1.0, 0.85, 1.0]];
    assert_same_image("mirror caustic", path, bdpt, &regions);
}

#[test]
fn splats_do_not_depend_on_the_threads_and_passes_add_up() {
    let s = shipped("cornell-box.toml", 24, 24, 6, Integrator::Bdpt);
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let two = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
    let a = one.install(|| render(&s, None, &|_| {}));
    let b = two.install(|| render(&s, None, &|_| {}));
    assert_eq!(a, b, "same seed, other thread count");
    // Samples 0..2 and 2..6 weighted by their counts are samples 0..6.
    let stop = std::sync::atomic::AtomicBool::new(false);
    let part = |r: std::ops::Range<u32>| {
        render_part(&s, None, &Part { samples: r, ..Part::whole(&s) }, &stop, &|_| {})
    };
    let (p, q) = (part(0..2), part(2..6));
    for i in 0..a.xyz.len() {
        for c in 0..3 {
            let merged = (2.0 * f64::from(p.xyz[i][c]) + 4.0 * f64::from(q.xyz[i][c])) / 6.0;
            let full = f64::from(a.xyz[i][c]);
            assert!((merged - full).abs() <= 1e-5 * full.abs().max(1e-3), "pixel {i}: {merged} vs {full}");
        }
    }
    // A tile cannot be rendered alone.
    let mut tile = Part::whole(&s);
    tile.pixels.x1 = 12;
    let err = tile.check(&s).unwrap_err();
    assert!(err.contains("bdpt") && err.contains("range of samples"), "{err}");
}
