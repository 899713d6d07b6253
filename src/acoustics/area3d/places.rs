//! Places of articulation along the extracted tract, and the narrowest section at each: what a
//! phonetician reads off an MRI area function (Story, Titze & Hoffman 1996 place /i/'s
//! constriction at the hard palate, /u/'s at the velum, /a/'s in the lower pharynx).
//!
//! A grid plane's place follows the upper wall its line meets: the pharyngeal wall (the larynx
//! where the plane's centre lies below the top of the anterior laryngeal wall — the epilarynx
//! and laryngopharynx, which the tongue root does not face), the velum behind the
//! posterior nasal spine, the hard palate, and the alveolar ridge in front of the boundary
//! between EPG rows 2 and 3 ([`super::epg`]), so the places and the palatogram's zones agree.
use super::epg::{Palate, ROWS};
use super::{GridPlane, TractAreas};
use crate::acoustics::area::AREA_FLOOR_CM2;
use crate::speaker::anatomy::Speaker;

/// Where along the tract a section lies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Place {
    /// Epilarynx and laryngopharynx, below the top of the anterior laryngeal wall.
    Larynx,
    /// Facing the posterior pharyngeal wall.
    Pharynx,
    /// Under the velum, behind the posterior nasal spine.
    Velar,
    /// Under the hard palate.
    Palatal,
    /// Under the alveolar ridge (in front of EPG rows 2–3).
    Alveolar,
}

impl Place {
    /// Glottis to lips.
    pub const ALL: [Place; 5] = [
        Place::Larynx,
        Place::Pharynx,
        Place::Velar,
        Place::Palatal,
        Place::Alveolar,
    ];

    /// Lower-case name, as in JSON and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Place::Larynx => "larynx",
            Place::Pharynx => "pharynx",
            Place::Velar => "velar",
            Place::Palatal => "palatal",
            Place::Alveolar => "alveolar",
        }
    }

    /// The place named `s` (see [`Place::name`]).
    pub fn parse(s: &str) -> Option<Place> {
        Place::ALL.into_iter().find(|p| p.name() == s)
    }
}

/// The boundaries between places on the speaker's roof (m).
#[derive(Debug, Clone, Copy)]
pub struct Landmarks {
    /// Behind this x the roof is the velum.
    pub pns_x: f64,
    /// In front of this x the roof is the alveolar ridge.
    pub alveolar_x: f64,
    /// Below this y the airway is the larynx (the top of the anterior laryngeal wall).
    pub larynx_top_y: f64,
}

impl Landmarks {
    /// The speaker's landmarks (from its EPG palate and laryngeal wall).
    pub fn new(sp: &Speaker) -> Landmarks {
        let palate = Palate::new(sp);
        let row_x = |r: usize| {
            palate
                .electrodes
                .iter()
                .find(|e| e.row == r)
                .map(|e| e.at.x)
                .unwrap_or(0.0)
        };
        Landmarks {
            pns_x: row_x(ROWS),
            alveolar_x: 0.5 * (row_x(2) + row_x(3)),
            larynx_top_y: sp.wall.larynx.iter().map(|p| p[1]).fold(f64::MIN, f64::max) * 0.01,
        }
    }

    /// The place of one grid plane of an extracted tract.
    pub fn place(&self, gp: &GridPlane) -> Place {
        let wall_x = (gp.plane.o + gp.plane.n * gp.section.wall_v).x;
        // Non-vaulted walls in front of the velum are the incisors' lingual faces: alveolar.
        if !gp.section.oral && wall_x < self.pns_x {
            return if gp.plane.o.y < self.larynx_top_y {
                Place::Larynx
            } else {
                Place::Pharynx
            };
        }
        if wall_x < self.pns_x {
            Place::Velar
        } else if wall_x < self.alveolar_x {
            Place::Palatal
        } else {
            Place::Alveolar
        }
    }
}

/// The narrowest section at one place.
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct Constriction {
    /// The place.
    pub place: Place,
    /// Smallest area there (cm², not floored).
    pub min_area_cm2: f64,
    /// Its distance from the glottis (cm, the plane's centre).
    pub at_cm: f64,
    /// Length of the sections there at the area floor (cm): a closure when ≥ a few mm.
    pub closed_cm: f64,
}

/// One [`Constriction`] per place the tract passes (glottis to incisors), in that order.
pub fn constrictions(tract: &TractAreas, lm: &Landmarks) -> Vec<Constriction> {
    let mut out: Vec<Constriction> = Vec::new();
    let dl = tract.section_length * 100.0;
    for gp in &tract.planes {
        let place = lm.place(gp);
        let area = gp.section.area * 1e4;
        let closed = if area < AREA_FLOOR_CM2 { dl } else { 0.0 };
        match out.iter_mut().find(|c| c.place == place) {
            Some(c) => {
                c.closed_cm += closed;
                if area < c.min_area_cm2 {
                    c.min_area_cm2 = area;
                    c.at_cm = gp.s * 100.0;
                }
            }
            None => out.push(Constriction {
                place,
                min_area_cm2: area,
                at_cm: gp.s * 100.0,
                closed_cm: closed,
            }),
        }
    }
    out.sort_by_key(|c| Place::ALL.iter().position(|p| *p == c.place));
    out
}

/// The tract's narrowest section overall (its place, area and position).
pub fn narrowest(cs: &[Constriction]) -> Option<Constriction> {
    cs.iter()
        .filter(|c| c.place != Place::Larynx)
        .min_by(|a, b| a.min_area_cm2.total_cmp(&b.min_area_cm2))
        .copied()
}
