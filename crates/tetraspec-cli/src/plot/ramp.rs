//! `tetraspec plot ramp`: a ramp of colours, from one colour to another in equal steps of
//! linear RGB, as a strip of swatches per method under D65, A and F11, so that banding is seen.
//!
//! Every method gives the ramp's colours exactly (or nearly) under the viewing illuminant, so
//! the strips agree there; under another light a method whose spectra jump between adjacent
//! colours shows bands. Beside each strip: the largest CIEDE2000 between adjacent swatches
//! under that light.

use anyhow::{Context, Result, bail};
use clap::Args as ClapArgs;
use plotters::coord::Shift;
use plotters::prelude::*;
use tetraspec::color::{RgbSpace, hex_to_linear_srgb, srgb_decode};

use super::CompareArgs;
use super::style::{self, Figure, LIGHTS, Light, OutputArgs, drawing};
use crate::common::{BaseArgs, ViewingArgs, parse_triplet};

/// The most steps a ramp may have.
pub const MAX_STEPS: usize = 4000;

#[derive(ClapArgs)]
pub struct Args {
    /// The first colour: a hex sRGB colour (#rrggbb) or linear RGB of --space (R,G,B).
    #[arg(long, value_name = "COLOUR", allow_hyphen_values = true)]
    from: String,
    /// The last colour, in the same forms.
    #[arg(long, value_name = "COLOUR", allow_hyphen_values = true)]
    to: String,
    /// Equal steps from the first colour to the last.
    #[arg(long, value_name = "N", default_value_t = 400, value_parser = crate::common::count_in(1..=MAX_STEPS as u64))]
    steps: usize,
    /// The working space of R,G,B colours and of the steps.
    #[arg(long, default_value = "srgb", value_name = "SPACE")]
    space: String,
    /// R,G,B colours are sRGB transfer-encoded, not linear.
    #[arg(long)]
    encoded: bool,
    #[command(flatten)]
    out: OutputArgs,
    #[command(flatten)]
    compare: CompareArgs,
    #[command(flatten)]
    viewing: ViewingArgs,
    #[command(flatten)]
    base: BaseArgs,
}

/// A colour of `--from` or `--to` as linear RGB of `space`.
fn parse_colour(
    text: &str,
    what: &str,
    space: RgbSpace,
    encoded: bool,
    colorimeter: &tetraspec::cie::Colorimeter,
) -> Result<[f64; 3]> {
    if text.trim_start().starts_with('#') {
        let srgb = hex_to_linear_srgb(text).with_context(|| what.to_string())?;
        return Ok(colorimeter.xyz_to_rgb_color(space, colorimeter.rgb_to_xyz_color(RgbSpace::Srgb, srgb)));
    }
    let rgb = parse_triplet(text, what)?;
    Ok(if encoded { rgb.map(srgb_decode) } else { rgb })
}

/// One method's strip under each light, and its largest step there.
struct Strip {
    label: String,
    swatches: [Vec<RGBColor>; 3],
    max_step: [f64; 3],
}

struct RampFigure {
    title: String,
    strips: Vec<Strip>,
}

pub fn run(args: Args) -> Result<()> {
    args.out.check()?;
    if !(1..=MAX_STEPS).contains(&args.steps) {
        bail!("--steps {} must be from 1 to {MAX_STEPS}", args.steps);
    }
    let space: RgbSpace = args.space.parse()?;
    let colorimeter = args.viewing.colorimeter()?;
    let from = parse_colour(&args.from, "--from", space, args.encoded, &colorimeter)?;
    let to = parse_colour(&args.to, "--to", space, args.encoded, &colorimeter)?;
    let kinds = args.compare.kinds(&super::COMPARED);
    let methods = args.compare.methods(&kinds, &colorimeter, &args.base, space)?;
    let lights = Light::all(colorimeter.observer())?;
    let colours: Vec<[f64; 3]> = (0..=args.steps)
        .map(|j| {
            let t = j as f64 / args.steps as f64;
            std::array::from_fn(|k| from[k] + t * (to[k] - from[k]))
        })
        .collect();
    let mut strips = Vec::new();
    for method in &methods {
        let spectra = colours
            .iter()
            .map(|&rgb| Ok(method.answer_rgb(space, rgb)?.spectrum))
            .collect::<Result<Vec<_>>>()?;
        let swatches = std::array::from_fn(|l| spectra.iter().map(|s| lights[l].swatch(s)).collect());
        let max_step = std::array::from_fn(|l| {
            let c = &lights[l].colorimeter;
            let lab: Vec<_> = spectra.iter().map(|s| c.lab(c.xyz(s))).collect();
            lab.windows(2).map(|w| tetraspec::color::delta_e2000(w[0], w[1])).fold(0.0, f64::max)
        });
        strips.push(Strip { label: method.kind().name().to_string(), swatches, max_step });
    }
    let title = format!(
        "{} to {} in {} steps of linear {space}, matched under {} / {}",
        args.from,
        args.to,
        args.steps,
        colorimeter.illuminant().name(),
        colorimeter.observer()
    );
    style::save(&RampFigure { title, strips }, &args.out)
}

const LABEL_W: i32 = 110;
const VALUE_W: i32 = 170;
const STRIP_H: i32 = 40;
const ROW_H: i32 = 48;
const GROUP_H: i32 = 34;
const HEADER_H: i32 = 40;

impl Figure for RampFigure {
    fn default_size(&self) -> (u32, u32) {
        let rows = self.strips.len() as i32;
        (1200, (HEADER_H + 3 * (GROUP_H + rows * ROW_H) + 10) as u32)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let (w, _) = root.dim_in_pixel();
        let font = style::label_font();
        root.draw(&Text::new(self.title.as_str(), (10, 10), font.clone())).map_err(drawing)?;
        let strip_w = (w as i32 - LABEL_W - VALUE_W - 20).max(10);
        let rows = self.strips.len() as i32;
        for (l, light) in LIGHTS.iter().enumerate() {
            let y0 = HEADER_H + l as i32 * (GROUP_H + rows * ROW_H);
            root.draw(&Text::new(format!("under {light}"), (10, y0 + 6), style::title_font()))
                .map_err(drawing)?;
            for (r, strip) in self.strips.iter().enumerate() {
                let y = y0 + GROUP_H + r as i32 * ROW_H;
                root.draw(&Text::new(strip.label.as_str(), (10, y + STRIP_H / 2 - 8), font.clone()))
                    .map_err(drawing)?;
                let n = strip.swatches[l].len() as i32;
                for (i, colour) in strip.swatches[l].iter().enumerate() {
                    let (a, b) = (i as i32 * strip_w / n, (i as i32 + 1) * strip_w / n);
                    let rect = [(LABEL_W + a, y), (LABEL_W + b.max(a + 1), y + STRIP_H)];
                    root.draw(&Rectangle::new(rect, colour.filled())).map_err(drawing)?;
                }
                let text = format!("max step dE {:.3}", strip.max_step[l]);
                root.draw(&Text::new(text, (LABEL_W + strip_w + 10, y + STRIP_H / 2 - 8), font.clone()))
                    .map_err(drawing)?;
            }
        }
        Ok(())
    }
}
