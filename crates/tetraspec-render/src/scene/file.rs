//! The TOML scene format (documented in `docs/scenes.md`).
//!
//! Errors name the file, the line, and the field: unknown fields, wrong types and bad numbers
//! are caught while parsing (with the line of the offending value), everything else (a
//! missing texture, an unknown material, a negative radius) while building, with the line of
//! the table it is in.

use std::cell::RefCell;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::{Affine3A, Mat3A, Vec2, Vec3, Vec3A};
use serde::Deserialize;
use tetraspec::color::{RgbSpace, hex_to_linear_srgb};
use tetraspec::construct::Upsampler;
use tetraspec::methods::{Method, MethodKind, Recipe, RgbToSpectrum};
use tetraspec::tables::{self, Expected};
use toml::Spanned;

use crate::camera::Camera;
use crate::error::{Error, Result};
use crate::geometry::{Disk, Primitive, Quad, Shape, Sphere, Triangle};
use crate::integrator::Integrator;
use crate::material::{Grating, Material, Metal, Reflectance, grating};
use crate::scene::{EmitterSpec, Scene, Settings};
use crate::spectral::{self, Spd};
use crate::texture::Texture;

/// Largest image side accepted.
pub const MAX_RESOLUTION: u32 = 16384;
/// Most pixels of an image (the film keeps a sum per pixel).
pub const MAX_PIXELS: u64 = 1 << 26;
/// Most primitives of a scene (the BVH holds up to 2^27).
pub const MAX_PRIMITIVES: usize = 1 << 26;
/// Largest magnitude of a length or coordinate in a scene (positions, radii, translations,
/// scales, matrix entries): far beyond any scene, and small enough that squares and sums of
/// them stay accurate in `f32`.
pub const MAX_LENGTH: f32 = 1e6;
/// Largest magnitude of a rotation angle, in degrees.
pub const MAX_ANGLE: f32 = 360.0;
/// Largest RGB component of a colour or an emission.
pub const MAX_RGB: f32 = 1e6;
/// Largest `scale` of an emission.
pub const MAX_EMISSION_SCALE: f32 = 1e12;
/// Longest path accepted (`max_depth`, `rr_depth`).
pub const MAX_DEPTH: u32 = 1000;
/// Most samples per pixel accepted.
pub const MAX_SPP: u32 = 1_000_000;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneFile {
    #[serde(default)]
    render: Option<Spanned<RenderSpec>>,
    camera: Spanned<CameraSpec>,
    #[serde(default)]
    background: Option<Spanned<EmissionSpec>>,
    #[serde(default)]
    materials: HashMap<String, Spanned<MaterialSpec>>,
    #[serde(default)]
    shapes: Vec<Spanned<ShapeSpec>>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RenderSpec {
    width: Option<u32>,
    height: Option<u32>,
    spp: Option<u32>,
    max_depth: Option<u32>,
    rr_depth: Option<u32>,
    seed: Option<u64>,
    integrator: Option<String>,
    table: Option<String>,
    method: Option<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CameraSpec {
    position: [f32; 3],
    look_at: [f32; 3],
    #[serde(default = "default_up")]
    up: [f32; 3],
    fov: f32,
}

fn default_up() -> [f32; 3] {
    [0.0, 1.0, 0.0]
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct EmissionSpec {
    illuminant: Option<String>,
    blackbody: Option<f64>,
    rgb: Option<[f32; 3]>,
    spectrum: Option<String>,
    #[serde(default = "one")]
    scale: f32,
    #[serde(default)]
    two_sided: bool,
}

fn one() -> f32 {
    1.0
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields, rename_all = "lowercase")]
enum MaterialType {
    Diffuse,
    Mirror,
    Conductor,
    Grating,
    Black,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct MaterialSpec {
    #[serde(rename = "type")]
    kind: MaterialType,
    rgb: Option<[f32; 3]>,
    hex: Option<String>,
    reflectance: Option<f32>,
    spectrum: Option<String>,
    named: Option<String>,
    texture: Option<String>,
    space: Option<String>,
    metal: Option<String>,
    pitch_um: Option<f32>,
    pit_depth_nm: Option<f32>,
    duty: Option<f32>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields, rename_all = "lowercase")]
enum ShapeType {
    Rectangle,
    Cube,
    Sphere,
    Disk,
    Mesh,
}

#[derive(Deserialize)]
#[serde(untagged)]
enum Scale {
    Uniform(f32),
    Axes([f32; 3]),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ShapeSpec {
    #[serde(rename = "type")]
    kind: ShapeType,
    material: Option<String>,
    emission: Option<EmissionSpec>,
    to_world: Option<[[f32; 4]; 4]>,
    translate: Option<[f32; 3]>,
    rotate_x: Option<f32>,
    rotate_y: Option<f32>,
    rotate_z: Option<f32>,
    scale: Option<Scale>,
    center: Option<[f32; 3]>,
    radius: Option<f32>,
    normal: Option<[f32; 3]>,
    inner_radius: Option<f32>,
    file: Option<String>,
}

/// Reads a scene file; relative paths in it are relative to its folder.
pub fn read(path: &Path) -> Result<Scene> {
    let text = tetraspec::input::read_text(path)?;
    parse(&text, path)
}

/// Parses a scene from its text; `path` names it in errors and anchors relative paths.
pub fn parse(text: &str, path: &Path) -> Result<Scene> {
    let ctx = Context {
        text,
        path,
        dir: path.parent().map(Path::to_path_buf).unwrap_or_default(),
        inputs: RefCell::new(vec![path.to_path_buf()]),
        warnings: RefCell::new(Vec::new()),
    };
    let file: SceneFile = toml::from_str(text).map_err(|e| ctx.parse_error(&e))?;
    let mut scene = ctx.build(file)?;
    scene.set_inputs(ctx.inputs.into_inner());
    scene.set_warnings(ctx.warnings.into_inner());
    Ok(scene)
}

struct Context<'a> {
    text: &'a str,
    path: &'a Path,
    dir: PathBuf,
    /// Every file the scene names, for the command line to keep its outputs off them.
    inputs: RefCell<Vec<PathBuf>>,
    /// What the scene asks for that is rendered otherwise (colours no reflectance has).
    warnings: RefCell<Vec<String>>,
}

impl Context<'_> {
    fn line_of(&self, byte: usize) -> usize {
        self.text[..byte.min(self.text.len())].bytes().filter(|&b| b == b'\n').count() + 1
    }

    fn err(&self, message: String) -> Error {
        Error::Scene { path: self.path.display().to_string(), message }
    }

    /// An error at the table spanning `span`, in field `field`.
    fn at(
        &self,
        span: &std::ops::Range<usize>,
        table: &str,
        field: &str,
        message: impl std::fmt::Display,
    ) -> Error {
        let line = self.line_of(span.start);
        let place = if field.is_empty() { table.to_string() } else { format!("{table}.{field}") };
        self.err(format!("line {line}: {place}: {message}"))
    }

    fn parse_error(&self, e: &toml::de::Error) -> Error {
        let message = e.message().trim().to_string();
        match e.span() {
            Some(span) => {
                let line = self.line_of(span.start);
                let text_line = self.text.lines().nth(line - 1).unwrap_or("");
                let field = text_line
                    .split('=')
                    .next()
                    .map(str::trim)
                    .filter(|k| text_line.contains('=') && !k.is_empty());
                match field {
                    Some(f) => self.err(format!("line {line}: field `{f}`: {message}")),
                    None => self.err(format!("line {line}: {message}")),
                }
            }
            None => self.err(message),
        }
    }

    /// Fails on the first field that is `present` but not `allowed` for this type of `what`.
    fn refuse_others(
        &self,
        present: &[(&str, bool)],
        allowed: &[&str],
        span: &std::ops::Range<usize>,
        name: &str,
        what: &str,
    ) -> Result<()> {
        match present.iter().find(|(f, p)| *p && !allowed.contains(f)) {
            Some((f, _)) => Err(self.at(span, name, f, format!("does not apply to this type of {what}"))),
            None => Ok(()),
        }
    }

    fn resolve(&self, p: &str) -> PathBuf {
        let p = Path::new(p);
        let p = if p.is_absolute() { p.to_path_buf() } else { self.dir.join(p) };
        self.inputs.borrow_mut().push(p.clone());
        p
    }

    fn build(&self, file: SceneFile) -> Result<Scene> {
        let (render, rspan) = match file.render {
            Some(r) => {
                let span = r.span();
                (r.into_inner(), span)
            }
            None => (RenderSpec::default(), 0..0),
        };
        let defaults = Settings::default();
        let settings = Settings {
            spp: render.spp.unwrap_or(defaults.spp),
            max_depth: render.max_depth.unwrap_or(defaults.max_depth),
            rr_depth: render.rr_depth.unwrap_or(defaults.rr_depth),
            seed: render.seed.unwrap_or(defaults.seed),
            integrator: match render.integrator.as_deref() {
                None => defaults.integrator,
                Some(name) => Integrator::from_name(name).ok_or_else(|| {
                    self.at(
                        &rspan,
                        "render",
                        "integrator",
                        format!("unknown integrator `{name}` (known: path, bdpt)"),
                    )
                })?,
            },
        };
        let (width, height) = (render.width.unwrap_or(256), render.height.unwrap_or(256));
        for (field, v, lo, hi) in [
            ("spp", settings.spp, 1, MAX_SPP),
            ("max_depth", settings.max_depth, 1, MAX_DEPTH),
            ("rr_depth", settings.rr_depth, 0, MAX_DEPTH),
            ("width", width, 1, MAX_RESOLUTION),
            ("height", height, 1, MAX_RESOLUTION),
        ] {
            if !(lo..=hi).contains(&v) {
                return Err(self.at(&rspan, "render", field, format!("must be from {lo} to {hi}")));
            }
        }
        if width > MAX_RESOLUTION || height > MAX_RESOLUTION {
            return Err(self.at(
                &rspan,
                "render",
                "width",
                format!("the image may be at most {MAX_RESOLUTION} pixels on a side"),
            ));
        }
        if u64::from(width) * u64::from(height) > MAX_PIXELS {
            return Err(self.at(
                &rspan,
                "render",
                "width",
                format!("the image may have at most {MAX_PIXELS} pixels"),
            ));
        }
        let table = self.reflectance_table(&render, &rspan)?;

        let cspan = file.camera.span();
        let cam = file.camera.into_inner();
        let (position, look_at, up) = (vec3(cam.position), vec3(cam.look_at), vec3(cam.up));
        if !(cam.fov > 0.0 && cam.fov < 180.0) {
            return Err(self.at(&cspan, "camera", "fov", "must be between 0 and 180 degrees"));
        }
        for (field, v) in [("position", position), ("look_at", look_at), ("up", up)] {
            if !within(v, MAX_LENGTH) {
                return Err(self.at(&cspan, "camera", field, LENGTHS));
            }
        }
        let Some(view) = (look_at - position).try_normalize() else {
            return Err(self.at(&cspan, "camera", "look_at", "must be a point other than the position"));
        };
        if view.cross(up.normalize_or_zero()).length() < 1e-6 {
            return Err(self.at(&cspan, "camera", "up", "must not be parallel to the viewing direction"));
        }
        let camera = Camera::new(position, look_at, up, cam.fov, width, height);

        let background = match file.background {
            Some(b) => {
                let span = b.span();
                let b = b.into_inner();
                if b.two_sided {
                    return Err(self.at(
                        &span,
                        "background",
                        "two_sided",
                        "does not apply to the background",
                    ));
                }
                Some(self.emission(&b, &span, "background", table.as_ref())?.0)
            }
            None => None,
        };

        let mut names: Vec<&String> = file.materials.keys().collect();
        names.sort();
        let mut materials = Vec::new();
        let mut index = HashMap::new();
        for name in names {
            let spec = &file.materials[name];
            let m = self.material(spec.get_ref(), &spec.span(), &format!("materials.{name}"), &table)?;
            index.insert(name.clone(), materials.len() as u32);
            materials.push(m);
        }
        let black = materials.len() as u32;
        materials.push(Material::Black);

        let mut prims = Vec::new();
        let mut emitters = Vec::new();
        for (i, spanned) in file.shapes.iter().enumerate() {
            let span = spanned.span();
            let s = spanned.get_ref();
            let table_name = format!("shapes[{i}]");
            let material = match &s.material {
                Some(m) => *index.get(m).ok_or_else(|| {
                    self.at(&span, &table_name, "material", format!("no material named `{m}` in [materials]"))
                })?,
                None if s.emission.is_some() => black,
                None => {
                    return Err(self.at(
                        &span,
                        &table_name,
                        "material",
                        "missing (every shape that does not emit needs one)",
                    ));
                }
            };
            if matches!(materials[material as usize], Material::Grating(_))
                && !matches!(s.kind, ShapeType::Disk)
            {
                return Err(self.at(
                    &span,
                    &table_name,
                    "material",
                    "a grating's tracks are around a disk's centre: use it on a disk",
                ));
            }
            let first = prims.len();
            for shape in self.shapes(s, &span, &table_name)? {
                prims.push(Primitive { shape, material, emitter: None });
            }
            if let Some(e) = &s.emission {
                let (radiance, two_sided) =
                    self.emission(e, &span, &format!("{table_name}.emission"), table.as_ref())?;
                if prims[first..].iter().any(|p| !(p.shape.area().is_finite() && p.shape.area() > 0.0)) {
                    return Err(self.at(
                        &span,
                        &table_name,
                        "emission",
                        "an emitter needs a finite, non-zero area",
                    ));
                }
                for p in first..prims.len() {
                    emitters.push(EmitterSpec { primitive: p, radiance: radiance.clone(), two_sided });
                }
            }
        }
        if prims.len() > MAX_PRIMITIVES {
            return Err(self.err(format!(
                "the scene has {} primitives; at most {MAX_PRIMITIVES} are supported",
                prims.len()
            )));
        }
        if prims.is_empty() {
            return Err(self.err("the scene has no [[shapes]]".into()));
        }
        Ok(Scene::new(prims, materials, emitters, background, camera, settings))
    }

    fn reflectance(
        &self,
        m: &MaterialSpec,
        span: &std::ops::Range<usize>,
        name: &str,
        table: &Arc<dyn RgbToSpectrum>,
        default: Option<f32>,
    ) -> Result<Reflectance> {
        let given = [
            m.rgb.is_some(),
            m.hex.is_some(),
            m.reflectance.is_some(),
            m.spectrum.is_some(),
            m.named.is_some(),
            m.texture.is_some(),
        ];
        const ONE_OF: &str = "`rgb`, `hex`, `reflectance`, `spectrum`, `named`, `texture`";
        match given.iter().filter(|&&g| g).count() {
            0 => {
                return default
                    .map(|v| Reflectance::Spectrum(Spd::constant(v)))
                    .ok_or_else(|| self.at(span, name, "", format!("needs one of {ONE_OF}")));
            }
            1 => {}
            _ => return Err(self.at(span, name, "", format!("give only one of {ONE_OF}"))),
        }
        if m.space.is_some() && m.texture.is_none() {
            return Err(self.at(span, name, "space", "says how to read a `texture`: give it with one"));
        }
        if let Some(rgb) = m.rgb {
            if rgb.iter().any(|v| !(0.0..=MAX_RGB).contains(v)) {
                return Err(self.at(span, name, "rgb", format!("components must be from 0 to {MAX_RGB:e}")));
            }
            return Ok(self.rgb_reflectance(rgb, table.as_ref(), name, "rgb"));
        }
        if let Some(hex) = &m.hex {
            let mut rgb = hex_to_linear_srgb(hex).map_err(|e| self.at(span, name, "hex", e))?;
            // A hex colour is sRGB whatever the table's space: convert it to that space.
            if table.space() != RgbSpace::Srgb {
                let c = crate::film::colorimeter();
                rgb = c.xyz_to_rgb_color(table.space(), c.rgb_to_xyz_color(RgbSpace::Srgb, rgb));
            }
            return Ok(self.rgb_reflectance(rgb.map(|v| v as f32), table.as_ref(), name, "hex"));
        }
        if let Some(v) = m.reflectance {
            if !(0.0..=1.0).contains(&v) {
                return Err(self.at(span, name, "reflectance", "must be between 0 and 1"));
            }
            return Ok(Reflectance::Spectrum(Spd::constant(v)));
        }
        if let Some(f) = &m.spectrum {
            let s = self.spectrum_file(f, span, name, "spectrum")?;
            if s.values().iter().any(|v| !(0.0..=1.0).contains(v)) {
                return Err(self.at(
                    span,
                    name,
                    "spectrum",
                    format!("{f}: a reflectance must stay between 0 and 1"),
                ));
            }
            return Ok(Reflectance::Spectrum(s));
        }
        if let Some(n) = &m.named {
            return named_reflectance(n).map(|s| Reflectance::Spectrum(Spd::from_spectrum(&s))).ok_or_else(
                || {
                    let hint = "Munsell names like `5R 4/14`, TM-30 names like `tm30_0042`";
                    self.at(
                        span,
                        name,
                        "named",
                        format!("no embedded measured spectrum named `{n}` ({hint})"),
                    )
                },
            );
        }
        let t = m.texture.as_deref().unwrap_or_default();
        let assume = m
            .space
            .as_deref()
            .map(str::parse::<RgbSpace>)
            .transpose()
            .map_err(|e| self.at(span, name, "space", e))?;
        // The texels are taken in the table's space: the file's colours are converted to it.
        let (texture, _, overridden) = Texture::read_in(&self.resolve(t), table.space(), assume)
            .map_err(|e| self.at(span, name, "texture", e))?;
        if let (Some(space), Some(tag)) = (assume, overridden) {
            self.warnings.borrow_mut().push(format!(
                "material '{name}': texture {t} is read as {space} (its `space`), not as the file says: {tag}"
            ));
        }
        let outside = texture.texels().iter().filter(|&&c| !tetraspec::tables::inside_cube(c)).count();
        if outside > 0 {
            self.warnings.borrow_mut().push(format!(
                "material '{name}': {outside} of {} texels of texture {t} lie outside the unit cube of {}; \
                 they are rendered with the nearest colours a reflectance can have",
                texture.texels().len(),
                table.space()
            ));
        }
        Ok(Reflectance::Texture { texture: Arc::new(texture), table: table.clone() })
    }

    /// The reflectance of a material's constant colour, with a warning when no reflectance
    /// has that colour and the table brought it onto what one can have.
    fn rgb_reflectance(
        &self,
        rgb: [f32; 3],
        table: &dyn RgbToSpectrum,
        name: &str,
        field: &str,
    ) -> Reflectance {
        let mut s = [0.0; tetraspec::spectrum::SAMPLES];
        if table.spectrum_mapped(rgb, &mut s) {
            self.warnings.borrow_mut().push(format!(
                "material '{name}': {field} {rgb:?} (linear {}) is a colour no reflectance has; it is rendered \
                 with the nearest one a reflectance can have",
                table.space()
            ));
        }
        Reflectance::Spectrum(Spd::new(s))
    }

    fn spectrum_file(&self, f: &str, span: &std::ops::Range<usize>, name: &str, field: &str) -> Result<Spd> {
        let t = tetraspec::spectrum::read_spectra_csv(&self.resolve(f))
            .map_err(|e| self.at(span, name, field, e))?;
        t.spectra
            .first()
            .map(Spd::from_spectrum)
            .ok_or_else(|| self.at(span, name, field, format!("{f}: no spectrum in it")))
    }

    fn material(
        &self,
        m: &MaterialSpec,
        span: &std::ops::Range<usize>,
        name: &str,
        table: &Arc<dyn RgbToSpectrum>,
    ) -> Result<Material> {
        let only = |allowed: &[&str]| -> Result<()> {
            let present = [
                ("rgb", m.rgb.is_some()),
                ("hex", m.hex.is_some()),
                ("reflectance", m.reflectance.is_some()),
                ("spectrum", m.spectrum.is_some()),
                ("named", m.named.is_some()),
                ("texture", m.texture.is_some()),
                ("space", m.space.is_some()),
                ("metal", m.metal.is_some()),
                ("pitch_um", m.pitch_um.is_some()),
                ("pit_depth_nm", m.pit_depth_nm.is_some()),
                ("duty", m.duty.is_some()),
            ];
            self.refuse_others(&present, allowed, span, name, "material")
        };
        let metal = |default: &str| -> Result<Metal> {
            let n = m.metal.as_deref().unwrap_or(default);
            Metal::named(n).ok_or_else(|| {
                self.at(
                    span,
                    name,
                    "metal",
                    format!("unknown metal `{n}` (known: {})", Metal::NAMES.join(", ")),
                )
            })
        };
        const REFLECTANCES: [&str; 6] = ["rgb", "hex", "reflectance", "spectrum", "named", "texture"];
        Ok(match m.kind {
            MaterialType::Diffuse => {
                only(&[&REFLECTANCES[..], &["space"]].concat())?;
                Material::Diffuse(self.reflectance(m, span, name, table, None)?)
            }
            MaterialType::Mirror => {
                only(&REFLECTANCES[..5])?;
                match self.reflectance(m, span, name, table, Some(1.0))? {
                    Reflectance::Spectrum(s) => Material::Mirror(s),
                    Reflectance::Texture { .. } => unreachable!("textures are refused above"),
                }
            }
            MaterialType::Conductor => {
                only(&["metal"])?;
                Material::Conductor(metal("aluminium")?)
            }
            MaterialType::Grating => {
                only(&["metal", "pitch_um", "pit_depth_nm", "duty"])?;
                let mut g = Grating::cd();
                g.metal = metal("aluminium")?;
                if let Some(p) = m.pitch_um {
                    if !(p >= 0.1 && p * 1000.0 <= grating::MAX_PITCH_NM) {
                        let most = grating::MAX_PITCH_NM / 1000.0;
                        return Err(self.at(
                            span,
                            name,
                            "pitch_um",
                            format!("must be from 0.1 to {most} micrometres"),
                        ));
                    }
                    g.pitch_nm = p * 1000.0;
                }
                if let Some(h) = m.pit_depth_nm {
                    if !(0.0..10_000.0).contains(&h) {
                        return Err(self.at(span, name, "pit_depth_nm", "must be between 0 and 10000 nm"));
                    }
                    g.pit_depth_nm = h;
                }
                if let Some(a) = m.duty {
                    if !(a > 0.0 && a < 1.0) {
                        return Err(self.at(span, name, "duty", "must be between 0 and 1"));
                    }
                    g.duty = a;
                }
                Material::Grating(Box::new(g))
            }
            MaterialType::Black => {
                only(&[])?;
                Material::Black
            }
        })
    }

    /// The lookups of RGB reflectances: `[render] table` (a grid or sigmoid table file made
    /// for the film's D65 and CIE 1931; its space is the scene's RGB space), or
    /// `[render] method` baked in memory over linear sRGB with the default base, or the
    /// default grid.
    fn reflectance_table(
        &self,
        render: &RenderSpec,
        span: &std::ops::Range<usize>,
    ) -> Result<Arc<dyn RgbToSpectrum>> {
        let kind = match &render.method {
            Some(m) => Some(m.parse::<MethodKind>().map_err(|e| self.at(span, "render", "method", e))?),
            None => None,
        };
        let method: Arc<dyn Method> = match (&render.table, kind) {
            (Some(t), _) => {
                let path = self.resolve(t);
                if let Some(k) = kind.filter(|k| !k.is_table()) {
                    return Err(self.at(
                        span,
                        "render",
                        "method",
                        format!("`{k}` makes spectra directly, not from the table `{t}`: drop one of them"),
                    ));
                }
                let expected = Expected { kind, ..Expected::default() };
                tables::read(&path, crate::film::colorimeter(), &expected)
                    .map_err(|e| self.at(span, "render", "table", e))?
                    .into_method()
            }
            (None, None | Some(MethodKind::Grid)) => Arc::new(tables::grid::DEFAULT_SRGB.clone()),
            (None, Some(kind)) => Recipe::new(kind)
                .build(crate::film::colorimeter(), || Ok(Arc::new(Upsampler::default_d65())))
                .map_err(|e| self.at(span, "render", "method", e))?,
        };
        let space = method.table_space().unwrap_or(RgbSpace::Srgb);
        method.lookup(space).map_err(|e| self.at(span, "render", "table", e))
    }

    fn emission(
        &self,
        e: &EmissionSpec,
        span: &std::ops::Range<usize>,
        name: &str,
        table: &dyn RgbToSpectrum,
    ) -> Result<(Spd, bool)> {
        let given = [e.illuminant.is_some(), e.blackbody.is_some(), e.rgb.is_some(), e.spectrum.is_some()];
        if given.iter().filter(|&&g| g).count() != 1 {
            return Err(self.at(
                span,
                name,
                "",
                "needs exactly one of `illuminant`, `blackbody`, `rgb`, `spectrum`",
            ));
        }
        if !(0.0..=MAX_EMISSION_SCALE).contains(&e.scale) {
            return Err(self.at(
                span,
                name,
                "scale",
                format!("must be a number from 0 to {MAX_EMISSION_SCALE:e}"),
            ));
        }
        let spd = if let Some(n) = &e.illuminant {
            spectral::illuminant(n).map_err(|err| self.at(span, name, "illuminant", err))?
        } else if let Some(k) = e.blackbody {
            if !(500.0..=100_000.0).contains(&k) {
                return Err(self.at(span, name, "blackbody", "temperature must be between 500 and 100000 K"));
            }
            spectral::blackbody(k)
        } else if let Some(rgb) = e.rgb {
            if rgb.iter().any(|v| !(0.0..=MAX_RGB).contains(v)) {
                return Err(self.at(span, name, "rgb", format!("components must be from 0 to {MAX_RGB:e}")));
            }
            rgb_emission(rgb, table)
        } else {
            let f = e.spectrum.as_deref().unwrap_or_default();
            let s = self.spectrum_file(f, span, name, "spectrum")?;
            if s.values().iter().any(|v| *v < 0.0) {
                return Err(self.at(span, name, "spectrum", format!("{f}: radiance must not be negative")));
            }
            s
        };
        let spd = spd.scaled(e.scale);
        if spd.values().iter().any(|v| !v.is_finite()) {
            return Err(self.at(span, name, "scale", "makes the radiance overflow"));
        }
        Ok((spd, e.two_sided))
    }

    fn transform(&self, s: &ShapeSpec, span: &std::ops::Range<usize>, name: &str) -> Result<Affine3A> {
        let convenience = s.translate.is_some()
            || s.rotate_x.is_some()
            || s.rotate_y.is_some()
            || s.rotate_z.is_some()
            || s.scale.is_some();
        let m = if let Some(m) = s.to_world {
            if convenience {
                return Err(self.at(
                    span,
                    name,
                    "to_world",
                    "give either `to_world` or translate/rotate/scale, not both",
                ));
            }
            if !m.iter().flatten().all(|v| v.abs() <= MAX_LENGTH) {
                return Err(self.at(span, name, "to_world", LENGTHS));
            }
            if m[3] != [0.0, 0.0, 0.0, 1.0] {
                return Err(self.at(
                    span,
                    name,
                    "to_world",
                    "the last row must be [0, 0, 0, 1] (an affine transform)",
                ));
            }
            let col = |j: usize| Vec3A::new(m[0][j], m[1][j], m[2][j]);
            Affine3A { matrix3: Mat3A::from_cols(col(0), col(1), col(2)), translation: col(3) }
        } else {
            let scale = match s.scale {
                None => Vec3::ONE,
                Some(Scale::Uniform(k)) => Vec3::splat(k),
                Some(Scale::Axes(a)) => Vec3::from(a),
            };
            let angle = |a: Option<f32>| a.is_none_or(|a| a.abs() <= MAX_ANGLE);
            let fields = [
                ("translate", s.translate.is_none_or(|t| within(Vec3A::from(t), MAX_LENGTH)), LENGTHS),
                ("rotate_x", angle(s.rotate_x), ANGLES),
                ("rotate_y", angle(s.rotate_y), ANGLES),
                ("rotate_z", angle(s.rotate_z), ANGLES),
                ("scale", within(scale.into(), MAX_LENGTH), LENGTHS),
            ];
            if let Some((field, _, message)) = fields.iter().find(|(_, ok, _)| !ok) {
                return Err(self.at(span, name, field, message));
            }
            let rot = glam::Quat::from_rotation_z(s.rotate_z.unwrap_or(0.0).to_radians())
                * glam::Quat::from_rotation_y(s.rotate_y.unwrap_or(0.0).to_radians())
                * glam::Quat::from_rotation_x(s.rotate_x.unwrap_or(0.0).to_radians());
            Affine3A::from_scale_rotation_translation(scale, rot, Vec3::from(s.translate.unwrap_or([0.0; 3])))
        };
        let det = m.matrix3.determinant();
        if !det.is_finite() || det.abs() < 1e-12 || !m.translation.is_finite() {
            let field = if s.to_world.is_some() { "to_world" } else { "scale" };
            return Err(self.at(
                span,
                name,
                field,
                format!("the transform must be invertible: its determinant is {det:e}, at least 1e-12 in magnitude is needed (no zero scale)"),
            ));
        }
        Ok(m)
    }

    fn shapes(&self, s: &ShapeSpec, span: &std::ops::Range<usize>, name: &str) -> Result<Vec<Shape>> {
        let fields_for = |allowed: &[&str]| -> Result<()> {
            let present = [
                ("to_world", s.to_world.is_some()),
                ("translate", s.translate.is_some()),
                ("rotate_x", s.rotate_x.is_some()),
                ("rotate_y", s.rotate_y.is_some()),
                ("rotate_z", s.rotate_z.is_some()),
                ("scale", s.scale.is_some()),
                ("center", s.center.is_some()),
                ("radius", s.radius.is_some()),
                ("normal", s.normal.is_some()),
                ("inner_radius", s.inner_radius.is_some()),
                ("file", s.file.is_some()),
            ];
            self.refuse_others(&present, allowed, span, name, "shape")
        };
        const TRANSFORM: [&str; 6] = ["to_world", "translate", "rotate_x", "rotate_y", "rotate_z", "scale"];
        let need = |v: Option<f32>, field: &str| -> Result<f32> {
            let v = v.ok_or_else(|| self.at(span, name, field, "missing"))?;
            if v > 0.0 && v <= MAX_LENGTH {
                Ok(v)
            } else {
                Err(self.at(span, name, field, format!("must be a positive number at most {MAX_LENGTH:e}")))
            }
        };
        let point = |v: Option<[f32; 3]>, field: &str| -> Result<Vec3A> {
            let p = vec3(v.ok_or_else(|| self.at(span, name, field, "missing"))?);
            if within(p, MAX_LENGTH) { Ok(p) } else { Err(self.at(span, name, field, LENGTHS)) }
        };
        match s.kind {
            ShapeType::Rectangle => {
                fields_for(&TRANSFORM)?;
                let m = self.transform(s, span, name)?;
                let c =
                    [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)].map(|(x, y)| Vec3A::new(x, y, 0.0));
                let uv = [Vec2::new(0.0, 0.0), Vec2::new(1.0, 0.0), Vec2::new(1.0, 1.0), Vec2::new(0.0, 1.0)];
                Ok(quad(&m, c, uv))
            }
            ShapeType::Cube => {
                fields_for(&TRANSFORM)?;
                let m = self.transform(s, span, name)?;
                let mut out = Vec::new();
                for axis in 0..3 {
                    for sign in [-1.0f32, 1.0] {
                        // Face on the plane x_axis = sign, corners counter-clockwise seen from outside.
                        let (a, b) = ((axis + 1) % 3, (axis + 2) % 3);
                        let corner = |u: f32, v: f32| {
                            let mut p = [0.0; 3];
                            p[axis] = sign;
                            p[a] = u;
                            p[b] = v * sign;
                            Vec3A::from(p)
                        };
                        let c = [corner(-1.0, -1.0), corner(1.0, -1.0), corner(1.0, 1.0), corner(-1.0, 1.0)];
                        let uv = [
                            Vec2::new(0.0, 0.0),
                            Vec2::new(1.0, 0.0),
                            Vec2::new(1.0, 1.0),
                            Vec2::new(0.0, 1.0),
                        ];
                        out.extend(quad(&m, c, uv));
                    }
                }
                Ok(out)
            }
            ShapeType::Sphere => {
                fields_for(&["center", "radius"])?;
                Ok(vec![Shape::Sphere(Sphere {
                    centre: point(s.center, "center")?,
                    radius: need(s.radius, "radius")?,
                })])
            }
            ShapeType::Disk => {
                fields_for(&["center", "radius", "normal", "inner_radius"])?;
                let radius = need(s.radius, "radius")?;
                let inner_radius = s.inner_radius.unwrap_or(0.0);
                if !(inner_radius >= 0.0 && inner_radius < radius) {
                    return Err(self.at(
                        span,
                        name,
                        "inner_radius",
                        "must be at least 0 and less than `radius`",
                    ));
                }
                let normal = point(s.normal.or(Some([0.0, 1.0, 0.0])), "normal")?;
                let normal = normal
                    .try_normalize()
                    .ok_or_else(|| self.at(span, name, "normal", "must be a direction, not zero"))?;
                Ok(vec![Shape::Disk(Disk {
                    centre: point(s.center, "center")?,
                    normal,
                    radius,
                    inner_radius,
                })])
            }
            ShapeType::Mesh => {
                let mut allowed = TRANSFORM.to_vec();
                allowed.push("file");
                fields_for(&allowed)?;
                let m = self.transform(s, span, name)?;
                let file = s.file.as_deref().ok_or_else(|| self.at(span, name, "file", "missing"))?;
                self.mesh(&self.resolve(file), &m)
                    .map_err(|e| self.at(span, name, "file", format!("{file}: {e}")))
            }
        }
    }

    fn mesh(&self, path: &Path, m: &Affine3A) -> std::result::Result<Vec<Shape>, String> {
        let opts = tobj::LoadOptions { triangulate: true, single_index: true, ..Default::default() };
        let text = tetraspec::input::read_text(path).map_err(|e| e.to_string())?;
        // The loader says only what kind of line failed: find the line, and why, first.
        check_obj(&text)?;
        // Materials come from the scene, never from the OBJ's own library.
        let no_materials = |_: &Path| Err(tobj::LoadError::OpenFileFailed);
        let (models, _) = tobj::load_obj_buf(&mut text.as_bytes(), &opts, no_materials)
            .map_err(|e| format!("not a mesh the OBJ reader accepts: {e}"))?;
        let mut out = Vec::new();
        // A mirroring transform flips the winding: undo it, so that the normal stays the
        // transformed one (as for rectangles and cubes).
        let mirrored = m.matrix3.determinant() < 0.0;
        for model in &models {
            let mesh = &model.mesh;
            let pos = |i: u32| {
                let i = i as usize * 3;
                Vec3A::new(mesh.positions[i], mesh.positions[i + 1], mesh.positions[i + 2])
            };
            let uv = |i: u32| {
                let i = i as usize * 2;
                mesh.texcoords.get(i..i + 2).map_or(Vec2::ZERO, |t| Vec2::new(t[0], t[1]))
            };
            for f in mesh.indices.chunks_exact(3) {
                if f.iter().any(|&i| i as usize * 3 + 2 >= mesh.positions.len()) {
                    return Err("a face refers to a vertex that is not there".into());
                }
                let corners = if mirrored { [0, 2, 1] } else { [0, 1, 2] };
                let p = corners.map(|k| m.transform_point3a(pos(f[k])));
                if p.iter().any(|v| !v.is_finite()) {
                    return Err("a vertex is not a finite point once transformed".into());
                }
                let t = Triangle::new(p, corners.map(|k| uv(f[k])));
                if t.n != Vec3A::ZERO {
                    if out.len() == MAX_PRIMITIVES {
                        return Err(format!("more than {MAX_PRIMITIVES} triangles"));
                    }
                    out.push(Shape::Triangle(t));
                }
            }
        }
        if out.is_empty() {
            return Err("no triangles in it".into());
        }
        Ok(out)
    }
}

/// Checks the lines of an OBJ file that the mesh reader uses (`v`, `vt`, `vn`, `f`,
/// `usemtl`): the numbers of fields, finite numbers, indices of vertices that exist. The
/// error names the 1-based line and what is wrong with it.
fn check_obj(text: &str) -> std::result::Result<(), String> {
    let keyword = |line: &str| line.split_whitespace().next().map(str::to_owned);
    let count = |k: &str| text.lines().filter(|l| keyword(l).as_deref() == Some(k)).count();
    let totals = [count("v"), count("vt"), count("vn")];
    let mut seen = [0usize; 3];
    for (i, line) in text.lines().enumerate() {
        let at = |what: String| format!("line {}: {what}", i + 1);
        let mut words = line.split_whitespace();
        let Some(key) = words.next() else { continue };
        let fields: Vec<&str> = words.collect();
        let numbers = |what: &str, counts: &[usize]| -> std::result::Result<(), String> {
            if !counts.contains(&fields.len()) {
                let n = counts.iter().map(usize::to_string).collect::<Vec<_>>().join(" or ");
                return Err(at(format!("`{key}` needs {n} numbers ({what}), not {}", fields.len())));
            }
            for f in &fields {
                match f.parse::<f32>() {
                    Ok(v) if v.is_finite() => {}
                    Ok(_) => return Err(at(format!("`{key}`: {what}: `{f}` is not a finite number"))),
                    Err(_) => return Err(at(format!("`{key}`: {what}: `{f}` is not a number"))),
                }
            }
            Ok(())
        };
        match key {
            "v" => {
                numbers("a position x y z, then an optional w or r g b", &[3, 4, 6])?;
                if fields.len() == 4 && fields[3].parse::<f32>() == Ok(0.0) {
                    return Err(at("`v`: the weight w must not be zero".into()));
                }
                seen[0] += 1;
            }
            "vt" => {
                numbers("texture coordinates u v and an optional w", &[2, 3])?;
                seen[1] += 1;
            }
            "vn" => {
                numbers("a normal x y z", &[3])?;
                seen[2] += 1;
            }
            "f" | "l" => {
                if key == "f" && fields.len() < 3 {
                    return Err(at(format!("`f` needs at least 3 vertices, not {}", fields.len())));
                }
                for f in &fields {
                    check_face_vertex(f, seen, totals).map_err(|e| at(format!("`{key}`: `{f}`: {e}")))?;
                }
            }
            "usemtl" if fields.is_empty() => return Err(at("`usemtl` needs a material name".into())),
            _ => {}
        }
    }
    Ok(())
}

/// Checks one vertex of a face, `v`, `v/vt`, `v//vn` or `v/vt/vn`: a negative index counts
/// back from the `seen` elements before the face, a positive one must be at most the `totals`.
fn check_face_vertex(f: &str, seen: [usize; 3], totals: [usize; 3]) -> std::result::Result<(), String> {
    const WHAT: [&str; 3] = ["position", "texture coordinate", "normal"];
    let parts: Vec<&str> = f.split('/').collect();
    if parts.len() > 3 || parts[0].is_empty() {
        return Err("expected v, v/vt, v//vn or v/vt/vn".into());
    }
    for (k, part) in parts.iter().enumerate().filter(|(_, p)| !p.is_empty()) {
        let what = WHAT[k];
        let Ok(index) = part.parse::<i64>() else {
            return Err(format!("the {what} index `{part}` is not a whole number"));
        };
        let ok = match index {
            0 => false,
            i if i > 0 => i as u64 <= totals[k] as u64,
            i => i.unsigned_abs() <= seen[k] as u64,
        };
        if !ok {
            let have = if index < 0 { seen[k] } else { totals[k] };
            return Err(format!(
                "there is no {what} {index} ({have} given{})",
                if index < 0 { " before it" } else { "" }
            ));
        }
    }
    Ok(())
}

/// The message of a coordinate or length out of range.
const LENGTHS: &str = "components must be finite numbers from -1e6 to 1e6";
/// The message of an angle out of range.
const ANGLES: &str = "must be an angle from -360 to 360 degrees";

/// Whether every component of `v` is a number of magnitude at most `max` (NaN is not).
fn within(v: Vec3A, max: f32) -> bool {
    v.abs().cmple(Vec3A::splat(max)).all()
}

fn vec3(a: [f32; 3]) -> Vec3A {
    Vec3A::from(a)
}

/// A transformed parallelogram (corners counter-clockwise about the local +z).
fn quad(m: &Affine3A, c: [Vec3A; 4], uv: [Vec2; 4]) -> Vec<Shape> {
    let p = c.map(|v| m.transform_point3a(v));
    // A mirroring transform flips the winding; keep the normal the transform gives +z.
    let q = if m.matrix3.determinant() < 0.0 {
        Quad::new(p[0], p[3] - p[0], p[1] - p[0], [uv[0], uv[3], uv[1]])
    } else {
        Quad::new(p[0], p[1] - p[0], p[3] - p[0], [uv[0], uv[1], uv[3]])
    };
    vec![Shape::Quad(q)]
}

/// An embedded measured reflectance by name: a Munsell chip (`5R 4/14`) or a TM-30 sample
/// (`tm30_0042`), optionally prefixed with its set (`munsell:5R 4/14`).
pub fn named_reflectance(name: &str) -> Option<tetraspec::spectrum::Spectrum> {
    use tetraspec::base::BaseSet;
    let (set, wanted) = match name.split_once(':') {
        Some((set, n)) => (Some(set.trim().to_ascii_lowercase()), n.trim()),
        None => (None, name.trim()),
    };
    let find =
        |base: BaseSet| (0..base.len()).find(|&i| base.name(i) == wanted).map(|i| base.spectrum(i).clone());
    match set.as_deref() {
        None => find(BaseSet::munsell()).or_else(|| find(BaseSet::tm30())),
        Some("munsell") => find(BaseSet::munsell()),
        Some("tm30") => find(BaseSet::tm30()),
        Some(_) => None,
    }
}

/// An RGB emission (linear sRGB) as pbrt-v4 and Mitsuba 3 make it,
/// [`tetraspec::methods::rgb_emission`]: `s R(rgb / s) D65` with `s = 2 max(rgb)` and D65 at
/// luminance 1.
pub fn rgb_emission(rgb: [f32; 3], table: &dyn RgbToSpectrum) -> Spd {
    let d65 = spectral::illuminant("D65").expect("built in");
    Spd::new(tetraspec::methods::rgb_emission(table, rgb, d65.values()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn named_reflectances_come_from_the_embedded_sets() {
        let a = named_reflectance("5R 4/14").expect("a Munsell chip");
        assert_eq!(named_reflectance("munsell:5R 4/14"), Some(a.clone()));
        assert!(named_reflectance("tm30:5R 4/14").is_none());
        assert!(named_reflectance("tm30_0042").is_some());
        assert!(named_reflectance("5R 4/15").is_none());
        // A strong red: long wavelengths reflect far more than short ones.
        assert!(a.value_at(650.0) > 4.0 * a.value_at(450.0));
    }

    #[test]
    fn obj_lines_are_checked_with_their_line_number() {
        let tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
        assert_eq!(
            check_obj(&format!("# ok\n{tri}vt 0 0\nvt 1 0 0\nvn 0 0 1\nf 1/1/1 2/2/1 -1//1\ng x\n")),
            Ok(())
        );
        // A face may name a vertex written after it; a negative index counts back from the face.
        assert_eq!(check_obj(&format!("f 1 2 3\n{tri}")), Ok(()));
        let err = |obj: String| check_obj(&obj).unwrap_err();
        for (obj, want) in [
            (
                format!("{tri}vt nan 0\n"),
                "line 4: `vt`: texture coordinates u v and an optional w: `nan` is not a finite number",
            ),
            (format!("{tri}vn 0 inf 1\n"), "line 4: `vn`: a normal x y z: `inf` is not a finite number"),
            (
                format!("{tri}vt 0\n"),
                "line 4: `vt` needs 2 or 3 numbers (texture coordinates u v and an optional w), not 1",
            ),
            (
                "v 0 0 1e39\n".into(),
                "line 1: `v`: a position x y z, then an optional w or r g b: `1e39` is not a finite number",
            ),
            (format!("{tri}f 1 2 -4\n"), "line 4: `f`: `-4`: there is no position -4 (3 given before it)"),
            (format!("{tri}f 1 2 9\n"), "line 4: `f`: `9`: there is no position 9 (3 given)"),
            (format!("{tri}f 1 2 3//1\n"), "line 4: `f`: `3//1`: there is no normal 1 (0 given)"),
            (format!("{tri}f 1 2 /1\n"), "line 4: `f`: `/1`: expected v, v/vt, v//vn or v/vt/vn"),
            (
                format!("{tri}l 1 99999999999999999999\n"),
                "line 4: `l`: `99999999999999999999`: the position index `99999999999999999999` is not a whole number",
            ),
        ] {
            assert_eq!(err(obj), want);
        }
    }

    /// The error of parsing `text` as a scene.
    fn scene_error(text: &str) -> String {
        parse(text, Path::new("s.toml")).map(|_| ()).unwrap_err().to_string()
    }

    #[test]
    fn huge_values_are_refused_with_their_range() {
        let head = "[camera]\nposition = [0, 0, 3]\nlook_at = [0, 0, 0]\nfov = 40\n[[shapes]]\n";
        let light = "emission = { rgb = [1, 1, 1] }\n";
        for (shape, want) in [
            (
                "type = \"sphere\"\ncenter = [0, 0, 0]\nradius = 1e300\n",
                "shapes[0].radius: must be a positive number at most 1e6",
            ),
            (
                "type = \"sphere\"\ncenter = [0, 0, 0]\nradius = 2e6\n",
                "shapes[0].radius: must be a positive number at most 1e6",
            ),
            (
                "type = \"disk\"\ncenter = [0, 0, 0]\nradius = 1\nnormal = [0, 1e300, 0]\n",
                "shapes[0].normal: components must be finite numbers from -1e6 to 1e6",
            ),
            (
                "type = \"rectangle\"\nrotate_y = 1e300\n",
                "shapes[0].rotate_y: must be an angle from -360 to 360 degrees",
            ),
            (
                "type = \"rectangle\"\nscale = [1, 1, 1e300]\n",
                "shapes[0].scale: components must be finite numbers from -1e6 to 1e6",
            ),
            (
                "type = \"rectangle\"\ntranslate = [1e300, 0, 0]\n",
                "shapes[0].translate: components must be finite numbers from -1e6 to 1e6",
            ),
        ] {
            let e = scene_error(&format!("{head}{shape}{light}"));
            assert_eq!(e, format!("s.toml: line 5: {want}"));
        }
        let e = scene_error(&format!("{head}type = \"rectangle\"\n").replace("[0, 0, 3]", "[0, 0, 1e300]"));
        assert_eq!(e, "s.toml: line 1: camera.position: components must be finite numbers from -1e6 to 1e6");
        // The limits themselves are accepted.
        let ok = format!("{head}type = \"sphere\"\ncenter = [1e6, -1e6, 0]\nradius = 1e6\n{light}");
        assert!(parse(&ok, Path::new("s.toml")).is_ok());
        let ok = format!(
            "{head}type = \"rectangle\"\nrotate_x = -360\nscale = 1e6\ntranslate = [0, 0, -1e6]\n{light}"
        );
        assert!(parse(&ok, Path::new("s.toml")).is_ok());
    }

    #[test]
    fn textures_are_read_in_their_encoding_or_the_space_given() {
        let dir = tempfile::tempdir().unwrap();
        // A pure red tagged Display P3 (cICP 12/13/0/1): outside the sRGB table's cube.
        let file = std::fs::File::create(dir.path().join("p3.png")).unwrap();
        let mut encoder = png::Encoder::new(file, 1, 1);
        encoder.set_color(png::ColorType::Rgb);
        let mut writer = encoder.write_header().unwrap();
        writer.write_chunk(png::chunk::ChunkType(*b"cICP"), &[12, 13, 0, 1]).unwrap();
        writer.write_image_data(&[255, 0, 0]).unwrap();
        writer.finish().unwrap();
        let scene = |material: &str| {
            let text = format!(
                "[camera]\nposition = [0, 0, 3]\nlook_at = [0, 0, 0]\nfov = 40\n[materials.m]\ntype = \"diffuse\"\n{material}\n[[shapes]]\ntype = \"sphere\"\ncenter = [0, 0, 0]\nradius = 1\nmaterial = \"m\"\n"
            );
            parse(&text, &dir.path().join("s.toml"))
        };
        let tagged = scene("texture = \"p3.png\"").unwrap();
        assert_eq!(tagged.warnings().len(), 1, "{:?}", tagged.warnings());
        assert!(
            tagged.warnings()[0]
                .contains("1 of 1 texels of texture p3.png lie outside the unit cube of srgb")
        );
        let given = scene("texture = \"p3.png\"\nspace = \"srgb\"").unwrap();
        assert_eq!(
            given.warnings(),
            [
                "material 'materials.m': texture p3.png is read as srgb (its `space`), not as the file says: display-p3, sRGB curve (PNG cICP 12/13/0/1)"
            ]
        );
        let e = scene("texture = \"p3.png\"\nspace = \"xyz\"").err().unwrap().to_string();
        assert!(e.contains("materials.m.space: unknown RGB space \"xyz\""), "{e}");
        let e = scene("rgb = [1, 0, 0]\nspace = \"srgb\"").err().unwrap().to_string();
        assert!(e.contains("materials.m.space: says how to read a `texture`"), "{e}");
    }

    #[test]
    fn a_scene_lists_the_files_it_reads() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("m.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
        let path = dir.path().join("s.toml");
        let text = "[camera]\nposition = [0, 0, 3]\nlook_at = [0, 0, 0]\nfov = 40\n[[shapes]]\ntype = \"mesh\"\nfile = \"m.obj\"\nemission = { rgb = [1, 1, 1] }\n";
        let scene = parse(text, &path).unwrap();
        assert_eq!(scene.inputs(), [path.clone(), dir.path().join("m.obj")]);
    }
}
