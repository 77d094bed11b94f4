//! The maximum-entropy blend over the default base set: the index against the brute-force
//! reference, exact colours and bounded spectra over every working space's cube, and
//! continuity where a neighbour enters the blend.

use std::sync::{Arc, LazyLock};

use proptest::prelude::*;
use tetraspec::color::{RgbSpace, Xyz};
use tetraspec::construct::{Search, Upsampler, random_in_hull_colours};
use tetraspec::maxent::{Maxent, Options, Step};
use tetraspec::methods::{Answer, Method, Provenance, Status};
use tetraspec::random::SplitMix64;

static UP: LazyLock<Arc<Upsampler>> = LazyLock::new(|| Arc::new(Upsampler::default_d65()));
static MAXENT: LazyLock<Maxent> = LazyLock::new(|| Maxent::new(Arc::clone(&UP), Options::default()).unwrap());

fn cube_colour(rng: &mut SplitMix64, space: RgbSpace) -> Xyz {
    UP.colorimeter().rgb_to_xyz_color(space, [0; 3].map(|_| rng.next_f64()))
}

fn max_diff(a: &Answer, b: &Answer) -> f64 {
    a.spectrum.values().iter().zip(b.spectrum.values()).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

#[test]
fn the_index_gives_the_brute_force_reference_answers() {
    let mut rng = SplitMix64::new(4);
    let mut colours = random_in_hull_colours(&UP, 600, 3);
    colours.extend((0..400).map(|_| cube_colour(&mut rng, RgbSpace::Srgb)));
    for xyz in colours {
        let fast = MAXENT.answer_xyz_with(xyz, Search::Index).unwrap();
        let slow = MAXENT.answer_xyz_with(xyz, Search::Scan).unwrap();
        assert_eq!(fast.provenance, slow.provenance, "{xyz:?}");
        let mut a: Vec<_> = fast.blend.iter().map(|c| (c.index, c.weight)).collect();
        let mut b: Vec<_> = slow.blend.iter().map(|c| (c.index, c.weight)).collect();
        a.sort_by_key(|e| e.0);
        b.sort_by_key(|e| e.0);
        assert_eq!(a.len(), b.len(), "{xyz:?}");
        for (x, y) in a.iter().zip(&b) {
            assert_eq!(x.0, y.0, "{xyz:?}");
            assert!((x.1 - y.1).abs() < 1e-12, "{xyz:?}: {x:?} vs {y:?}");
        }
        assert!(max_diff(&fast, &slow) < 1e-12, "{xyz:?}");
    }
}

#[test]
fn blends_are_convex_and_of_base_spectra() {
    let base = UP.base();
    for xyz in random_in_hull_colours(&UP, 200, 8) {
        let a = MAXENT.answer_xyz(xyz).unwrap();
        assert!(a.blend.len() >= 4, "{xyz:?}: {} spectra", a.blend.len());
        let sum: f64 = a.blend.iter().map(|c| c.weight).sum();
        assert!((sum - 1.0).abs() < 1e-12);
        assert!(a.blend.iter().all(|c| c.weight > 0.0 && c.corner.is_none()));
        let blend =
            tetraspec::spectrum::Spectrum::blend(a.blend.iter().map(|c| (c.weight, base.spectrum(c.index))));
        assert!(blend.rmse(&a.spectrum, 380.0, 780.0) < 1e-12);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1500))]

    #[test]
    fn exact_colours_and_bounded_spectra_over_every_cube(
        space in 0usize..5,
        rgb in prop::array::uniform3(0.0f64..=1.0),
    ) {
        let space = RgbSpace::ALL[space];
        let a = MAXENT.answer_rgb(space, rgb).unwrap();
        let (lo, hi) = a.spectrum.range();
        prop_assert!(lo >= 0.0 && hi <= 1.0, "{space} {rgb:?}: [{lo}, {hi}]");
        if a.status() != Status::Mapped {
            prop_assert!(a.delta_e2000() < 1e-9, "{space} {rgb:?}: {:?} dE {}", a.provenance, a.delta_e2000());
        }
        prop_assert!(matches!(a.provenance, Provenance::Maxent(_)));
    }
}

#[test]
fn a_neighbour_entering_the_blend_does_not_make_the_spectrum_jump() {
    // Walk in tiny steps along lines through the measured colours and find steps across which
    // the set of blended spectra changes: the spectrum must change there no more than along
    // the rest of the walk.
    let mut rng = SplitMix64::new(12);
    let mut crossings = 0;
    for start in random_in_hull_colours(&UP, 40, 21) {
        let dir = glam::DVec3::new(rng.next_f64() - 0.5, rng.next_f64() - 0.5, rng.next_f64() - 0.5) * 2e-5;
        let mut last = MAXENT.answer_xyz(start).unwrap();
        let (mut within_set, mut across) = (0.0f64, 0.0f64);
        for j in 1..=400 {
            let xyz = Xyz::from(start.to_vec3() + dir * j as f64);
            let a = MAXENT.answer_xyz(xyz).unwrap();
            if a.provenance != Provenance::Maxent(Step::Neighbours) || last.provenance != a.provenance {
                last = a;
                continue;
            }
            let mut ids: Vec<usize> = a.blend.iter().map(|c| c.index).collect();
            let mut before: Vec<usize> = last.blend.iter().map(|c| c.index).collect();
            ids.sort_unstable();
            before.sort_unstable();
            let d = max_diff(&a, &last);
            if ids == before {
                within_set = within_set.max(d);
            } else {
                across = across.max(d);
                crossings += 1;
            }
            last = a;
        }
        assert!(across <= 3.0 * within_set + 1e-9, "across {across} vs within {within_set}");
    }
    assert!(crossings > 20, "only {crossings} crossings seen");
}

#[test]
fn colours_outside_the_hull_are_mapped_like_the_construction_maps_them() {
    let xyz = Xyz::new(0.6, 0.25, 0.0);
    let a = MAXENT.answer_xyz(xyz).unwrap();
    assert_eq!(a.status(), Status::Mapped);
    assert!(a.delta_e2000() > 1.0);
    assert_eq!(a.spectrum, UP.answer_xyz(xyz).unwrap().spectrum);
    assert!(MAXENT.answer_xyz(Xyz::new(f64::NAN, 0.0, 0.0)).is_err());
}
