//! The fixed and jaw-borne boundaries of the airway as midsagittal polylines, swept laterally
//! (thesis §2.5.2: the rigid vocal-tract wall; Fig. 2.13 grid). SI metres.
use super::geom::{hinge_place, P2};
use crate::speaker::anatomy::Speaker;

/// One airway's walls. The upper/posterior wall is one polyline from the glottis end to the lips
/// end; every other boundary (larynx, jaw, teeth) is a "floor" polyline: air in a grid plane
/// extends from the upper wall toward the floor until the first tongue or floor crossing.
#[derive(Debug, Clone)]
pub struct Walls {
    /// Upper/posterior wall, glottis → lips (pharynx, velopharyngeal closure, velum, palate,
    /// upper incisor).
    pub upper: Vec<P2>,
    /// Per segment of `upper`: lateral half-width of the airway there (m).
    pub half_width: Vec<f64>,
    /// Per segment of `upper`: the palatal vault applies (y falls by depth·(z/scale)²).
    pub vaulted: Vec<bool>,
    pub vault_depth: f64,
    pub vault_scale: f64,
    /// Floor polylines (closed polygons repeat their first point).
    pub floors: Vec<Vec<P2>>,
    /// Guide rays (origin, unit direction toward the upper wall) for the midline, in order.
    pub guides: Vec<(P2, P2)>,
    /// Midline end points: glottis and the mouth end (between the incisors).
    pub start: P2,
    pub end: P2,
    /// Deepest extent of air below the upper wall where no floor is found (m).
    pub max_depth: f64,
}

fn m(p: &[f64; 2]) -> P2 {
    P2::new(p[0], p[1]) * 0.01
}

/// Centre of the radial guide fan in the oral cavity and the pharynx guide depth (cm): the fan
/// centre sits below the palate dome near the tongue body centre, like Maeda's semi-polar grid
/// (Maeda 1982; thesis Fig. 2.13 shows the same glottis → lips sequence of grid lines).
const FAN_CENTRE_CM: [f64; 2] = [-4.0, -1.5];
/// The dental-arch floor stops here (cm): behind it the pharynx must stay free.
const FLOOR_BACK_CM: f64 = -5.0;
const PHARYNX_STEP_CM: f64 = 0.45;
const FAN_STEP_DEG: f64 = 5.0;

impl Walls {
    /// The speaker's walls with the jaw at angle θ (rad).
    ///
    /// Upper wall: posterior pharyngeal wall from the glottis up to the velum tip's height, a
    /// straight closure to the velum tip (velopharyngeal port closed, as for oral vowels), then
    /// the roof back → front (velum, hard palate, upper incisor). The vault of the contact model
    /// (`contact.palate_vault`) lowers the roof laterally. Floors: the anterior laryngeal wall
    /// (fixed) and the lower incisor crown and the symphysis' lingual face (moved by θ). The
    /// mandibular body and ramus are lateral to the airway and are represented by the lateral
    /// walls at ±half-width, not as floors.
    pub fn from_speaker(sp: &Speaker, theta: f64) -> Walls {
        let w = &sp.wall;
        let roof: Vec<P2> = w.roof.iter().map(m).collect();
        let velum_tip = *roof.last().expect("roof has points");
        let mut upper: Vec<P2> = Vec::new();
        let mut half_width = Vec::new();
        let mut vaulted = Vec::new();
        let hp = w.pharynx_half_width * 0.01;
        let ho = w.oral_half_width * 0.01;
        for p in w.pharynx.iter().rev().map(m) {
            if let Some(last) = upper.last() {
                if last.y >= velum_tip.y - 1e-12 {
                    break;
                }
                half_width.push(hp);
                vaulted.push(false);
            }
            upper.push(p);
        }
        for p in roof.iter().rev() {
            half_width.push(if upper.len() == 1 || p == &velum_tip {
                hp
            } else {
                ho
            });
            vaulted.push(p != &velum_tip);
            upper.push(*p);
        }
        // In front of the incisal edge: the upper incisor's labial face (its crown polygon's
        // points in front of and below the roof's start), so planes next to the mouth end still
        // meet an upper wall.
        let edge = roof[0];
        let mut labial: Vec<P2> = sp
            .contact
            .upper_teeth
            .iter()
            .map(m)
            .filter(|p| p.x > edge.x)
            .collect();
        labial.sort_by(|a, b| a.y.total_cmp(&b.y));
        for p in labial {
            half_width.push(ho);
            vaulted.push(false);
            upper.push(p);
        }
        let hinge = m(&sp.jaw.hinge);
        let jaw = |pts: &[[f64; 2]]| -> Vec<P2> {
            let mut v: Vec<P2> = pts
                .iter()
                .map(|p| hinge_place(&m(p), &hinge, theta))
                .collect();
            v.push(v[0]);
            v
        };
        // The lower dental arch's crest (the jaw outline's upper edge in front of the molars,
        // x ≥ FLOOR_BACK_CM): laterally of a narrow tongue blade the air ends at the teeth, not
        // at the floor of the mouth. Open polyline, jaw-borne.
        let crest: Vec<P2> = sp
            .jaw
            .outline
            .windows(2)
            .filter(|s| s[0][0] >= FLOOR_BACK_CM && s[1][0] >= FLOOR_BACK_CM && s[1][0] > s[0][0])
            .flat_map(|s| [s[0], s[1]])
            .map(|p| hinge_place(&m(&p), &hinge, theta))
            .fold(Vec::new(), |mut v: Vec<P2>, p| {
                if v.last().is_none_or(|q| (p - q).norm() > 1e-12) {
                    v.push(p);
                }
                v
            });
        let floors = vec![
            w.larynx.iter().map(m).collect(),
            jaw(&sp.contact.lower_teeth),
            jaw(&sp.contact.jaw_lingual),
            crest,
        ];
        let c = m(&FAN_CENTRE_CM);
        let start = m(&w.glottis);
        let incisor = hinge_place(&m(&sp.jaw.incisor), &hinge, theta);
        let end = (roof[0] + incisor) * 0.5;
        let mut guides = Vec::new();
        let mut y = start.y + 0.25e-2;
        while y < c.y - 0.2e-2 {
            guides.push((P2::new(c.x, y), P2::new(-1.0, 0.0)));
            y += PHARYNX_STEP_CM * 0.01;
        }
        let d_end = roof[0] - c;
        let phi_end = d_end.y.atan2(d_end.x).to_degrees() + 3.0;
        let mut phi: f64 = 180.0;
        while phi > phi_end {
            let r = phi.to_radians();
            guides.push((c, P2::new(r.cos(), r.sin())));
            phi -= FAN_STEP_DEG;
        }
        Walls {
            upper,
            half_width,
            vaulted,
            vault_depth: sp.contact.palate_vault * 0.01,
            vault_scale: ho,
            floors,
            guides,
            start,
            end,
            max_depth: 0.04,
        }
    }

    /// A straight rectangular duct along +x (tests): upper wall y = +h/2, floor y = −h/2,
    /// half-width `hw`, optional vault; guides every 5 mm.
    pub fn straight_duct(length: f64, h: f64, hw: f64, vault: f64) -> Walls {
        let n = (length / 0.005).round() as usize;
        Walls {
            upper: vec![P2::new(-0.01, h / 2.0), P2::new(length + 0.01, h / 2.0)],
            half_width: vec![hw],
            vaulted: vec![vault > 0.0],
            vault_depth: vault,
            vault_scale: hw,
            floors: vec![vec![
                P2::new(-0.01, -h / 2.0),
                P2::new(length + 0.01, -h / 2.0),
            ]],
            guides: (1..n)
                .map(|i| (P2::new(i as f64 * 0.005, 0.0), P2::new(0.0, 1.0)))
                .collect(),
            start: P2::new(0.0, 0.0),
            end: P2::new(length, 0.0),
            max_depth: 2.0 * h,
        }
    }

    /// The vault offset (m) at lateral position z on a vaulted segment.
    #[inline]
    pub fn vault(&self, z: f64) -> f64 {
        let t = z / self.vault_scale;
        self.vault_depth * t * t
    }
}
