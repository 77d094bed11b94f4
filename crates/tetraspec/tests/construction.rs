//! Invariants of the construction over the default base set: exact colour, values in [0, 1],
//! the corner naming, the fallback chain, mapping, and thread safety.

use std::sync::LazyLock;

use glam::DVec3;
use proptest::prelude::*;
use tetraspec::base::{BaseSet, Bouguer};
use tetraspec::cie::{Colorimeter, ObjectColorSolid};
use tetraspec::color::{RgbSpace, Xyz};
use tetraspec::construct::index::octant_of;
use tetraspec::construct::{Construction, Options, Search, Step, Upsampler, random_in_hull_colours};
use tetraspec::methods::Status;
use tetraspec::spectrum::Spectrum;

static UP: LazyLock<Upsampler> = LazyLock::new(Upsampler::default_d65);

fn assert_valid(c: &Construction, what: &str) {
    let (lo, hi) = c.spectrum.range();
    assert!(lo >= 0.0 && hi <= 1.0, "{what}: values in [{lo}, {hi}]");
    let w: f64 = c.blend().iter().map(|v| v.weight).sum();
    assert!((w - 1.0).abs() < 1e-12, "{what}: weights sum to {w}");
    assert!(c.blend().iter().all(|v| v.weight > 0.0), "{what}: non-positive weight");
    assert!((1..=4).contains(&c.blend().len()), "{what}: {} vertices", c.blend().len());
}

fn assert_exact_colour(c: &Construction, what: &str) {
    let d = (c.output_xyz.to_vec3() - c.input_xyz.to_vec3()).abs().max_element();
    assert!(d < 1e-10, "{what}: colour off by {d}");
    assert!(c.delta_e2000() < 1e-6, "{what}: dE2000 {}", c.delta_e2000());
}

/// A convex combination of base colours: inside the hull by construction.
fn in_hull_colour(ids: [usize; 4], weights: [f64; 4]) -> Xyz {
    let sum: f64 = weights.iter().sum();
    let n = UP.base().len();
    Xyz::from(ids.iter().zip(weights).map(|(&i, w)| w / sum * UP.base_xyz(i % n).to_vec3()).sum::<DVec3>())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn in_hull_colours_round_trip_within_unit_range(
        ids in prop::array::uniform4(0usize..100_000),
        weights in prop::array::uniform4(0.001f64..1.0),
    ) {
        let p = in_hull_colour(ids, weights);
        let c = UP.upsample_xyz(p).unwrap();
        prop_assert_ne!(c.status, Status::Mapped, "in-hull colour {:?} was mapped", p);
        assert_valid(&c, "in-hull");
        assert_exact_colour(&c, "in-hull");
    }

    #[test]
    fn any_rgb_gives_a_valid_spectrum_and_honest_error(rgb in prop::array::uniform3(-0.5f64..1.5)) {
        let c = UP.upsample_rgb(RgbSpace::Srgb, rgb).unwrap();
        assert_valid(&c, "rgb");
        if c.status == Status::Mapped {
            prop_assert!(c.delta_e2000() > 1e-6, "mapped colour with zero error");
        } else {
            assert_exact_colour(&c, "rgb");
        }
    }
}

#[test]
fn paper_vertices_come_from_the_octants_they_are_named_for() {
    for p in random_in_hull_colours(&UP, 3000, 11) {
        let c = UP.upsample_xyz(p).unwrap();
        if c.step != Step::PaperTetrahedra {
            continue;
        }
        let q = UP.to_construction_space(p);
        for v in c.blend() {
            let corner = v.corner.expect("paper vertices carry their corner");
            assert_eq!(octant_of(q, UP.base_point(v.index)), corner.octant(), "{corner:?}");
        }
        // The vertices are the nearest base points of their octants.
        let neighbours = UP.octant_neighbours(p, Search::Index);
        for v in c.blend() {
            assert_eq!(neighbours[v.corner.unwrap() as usize], Some(v.index));
        }
    }
}

#[test]
fn fallback_chain_answers_every_in_hull_colour() {
    let colours = random_in_hull_colours(&UP, 20_000, 3);
    let mut steps = std::collections::BTreeMap::new();
    for p in colours {
        let c = UP.upsample_xyz(p).unwrap();
        assert_ne!(c.status, Status::Mapped, "{p:?}");
        assert_exact_colour(&c, "random in-hull");
        *steps.entry(c.step.name()).or_insert(0) += 1;
    }
    // The paper's rule answers the most colours; the chain must still have had work.
    let paper = steps["paper-tetrahedra"];
    assert!(steps.values().all(|&n| n <= paper) && paper < 20_000, "{steps:?}");
}

#[test]
fn without_fallback_unanswered_colours_are_mapped_not_wrong() {
    let base = BaseSet::munsell();
    let options = Options { fallback: false, ..Options::default() };
    let up = Upsampler::new(base, Colorimeter::default(), options).unwrap();
    let mut mapped = 0;
    for p in random_in_hull_colours(&up, 2000, 5) {
        let c = up.upsample_xyz(p).unwrap();
        assert_valid(&c, "no-fallback");
        match c.status {
            Status::Exact => assert_exact_colour(&c, "no-fallback"),
            Status::Mapped => mapped += 1,
            Status::Fallback | Status::Fitted => panic!("{:?} although the fallback is disabled", c.status),
        }
    }
    assert!(mapped > 0, "the paper rule alone should miss some in-hull colours");
}

#[test]
fn colours_no_reflectance_can_have_are_mapped_toward_neutral() {
    let white = UP.colorimeter().white().to_vec3();
    let solid = ObjectColorSolid::new(UP.colorimeter());
    for (p, what) in [
        (Xyz::new(0.6, 0.25, 0.0), "red beyond the spectral locus"),
        (Xyz::from(white * 1.5), "brighter than white"),
        (Xyz::new(-0.1, 0.2, 0.1), "negative X"),
        (Xyz::new(0.05, 0.4, 0.05), "green beyond any reflectance"),
    ] {
        assert!(!solid.contains(p), "{what} should be unrealisable");
        let c = UP.upsample_xyz(p).unwrap();
        assert_eq!(c.status, Status::Mapped, "{what}");
        assert_eq!(c.step, Step::MappedToHull);
        assert_valid(&c, what);
        assert!(c.delta_e2000() > 0.1, "{what}: {}", c.delta_e2000());
    }
    // Mapping keeps the luminance when the neutral of that luminance is inside the hull.
    let c = UP.upsample_xyz(Xyz::new(0.05, 0.4, 0.05)).unwrap();
    assert!((c.output_xyz.y - 0.4).abs() < 1e-9, "Y {}", c.output_xyz.y);
    // Black and white are realisable and answered exactly.
    for p in [Xyz::default(), Xyz::from(white)] {
        let c = UP.upsample_xyz(p).unwrap();
        assert_ne!(c.status, Status::Mapped, "{p:?}");
        assert_exact_colour(&c, "black or white");
    }
}

#[test]
fn realisable_colours_of_the_srgb_cube_are_never_mapped() {
    for r in 0..=6 {
        for g in 0..=6 {
            for b in 0..=6 {
                let rgb = [r, g, b].map(|v| f64::from(v) / 6.0);
                let c = UP.upsample_rgb(RgbSpace::Srgb, rgb).unwrap();
                assert_ne!(c.status, Status::Mapped, "{rgb:?}");
                assert_exact_colour(&c, "sRGB cube");
            }
        }
    }
}

#[test]
fn spectra_are_the_blends_of_their_vertices_at_the_bases_precision() {
    // The upsampler keeps its base at single precision, and blends exactly those values.
    let base = UP.base();
    assert!(base.spectra().iter().all(|s| s.values().iter().all(|&v| f64::from(v as f32) == v)));
    for c in random_in_hull_colours(&UP, 500, 11) {
        let got = UP.upsample_xyz(c).unwrap();
        let blend = Spectrum::blend(got.blend().iter().map(|v| (v.weight, base.spectrum(v.index))));
        let d =
            got.spectrum.values().iter().zip(blend.values()).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(d < 1e-15, "{c:?}: {d}");
        assert_exact_colour(&got, "blend");
    }
}

#[test]
fn kd_tree_and_scan_give_the_same_constructions() {
    for p in random_in_hull_colours(&UP, 500, 9) {
        let a = UP.upsample_xyz(p).unwrap();
        let b = UP.upsample_xyz_with(p, Search::Scan).unwrap();
        assert_eq!(a.step, b.step);
        assert!((a.output_xyz.to_vec3() - b.output_xyz.to_vec3()).length() < 1e-12);
    }
}

#[test]
fn candidate_cells_give_the_scans_constructions() {
    // The index answers from its candidate cells once prepared: the same octant neighbours,
    // hence the same vertices and weights, as the scan of every base colour.
    UP.prepare();
    let mut rng = tetraspec::random::SplitMix64::new(21);
    let spread: Vec<Xyz> = (0..1000)
        .map(|_| UP.colorimeter().rgb_to_xyz_color(RgbSpace::Srgb, [(); 3].map(|_| rng.next_f64())))
        .collect();
    for p in random_in_hull_colours(&UP, 3000, 17).into_iter().chain(spread) {
        assert_eq!(UP.octant_neighbours(p, Search::Index), UP.octant_neighbours(p, Search::Scan), "{p:?}");
        let (a, b) = (UP.upsample_xyz(p).unwrap(), UP.upsample_xyz_with(p, Search::Scan).unwrap());
        assert_eq!(a.step, b.step);
        assert_eq!(a.blend(), b.blend(), "{p:?}");
    }
}

#[test]
fn construction_spaces_all_keep_the_guarantees() {
    let base = BaseSet::measured_default().with_bouguer(&Bouguer::default());
    for space in ["xyz", "lab", "srgb", "rec2020"] {
        let options = Options { space: space.parse().unwrap(), ..Options::default() };
        let up = Upsampler::new(base.clone(), Colorimeter::default(), options).unwrap();
        for p in random_in_hull_colours(&up, 1000, 13) {
            let c = up.upsample_xyz(p).unwrap();
            assert_ne!(c.status, Status::Mapped, "{space}");
            assert_valid(&c, space);
            assert_exact_colour(&c, space);
        }
    }
}

#[test]
fn upsampler_is_send_and_sync_and_agrees_across_threads() {
    fn check<T: Send + Sync>() {}
    check::<Upsampler>();
    let colours = random_in_hull_colours(&UP, 64, 21);
    let serial: Vec<_> = colours.iter().map(|&p| UP.upsample_xyz(p).unwrap().spectrum).collect();
    let parallel: Vec<_> = std::thread::scope(|s| {
        let handles: Vec<_> =
            colours.iter().map(|&p| s.spawn(move || UP.upsample_xyz(p).unwrap().spectrum)).collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    assert_eq!(serial, parallel);
}

#[test]
fn unusable_base_sets_and_colours_are_refused() {
    assert!(Upsampler::new(BaseSet::new(), Colorimeter::default(), Options::default()).is_err());
    let mut flat = BaseSet::new();
    let grey = |v: f64| tetraspec::spectrum::Spectrum::constant(v);
    flat.add_synthetic("greys", (1..5).map(|i| (format!("g{i}"), grey(i as f64 / 5.0))).collect());
    let err = Upsampler::new(flat, Colorimeter::default(), Options::default()).unwrap_err();
    assert!(err.to_string().contains("do not span a volume"), "{err}");
    assert!(UP.upsample_xyz(Xyz::new(f64::NAN, 0.1, 0.1)).is_err());
    assert!(UP.upsample_rgb(RgbSpace::Srgb, [f64::INFINITY, 0.1, 0.1]).is_err());
}
