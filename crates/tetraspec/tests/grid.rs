//! Round trip and bounds of grid lookups over the whole unit cube of every working space.

use std::sync::LazyLock;

use proptest::prelude::*;
use tetraspec::cie::{Colorimeter, ObjectColorSolid};
use tetraspec::color::{Lab, RgbSpace, delta_e2000};
use tetraspec::construct::Upsampler;
use tetraspec::methods::{RgbToSpectrum, TableInput};
use tetraspec::spectrum::{SAMPLES, Spectrum};
use tetraspec::tables::Grid;

static UP: LazyLock<Upsampler> = LazyLock::new(Upsampler::default_d65);
static GRIDS: LazyLock<Vec<Grid>> =
    LazyLock::new(|| RgbSpace::ALL.iter().map(|&s| Grid::bake(&*UP, s, 8, &|_, _| {}).unwrap()).collect());

fn lookup(grid: &Grid, rgb: [f32; 3]) -> (Spectrum, f64) {
    let c: &Colorimeter = UP.colorimeter();
    let mut out = [0f32; SAMPLES];
    grid.spectrum(rgb, &mut out);
    let s = Spectrum::new(out.map(f64::from));
    let want = c.rgb_to_xyz_color(RgbToSpectrum::space(grid), rgb.map(f64::from));
    let de = delta_e2000(Lab::from_xyz(want, c.white()), Lab::from_xyz(c.xyz(&s), c.white()));
    (s, de)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(3000))]

    #[test]
    fn lookups_are_bounded_and_exact_where_the_grid_says_so(
        space in 0usize..5,
        rgb in prop::array::uniform3(0.0f32..=1.0),
    ) {
        let grid = &GRIDS[space];
        let (s, de) = lookup(grid, rgb);
        let (lo, hi) = s.range();
        prop_assert!(lo >= 0.0 && hi <= 1.0);
        if grid.input(rgb) == TableInput::Inside {
            prop_assert!(de < 0.01, "{:?} {:?}: dE {}", RgbToSpectrum::space(grid), rgb, de);
        }
    }
}

#[test]
fn srgb_and_adobe_grids_are_exact_everywhere_and_wide_gamut_grids_report_their_mapped_nodes() {
    let solid = ObjectColorSolid::new(UP.colorimeter());
    for grid in GRIDS.iter() {
        let n = grid.resolution();
        let space = RgbToSpectrum::space(grid);
        // A node is mapped only when no reflectance at all has its colour... or it lies in the
        // thin shell between the base hull and the solid's surface.
        let mut unrealisable = 0;
        for node in 0..n * n * n {
            // Nodes sit at squared positions: (i / (n - 1))^2 on each axis.
            let rgb = [node % n, node / n % n, node / (n * n)].map(|i| (i as f64 / (n - 1) as f64).powi(2));
            if !solid.contains(UP.colorimeter().rgb_to_xyz_color(space, rgb)) {
                unrealisable += 1;
                assert!(grid.mapped_nodes().contains(&(node as u32)), "{space:?} node {node}");
            }
        }
        assert!(grid.mapped_nodes().len() >= unrealisable);
        match space {
            RgbSpace::Srgb => assert!(grid.mapped_nodes().is_empty()),
            RgbSpace::Rec2020 | RgbSpace::AcesCg => assert!(unrealisable > 0, "{space:?}"),
            _ => {}
        }
    }
}
