//! Smooth metals: the Fresnel reflectance of a complex refractive index `n + ik`, with
//! measured `n, k` of aluminium and silver (sources in `data/README.md`).

use std::sync::LazyLock;

use tetraspec::spectrum::{SAMPLES, Spectrum};

use crate::spectral::Spd;

/// A metal's complex refractive index on the canonical grid.
#[derive(Clone, Debug, PartialEq)]
pub struct Metal {
    /// Real part.
    pub n: Spd,
    /// Imaginary part (extinction coefficient).
    pub k: Spd,
}

fn parse_nk(name: &str, csv: &str) -> Metal {
    let mut samples_n = Vec::new();
    let mut samples_k = Vec::new();
    for line in csv.lines().skip(1).filter(|l| !l.trim().is_empty()) {
        let f: Vec<f64> =
            line.split(',').map(|x| x.trim().parse().expect("embedded n,k data are numbers")).collect();
        samples_n.push((f[0], f[1]));
        samples_k.push((f[0], f[2]));
    }
    let resample = |s: &[(f64, f64)]| {
        Spd::from_spectrum(
            &Spectrum::from_samples(s).unwrap_or_else(|e| panic!("embedded {name} n,k data: {e}")),
        )
    };
    Metal { n: resample(&samples_n), k: resample(&samples_k) }
}

static ALUMINIUM: LazyLock<Metal> =
    LazyLock::new(|| parse_nk("aluminium", include_str!("../../../../data/conductors/al.csv")));
static SILVER: LazyLock<Metal> =
    LazyLock::new(|| parse_nk("silver", include_str!("../../../../data/conductors/ag.csv")));

impl Metal {
    /// The names [`Metal::named`] knows.
    pub const NAMES: [&'static str; 2] = ["aluminium", "silver"];

    /// A built-in metal: `aluminium` (or `aluminum`, `al`) or `silver` (`ag`).
    pub fn named(name: &str) -> Option<Metal> {
        match name.to_ascii_lowercase().as_str() {
            "aluminium" | "aluminum" | "al" => Some(ALUMINIUM.clone()),
            "silver" | "ag" => Some(SILVER.clone()),
            _ => None,
        }
    }

    /// Unpolarised Fresnel reflectance at `lambda` for the cosine of the incidence angle.
    #[inline]
    pub fn reflectance(&self, lambda: f32, cos_i: f32) -> f32 {
        fresnel_conductor(cos_i, self.n.eval(lambda), self.k.eval(lambda))
    }

    /// Normal-incidence reflectance on the canonical grid.
    pub fn normal_reflectance(&self) -> [f32; SAMPLES] {
        std::array::from_fn(|i| fresnel_conductor(1.0, self.n.values()[i], self.k.values()[i]))
    }
}

#[derive(Clone, Copy, Debug)]
struct C(f32, f32);

impl C {
    fn add(self, o: C) -> C {
        C(self.0 + o.0, self.1 + o.1)
    }
    fn sub(self, o: C) -> C {
        C(self.0 - o.0, self.1 - o.1)
    }
    fn mul(self, o: C) -> C {
        C(self.0 * o.0 - self.1 * o.1, self.0 * o.1 + self.1 * o.0)
    }
    fn div(self, o: C) -> C {
        let d = o.0 * o.0 + o.1 * o.1;
        C((self.0 * o.0 + self.1 * o.1) / d, (self.1 * o.0 - self.0 * o.1) / d)
    }
    fn norm2(self) -> f32 {
        self.0 * self.0 + self.1 * self.1
    }
    fn sqrt(self) -> C {
        let r = self.norm2().sqrt();
        let re = (0.5 * (r + self.0)).max(0.0).sqrt();
        let im = (0.5 * (r - self.0)).max(0.0).sqrt().copysign(self.1);
        C(re, im)
    }
}

/// Fresnel reflectance of a smooth interface from air into `n + ik` (the exact complex form:
/// Snell's law with a complex index, then the average of the s and p amplitudes squared).
pub fn fresnel_conductor(cos_i: f32, n: f32, k: f32) -> f32 {
    let cos_i = cos_i.clamp(0.0, 1.0);
    let eta = C(n, k);
    let sin2_i = 1.0 - cos_i * cos_i;
    let sin2_t = C(sin2_i, 0.0).div(eta.mul(eta));
    let cos_t = C(1.0, 0.0).sub(sin2_t).sqrt();
    let ci = C(cos_i, 0.0);
    let r_parl = eta.mul(ci).sub(cos_t).div(eta.mul(ci).add(cos_t));
    let r_perp = ci.sub(eta.mul(cos_t)).div(ci.add(eta.mul(cos_t)));
    0.5 * (r_parl.norm2() + r_perp.norm2())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normal_incidence_matches_the_closed_form_and_grazing_reflects_all() {
        let (n, k) = (1.2, 7.0);
        let closed = ((n - 1.0) * (n - 1.0) + k * k) / ((n + 1.0) * (n + 1.0) + k * k);
        assert!((fresnel_conductor(1.0, n, k) - closed).abs() < 1e-5);
        assert!(fresnel_conductor(1e-4, n, k) > 0.99);
        // A dielectric (k = 0) at normal incidence: ((n-1)/(n+1))^2.
        assert!((fresnel_conductor(1.0, 1.5, 0.0) - 0.04).abs() < 1e-5);
    }

    #[test]
    fn metals_reflect_as_measured() {
        let al = Metal::named("Aluminium").unwrap().normal_reflectance();
        let ag = Metal::named("ag").unwrap().normal_reflectance();
        let at = |r: &[f32; SAMPLES], nm: usize| r[(nm - 380) / 5];
        for nm in [450, 550, 650] {
            assert!((0.86..0.94).contains(&at(&al, nm)), "Al {nm}: {}", at(&al, nm));
            assert!((0.9..0.995).contains(&at(&ag, nm)), "Ag {nm}: {}", at(&ag, nm));
        }
        assert!(Metal::named("gold").is_none());
    }
}
