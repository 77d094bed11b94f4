//! The sigmoid table in the table-file container ([`crate::tables::file`]): kind `sigmoid`,
//! payload = the `res` brightness nodes followed by the coefficients in table order; and the
//! table as a [`Method`].

use std::sync::Arc;

use serde_json::json;

use super::SigmoidTable;
use crate::cie::Colorimeter;
use crate::color::{RgbSpace, Xyz};
use crate::error::{Error, Result};
use crate::methods::{Answer, Method, MethodKind, Provenance, RgbToSpectrum};
use crate::spectrum::{LAMBDA_MIN, LAMBDA_STEP};
use crate::tables::file::{self, Contents, TableHeader};

impl SigmoidTable {
    /// The file header for this table.
    pub fn header(&self) -> TableHeader {
        let colorimeter = self.colorimeter();
        TableHeader {
            contents: Contents::Sigmoid,
            space: self.space(),
            illuminant: colorimeter.illuminant().name().into(),
            observer: colorimeter.observer(),
            colorimeter_fingerprint: colorimeter.fingerprint(),
            lambda_min: LAMBDA_MIN,
            lambda_step: LAMBDA_STEP,
            samples: 0,
            resolution: self.resolution(),
            parameters: json!({
                "model": "S(lambda) = 1/2 + x / (2 sqrt(1 + x^2)), x = c0 lambda^2 + c1 lambda + c2, lambda in nm",
                "layout": "scale[res], then coefficients[3][res][res][res][3] (block, z, y, x, c)",
            }),
            payload_len: self.resolution() + self.coefficients().len(),
        }
    }

    /// Writes the table file.
    pub fn write(&self, out: impl std::io::Write) -> std::io::Result<()> {
        let mut payload = self.scale().to_vec();
        payload.extend_from_slice(self.coefficients());
        file::write_table(out, &self.header(), &payload)
    }

    /// A table from a parsed table file whose header [`crate::tables::read`] has checked
    /// against `colorimeter`.
    pub fn from_table(
        header: &TableHeader,
        mut payload: Vec<f32>,
        name: &str,
        colorimeter: &Colorimeter,
    ) -> Result<SigmoidTable> {
        let bad = |msg: String| Error::BadTable(format!("{name}: {msg}"));
        if header.contents != Contents::Sigmoid {
            return Err(bad(format!("holds a {} table, not a sigmoid table", header.kind())));
        }
        let res = header.resolution;
        if payload.len() < res {
            return Err(bad(format!("resolution {res} does not match its {} values", payload.len())));
        }
        let coeffs = payload.split_off(res);
        SigmoidTable::from_parts(colorimeter, header.space, res, payload, coeffs)
            .map_err(|e| bad(e.to_string()))
    }

    fn answer(&self, xyz: Xyz, rgb: [f32; 3]) -> Answer {
        let provenance = Provenance::Sigmoid { input: crate::tables::table_input(rgb, false) };
        crate::tables::answer(self, self.colorimeter(), xyz, rgb, provenance)
    }
}

impl Method for SigmoidTable {
    fn kind(&self) -> MethodKind {
        MethodKind::Sigmoid
    }

    fn colorimeter(&self) -> &Colorimeter {
        SigmoidTable::colorimeter(self)
    }

    fn table_space(&self) -> Option<RgbSpace> {
        Some(self.space())
    }

    fn answer_xyz(&self, xyz: Xyz) -> Result<Answer> {
        let rgb = crate::tables::table_rgb(self.colorimeter(), self.space(), xyz)?;
        Ok(self.answer(xyz, rgb))
    }

    fn answer_rgb(&self, space: RgbSpace, rgb: [f64; 3]) -> Result<Answer> {
        crate::methods::check_finite_rgb(rgb)?;
        let xyz = self.colorimeter().rgb_to_xyz_color(space, rgb);
        if space != self.space() {
            return Method::answer_xyz(self, xyz);
        }
        Ok(self.answer(xyz, rgb.map(|v| v as f32)))
    }

    fn lookup(self: Arc<Self>, space: RgbSpace) -> Result<Arc<dyn RgbToSpectrum>> {
        crate::tables::check_lookup_space(MethodKind::Sigmoid, self.space(), space)?;
        Ok(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_round_trip() {
        let c = Colorimeter::default();
        let table = SigmoidTable::bake(&c, RgbSpace::Srgb, 8, &|_, _| {}).unwrap();
        let mut bytes = Vec::new();
        table.write(&mut bytes).unwrap();
        let (h, p) = file::parse_table(&bytes, "mem").unwrap();
        let back = SigmoidTable::from_table(&h, p, "mem", &c).unwrap();
        assert_eq!(back.coefficients(), table.coefficients());
        assert_eq!(back.value([0.3, 0.5, 0.2], 550.0), table.value([0.3, 0.5, 0.2], 550.0));
        let mut h2 = h.clone();
        h2.contents = Contents::Grid {
            construction: MethodKind::Tetra,
            base_fingerprint: String::new(),
            mapped_nodes: Vec::new(),
        };
        let (_, p) = file::parse_table(&bytes, "mem").unwrap();
        assert!(SigmoidTable::from_table(&h2, p, "mem", &c).is_err());
    }
}
