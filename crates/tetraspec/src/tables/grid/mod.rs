//! A grid of constructed spectra over the linear RGB cube of a working space: the paper's
//! "spectral database in terms of a regular grid", for constant-time lookups.
//!
//! An `N x N x N` grid has its nodes at linear RGB `(p_i, p_j, p_k)`, `p_i = (i / (N - 1))^2`
//! on each axis: squared spacing puts the nodes closer together toward black, where most
//! surface colours lie and where equal steps of linear RGB are large steps in lightness.
//! A node stores a spectrum of a direct method ([`crate::construct`] or [`crate::maxent`]),
//! as f32 on the canonical grid; the file header says which method. A lookup clamps RGB to
//! [0, 1], finds its cell on each axis (`i = floor(sqrt(x) (N - 1))`, at most `N - 2`), and
//! blends the cell's eight node spectra with trilinear weights of the fractions
//! `u = (x - p_i) / (p_{i+1} - p_i)`, linear in linear RGB:
//!
//! ```text
//! R(rgb, lambda) = sum_{c in cell corners} w_c(rgb) R_c(lambda),   w_c >= 0,  sum_c w_c = 1.
//! ```
//!
//! The node spectra are the method's constructions at the nodes, fitted ([`fit`]) so that the
//! blend reproduces the method at the colours of the base's measured spectra, each node
//! keeping exactly its construction's colour. The blend's colour is `sum_c w_c XYZ_c`; node
//! colours are a linear function of node RGB, and trilinear interpolation reproduces linear
//! functions, so the colour is exactly the query's (to f32 rounding) whenever the eight nodes
//! were constructed exactly. A convex blend of [0, 1] spectra stays in [0, 1]. The cost is
//! independent of the base set: eight node fetches per wavelength. Nodes whose colour no base
//! blend reaches are mapped ([`Grid::mapped_nodes`]).
//!
//! Between the 5 nm samples a spectrum is linear in wavelength, as everywhere in tetraspec.

pub mod fit;

use std::sync::{Arc, LazyLock};

use rayon::prelude::*;
use serde_json::json;

use super::file::{Contents, TableHeader};
use crate::cie::Colorimeter;
use crate::color::{RgbSpace, Xyz};
use crate::construct::Upsampler;
use crate::error::{Error, Result};
use crate::methods::{Answer, Method, MethodKind, Provenance, RgbToSpectrum, Status};
use crate::spectrum::{LAMBDA_MIN, LAMBDA_STEP, SAMPLES};

/// The resolution of the default tables, nodes per axis (chosen by measurement: see
/// `docs/measurements.md`).
pub const DEFAULT_RESOLUTION: usize = 16;

/// The largest grid: 128^3 nodes hold 680 MB of spectra.
pub const MAX_RESOLUTION: usize = 128;

/// A grid of spectra over the linear RGB cube of a working space.
#[derive(Clone)]
pub struct Grid {
    header: TableHeader,
    colorimeter: Colorimeter,
    space: RgbSpace,
    nodes: MethodKind,
    res: usize,
    /// Node spectra, node-major: node `(i, j, k)` (r, g, b) starts at `((k * N + j) * N + i) * 81`.
    data: Vec<f32>,
    mapped: Vec<u32>,
}

impl std::fmt::Debug for Grid {
    // The node spectra run to megabytes; the shape is what a reader of a debug print needs.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Grid")
            .field("space", &self.space)
            .field("nodes", &self.nodes)
            .field("res", &self.res)
            .field("mapped", &self.mapped.len())
            .finish()
    }
}

/// The default sRGB grid (D65, CIE 1931, default base and options), baked on first use. It
/// takes about 0.4 s, half of it building the default upsampler, the rest the nodes and their
/// fit, so no file or cache is involved.
pub static DEFAULT_SRGB: LazyLock<Grid> = LazyLock::new(|| {
    Grid::bake(&Upsampler::default_d65(), RgbSpace::Srgb, DEFAULT_RESOLUTION, &|_, _| {})
        .expect("the default resolution is valid")
});

impl Grid {
    /// Bakes a grid of `resolution` nodes per axis (2 to [`MAX_RESOLUTION`]) over `space`'s
    /// unit cube with the direct method `method` (the construction), in parallel;
    /// `progress(done, total)` is called as nodes are finished.
    pub fn bake(
        method: &dyn Method,
        space: RgbSpace,
        resolution: usize,
        progress: &(dyn Fn(usize, usize) + Sync),
    ) -> Result<Grid> {
        if method.kind().is_table() {
            return Err(Error::InvalidParameter(format!(
                "a grid's nodes come from a direct method, not the {} table",
                method.kind()
            )));
        }
        if !(2..=MAX_RESOLUTION).contains(&resolution) {
            return Err(Error::InvalidParameter(format!(
                "grid resolution {resolution} must be between 2 and {MAX_RESOLUTION}"
            )));
        }
        let n = resolution;
        let total = n * n * n;
        let positions = fit::positions(n);
        let done = std::sync::atomic::AtomicUsize::new(0);
        let nodes: Vec<(Vec<f32>, bool)> = (0..total)
            .into_par_iter()
            .map(|node| {
                let rgb = [node % n, node / n % n, node / (n * n)].map(|i| positions[i]);
                let a = method.answer_rgb(space, rgb)?;
                let finished = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
                if finished % 256 == 0 || finished == total {
                    progress(finished, total);
                }
                Ok((a.spectrum.values().iter().map(|&v| v as f32).collect(), a.status() == Status::Mapped))
            })
            .collect::<Result<_>>()?;
        let mapped: Vec<u32> = nodes.iter().enumerate().filter(|(_, n)| n.1).map(|(i, _)| i as u32).collect();
        let mut data: Vec<f32> = nodes.into_iter().flat_map(|n| n.0).collect();
        fit::fit(method, space, n, &mut data)?;
        let colorimeter = method.colorimeter().clone();
        let mut parameters = json!({
            "construction": method.kind().name(),
            "nodes": format!("squared spacing, fitted to the base's measured colours (beta {})", fit::BETA),
        });
        if let Some(base) = method.base() {
            parameters["base_size"] = json!(base.len());
            parameters["sources"] =
                base.source_counts().iter().map(|(s, k)| json!([s.name, k])).collect::<Vec<_>>().into();
        }
        let header = TableHeader {
            contents: Contents::Grid {
                construction: method.kind(),
                base_fingerprint: method.base_fingerprint().unwrap_or_default(),
                mapped_nodes: mapped.clone(),
            },
            space,
            illuminant: colorimeter.illuminant().name().into(),
            observer: colorimeter.observer(),
            colorimeter_fingerprint: colorimeter.fingerprint(),
            lambda_min: LAMBDA_MIN,
            lambda_step: LAMBDA_STEP,
            samples: SAMPLES,
            resolution,
            parameters,
            payload_len: data.len(),
        };
        Ok(Grid { header, colorimeter, space, nodes: method.kind(), res: n, data, mapped })
    }

    /// A grid from a parsed table file whose header [`super::read`] has checked against
    /// `colorimeter`.
    pub fn from_table(
        header: TableHeader,
        data: Vec<f32>,
        name: &str,
        colorimeter: &Colorimeter,
    ) -> Result<Grid> {
        let bad = |msg: String| Error::BadTable(format!("{name}: {msg}"));
        let Contents::Grid { construction, mapped_nodes, .. } = &header.contents else {
            return Err(bad(format!("holds a {} table, not a grid", header.kind())));
        };
        if construction.is_table() {
            return Err(bad(format!("its nodes say they come from the {construction} table")));
        }
        if header.samples != SAMPLES || header.lambda_min != LAMBDA_MIN || header.lambda_step != LAMBDA_STEP {
            return Err(bad("its wavelength grid is not 380-780 nm by 5 nm".into()));
        }
        let n = header.resolution;
        if !(2..=MAX_RESOLUTION).contains(&n) || data.len() != n * n * n * SAMPLES {
            return Err(bad(format!("resolution {n} does not match its {} values", data.len())));
        }
        if data.iter().any(|v| !(0.0..=1.0).contains(v)) {
            return Err(bad("holds values outside [0, 1]".into()));
        }
        let mapped = mapped_nodes.clone();
        if mapped.windows(2).any(|w| w[0] >= w[1]) || mapped.last().is_some_and(|&m| m as usize >= n * n * n)
        {
            return Err(bad("its mapped nodes are not ascending node indices".into()));
        }
        Ok(Grid {
            space: header.space,
            nodes: *construction,
            colorimeter: colorimeter.clone(),
            header,
            res: n,
            data,
            mapped,
        })
    }

    /// Writes the grid as a table file (see the [`file` module](mod@super::file)).
    pub fn write(&self, out: impl std::io::Write) -> std::io::Result<()> {
        super::file::write_table(out, &self.header, &self.data)
    }

    /// The file header: space, illuminant, observer, fingerprints, mapped nodes, parameters.
    pub fn header(&self) -> &TableHeader {
        &self.header
    }

    /// The direct method whose constructions the nodes hold.
    pub fn nodes(&self) -> MethodKind {
        self.nodes
    }

    /// Nodes per axis.
    pub fn resolution(&self) -> usize {
        self.res
    }

    /// Indices `(k * N + j) * N + i` of the nodes whose colour had to be mapped.
    pub fn mapped_nodes(&self) -> &[u32] {
        &self.mapped
    }

    /// Bytes of spectral data.
    pub fn data_bytes(&self) -> usize {
        self.data.len() * std::mem::size_of::<f32>()
    }

    /// Where the lookup of `rgb` lies: inside the cube in a cell of exact nodes, in a cell
    /// with a mapped node, or outside the cube.
    pub fn input(&self, rgb: [f32; 3]) -> crate::methods::TableInput {
        let (base, _) = self.cell(rgb);
        let mapped = fit::corner_offsets(self.res)
            .iter()
            .any(|c| self.mapped.binary_search(&((base + c) as u32)).is_ok());
        super::table_input(rgb, mapped)
    }

    /// The first node of `rgb`'s cell and the fractional position in it.
    #[inline]
    #[allow(clippy::manual_clamp)]
    fn cell(&self, rgb: [f32; 3]) -> (usize, [f32; 3]) {
        let s = (self.res - 1) as f32;
        let mut idx = [0usize; 3];
        let mut frac = [0f32; 3];
        for a in 0..3 {
            // Not `clamp`: `max` sends NaN to 0, so a NaN input still reads a valid cell.
            let x = rgb[a].max(0.0).min(1.0);
            let i = ((x.sqrt() * s) as usize).min(self.res - 2);
            // With p_i = i^2 / s^2, the fraction (x - p_i) / (p_{i+1} - p_i) is
            // (x s^2 - i^2) / (2 i + 1).
            let fi = i as f32;
            idx[a] = i;
            frac[a] = ((x * s * s - fi * fi) / (2.0 * fi + 1.0)).max(0.0).min(1.0);
        }
        ((idx[2] * self.res + idx[1]) * self.res + idx[0], frac)
    }

    /// Offsets (in f32) of the eight corners of the cell at `base`, and their weights.
    #[inline]
    fn corners(&self, rgb: [f32; 3]) -> ([usize; 8], [f32; 8]) {
        let (base, [fx, fy, fz]) = self.cell(rgb);
        let n = self.res;
        let o = base * SAMPLES;
        // The corners of [`fit::corner_offsets`], written out in f32 offsets: mapping that
        // array costs a lookup of one wavelength 6% more.
        let (dx, dy, dz) = (SAMPLES, n * SAMPLES, n * n * SAMPLES);
        let offsets = [o, o + dx, o + dy, o + dx + dy, o + dz, o + dx + dz, o + dy + dz, o + dx + dy + dz];
        let (gx, gy, gz) = (1.0 - fx, 1.0 - fy, 1.0 - fz);
        let weights = [
            gx * gy * gz,
            fx * gy * gz,
            gx * fy * gz,
            fx * fy * gz,
            gx * gy * fz,
            fx * gy * fz,
            gx * fy * fz,
            fx * fy * fz,
        ];
        (offsets, weights)
    }
}

/// Position of `lambda` on the canonical grid: sample index and fraction toward the next.
#[inline]
fn wavelength_position(lambda_nm: f32) -> (usize, f32) {
    let u = ((lambda_nm - LAMBDA_MIN as f32) / LAMBDA_STEP as f32).max(0.0).min((SAMPLES - 1) as f32);
    let j = (u as usize).min(SAMPLES - 2);
    (j, u - j as f32)
}

impl RgbToSpectrum for Grid {
    fn space(&self) -> RgbSpace {
        self.space
    }

    #[inline]
    fn value(&self, rgb: [f32; 3], lambda_nm: f32) -> f32 {
        let (offsets, weights) = self.corners(rgb);
        let (j, g) = wavelength_position(lambda_nm);
        let d = &self.data;
        let mut lo = 0.0;
        let mut hi = 0.0;
        for c in 0..8 {
            lo += weights[c] * d[offsets[c] + j];
            hi += weights[c] * d[offsets[c] + j + 1];
        }
        // f32 weights can sum to a hair over 1: the clamp keeps the [0, 1] guarantee.
        (lo + g * (hi - lo)).clamp(0.0, 1.0)
    }

    #[inline]
    fn values(&self, rgb: [f32; 3], lambdas_nm: &[f32], out: &mut [f32]) {
        let (offsets, weights) = self.corners(rgb);
        let d = &self.data;
        for (o, &l) in out.iter_mut().zip(lambdas_nm) {
            let (j, g) = wavelength_position(l);
            let mut lo = 0.0;
            let mut hi = 0.0;
            for c in 0..8 {
                lo += weights[c] * d[offsets[c] + j];
                hi += weights[c] * d[offsets[c] + j + 1];
            }
            *o = (lo + g * (hi - lo)).clamp(0.0, 1.0);
        }
    }

    #[inline]
    fn spectrum(&self, rgb: [f32; 3], out: &mut [f32; SAMPLES]) {
        let (offsets, weights) = self.corners(rgb);
        let d = &self.data;
        *out = [0.0; SAMPLES];
        for c in 0..8 {
            let node = &d[offsets[c]..offsets[c] + SAMPLES];
            let w = weights[c];
            for (o, v) in out.iter_mut().zip(node) {
                *o += w * v;
            }
        }
        for o in out.iter_mut() {
            *o = o.clamp(0.0, 1.0);
        }
    }
}

impl Method for Grid {
    fn kind(&self) -> MethodKind {
        MethodKind::Grid
    }

    fn colorimeter(&self) -> &Colorimeter {
        &self.colorimeter
    }

    fn base_fingerprint(&self) -> Option<String> {
        match &self.header.contents {
            Contents::Grid { base_fingerprint, .. } => Some(base_fingerprint.clone()),
            Contents::Sigmoid => None,
        }
    }

    fn table_space(&self) -> Option<RgbSpace> {
        Some(self.space)
    }

    fn answer_xyz(&self, xyz: Xyz) -> Result<Answer> {
        let rgb = super::table_rgb(&self.colorimeter, self.space, xyz)?;
        Ok(self.answer(xyz, rgb))
    }

    fn answer_rgb(&self, space: RgbSpace, rgb: [f64; 3]) -> Result<Answer> {
        crate::methods::check_finite_rgb(rgb)?;
        let xyz = self.colorimeter.rgb_to_xyz_color(space, rgb);
        if space != self.space {
            return self.answer_xyz(xyz);
        }
        Ok(self.answer(xyz, rgb.map(|v| v as f32)))
    }

    fn lookup(self: Arc<Self>, space: RgbSpace) -> Result<Arc<dyn RgbToSpectrum>> {
        super::check_lookup_space(MethodKind::Grid, self.space, space)?;
        Ok(self)
    }
}

impl Grid {
    fn answer(&self, xyz: Xyz, rgb: [f32; 3]) -> Answer {
        let provenance = Provenance::Grid { nodes: self.nodes, input: self.input(rgb) };
        super::answer(self, &self.colorimeter, xyz, rgb, provenance)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cie::Colorimeter;
    use crate::color::{Lab, delta_e2000};
    use crate::spectrum::Spectrum;

    fn colour_error(grid: &Grid, c: &Colorimeter, rgb: [f32; 3]) -> f64 {
        let mut s = [0f32; SAMPLES];
        grid.spectrum(rgb, &mut s);
        let spectrum = Spectrum::new(s.map(f64::from));
        let want = c.rgb_to_xyz_color(grid.space(), rgb.map(f64::from));
        delta_e2000(Lab::from_xyz(want, c.white()), Lab::from_xyz(c.xyz(&spectrum), c.white()))
    }

    #[test]
    fn default_grid_round_trips_the_srgb_cube() {
        // Over 100,000 random colours of the cube the f32 nodes keep the colour: median
        // CIEDE2000 below 0.001 and maximum below 0.01.
        let grid = &*DEFAULT_SRGB;
        let c = Colorimeter::default();
        assert!(grid.mapped_nodes().is_empty(), "{} mapped nodes", grid.mapped_nodes().len());
        let mut rng = crate::random::SplitMix64::new(5);
        let mut errors: Vec<f64> = (0..100_000)
            .map(|_| {
                let rgb = [0, 1, 2].map(|_| rng.next_f64() as f32);
                assert_eq!(grid.input(rgb), crate::methods::TableInput::Inside);
                colour_error(grid, &c, rgb)
            })
            .collect();
        errors.sort_by(f64::total_cmp);
        let (median, max) = (errors[errors.len() / 2], errors[errors.len() - 1]);
        assert!(median < 0.001 && max < 0.01, "median {median}, max {max}");
    }

    #[test]
    fn lookups_agree_and_stay_in_range() {
        let grid = &*DEFAULT_SRGB;
        let mut rng = crate::random::SplitMix64::new(9);
        for _ in 0..500 {
            let rgb = [0, 1, 2].map(|_| (rng.next_f64() * 1.4 - 0.2) as f32);
            let mut s = [0f32; SAMPLES];
            grid.spectrum(rgb, &mut s);
            assert!(s.iter().all(|v| (0.0..=1.0).contains(v)));
            let lambdas = [380.0, 452.5, 611.0, 780.0];
            let mut four = [0f32; 4];
            grid.values(rgb, &lambdas, &mut four);
            for (k, &l) in lambdas.iter().enumerate() {
                let one = grid.value(rgb, l);
                assert!((one - four[k]).abs() < 1e-6);
                let from_spectrum = Spectrum::new(s.map(f64::from)).value_at(f64::from(l)) as f32;
                assert!((one - from_spectrum).abs() < 1e-5, "{one} vs {from_spectrum}");
            }
        }
        assert_eq!(grid.input([1.2, 0.5, 0.5]), crate::methods::TableInput::Clamped);
    }

    #[test]
    fn nodes_sit_at_squared_positions_with_their_constructions_colour() {
        let up = Upsampler::default_d65();
        let c = up.colorimeter();
        let grid = Grid::bake(&up, RgbSpace::Srgb, 5, &|_, _| {}).unwrap();
        // Node (1, 2, 4) of a 5^3 grid sits at (1/16, 4/16, 1).
        let rgb = [1.0 / 16.0, 0.25, 1.0];
        let mut s = [0f32; SAMPLES];
        grid.spectrum(rgb.map(|v| v as f32), &mut s);
        let node = (4 * 5 + 2) * 5 + 1;
        for (a, b) in s.iter().zip(&grid.data[node * SAMPLES..(node + 1) * SAMPLES]) {
            assert!((a - b).abs() < 1e-6, "{a} {b}");
        }
        let direct = up.upsample_rgb(RgbSpace::Srgb, rgb).unwrap().spectrum;
        let fitted = c.xyz(&Spectrum::new(s.map(f64::from)));
        let de = delta_e2000(Lab::from_xyz(c.xyz(&direct), c.white()), Lab::from_xyz(fitted, c.white()));
        assert!(de < 1e-4, "{de}");
        // The fit changed the node: it is not the construction's spectrum itself.
        let change =
            s.iter().zip(direct.values()).map(|(a, b)| (f64::from(*a) - b).abs()).fold(0.0, f64::max);
        assert!(change > 1e-4, "{change}");
        assert!(Grid::bake(&up, RgbSpace::Srgb, 1, &|_, _| {}).is_err());
    }

    #[test]
    fn file_round_trip_and_refusals() {
        let up = Upsampler::default_d65();
        let c = up.colorimeter();
        let grid = Grid::bake(&up, RgbSpace::Rec2020, 4, &|_, _| {}).unwrap();
        assert!(!grid.mapped_nodes().is_empty(), "Rec.2020 has corners no reflectance reaches");
        let corner = [1.0, 0.0, 0.0];
        assert_eq!(grid.input(corner), crate::methods::TableInput::MappedCell);
        assert_eq!(
            grid.answer_rgb(RgbSpace::Rec2020, corner.map(f64::from)).unwrap().status(),
            Status::Mapped
        );
        let mut bytes = Vec::new();
        grid.write(&mut bytes).unwrap();
        let (h, p) = crate::tables::file::parse_table(&bytes, "mem").unwrap();
        let back = Grid::from_table(h, p, "mem", c).unwrap();
        assert_eq!(back.data, grid.data);
        assert_eq!(back.mapped_nodes(), grid.mapped_nodes());
        assert_eq!(back.nodes(), MethodKind::Tetra);
        assert_eq!(RgbToSpectrum::space(&back), RgbSpace::Rec2020);
        assert_eq!(back.base_fingerprint(), up.base_fingerprint());
        let mut h = grid.header().clone();
        h.contents = Contents::Sigmoid;
        let e = Grid::from_table(h, grid.data.clone(), "mem", c).unwrap_err().to_string();
        assert!(e.contains("not a grid"), "{e}");
        let h = grid.header().clone();
        assert!(Grid::from_table(h, grid.data[1..].to_vec(), "mem", c).is_err());
        let mut h = grid.header().clone();
        h.contents = Contents::Grid {
            construction: MethodKind::Tetra,
            base_fingerprint: String::new(),
            mapped_nodes: vec![5, 2],
        };
        assert!(
            Grid::from_table(h, grid.data.clone(), "mem", c).unwrap_err().to_string().contains("ascending")
        );
        assert!(Grid::bake(&grid, RgbSpace::Srgb, 3, &|_, _| {}).is_err(), "a grid of a grid");
    }
}
