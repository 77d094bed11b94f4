//! Options shared by the commands: illuminant and observer, base set, construction settings.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use clap::Args;
use tetraspec::base::{BaseSet, Bouguer, BouguerMode, SurfaceSpectra};
use tetraspec::cie::{Colorimeter, Illuminant, Observer};
use tetraspec::construct::{ConstructionSpace, Options, Upsampler};
use tetraspec::input::abbreviate;
use tetraspec::spectrum::read_spectra_csv;

/// Viewing conditions.
#[derive(Args, Clone, Debug)]
pub struct ViewingArgs {
    /// Illuminant: a CIE name (D65, D50, A, F2, F11, LED-B1, ...; see `tetraspec info`) or a
    /// CSV file holding one spectrum.
    #[arg(long, default_value = "D65")]
    pub illuminant: String,
    /// Observer: cie1931 (2 degree) or cie1964 (10 degree).
    #[arg(long, default_value = "cie1931")]
    pub observer: String,
}

impl ViewingArgs {
    pub fn colorimeter(&self) -> Result<Colorimeter> {
        let observer: Observer = self.observer.parse()?;
        let colorimeter = Colorimeter::new(illuminant(&self.illuminant)?, observer);
        colorimeter.with_context(|| format!("--illuminant {}", self.illuminant))
    }
}

/// A built-in illuminant by name, or the single spectrum of a CSV file.
pub fn illuminant(name: &str) -> Result<Illuminant> {
    if let Ok(builtin) = Illuminant::named(name) {
        return Ok(builtin);
    }
    let path = Path::new(name);
    if name.to_ascii_lowercase().ends_with(".csv") || path.is_file() {
        let table = read_spectra_csv(path)?;
        if table.len() != 1 {
            bail!("{name}: an illuminant file must hold exactly one spectrum, it holds {}", table.len());
        }
        // Named after the file, so that a column called `D65` cannot pass for the built-in one.
        return Ok(Illuminant::custom(format!("{name}:{}", table.names[0]), table.spectra[0].clone()));
    }
    Ok(Illuminant::named(name)?)
}

/// The base set and how the construction uses it.
#[derive(Args, Clone, Debug)]
pub struct BaseArgs {
    /// Add the reflectances of a CSV file to the base set (repeatable). Layout: a wavelength
    /// column and one column per spectrum, or one row per spectrum with wavelength headers.
    #[arg(long = "base", value_name = "FILE")]
    pub base: Vec<PathBuf>,
    /// Use only the --base files, not the embedded Munsell and TM-30 sets.
    #[arg(long)]
    pub no_default_base: bool,
    /// Bouguer generation: density (R^l), paper (10^(-l R)) or none [default: density].
    #[arg(long, value_name = "MODE")]
    pub bouguer: Option<String>,
    /// Bouguer path lengths, comma separated [default: 0.7,2].
    #[arg(long, value_name = "L,L,...")]
    pub bouguer_lengths: Option<String>,
    /// Space for octants and distances: xyz, lab, or a linear RGB space [default: rec2020].
    #[arg(long, value_name = "SPACE")]
    pub construction_space: Option<String>,
    /// Number of synthetic surface spectra (0: none) [default: 2000].
    #[arg(long, value_name = "N", value_parser = count_in(0..=100_000))]
    pub surface_spectra: Option<usize>,
    /// Steepness of the synthetic surface spectra [default: 80].
    #[arg(long, value_name = "K")]
    pub surface_steepness: Option<f64>,
    /// Answer only with the paper's five tetrahedra; map everything else.
    #[arg(long)]
    pub no_fallback: bool,
}

impl ViewingArgs {
    /// The file the illuminant is read from, when it is one.
    pub fn files(&self) -> Vec<&Path> {
        let p = Path::new(&self.illuminant);
        if p.is_file() { vec![p] } else { Vec::new() }
    }
}

impl BaseArgs {
    /// The files of the base set (`--base`).
    pub fn files(&self) -> Vec<&Path> {
        self.base.iter().map(PathBuf::as_path).collect()
    }

    /// The measured spectra: embedded sets and/or user files, duplicates removed.
    pub fn measured(&self) -> Result<BaseSet> {
        let mut base = if self.no_default_base { BaseSet::new() } else { BaseSet::measured_default() };
        for path in &self.base {
            base.extend(&BaseSet::from_csv(path)?);
        }
        base.dedup();
        if base.is_empty() {
            bail!("the base set is empty: give --base FILE, or drop --no-default-base");
        }
        Ok(base)
    }

    /// The Bouguer generation: the library's default for whatever is not given.
    pub fn bouguer(&self) -> Result<Bouguer> {
        let default = Bouguer::default();
        let mode = match &self.bouguer {
            Some(m) if m.eq_ignore_ascii_case("none") => return Ok(Bouguer::none()),
            Some(m) => m.parse::<BouguerMode>()?,
            None => default.mode,
        };
        let lengths = match &self.bouguer_lengths {
            Some(l) => {
                let lengths = parse_list(l).context("--bouguer-lengths")?;
                if lengths.len() > 16 {
                    bail!("--bouguer-lengths: {} lengths are too many (at most 16)", lengths.len());
                }
                lengths
            }
            None => default.lengths,
        };
        Ok(Bouguer::new(mode, lengths)?)
    }

    pub fn options(&self) -> Result<Options> {
        let space = match &self.construction_space {
            Some(s) => s.parse()?,
            None => ConstructionSpace::default(),
        };
        Ok(Options { space, fallback: !self.no_fallback, ..Options::default() })
    }

    /// The synthetic surface spectra: the library's default unless overridden.
    pub fn surface(&self) -> Result<SurfaceSpectra> {
        let default = SurfaceSpectra::default();
        let s = SurfaceSpectra {
            directions: self.surface_spectra.unwrap_or(default.directions),
            steepness: self.surface_steepness.unwrap_or(default.steepness),
        };
        if !(s.steepness.is_finite() && s.steepness > 0.0) {
            bail!("--surface-steepness must be a positive number");
        }
        if s.directions > 100_000 {
            bail!("--surface-spectra {} is too many (at most 100000)", s.directions);
        }
        Ok(s)
    }

    /// Adds the surface spectra (unless there are none) to `base`.
    pub fn add_surface(&self, base: &mut BaseSet, observer: Observer) -> Result<()> {
        let surface = self.surface()?;
        if surface.directions > 0 {
            base.add_synthetic("surface", surface.spectra(observer));
        }
        Ok(())
    }

    /// The upsampler for colours under `colorimeter`: measured spectra, their Bouguer
    /// generation, the surface spectra.
    pub fn upsampler(&self, colorimeter: &Colorimeter) -> Result<Upsampler> {
        let mut base = self.measured()?.with_bouguer(&self.bouguer()?);
        self.add_surface(&mut base, colorimeter.observer())?;
        Ok(Upsampler::new(base, colorimeter.clone(), self.options()?)?)
    }

    /// Whether every base option is left at its default.
    pub fn is_default(&self) -> bool {
        let BaseArgs {
            base,
            no_default_base,
            bouguer,
            bouguer_lengths,
            construction_space,
            surface_spectra,
            surface_steepness,
            no_fallback,
        } = self;
        base.is_empty()
            && !no_default_base
            && bouguer.is_none()
            && bouguer_lengths.is_none()
            && construction_space.is_none()
            && surface_spectra.is_none()
            && surface_steepness.is_none()
            && !no_fallback
    }

    /// A short description for reports.
    pub fn describe(&self) -> String {
        let mut parts = Vec::new();
        if !self.no_default_base {
            parts.push("munsell+tm30".to_string());
        }
        parts.extend(self.base.iter().map(|p| p.display().to_string()));
        let bouguer = match self.bouguer() {
            Ok(b) if b.lengths.is_empty() => "none".to_string(),
            Ok(b) => {
                format!("{} l={}", b.mode, b.lengths.iter().map(f64::to_string).collect::<Vec<_>>().join(","))
            }
            Err(_) => "?".to_string(),
        };
        let space = self.options().map_or_else(|_| "?".to_string(), |o| o.space.to_string());
        let surface = match self.surface() {
            Ok(s) if s.directions == 0 => "none".to_string(),
            Ok(s) => format!("{} k={}", s.directions, s.steepness),
            Err(_) => "?".to_string(),
        };
        format!("base {}, bouguer {bouguer}, surface {surface}, construction space {space}", parts.join("+"))
    }
}

/// The parser of a whole-number option within `range` (clap's error then names the range).
pub fn count_in(range: std::ops::RangeInclusive<u64>) -> clap::builder::RangedU64ValueParser<usize> {
    clap::builder::RangedU64ValueParser::new().range(range)
}

/// Longest echo of a user's value in an error.
pub use tetraspec::input::MAX_ECHO;

/// Comma-separated finite numbers.
pub fn parse_list(s: &str) -> Result<Vec<f64>> {
    s.split(',')
        .map(|p| {
            let p = p.trim();
            match p.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(v),
                _ => bail!("'{}' is not a finite number", abbreviate(p, MAX_ECHO)),
            }
        })
        .collect()
}

/// Three comma-separated finite numbers.
pub fn parse_triplet(s: &str, what: &str) -> Result<[f64; 3]> {
    let shown = abbreviate(s, MAX_ECHO);
    let v = parse_list(s).with_context(|| format!("{what} '{shown}'"))?;
    match v.as_slice() {
        &[a, b, c] => Ok([a, b, c]),
        _ => bail!("{what} '{shown}': expected 3 comma-separated numbers, got {}", v.len()),
    }
}
