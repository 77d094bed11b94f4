//! The eight octant corners, the paper's five tetrahedra, and barycentric weights.
//!
//! The nearest base point in each octant around P is named as a corner of a cube, `+` meaning
//! "coordinate at least P's" (octant bits x, y, z):
//!
//! ```text
//! A = (-,-,-)  B = (+,-,-)  C = (+,+,-)  D = (-,+,-)
//! E = (-,-,+)  F = (+,-,+)  G = (+,+,+)  H = (-,+,+)
//! ```
//!
//! The paper splits the cube into ABCF, ACDH, AEFH, CFGH and the central ACFH
//! ([`PAPER_TETRAHEDRA`]). The cube's other five-tetrahedron split, with central BDEG
//! ([`ALTERNATE_TETRAHEDRA`]), is the first fallback.
//!
//! Barycentric weights of P in a tetrahedron `V0..V3` solve `sum w_j V_j = P`, `sum w_j = 1`:
//! with `T = [V1 - V0, V2 - V0, V3 - V0]`, `(w1, w2, w3) = T^-1 (P - V0)` and
//! `w0 = 1 - w1 - w2 - w3`. P is inside when every weight is at least `-tolerance`; weights
//! within the tolerance below zero are set to zero and the rest rescaled to sum 1, which moves
//! the colour by at most the tolerance times the tetrahedron's size.

use glam::DVec3;

/// A corner of the octant cube.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Corner {
    /// (-,-,-)
    A,
    /// (+,-,-)
    B,
    /// (+,+,-)
    C,
    /// (-,+,-)
    D,
    /// (-,-,+)
    E,
    /// (+,-,+)
    F,
    /// (+,+,+)
    G,
    /// (-,+,+)
    H,
}

impl Corner {
    /// All corners in the paper's order.
    pub const ALL: [Corner; 8] =
        [Corner::A, Corner::B, Corner::C, Corner::D, Corner::E, Corner::F, Corner::G, Corner::H];

    /// The octant code of this corner: bit 0 for `x >= P.x`, bit 1 for y, bit 2 for z.
    pub const fn octant(self) -> usize {
        match self {
            Corner::A => 0b000,
            Corner::B => 0b001,
            Corner::C => 0b011,
            Corner::D => 0b010,
            Corner::E => 0b100,
            Corner::F => 0b101,
            Corner::G => 0b111,
            Corner::H => 0b110,
        }
    }

    /// The signs of the corner, `[x, y, z]`, `true` for `+`.
    #[cfg(test)]
    const fn signs(self) -> [bool; 3] {
        let o = self.octant();
        [o & 1 == 1, o & 2 == 2, o & 4 == 4]
    }
}

use Corner::{A, B, C, D, E, F, G, H};

/// The paper's tetrahedra: ABCF, ACDH, AEFH, CFGH, ACFH.
pub const PAPER_TETRAHEDRA: [[Corner; 4]; 5] =
    [[A, B, C, F], [A, C, D, H], [A, E, F, H], [C, F, G, H], [A, C, F, H]];

/// The cube's other five-tetrahedron split: ABDE, BCDG, BEFG, DEGH and the central BDEG.
pub const ALTERNATE_TETRAHEDRA: [[Corner; 4]; 5] =
    [[A, B, D, E], [B, C, D, G], [B, E, F, G], [D, E, G, H], [B, D, E, G]];

/// Relative tolerance for "P lies in the tetrahedron" (points on faces and edges count).
pub const INSIDE_TOLERANCE: f64 = 1e-10;

/// Barycentric weights of `p` in the tetrahedron `v`, or `None` when the tetrahedron is flat
/// (volume below `1e-14` of its edge length cubed) or `p` lies outside it.
#[cfg(test)]
fn barycentric(v: [DVec3; 4], p: DVec3) -> Option<[f64; 4]> {
    locate(v, p).map(|l| l.weights())
}

/// Where `p` lies in a tetrahedron that contains it: its barycentric weights times the
/// determinant `det = 6 x signed volume`, so that finding the containing tetrahedra needs no
/// division and only the one chosen pays for its weights.
#[derive(Clone, Copy, Debug)]
pub struct Location {
    det: f64,
    scaled: [f64; 4],
}

/// `p` in the tetrahedron `v`, or `None` when the tetrahedron is flat (volume below `1e-14`
/// of its edge length cubed) or `p` lies outside it.
#[inline]
pub fn locate(v: [DVec3; 4], p: DVec3) -> Option<Location> {
    let (a, b, c) = (v[1] - v[0], v[2] - v[0], v[3] - v[0]);
    // The rows of the inverse of the matrix [a b c] are these cross products over det.
    let (bc, ca, ab) = (b.cross(c), c.cross(a), a.cross(b));
    let det = a.dot(bc);
    let d = p - v[0];
    let (x, y, z) = (bc.dot(d), ca.dot(d), ab.dot(d));
    let scaled = [det - x - y - z, x, y, z];
    // Inside: every weight (scaled / det) at least -tolerance. A NaN fails every comparison.
    let floor = -INSIDE_TOLERANCE * det.abs();
    let sign = if det < 0.0 { -1.0 } else { 1.0 };
    if !scaled.iter().all(|&s| s * sign >= floor) {
        return None;
    }
    let scale2 = a.length_squared().max(b.length_squared()).max(c.length_squared());
    // |det| > 1e-14 scale^3, squared.
    if det * det <= 1e-28 * scale2 * scale2 * scale2 {
        return None;
    }
    Some(Location { det, scaled })
}

impl Location {
    /// The tetrahedron's volume.
    pub fn volume(&self) -> f64 {
        self.det.abs() / 6.0
    }

    /// The barycentric weights: at least 0 (those within the tolerance below it set to 0) and
    /// summing to 1.
    pub fn weights(&self) -> [f64; 4] {
        let inv = 1.0 / self.det;
        let (x, y, z) = (self.scaled[1] * inv, self.scaled[2] * inv, self.scaled[3] * inv);
        let clamped = [1.0 - x - y - z, x, y, z].map(|w| w.max(0.0));
        let sum: f64 = clamped.iter().sum();
        clamped.map(|w| w / sum)
    }
}

/// The volume of the tetrahedron `v`.
#[cfg(test)]
fn volume(v: [DVec3; 4]) -> f64 {
    glam::DMat3::from_cols(v[1] - v[0], v[2] - v[0], v[3] - v[0]).determinant().abs() / 6.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn corners_match_the_papers_signs() {
        let expected = [
            (A, [false, false, false]),
            (B, [true, false, false]),
            (C, [true, true, false]),
            (D, [false, true, false]),
            (E, [false, false, true]),
            (F, [true, false, true]),
            (G, [true, true, true]),
            (H, [false, true, true]),
        ];
        for (corner, signs) in expected {
            assert_eq!(corner.signs(), signs, "{corner:?}");
        }
        let mut octants: Vec<usize> = Corner::ALL.iter().map(|c| c.octant()).collect();
        octants.sort();
        assert_eq!(octants, (0..8).collect::<Vec<_>>());
    }

    fn cube(c: Corner) -> DVec3 {
        let s = c.signs();
        DVec3::new(s[0] as u8 as f64, s[1] as u8 as f64, s[2] as u8 as f64)
    }

    #[test]
    fn each_split_tiles_the_cube() {
        for split in [PAPER_TETRAHEDRA, ALTERNATE_TETRAHEDRA] {
            let total: f64 = split.iter().map(|t| volume(t.map(cube))).sum();
            assert!((total - 1.0).abs() < 1e-12);
            // The central tetrahedron holds a third of the cube, each corner one a sixth.
            assert!((volume(split[4].map(cube)) - 1.0 / 3.0).abs() < 1e-12);
            // Every point of the cube lies in some tetrahedron of the split.
            for i in 0..=10 {
                for j in 0..=10 {
                    for k in 0..=10 {
                        let p = DVec3::new(i as f64, j as f64, k as f64) / 10.0;
                        assert!(split.iter().any(|t| barycentric(t.map(cube), p).is_some()), "{p}");
                    }
                }
            }
        }
    }

    #[test]
    fn barycentric_reproduces_the_point() {
        let v = [
            DVec3::new(0.1, 0.2, 0.3),
            DVec3::new(0.9, 0.1, 0.2),
            DVec3::new(0.3, 0.8, 0.1),
            DVec3::new(0.2, 0.3, 0.9),
        ];
        let p = 0.1 * v[0] + 0.2 * v[1] + 0.3 * v[2] + 0.4 * v[3];
        let w = barycentric(v, p).unwrap();
        let back: DVec3 = (0..4).map(|j| w[j] * v[j]).sum();
        assert!((back - p).length() < 1e-15);
        assert!((w[3] - 0.4).abs() < 1e-14);
        assert!(barycentric(v, DVec3::new(2.0, 2.0, 2.0)).is_none());
        let flat = [DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::X + DVec3::Y];
        assert!(barycentric(flat, DVec3::new(0.2, 0.2, 0.0)).is_none());
    }
}
