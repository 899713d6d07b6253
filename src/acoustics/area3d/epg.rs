//! Electropalatography (EPG) of the model: tongue–palate contact on the 62 electrodes of the
//! Reading palate (8 rows; row 1, behind the upper incisors, has 6 electrodes in columns 2–7,
//! rows 2–8 have 8; row 8 lies at the junction of the hard and soft palate). Layout and zones
//! as documented in `data/epg/reading62.md` (emuR's Reading-format decoder; the Linguagraph zones
//! alveolar = rows 1–2, palatal = rows 3–5, velar = rows 6–8).
//!
//! A real palate is custom-made, so the grid is topological; here the rows are spaced equally
//! along the midsagittal roof from the alveolar ridge (the first point of the speaker's
//! `contact.palate`) back to the posterior nasal spine (where the hard palate's roof ends: the
//! last roof point no lower than [`PNS_DROP_CM`] below the vault's top), and the columns at the
//! centres of eight equal bins across the dental arch's width at that row. An electrode is in
//! contact when the tongue surface, on the vertical line through it, reaches within
//! [`CONTACT_CM`] of it (or passes it: contact penetration).
use super::geom::P2;
use super::tongue::TongueSurface;
use super::walls::arch_half_width;
use crate::contact::surface::ContactSurface;
use crate::speaker::anatomy::Speaker;
use crate::system::build::palate_solid;
use nalgebra::Vector3;

/// Rows of the Reading palate, front (1) to back (8).
pub const ROWS: usize = 8;
/// Columns of rows 2–8 (row 1 uses columns 2–7).
pub const COLUMNS: usize = 8;
/// Electrodes in all.
pub const ELECTRODES: usize = 62;
/// A tongue within this distance of an electrode touches it (cm): the contact gap of the area
/// function ([`super::section::CONTACT_GAP`]).
pub const CONTACT_CM: f64 = super::section::CONTACT_GAP * 100.0;
/// The hard palate ends where the roof has fallen this far below its highest point, going back.
pub const PNS_DROP_CM: f64 = 0.35;

/// The zone of a row (Linguagraph display zones for the Reading palate).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Zone {
    /// Rows 1–2.
    Alveolar,
    /// Rows 3–5.
    Palatal,
    /// Rows 6–8.
    Velar,
}

impl Zone {
    /// Zone of row `r` (1-based).
    pub fn of_row(r: usize) -> Zone {
        match r {
            1 | 2 => Zone::Alveolar,
            3..=5 => Zone::Palatal,
            _ => Zone::Velar,
        }
    }
}

/// One electrode: row and column (1-based, as on a palatogram) and its position (m).
#[derive(Debug, Clone, Copy)]
pub struct Electrode {
    /// Row, 1 (front) to 8 (back).
    pub row: usize,
    /// Column, 1 to 8 (row 1 uses 2–7).
    pub column: usize,
    /// Position on the palate (m).
    pub at: Vector3<f64>,
}

/// The 62 electrodes placed on a speaker's palate.
#[derive(Debug, Clone)]
pub struct Palate {
    /// Electrodes row by row, front first.
    pub electrodes: Vec<Electrode>,
    /// The palate solid of the contact: an electrode over a tongue triangle lying on it is
    /// touched ([`super::tongue::TongueSurface::on_roof`]), as the area function counts it.
    pub roof: ContactSurface,
}

/// One EPG frame: which electrodes the tongue touches.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct Frame {
    /// Row by row (row 1 first), column 1 first; row 1 has 6 entries, the others 8.
    pub rows: Vec<Vec<bool>>,
}

impl Palate {
    /// The Reading layout on the speaker's hard palate (static: the palate is on the skull).
    pub fn new(sp: &Speaker) -> Palate {
        let roof: Vec<P2> = sp.wall.roof.iter().map(|p| P2::new(p[0], p[1])).collect();
        let front = sp.contact.palate.first().map(|p| p[0]).unwrap_or(roof[0].x);
        let top = roof.iter().map(|p| p.y).fold(f64::MIN, f64::max);
        let i_top = roof
            .iter()
            .position(|p| p.y == top)
            .expect("roof has a top");
        let back = roof[i_top..]
            .iter()
            .take_while(|p| p.y >= top - PNS_DROP_CM)
            .last()
            .map(|p| p.x)
            .unwrap_or(roof[i_top].x);
        let vault = sp.contact.palate_vault;
        let scale = sp.wall.oral_half_width;
        let mut electrodes = Vec::with_capacity(ELECTRODES);
        for row in 1..=ROWS {
            let x = front + (back - front) * (row - 1) as f64 / (ROWS - 1) as f64;
            let y = roof_height(&roof, x);
            let hw = arch_half_width(x * 0.01, scale * 0.01) * 100.0;
            let cols = if row == 1 { 2..=7 } else { 1..=8 };
            for column in cols {
                let z = hw * (-1.0 + (2.0 * column as f64 - 1.0) / COLUMNS as f64);
                let t = z / scale;
                electrodes.push(Electrode {
                    row,
                    column,
                    at: Vector3::new(x, y - vault * t * t, z) * 0.01,
                });
            }
        }
        Palate {
            electrodes,
            roof: palate_solid(sp),
        }
    }

    /// The frame for tongue node positions `x` (mesh nodes first, as `Simulator::positions`).
    pub fn frame(&self, surface: &TongueSurface, x: &[Vector3<f64>]) -> Frame {
        let mut rows: Vec<Vec<bool>> = (1..=ROWS)
            .map(|r| Vec::with_capacity(if r == 1 { 6 } else { 8 }))
            .collect();
        let on_roof = surface.on_roof(x, &self.roof);
        for e in &self.electrodes {
            rows[e.row - 1].push(touches(surface, x, &on_roof, &e.at));
        }
        Frame { rows }
    }
}

/// Height of the midsagittal roof at x (cm), linear between its points.
fn roof_height(roof: &[P2], x: f64) -> f64 {
    for w in roof.windows(2) {
        let (a, b) = (w[0], w[1]);
        if (x <= a.x && x >= b.x) || (x >= a.x && x <= b.x) {
            let t = if (b.x - a.x).abs() > 1e-12 {
                (x - a.x) / (b.x - a.x)
            } else {
                0.0
            };
            return a.y + (b.y - a.y) * t;
        }
    }
    roof.iter()
        .min_by(|p, q| (p.x - x).abs().total_cmp(&(q.x - x).abs()))
        .map(|p| p.y)
        .unwrap_or(0.0)
}

/// Whether the tongue surface reaches within [`CONTACT_CM`] below the electrode at `e` on the
/// vertical line through it, lies there on a triangle whose corners touch the roof
/// (`on_roof`, per triangle), or encloses it.
fn touches(
    surface: &TongueSurface,
    x: &[Vector3<f64>],
    on_roof: &[bool],
    e: &Vector3<f64>,
) -> bool {
    let reach = e.y - CONTACT_CM * 0.01;
    let mut above = 0u32;
    for (k, tri) in surface.triangles.iter().enumerate() {
        let on = on_roof.get(k).copied().unwrap_or(false);
        let (a, b, c) = (x[tri[0]], x[tri[1]], x[tri[2]]);
        if let Some(y) = vertical_hit(&a, &b, &c, e.x, e.z) {
            if on && y < e.y {
                return true;
            }
            if y >= e.y {
                above += 1;
            } else if y >= reach {
                return true;
            }
        }
    }
    // An odd number of surface crossings above the electrode: it lies inside the tongue.
    above % 2 == 1
}

/// Height at which the vertical line (x, z) crosses triangle abc, if it does.
fn vertical_hit(
    a: &Vector3<f64>,
    b: &Vector3<f64>,
    c: &Vector3<f64>,
    x: f64,
    z: f64,
) -> Option<f64> {
    let (ax, az) = (a.x - x, a.z - z);
    let (bx, bz) = (b.x - x, b.z - z);
    let (cx, cz) = (c.x - x, c.z - z);
    let d0 = bx * cz - bz * cx;
    let d1 = cx * az - cz * ax;
    let d2 = ax * bz - az * bx;
    let neg = d0 < 0.0 || d1 < 0.0 || d2 < 0.0;
    let pos = d0 > 0.0 || d1 > 0.0 || d2 > 0.0;
    if neg && pos {
        return None;
    }
    let sum = d0 + d1 + d2;
    if sum.abs() < 1e-30 {
        return None;
    }
    Some((d0 * a.y + d1 * b.y + d2 * c.y) / sum)
}

impl Frame {
    /// Electrodes in contact.
    pub fn count(&self) -> usize {
        self.rows.iter().flatten().filter(|&&c| c).count()
    }

    /// Electrodes in contact in a zone, and the zone's electrodes.
    pub fn zone_count(&self, zone: Zone) -> (usize, usize) {
        let rows = self
            .rows
            .iter()
            .enumerate()
            .filter(|(i, _)| Zone::of_row(i + 1) == zone);
        rows.fold((0, 0), |(on, all), (_, r)| {
            (on + r.iter().filter(|&&c| c).count(), all + r.len())
        })
    }

    /// Rows (1-based) in contact across their whole width: a seal at that row.
    pub fn full_rows(&self) -> Vec<usize> {
        (0..self.rows.len())
            .filter(|&i| self.rows[i].iter().all(|&c| c))
            .map(|i| i + 1)
            .collect()
    }

    /// Whether both lateral margins touch (one of the two outermost columns on each side) in
    /// some row — the lateral bracing of high front vowels.
    pub fn lateral_contact(&self) -> bool {
        self.rows.iter().any(|r| {
            let n = r.len();
            n >= 4 && r[..2].contains(&true) && r[n - 2..].contains(&true)
        })
    }

    /// A palatogram: one line per row, `o` contact, `.` none, row 1 indented by one column.
    pub fn palatogram(&self) -> String {
        let mut out = String::new();
        for (i, r) in self.rows.iter().enumerate() {
            if r.len() < COLUMNS {
                out.push_str("  ");
            }
            let cells: Vec<&str> = r.iter().map(|&c| if c { "o" } else { "." }).collect();
            out.push_str(&cells.join(" "));
            if i + 1 < self.rows.len() {
                out.push('\n');
            }
        }
        out
    }

    /// The 62 electrodes as 0/1, row 1 first (the CSV column order of `glossa speak --epg`).
    pub fn bits(&self) -> Vec<u8> {
        self.rows.iter().flatten().map(|&c| c as u8).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_reading_layout_has_62_electrodes_in_8_rows() {
        let p = Palate::new(&Speaker::default_speaker());
        assert_eq!(p.electrodes.len(), ELECTRODES);
        let row1: Vec<usize> = p
            .electrodes
            .iter()
            .filter(|e| e.row == 1)
            .map(|e| e.column)
            .collect();
        assert_eq!(row1, vec![2, 3, 4, 5, 6, 7]);
        // Rows run back from the alveolar ridge; columns are symmetric about the midline.
        let xs: Vec<f64> = (1..=ROWS)
            .map(|r| p.electrodes.iter().find(|e| e.row == r).unwrap().at.x)
            .collect();
        assert!(xs.windows(2).all(|w| w[1] < w[0]), "{xs:?}");
        for r in 2..=ROWS {
            let z: Vec<f64> = p
                .electrodes
                .iter()
                .filter(|e| e.row == r)
                .map(|e| e.at.z)
                .collect();
            assert!((z[0] + z[7]).abs() < 1e-12 && z[0] < 0.0);
        }
        assert_eq!(Zone::of_row(2), Zone::Alveolar);
        assert_eq!(Zone::of_row(5), Zone::Palatal);
        assert_eq!(Zone::of_row(6), Zone::Velar);
    }

    #[test]
    fn a_flat_plate_pressed_up_touches_every_electrode_it_reaches() {
        // A horizontal square (two triangles) at height h under one electrode.
        let e = Vector3::new(-0.03, 0.018, 0.004);
        let at = |h: f64| {
            vec![
                Vector3::new(-0.05, h, -0.02),
                Vector3::new(0.0, h, -0.02),
                Vector3::new(0.0, h, 0.02),
                Vector3::new(-0.05, h, 0.02),
            ]
        };
        let s = TongueSurface {
            triangles: vec![[0, 1, 2], [0, 2, 3]],
        };
        assert!(!touches(&s, &at(0.017), &[], &e)); // 1 mm below: no contact
        assert!(touches(&s, &at(0.0178), &[], &e)); // 0.2 mm below: contact
        assert!(touches(&s, &at(0.0185), &[], &e)); // 0.5 mm above (one crossing above): inside
    }
}
