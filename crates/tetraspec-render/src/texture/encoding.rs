//! How an image file's pixel values become linear RGB: its colour space and transfer
//! function, as the file says them.
//!
//! What is read, first found first (the order libpng and the browsers give them):
//!
//! - PNG: the `cICP` chunk (ITU-T H.273 code points), then an `iCCP` ICC profile, then the
//!   `sRGB` chunk, then `gAMA` and `cHRM`; without any, sRGB.
//! - JPEG: an embedded ICC profile; without one, sRGB.
//! - OpenEXR: the `chromaticities` attribute, values linear; without it, the Rec.709 (sRGB)
//!   primaries, as the OpenEXR standard has it.
//!
//! The spaces are those of [`RgbSpace`]; an encoding that is none of them is an error, for the
//! caller to give the space instead. An ICC profile is recognised by its content, not its
//! name: its colorants (D50-adapted, as ICC stores them) against each space's Bradford-adapted
//! primaries, its tone curves against the transfer functions below.

use std::fmt;

use glam::DMat3;
use tetraspec::color::{RgbSpace, Xyz, bradford, srgb_decode};

/// A transfer function, from encoded values in `[0, 1]` to linear ones.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Transfer {
    /// The sRGB curve (IEC 61966-2-1), also Display P3's.
    Srgb,
    /// The inverse of the Rec.709 camera curve (BT.709, BT.2020's SDR curve).
    Rec709,
    /// A pure power, `L = V^γ`, with the exponent given (2.2, Adobe RGB's 563/256, ...).
    Gamma(f64),
    /// Values that are linear already.
    Linear,
}

impl Transfer {
    /// The linear value of an encoded one (odd-symmetric for negative values, as
    /// [`srgb_decode`]).
    ///
    /// ```
    /// use tetraspec_render::texture::Transfer;
    ///
    /// assert_eq!(Transfer::Gamma(2.0).decode(0.5), 0.25);
    /// assert_eq!(Transfer::Linear.decode(0.5), 0.5);
    /// assert!((Transfer::Srgb.decode(0.5) - 0.214_041).abs() < 1e-6);
    /// ```
    pub fn decode(self, v: f64) -> f64 {
        match self {
            Transfer::Srgb => srgb_decode(v),
            Transfer::Rec709 => {
                let x = v.abs();
                let l = if x < 0.081 { x / 4.5 } else { ((x + 0.099) / 1.099).powf(1.0 / 0.45) };
                l.copysign(v)
            }
            Transfer::Gamma(g) => v.abs().powf(g).copysign(v),
            Transfer::Linear => v,
        }
    }
}

impl fmt::Display for Transfer {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Transfer::Srgb => f.write_str("sRGB curve"),
            Transfer::Rec709 => f.write_str("Rec.709 curve"),
            Transfer::Gamma(g) => write!(f, "gamma {}", (g * 1e4).round() / 1e4),
            Transfer::Linear => f.write_str("linear"),
        }
    }
}

/// How an image's pixel values become linear RGB, and what said so.
#[derive(Clone, Debug, PartialEq)]
pub struct ColorEncoding {
    /// The space of the linear RGB (primaries and white).
    pub space: RgbSpace,
    /// The transfer function of the stored values.
    pub transfer: Transfer,
    /// Where the encoding came from: `PNG sRGB chunk`, `PNG cICP 1/13/0/1`,
    /// `ICC profile 'Display P3'`, `EXR chromaticities`, `assumed` (a file that says nothing;
    /// `assumed: ...` for an OpenEXR file), `given` (the caller's override).
    pub source: String,
}

impl ColorEncoding {
    /// sRGB with the sRGB curve, taken for a PNG or JPEG file that says nothing.
    pub fn assumed_srgb() -> Self {
        ColorEncoding { space: RgbSpace::Srgb, transfer: Transfer::Srgb, source: "assumed".into() }
    }

    /// Whether the encoding is what a file that says nothing is taken to have, rather than
    /// what the file says.
    pub fn is_assumed(&self) -> bool {
        self.source.starts_with("assumed")
    }
}

impl fmt::Display for ColorEncoding {
    /// `display-p3, sRGB curve (ICC profile 'Display P3')`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}, {} ({})", self.space, self.transfer, self.source)
    }
}

/// The hint ending every refusal of an encoding.
const GIVE_SPACE: &str =
    "give the space to read it in (`tetraspec convert --space`, a texture's `space` in a scene)";

/// The supported space with these primaries and white (CIE xy, red, green, blue, white),
/// each within `0.002` of the space's.
pub fn space_of_chromaticities(xy: [[f64; 2]; 4]) -> Option<RgbSpace> {
    RgbSpace::ALL.into_iter().find(|space| {
        let [r, g, b] = space.primaries();
        let w = space.white();
        [r, g, b, w].iter().zip(&xy).all(|(c, p)| (c.x - p[0]).abs() < 2e-3 && (c.y - p[1]).abs() < 2e-3)
    })
}

fn format_xy(xy: [[f64; 2]; 4]) -> String {
    let f = |p: [f64; 2]| format!("({:.4}, {:.4})", p[0], p[1]);
    format!("red {}, green {}, blue {}, white {}", f(xy[0]), f(xy[1]), f(xy[2]), f(xy[3]))
}

fn unknown_chromaticities(what: &str, xy: [[f64; 2]; 4]) -> String {
    let aces = [[0.7347, 0.2653], [0.0, 1.0], [0.0001, -0.077], [0.32168, 0.33767]];
    let ap0 = xy.iter().zip(&aces).all(|(p, q)| (p[0] - q[0]).abs() < 2e-3 && (p[1] - q[1]).abs() < 2e-3);
    let which = if ap0 { " (ACES2065-1, AP0, which is not supported: convert it to ACEScg)" } else { "" };
    format!("{what} {}{which} are none of the supported spaces' ({}); {GIVE_SPACE}", format_xy(xy), names())
}

fn names() -> String {
    RgbSpace::ALL.map(|s| s.name()).join(", ")
}

/// The encoding of a PNG file from its header's chunks (see the module docs for the order).
pub fn png_encoding(info: &png::Info<'_>) -> Result<ColorEncoding, String> {
    if let Some(c) = info.coding_independent_code_points {
        return cicp_encoding(c);
    }
    if let Some(icc) = &info.icc_profile {
        return icc_encoding(icc);
    }
    if info.srgb.is_some() {
        return Ok(ColorEncoding {
            space: RgbSpace::Srgb,
            transfer: Transfer::Srgb,
            source: "PNG sRGB chunk".into(),
        });
    }
    let (gama, chrm) = (info.gama_chunk, info.chrm_chunk);
    if gama.is_none() && chrm.is_none() {
        return Ok(ColorEncoding::assumed_srgb());
    }
    let space = match chrm {
        None => RgbSpace::Srgb,
        Some(c) => {
            let f = |p: (png::ScaledFloat, png::ScaledFloat)| {
                [f64::from(p.0.into_scaled()) / 1e5, f64::from(p.1.into_scaled()) / 1e5]
            };
            let xy = [f(c.red), f(c.green), f(c.blue), f(c.white)];
            space_of_chromaticities(xy)
                .ok_or_else(|| unknown_chromaticities("PNG cHRM chromaticities", xy))?
        }
    };
    let transfer = match gama.map(png::ScaledFloat::into_scaled) {
        None => Transfer::Srgb,
        Some(0) => return Err(format!("PNG gAMA of 0 has no meaning; {GIVE_SPACE}")),
        Some(100_000) => Transfer::Linear,
        // 1/2.2 as PNG writes it: what sRGB-producing tools write for sRGB, read as its curve
        // where the primaries are sRGB's (or not given), as libpng and browsers do.
        Some(45_454..=45_456) if space == RgbSpace::Srgb => Transfer::Srgb,
        Some(g) => Transfer::Gamma(1e5 / f64::from(g)),
    };
    let source = match (gama, chrm) {
        (Some(g), Some(_)) => format!("PNG gAMA {:.5} and cHRM", f64::from(g.into_scaled()) / 1e5),
        (Some(g), None) => format!("PNG gAMA {:.5}", f64::from(g.into_scaled()) / 1e5),
        _ => "PNG cHRM".into(),
    };
    Ok(ColorEncoding { space, transfer, source })
}

/// The encoding of ITU-T H.273 code points (PNG's `cICP`).
pub fn cicp_encoding(c: png::CodingIndependentCodePoints) -> Result<ColorEncoding, String> {
    let source = format!(
        "PNG cICP {}/{}/{}/{}",
        c.color_primaries,
        c.transfer_function,
        c.matrix_coefficients,
        u8::from(c.is_video_full_range_image)
    );
    let space = match c.color_primaries {
        1 => RgbSpace::Srgb,
        9 => RgbSpace::Rec2020,
        12 => RgbSpace::DisplayP3,
        p => {
            return Err(format!(
                "{source}: colour primaries {p} are not supported (1 sRGB/Rec.709, 9 Rec.2020, 12 Display P3); {GIVE_SPACE}"
            ));
        }
    };
    let transfer = match c.transfer_function {
        13 => Transfer::Srgb,
        1 | 6 | 14 | 15 => Transfer::Rec709,
        8 => Transfer::Linear,
        4 => Transfer::Gamma(2.2),
        5 => Transfer::Gamma(2.8),
        16 => return Err(format!("{source}: PQ (HDR) values are not supported; {GIVE_SPACE}")),
        18 => return Err(format!("{source}: HLG (HDR) values are not supported; {GIVE_SPACE}")),
        t => return Err(format!("{source}: transfer characteristics {t} are not supported; {GIVE_SPACE}")),
    };
    if c.matrix_coefficients != 0 {
        return Err(format!("{source}: matrix coefficients must be 0 (RGB) in a PNG"));
    }
    if !c.is_video_full_range_image {
        return Err(format!("{source}: narrow-range values are not supported; {GIVE_SPACE}"));
    }
    Ok(ColorEncoding { space, transfer, source })
}

/// The D50 white of the ICC profile connection space.
const ICC_D50: Xyz = Xyz::new(0.9642, 1.0, 0.8249);

/// The text of an ICC description tag.
fn profile_text(t: &moxcms::ProfileText) -> String {
    match t {
        moxcms::ProfileText::PlainString(s) => s.clone(),
        moxcms::ProfileText::Localizable(v) => {
            v.iter().find(|l| l.language == "en").or(v.first()).map(|l| l.value.clone()).unwrap_or_default()
        }
        moxcms::ProfileText::Description(d) => {
            if d.ascii_string.is_empty() {
                d.unicode_string.clone()
            } else {
                d.ascii_string.clone()
            }
        }
    }
}

/// The value of an ICC tone curve at `x` in `[0, 1]` (ICC.1 `curv` and `para`), `None` for
/// a malformed one. Evaluated here in f64 rather than by moxcms's evaluators, whose fast
/// powers are off at 0.
fn curve_value(curve: &moxcms::ToneReprCurve, x: f64) -> Option<f64> {
    let pow = |base: f64, g: f64| if base <= 0.0 { 0.0 } else { base.powf(g) };
    match curve {
        moxcms::ToneReprCurve::Lut(l) => match l.len() {
            0 => Some(x),
            1 => Some(pow(x, f64::from(l[0]) / 256.0)),
            n => {
                let t = x.clamp(0.0, 1.0) * (n - 1) as f64;
                let i = (t.floor() as usize).min(n - 2);
                let (a, b) = (f64::from(l[i]) / 65535.0, f64::from(l[i + 1]) / 65535.0);
                Some(a + (t - i as f64) * (b - a))
            }
        },
        moxcms::ToneReprCurve::Parametric(p) => {
            let p: Vec<f64> = p.iter().map(|&v| f64::from(v)).collect();
            match p[..] {
                [g] => Some(pow(x, g)),
                [g, a, b] => Some(if x >= -b / a { pow(a * x + b, g) } else { 0.0 }),
                [g, a, b, c] => Some(if x >= -b / a { pow(a * x + b, g) + c } else { c }),
                [g, a, b, c, d] => Some(if x >= d { pow(a * x + b, g) } else { c * x }),
                [g, a, b, c, d, e, f] => Some(if x >= d { pow(a * x + b, g) + e } else { c * x + f }),
                _ => None,
            }
        }
    }
}

/// The transfer function a tone curve is, within `1e-3` (linear) at 65 points; `None` for
/// a curve that is none of them.
fn classify_curve(curve: &moxcms::ToneReprCurve) -> Option<Transfer> {
    let samples: Vec<f64> =
        (0..=64).map(|i| curve_value(curve, f64::from(i) / 64.0)).collect::<Option<_>>()?;
    // The exponent of a pure power where the curve states it, estimated from its middle
    // otherwise (a sampled curve).
    let gamma = match curve {
        moxcms::ToneReprCurve::Lut(l) if l.len() == 1 => f64::from(l[0]) / 256.0,
        moxcms::ToneReprCurve::Parametric(p) if p.len() == 1 => f64::from(p[0]),
        _ => samples[32].ln() / 0.5_f64.ln(),
    };
    let mut candidates = vec![Transfer::Linear, Transfer::Srgb, Transfer::Rec709];
    if gamma.is_finite() && gamma > 0.0 {
        candidates.push(Transfer::Gamma(gamma));
    }
    candidates
        .into_iter()
        .find(|t| samples.iter().enumerate().all(|(i, &v)| (v - t.decode(i as f64 / 64.0)).abs() < 1e-3))
}

/// The encoding of an ICC profile, recognised by its content (see the module docs).
pub fn icc_encoding(bytes: &[u8]) -> Result<ColorEncoding, String> {
    let profile = moxcms::ColorProfile::new_from_slice(bytes)
        .map_err(|e| format!("cannot read the embedded ICC profile ({e}); {GIVE_SPACE}"))?;
    let name = profile.description.as_ref().map(profile_text).unwrap_or_default();
    let name = tetraspec::input::abbreviate(name.trim(), 80);
    let source = format!("ICC profile '{name}'");
    let unknown = |why: &str| format!("unknown ICC profile '{name}': {why}; {GIVE_SPACE}");
    if profile.pcs != moxcms::DataColorSpace::Xyz {
        return Err(unknown("its connection space is not XYZ"));
    }
    match profile.color_space {
        moxcms::DataColorSpace::Gray => {
            // Grey is neutral in every D65 space: only the curve matters.
            let curve = profile.gray_trc.as_ref().ok_or_else(|| unknown("it has no grey tone curve"))?;
            let transfer =
                classify_curve(curve).ok_or_else(|| unknown("its tone curve is no supported one"))?;
            Ok(ColorEncoding { space: RgbSpace::Srgb, transfer, source })
        }
        moxcms::DataColorSpace::Rgb => {
            let (Some(r), Some(g), Some(b)) = (&profile.red_trc, &profile.green_trc, &profile.blue_trc)
            else {
                return Err(unknown("it has no tone curves (a table-based profile)"));
            };
            let col = |c: moxcms::Xyzd| glam::DVec3::new(c.x, c.y, c.z);
            let colorants = DMat3::from_cols(
                col(profile.red_colorant),
                col(profile.green_colorant),
                col(profile.blue_colorant),
            );
            let space = RgbSpace::ALL
                .into_iter()
                .find(|s| {
                    let want = bradford(s.nominal_white(), ICC_D50) * s.nominal_rgb_to_xyz();
                    (want - colorants).to_cols_array().iter().all(|d| d.abs() < 3e-3)
                })
                .ok_or_else(|| {
                    unknown(&format!("its primaries are none of the supported spaces' ({})", names()))
                })?;
            let curves = [r, g, b].map(classify_curve);
            let transfer = match curves {
                [Some(a), Some(b), Some(c)] if a == b && b == c => a,
                _ => {
                    return Err(unknown(
                        "its tone curves are no supported one (sRGB, Rec.709, a pure gamma, linear)",
                    ));
                }
            };
            Ok(ColorEncoding { space, transfer, source })
        }
        other => Err(unknown(&format!("its colour space is {other:?}, not RGB or grey"))),
    }
}

/// The encoding of an OpenEXR file from its `chromaticities` attribute (`None` where it has
/// none: the Rec.709 primaries).
pub fn exr_encoding(
    chromaticities: Option<&exr::meta::attribute::Chromaticities>,
) -> Result<ColorEncoding, String> {
    let Some(c) = chromaticities else {
        return Ok(ColorEncoding {
            space: RgbSpace::Srgb,
            transfer: Transfer::Linear,
            source: "assumed: OpenEXR without chromaticities is Rec.709".into(),
        });
    };
    let f = |v: exr::math::Vec2<f32>| [f64::from(v.0), f64::from(v.1)];
    let xy = [f(c.red), f(c.green), f(c.blue), f(c.white)];
    let space =
        space_of_chromaticities(xy).ok_or_else(|| unknown_chromaticities("EXR chromaticities", xy))?;
    Ok(ColorEncoding { space, transfer: Transfer::Linear, source: "EXR chromaticities".into() })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn transfers_decode_their_curves() {
        assert_eq!(Transfer::Srgb.decode(0.5), srgb_decode(0.5));
        // Rec.709: 0.081 is 4.5 x 0.018, where its two pieces meet.
        assert!((Transfer::Rec709.decode(0.081) - 0.018).abs() < 1e-4);
        assert!((Transfer::Rec709.decode(1.0) - 1.0).abs() < 1e-12);
        assert!((Transfer::Rec709.decode(0.5) - 0.259_589).abs() < 1e-6);
        assert_eq!(Transfer::Gamma(2.2).decode(-0.5), -(0.5_f64.powf(2.2)));
        assert_eq!(Transfer::Linear.decode(-3.0), -3.0);
    }

    #[test]
    fn icc_profiles_are_recognised_by_content() {
        let cases = [
            (moxcms::ColorProfile::new_srgb(), RgbSpace::Srgb, Transfer::Srgb),
            (moxcms::ColorProfile::new_display_p3(), RgbSpace::DisplayP3, Transfer::Srgb),
            (moxcms::ColorProfile::new_bt2020(), RgbSpace::Rec2020, Transfer::Rec709),
            (moxcms::ColorProfile::new_adobe_rgb(), RgbSpace::AdobeRgb, Transfer::Gamma(2.19921875)),
            (moxcms::ColorProfile::new_aces_cg_linear(), RgbSpace::AcesCg, Transfer::Linear),
        ];
        for (profile, space, transfer) in cases {
            let mut profile = profile;
            // The name is not what decides.
            profile.description = Some(moxcms::ProfileText::PlainString("some name".into()));
            let e = icc_encoding(&profile.encode().unwrap()).unwrap();
            assert_eq!((e.space, e.transfer), (space, transfer), "{space}");
            assert_eq!(e.source, "ICC profile 'some name'");
        }
        let e = icc_encoding(&moxcms::ColorProfile::new_gray_with_gamma(2.2).encode().unwrap()).unwrap();
        assert_eq!((e.space, e.transfer), (RgbSpace::Srgb, Transfer::Gamma(2.19921875)));
    }

    #[test]
    fn widespread_profiles_with_their_rounded_colorants_and_sampled_curves_are_recognised() {
        let xyz = |x, y, z| moxcms::Xyzd { x, y, z };
        // The colorants of HP's "sRGB IEC61966-2.1" (to 4 decimals) with a 1024-entry sampled
        // sRGB curve, and of Apple's "Display P3" with its parametric sRGB curve.
        let mut hp = moxcms::ColorProfile::new_srgb();
        hp.red_colorant = xyz(0.4361, 0.2225, 0.0139);
        hp.green_colorant = xyz(0.3851, 0.7169, 0.0971);
        hp.blue_colorant = xyz(0.1431, 0.0606, 0.7141);
        let lut: Vec<u16> =
            (0..1024).map(|i| (srgb_decode(f64::from(i) / 1023.0) * 65535.0).round() as u16).collect();
        for trc in [&mut hp.red_trc, &mut hp.green_trc, &mut hp.blue_trc] {
            *trc = Some(moxcms::ToneReprCurve::Lut(lut.clone()));
        }
        let e = icc_encoding(&hp.encode().unwrap()).unwrap();
        assert_eq!((e.space, e.transfer), (RgbSpace::Srgb, Transfer::Srgb));
        let mut apple = moxcms::ColorProfile::new_display_p3();
        apple.red_colorant = xyz(0.5151, 0.2412, -0.0011);
        apple.green_colorant = xyz(0.2919, 0.6922, 0.0419);
        apple.blue_colorant = xyz(0.1571, 0.0666, 0.7841);
        let curve = moxcms::ToneReprCurve::Parametric(vec![2.4, 0.948, 0.052, 0.0774, 0.0405]);
        for trc in [&mut apple.red_trc, &mut apple.green_trc, &mut apple.blue_trc] {
            *trc = Some(curve.clone());
        }
        let e = icc_encoding(&apple.encode().unwrap()).unwrap();
        assert_eq!((e.space, e.transfer), (RgbSpace::DisplayP3, Transfer::Srgb));
        // A curve that is a gamma 1.8 is read as one; three curves that differ are refused.
        let mut mac = moxcms::ColorProfile::new_srgb();
        mac.red_trc = Some(moxcms::curve_from_gamma(1.8));
        mac.green_trc = mac.red_trc.clone();
        mac.blue_trc = mac.red_trc.clone();
        assert_eq!(icc_encoding(&mac.encode().unwrap()).unwrap().transfer, Transfer::Gamma(461.0 / 256.0));
        mac.blue_trc = Some(moxcms::curve_from_gamma(2.2));
        assert!(
            icc_encoding(&mac.encode().unwrap()).unwrap_err().contains("tone curves are no supported one")
        );
    }

    #[test]
    fn unknown_icc_profiles_are_refused_with_their_name() {
        for profile in [
            moxcms::ColorProfile::new_pro_photo_rgb(),
            moxcms::ColorProfile::new_aces_aces_2065_1_linear(),
            moxcms::ColorProfile::new_dci_p3(),
        ] {
            let name = profile.description.as_ref().map(profile_text).unwrap();
            let e = icc_encoding(&profile.encode().unwrap()).unwrap_err();
            assert!(e.starts_with(&format!("unknown ICC profile '{name}': its primaries")), "{e}");
            assert!(e.contains("--space"), "{e}");
        }
        // The right primaries with a curve that is no supported one: PQ.
        let e = icc_encoding(&moxcms::ColorProfile::new_display_p3_pq().encode().unwrap()).unwrap_err();
        assert!(e.contains("tone curves are no supported one"), "{e}");
        let e = icc_encoding(b"not a profile").unwrap_err();
        assert!(e.starts_with("cannot read the embedded ICC profile"), "{e}");
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(2000))]
        /// A damaged profile (bytes changed, the end cut off) is read or refused, never a panic.
        #[test]
        fn damaged_icc_profiles_are_refused_or_read(
            edits in proptest::collection::vec((0..600_usize, proptest::prelude::any::<u8>()), 1..8),
            keep in 0..700_usize,
        ) {
            let mut bytes = moxcms::ColorProfile::new_display_p3().encode().unwrap();
            for (at, v) in edits {
                let n = bytes.len();
                bytes[at % n] = v;
            }
            bytes.truncate(keep.max(1));
            let _ = icc_encoding(&bytes);
        }
    }

    #[test]
    fn cicp_code_points() {
        let c = |p, t, m, full| png::CodingIndependentCodePoints {
            color_primaries: p,
            transfer_function: t,
            matrix_coefficients: m,
            is_video_full_range_image: full,
        };
        let e = cicp_encoding(c(12, 13, 0, true)).unwrap();
        assert_eq!(
            (e.space, e.transfer, e.source.as_str()),
            (RgbSpace::DisplayP3, Transfer::Srgb, "PNG cICP 12/13/0/1")
        );
        assert_eq!(cicp_encoding(c(9, 8, 0, true)).unwrap().transfer, Transfer::Linear);
        assert_eq!(cicp_encoding(c(1, 1, 0, true)).unwrap().transfer, Transfer::Rec709);
        for (bad, why) in [
            (c(9, 16, 0, true), "PQ"),
            (c(9, 18, 0, true), "HLG"),
            (c(5, 13, 0, true), "primaries 5"),
            (c(1, 13, 1, true), "matrix"),
            (c(1, 13, 0, false), "narrow-range"),
        ] {
            let e = cicp_encoding(bad).unwrap_err();
            assert!(e.contains(why), "{e}");
        }
    }

    #[test]
    fn chromaticities_pick_the_nearest_space_within_tolerance() {
        let of = |s: RgbSpace| {
            let [r, g, b] = s.primaries();
            let w = s.white();
            [[r.x, r.y], [g.x, g.y], [b.x, b.y], [w.x, w.y]]
        };
        for s in RgbSpace::ALL {
            assert_eq!(space_of_chromaticities(of(s)), Some(s));
            let mut off = of(s);
            off[1][0] += 0.01;
            assert_eq!(space_of_chromaticities(off), None, "{s}");
        }
        let ap0 = [[0.7347, 0.2653], [0.0, 1.0], [0.0001, -0.077], [0.32168, 0.33767]];
        assert!(unknown_chromaticities("EXR chromaticities", ap0).contains("ACES2065-1"));
    }
}
