//! The airway cross-section in one grid plane (thesis §2.5.2, Fig. 2.14): inside the vocal-tract
//! wall, not occupied by the tongue or the jaw/teeth, integrated exactly over the lateral axis.
//!
//! Plane coordinates: `v` along the plane's midsagittal line toward the upper/posterior wall,
//! `z` lateral. At each z the air is the chord from the upper wall (lowered by the palatal vault)
//! down to the first solid: a tongue crossing or a floor (larynx, lower teeth, symphysis); a point
//! of the wall inside the tongue (contact penetration) gives no air. Only air connected to the
//! upper wall counts, so closed pockets under the tongue (sublingual space) are excluded.
//! The chord length is piecewise linear in z between the z of the cut segments' end points (and
//! quadratic under the vault), so a 2-point Gauss rule on those intervals is exact for
//! polyhedral tongues and parabolic vaults; intervals are also split to ≤ 2 mm to bound the error
//! where the vaulted wall passes a roof vertex or a chord closes.
use super::geom::{cross, left, line_segment, P2};
use super::tongue::Seg;
use super::walls::Walls;

/// A grid plane: through `o` (z = 0) with unit normal `t` (the midline tangent) and in-plane
/// direction `n` = `t` rotated +90°, toward the upper/posterior wall.
#[derive(Debug, Clone, Copy)]
pub struct Plane {
    /// Centre of the plane on the midline (m).
    pub o: P2,
    /// Unit normal: the midline tangent.
    pub t: P2,
    /// Unit in-plane direction toward the upper/posterior wall.
    pub n: P2,
}

/// One cross-section's numbers (m, m²).
#[derive(Debug, Clone, Copy)]
pub struct CrossSection {
    /// Airway area (m²).
    pub area: f64,
    /// Lateral half-width of the airway at the plane (m).
    pub half_width: f64,
    /// The plane meets the upper wall under the (vaulted) oral roof, not the pharynx.
    pub oral: bool,
    /// v of the upper wall on the midsagittal line (m).
    pub wall_v: f64,
    /// v of the air's lower end on the midsagittal line (m).
    pub floor_v: f64,
    /// The plane's line found no upper wall (area 0).
    pub missed: bool,
}

const MAX_STEP: f64 = 0.002;

/// An air chord shorter than this (m) is tongue–wall contact, not airway. Between two mesh
/// nodes pressed against a curved wall the flat element face stands off it by the sagitta
/// h²κ/8 — at level 1, h ≈ 1 cm across the dorsum under a vault of curvature κ ≈ 0.5 cm⁻¹,
/// ≈ 0.6 mm — a gap of the discretisation that soft mucosa under contact pressure closes. The
/// same threshold marks an EPG electrode as touched ([`super::epg`]), so a palatogram and the
/// area function agree on where the tongue meets the roof.
pub const CONTACT_GAP: f64 = 0.0005;
/// The largest air chord (m) under a tongue face whose corners all touch the roof that still
/// counts as contact: above the stand-off such faces show against the vaulted palate at level 1
/// (their sagitta h²κ/8, measured 0.5–1.2 mm), with margin. A longer chord under such a face is
/// air against another wall (e.g. the pharyngeal wall beside the velum).
pub const ROOF_STANDOFF: f64 = 0.002;
const G: f64 = 0.288_675_134_594_812_9; // 1/(2√3): 2-point Gauss abscissa on [-1/2, 1/2]

struct Ctx<'a> {
    walls: &'a Walls,
    plane: &'a Plane,
    segs: &'a [Seg],
    fixed: &'a [f64],
    v0: f64,
    k0: usize,
    hw: f64,
    /// The plane's own wall piece and its neighbours, as [`Piece`]s.
    near: [Piece; NEAR],
    n_near: usize,
}

/// Upper-wall segments searched at each lateral z: the plane's own and two either side.
const NEAR: usize = 5;

/// How an upper-wall segment moves laterally.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Shape {
    Flat,
    Vaulted,
    Rounded,
}

/// One upper-wall segment `a → b` against the plane's line `o + v·n`, the crossing's terms
/// that do not depend on z: shifted by `g·u` (a fixed direction for the segment, a size `g` for
/// the z) the segment is crossed at s = (cs − g·ps)/den along it and v = (cv − g·pv)/den on the
/// line (the cross products of [`line_segment`] are linear in the shift), so a chord need not
/// recompute each segment's crossing at each z, which was most of a chord's cost.
#[derive(Debug, Clone, Copy)]
struct Piece {
    shape: Shape,
    den: f64,
    cs: f64,
    ps: f64,
    cv: f64,
    pv: f64,
}

impl Piece {
    const NONE: Piece = Piece {
        shape: Shape::Flat,
        den: 0.0,
        cs: 0.0,
        ps: 0.0,
        cv: 0.0,
        pv: 0.0,
    };

    fn new(w: &Walls, j: usize, plane: &Plane) -> Piece {
        let (a, b) = (w.upper[j], w.upper[j + 1]);
        let e = b - a;
        let (shape, u) = if w.vaulted[j] {
            (Shape::Vaulted, P2::new(0.0, 1.0))
        } else if w.rounded[j] && w.round_depth > 0.0 {
            (Shape::Rounded, left(&e) / e.norm())
        } else {
            (Shape::Flat, P2::zeros())
        };
        let ao = a - plane.o;
        Piece {
            shape,
            den: cross(&plane.n, &e),
            cs: cross(&ao, &plane.n),
            ps: cross(&u, &plane.n),
            cv: cross(&ao, &e),
            pv: cross(&u, &e),
        }
    }

    /// v of the crossing with the segment shifted by `g` (None if parallel or missed).
    #[inline]
    fn crossing(&self, g: f64) -> Option<f64> {
        if self.den.abs() < 1e-300 {
            return None;
        }
        let s = (self.cs - g * self.ps) / self.den;
        (0.0..1.0)
            .contains(&s)
            .then(|| (self.cv - g * self.pv) / self.den)
    }
}

impl Ctx<'_> {
    /// Shift of upper-wall segment `j` at lateral z (subtracted from its points): the palatal
    /// vault lowers the roof by depth·(z/scale)²; the rounded pharynx moves the posterior wall
    /// toward the air by r·(1 − √(1 − (z/hw)²)) (an elliptic arc reaching r at the lateral wall).
    fn shift(&self, j: usize, z: f64) -> P2 {
        let w = self.walls;
        if w.vaulted[j] {
            P2::new(0.0, w.vault(z))
        } else if w.rounded[j] && w.round_depth > 0.0 {
            let e = w.upper[j + 1] - w.upper[j];
            let t = (z / self.hw).clamp(-1.0, 1.0);
            left(&e) / e.norm() * (w.round_depth * (1.0 - (1.0 - t * t).sqrt()))
        } else {
            P2::zeros()
        }
    }

    /// Upper wall at lateral z: the crossing with the shifted (vaulted or rounded) wall nearest
    /// to the midsagittal one, so the section follows the same wall piece laterally.
    fn wall_v(&self, z: f64) -> f64 {
        let w = self.walls;
        if (w.vault_depth == 0.0 && w.round_depth == 0.0) || z == 0.0 {
            return self.v0;
        }
        let mut best: Option<f64> = None;
        // Only the plane's own wall piece and its neighbours: the plane's line also crosses far
        // parts of the wall (the roof, seen from the bottom of the pharynx), which are not the
        // lateral continuation of this section's wall. Shift sizes as in [`Ctx::shift`].
        let vault = w.vault(z);
        let round = {
            let t = (z / self.hw).clamp(-1.0, 1.0);
            w.round_depth * (1.0 - (1.0 - t * t).sqrt())
        };
        for p in &self.near[..self.n_near] {
            let g = match p.shape {
                Shape::Flat => 0.0,
                Shape::Vaulted => vault,
                Shape::Rounded => round,
            };
            if let Some(v) = p.crossing(g) {
                if best.is_none_or(|b| (v - self.v0).abs() < (b - self.v0).abs()) {
                    best = Some(v);
                }
            }
        }
        best.unwrap_or_else(|| {
            // Off the end of the wall piece: extend its shifted segment as a straight line.
            let sh = self.shift(self.k0, z);
            let e = w.upper[self.k0 + 1] - w.upper[self.k0];
            let mn = P2::new(-e.y, e.x);
            let den = mn.dot(&self.plane.n);
            if den.abs() < 1e-12 {
                self.v0
            } else {
                self.v0 - mn.dot(&sh) / den
            }
        })
    }

    /// The air chord at lateral z: (length ≥ 0, lower end v).
    fn chord(&self, z: f64) -> (f64, f64) {
        self.chord_among(z, self.segs.iter())
    }

    /// [`Ctx::chord`] with only `segs` of the cut, which must include every segment spanning z
    /// (the result is the same: the lowest end is a maximum and the crossings above a count).
    fn chord_among<'s>(&self, z: f64, segs: impl Iterator<Item = &'s Seg>) -> (f64, f64) {
        let vh = self.wall_v(z);
        let mut lo = vh - self.walls.max_depth;
        let mut lo_on_roof = false;
        let mut above = 0u32;
        for s in segs {
            if (s.a[1] <= z) != (s.b[1] <= z) {
                let v = s.a[0] + (z - s.a[1]) / (s.b[1] - s.a[1]) * (s.b[0] - s.a[0]);
                if v >= vh {
                    above += 1;
                } else if v > lo {
                    lo = v;
                    lo_on_roof = s.on_roof;
                }
            }
        }
        // Inside the tongue, or under a face whose corners all touch the roof, within the
        // face's stand-off: contact.
        if above % 2 == 1 || (lo_on_roof && vh - lo <= ROOF_STANDOFF) {
            return (0.0, vh);
        }
        // Floors below the midsagittal wall point: a shifted (vaulted or rounded) wall that has
        // passed a floor (the laryngeal wall near the glottis, the teeth under the vault's edge)
        // leaves no air there, instead of air down to `max_depth` beneath the floor.
        let top = vh.max(self.v0);
        for &v in self.fixed {
            if v < top && v > lo {
                lo = v;
            }
        }
        let chord = vh - lo;
        (if chord > CONTACT_GAP { chord } else { 0.0 }, lo.min(vh))
    }
}

/// Space a cross-section reuses from the previous plane's.
#[derive(Debug, Default)]
pub struct Scratch {
    /// The z that bound the integration intervals.
    zs: Vec<f64>,
    /// The cut's segments by their lower z, and those that may span the current interval.
    order: Vec<(f64, usize)>,
    active: Vec<usize>,
    /// The floors' crossings.
    fixed: Vec<f64>,
}

/// The air chord's length (m) at each lateral `z` of `zs` in `plane` (0 where the tongue or a
/// floor meets the upper wall, e.g. tongue–palate contact), and the plane's half-width (m); None
/// when the plane's line meets no upper wall.
pub fn chords(walls: &Walls, plane: &Plane, segs: &[Seg], zs: &[f64]) -> Option<(Vec<f64>, f64)> {
    let mut fixed = Vec::new();
    let ctx = context(walls, plane, segs, &mut fixed)?;
    let hw = ctx.hw;
    Some((zs.iter().map(|&z| ctx.chord(z).0).collect(), hw))
}

/// The upper wall the plane's line meets first (v along `n`, segment index), its half-width
/// there, and the floors' crossings in `fixed`.
fn context<'a>(
    walls: &'a Walls,
    plane: &'a Plane,
    segs: &'a [Seg],
    fixed: &'a mut Vec<f64>,
) -> Option<Ctx<'a>> {
    let mut hit: Option<(f64, usize)> = None;
    for (j, s) in walls.upper.windows(2).enumerate() {
        if let Some(v) = line_segment(&plane.o, &plane.n, &s[0], &s[1]) {
            if v > 0.0 && hit.is_none_or(|(b, _)| v < b) {
                hit = Some((v, j));
            }
        }
    }
    let (v0, k0) = hit?;
    let (a, b) = (walls.upper[k0], walls.upper[k0 + 1]);
    let e = b - a;
    let f = ((plane.o + plane.n * v0 - a).dot(&e) / e.norm_squared()).clamp(0.0, 1.0);
    let hw = walls.half_width[k0] + (walls.half_width[k0 + 1] - walls.half_width[k0]) * f;
    fixed.clear();
    for f in &walls.floors {
        super::geom::line_polyline(&plane.o, &plane.n, f, fixed);
    }
    let mut near = [Piece::NONE; NEAR];
    let mut n_near = 0;
    for j in k0.saturating_sub(2)..(k0 + 3).min(walls.upper.len() - 1) {
        near[n_near] = Piece::new(walls, j, plane);
        n_near += 1;
    }
    Some(Ctx {
        walls,
        plane,
        segs,
        fixed,
        v0,
        k0,
        hw,
        near,
        n_near,
    })
}

/// The cross-section of the airway in `plane`; `segs` is the tongue's cut by the plane
/// ([`super::tongue::TongueSurface::cut_plane`]).
pub fn cross_section(
    walls: &Walls,
    plane: &Plane,
    segs: &[Seg],
    scratch: &mut Scratch,
) -> CrossSection {
    let Scratch {
        zs,
        order,
        active,
        fixed,
    } = scratch;
    // Half-width at the wall point: linear between the segment's vertices.
    let Some(ctx) = context(walls, plane, segs, fixed) else {
        return CrossSection {
            area: 0.0,
            half_width: 0.0,
            oral: false,
            wall_v: 0.0,
            floor_v: 0.0,
            missed: true,
        };
    };
    let (v0, k0, hw) = (ctx.v0, ctx.k0, ctx.hw);
    zs.clear();
    zs.push(-hw);
    zs.push(hw);
    let deep = v0 - 2.0 * walls.max_depth - walls.vault_depth;
    for s in segs {
        if s.a[0].max(s.b[0]) > deep {
            for z in [s.a[1], s.b[1]] {
                if z > -hw && z < hw {
                    zs.push(z);
                }
            }
        }
    }
    zs.sort_unstable_by(f64::total_cmp);
    // A sweep over z: each interval's chords test only the segments whose z-range overlaps it
    // (testing every segment of the cut for every chord dominated an extraction's cost).
    order.clear();
    order.extend(
        segs.iter()
            .enumerate()
            .map(|(i, s)| (s.a[1].min(s.b[1]), i)),
    );
    order.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
    active.clear();
    let mut next = 0;
    let mut area = 0.0;
    for w in zs.windows(2) {
        let span = w[1] - w[0];
        if span <= 1e-12 {
            continue;
        }
        while next < order.len() && order[next].0 < w[1] {
            active.push(order[next].1);
            next += 1;
        }
        active.retain(|&i| segs[i].a[1].max(segs[i].b[1]) > w[0]);
        let among = |z: f64| ctx.chord_among(z, active.iter().map(|&i| &segs[i])).0;
        let n = (span / MAX_STEP).ceil() as usize;
        let h = span / n as f64;
        for i in 0..n {
            let c = w[0] + (i as f64 + 0.5) * h;
            area += 0.5 * h * (among(c - G * h) + among(c + G * h));
        }
    }
    CrossSection {
        area,
        half_width: hw,
        oral: walls.vaulted[k0],
        wall_v: v0,
        floor_v: ctx.chord(0.0).1,
        missed: false,
    }
}
