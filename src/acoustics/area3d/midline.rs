//! The vocal-tract midline for the current configuration (thesis §2.5.2, Fig. 2.13): midpoints
//! of guide rays between the upper/posterior wall and the first solid below it (tongue contour
//! at z = 0, larynx, teeth), from the glottis to the incisors; resampled, smoothed, and
//! parametrised by arc length.
use super::geom::{line_polyline, line_segment, P2};
use super::walls::Walls;

/// Resampling step before smoothing (m) and the number of [1 2 1]/4 passes: the smoothing
/// length ≈ step·√(passes/2) ≈ 4.5 mm removes the kinks where the guide fan changes shape
/// without flattening the velar bend.
const STEP: f64 = 0.002;
const PASSES: usize = 10;

/// A polyline with cumulative arc length.
#[derive(Debug, Clone)]
pub struct Midline {
    /// Points glottis → incisors (m).
    pub points: Vec<P2>,
    /// Cumulative arc length at each point (m), from 0.
    pub s: Vec<f64>,
}

impl Midline {
    /// The polyline through `points` with its arc lengths.
    pub fn from_points(points: Vec<P2>) -> Midline {
        let mut s = Vec::with_capacity(points.len());
        let mut acc = 0.0;
        for (i, p) in points.iter().enumerate() {
            if i > 0 {
                acc += (p - points[i - 1]).norm();
            }
            s.push(acc);
        }
        Midline { points, s }
    }

    /// Total arc length (m).
    pub fn length(&self) -> f64 {
        *self.s.last().unwrap_or(&0.0)
    }

    /// Point at arc length `s` (clamped to the ends).
    pub fn at(&self, s: f64) -> P2 {
        let s = s.clamp(0.0, self.length());
        let i = self
            .s
            .partition_point(|&x| x <= s)
            .clamp(1, self.points.len() - 1);
        let (s0, s1) = (self.s[i - 1], self.s[i]);
        let f = if s1 > s0 { (s - s0) / (s1 - s0) } else { 0.0 };
        self.points[i - 1] + (self.points[i] - self.points[i - 1]) * f
    }

    /// Unit tangent at `s` (central difference over ±`STEP`).
    pub fn tangent(&self, s: f64) -> P2 {
        let d = self.at(s + STEP) - self.at(s - STEP);
        let n = d.norm();
        if n > 0.0 {
            d / n
        } else {
            P2::new(1.0, 0.0)
        }
    }

    fn resample(&self, step: f64) -> Vec<P2> {
        let n = (self.length() / step).ceil().max(1.0) as usize;
        (0..=n)
            .map(|i| self.at(self.length() * i as f64 / n as f64))
            .collect()
    }
}

/// Midpoint of one guide ray, or None if it finds no upper wall.
fn midpoint(walls: &Walls, contour: &[(P2, P2)], o: &P2, d: &P2) -> Option<P2> {
    let mut vh: Option<f64> = None;
    for s in walls.upper.windows(2) {
        if let Some(v) = line_segment(o, d, &s[0], &s[1]) {
            if v > 0.0 && vh.is_none_or(|b| v < b) {
                vh = Some(v);
            }
        }
    }
    let vh = vh?;
    let mut lo = vh - walls.max_depth;
    let mut above = 0u32;
    for (a, b) in contour {
        if let Some(v) = line_segment(o, d, a, b) {
            if v >= vh {
                above += 1;
            } else if v > lo {
                lo = v;
            }
        }
    }
    if above % 2 == 1 {
        return Some(o + d * vh); // the tongue touches the wall here
    }
    let mut fixed = Vec::new();
    for f in &walls.floors {
        line_polyline(o, d, f, &mut fixed);
    }
    for v in fixed {
        if v < vh && v > lo {
            lo = v;
        }
    }
    Some(o + d * (0.5 * (vh + lo)))
}

/// The smoothed midline glottis → incisors for the tongue's midsagittal contour `contour`.
pub fn midline(walls: &Walls, contour: &[(P2, P2)]) -> Midline {
    let mut pts = vec![walls.start];
    pts.extend(
        walls
            .guides
            .iter()
            .filter_map(|(o, d)| midpoint(walls, contour, o, d)),
    );
    pts.push(walls.end);
    // Drop points that fold the line back on itself (neighbouring rays of the two guide
    // families can order their midpoints the wrong way round at the velar corner).
    let mut clean: Vec<P2> = Vec::with_capacity(pts.len());
    for p in pts {
        while clean.len() >= 2 {
            let n = clean.len();
            let a = clean[n - 1] - clean[n - 2];
            if (p - clean[n - 1]).dot(&a) < 0.0 {
                clean.pop();
            } else {
                break;
            }
        }
        if clean.last().is_none_or(|q| (p - q).norm() > 1e-6) {
            clean.push(p);
        }
    }
    let mut p = Midline::from_points(clean).resample(STEP);
    let mut next = p.clone();
    for _ in 0..PASSES {
        for i in 1..p.len() - 1 {
            next[i] = (p[i - 1] + p[i] * 2.0 + p[i + 1]) * 0.25;
        }
        std::mem::swap(&mut p, &mut next);
    }
    Midline::from_points(p)
}
