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
    /// Per vertex of `upper`: lateral half-width of the airway there (m), linear in between.
    pub half_width: Vec<f64>,
    /// Per segment of `upper`: the palatal vault applies (y falls by depth·(z/scale)²).
    pub vaulted: Vec<bool>,
    /// Depth of the palatal vault at `vault_scale` (m).
    pub vault_depth: f64,
    /// Lateral distance over which the vault reaches `vault_depth` (m).
    pub vault_scale: f64,
    /// Per segment of `upper`: the posterior pharyngeal wall is rounded laterally (it comes
    /// forward by `round_depth` at the lateral wall, an elliptic arc; see [`PHARYNX_ROUND_CM`]).
    pub rounded: Vec<bool>,
    /// How far the rounded pharyngeal wall comes forward at the lateral wall (m).
    pub round_depth: f64,
    /// Floor polylines (closed polygons repeat their first point).
    pub floors: Vec<Vec<P2>>,
    /// Guide rays (origin, unit direction toward the upper wall) for the midline, in order.
    pub guides: Vec<(P2, P2)>,
    /// Midline start: the glottis.
    pub start: P2,
    /// Midline end: the mouth end, between the incisors.
    pub end: P2,
    /// Deepest extent of air below the upper wall where no floor is found (m).
    pub max_depth: f64,
    /// Top of the anterior laryngeal wall: the epiglottis bridges it to the tongue root
    /// (see [`Walls::with_epiglottis`]); None for test ducts.
    pub epiglottis_base: Option<P2>,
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
/// How far the posterior pharyngeal wall comes forward at the lateral walls (cm): axial MRI
/// sections of the oro- and laryngopharynx are rounded (elliptic to kidney-shaped, lateral
/// width ≈ 3–3.5 cm, the posterior wall concave forward), not rectangular; an elliptic arc of
/// half the lateral half-width (0.8 cm for 1.6 cm) takes 0.34 cm² from a 3.2 cm-wide section
/// with a flat tongue root, and closes its corners first when the root approaches the wall.
pub const PHARYNX_ROUND_CM: f64 = 0.8;
const FAN_STEP_DEG: f64 = 5.0;

/// Lateral half-width of the oral airway along the roof, (x cm behind the incisal edge as a
/// negative x, half-width cm): the lingual (palatal) width of an adult male upper dental arch at
/// the gingival margin, where the palatal vault meets the teeth — about 2.5 cm between the
/// canines, 3.0–3.3 cm between the premolars, 3.7 cm at the first and 4.0 cm at the second
/// molars (orthodontic arch-width norms; approximate, not one speaker) — then narrowing through
/// the faucial isthmus (palatoglossal arches, ≈ 3.2 cm) to the oropharynx. Behind the last
/// entry the speaker's pharynx half-width applies. A rectangle of constant width (the previous
/// model, 2.2 cm everywhere) overstated the oral areas most where the arch is narrow.
pub const DENTAL_ARCH_CM: [(f64, f64); 8] = [
    (0.0, 1.2),
    (-1.0, 1.3),
    (-1.8, 1.5),
    (-2.5, 1.65),
    (-3.3, 1.85),
    (-4.3, 2.0),
    (-5.2, 1.9),
    (-6.0, 1.6),
];

/// Half-width (m) of the oral airway at x (m) by linear interpolation in [`DENTAL_ARCH_CM`],
/// clamped to the end values, never wider than `max` (the speaker's oral half-width).
pub fn arch_half_width(x: f64, max: f64) -> f64 {
    let xc = x * 100.0;
    let t = &DENTAL_ARCH_CM;
    let hw = if xc >= t[0].0 {
        t[0].1
    } else if xc <= t[t.len() - 1].0 {
        t[t.len() - 1].1
    } else {
        let k = t
            .windows(2)
            .position(|w| xc <= w[0].0 && xc >= w[1].0)
            .unwrap_or(0);
        let (a, b) = (t[k], t[k + 1]);
        a.1 + (b.1 - a.1) * (xc - a.0) / (b.0 - a.0)
    };
    (hw * 0.01).min(max)
}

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
        let mut rounded = Vec::new();
        let hp = w.pharynx_half_width * 0.01;
        let ho = w.oral_half_width * 0.01;
        for p in w.pharynx.iter().rev().map(m) {
            if let Some(last) = upper.last() {
                if last.y >= velum_tip.y - 1e-12 {
                    break;
                }
                vaulted.push(false);
                rounded.push(true);
            }
            half_width.push(hp);
            upper.push(p);
        }
        for p in roof.iter().rev() {
            // The straight velopharyngeal closure (pharynx top → velum tip) stays pharyngeal.
            half_width.push(if p == &velum_tip {
                hp
            } else {
                arch_half_width(p.x, ho)
            });
            vaulted.push(p != &velum_tip);
            rounded.push(false);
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
            half_width.push(arch_half_width(p.x, ho));
            vaulted.push(false);
            rounded.push(false);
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
            rounded,
            round_depth: PHARYNX_ROUND_CM * 0.01,
            floors,
            guides,
            start,
            end,
            max_depth: 0.04,
            epiglottis_base: w.larynx.first().map(m),
        }
    }

    /// These walls with the epiglottis as a floor: a straight segment from the top of the
    /// anterior laryngeal wall to the nearest point of the tongue's midsagittal contour
    /// (`contour`, segments in x, y). The epiglottis rises from the larynx and is tied to the
    /// tongue base (glossoepiglottic folds) and the hyoid, so the airway above the larynx ends
    /// at it; the vallecula in front of it is a side pocket. Without it, planes between the
    /// larynx top and a tongue root pulled forward (GGp) found no floor and counted air down
    /// to `max_depth` (4 cm: 12.8 cm² spikes in /i/).
    pub fn with_epiglottis(&self, contour: &[(P2, P2)]) -> Walls {
        let mut w = self.clone();
        if let Some(base) = self.epiglottis_base {
            let nearest = contour
                .iter()
                .flat_map(|(a, b)| [*a, *b])
                .filter(|p| p.y >= base.y - 0.005)
                .min_by(|p, q| (p - base).norm().total_cmp(&(q - base).norm()));
            if let Some(tip) = nearest {
                if (tip - base).norm() > 1e-6 {
                    w.floors.push(vec![base, tip]);
                }
            }
        }
        w
    }

    /// A straight rectangular duct along +x (tests): upper wall y = +h/2, floor y = −h/2,
    /// half-width `hw`, optional vault; guides every 5 mm.
    pub fn straight_duct(length: f64, h: f64, hw: f64, vault: f64) -> Walls {
        let n = (length / 0.005).round() as usize;
        Walls {
            upper: vec![P2::new(-0.01, h / 2.0), P2::new(length + 0.01, h / 2.0)],
            half_width: vec![hw, hw],
            vaulted: vec![vault > 0.0],
            vault_depth: vault,
            vault_scale: hw,
            rounded: vec![false],
            round_depth: 0.0,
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
            epiglottis_base: None,
        }
    }

    /// The vault offset (m) at lateral position z on a vaulted segment.
    #[inline]
    pub fn vault(&self, z: f64) -> f64 {
        let t = z / self.vault_scale;
        self.vault_depth * t * t
    }
}
