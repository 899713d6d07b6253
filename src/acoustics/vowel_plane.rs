//! The F1–F2 plane of `glossa vowel-space`: published vowel means (`data/vowels/means.toml`),
//! convex hulls, how much of a reference polygon a reachable hull covers, and a density grid.
//!
//! Everything is in Hz on the plotted plane: a point is (F1, F2). Coverage of a reference set is
//! the area of (its means' convex hull ∩ the reachable hull) over the area of its hull, both
//! convex, so the intersection is one Sutherland–Hodgman clip. The convex hull of the samples
//! overstates a reachable region with holes; the density grid shows where samples really lie.
use crate::error::{GlossaError, Result};

/// The reference means shipped with glossa (sources in the file).
pub const MEANS_TOML: &str = include_str!("../../data/vowels/means.toml");

/// One published vowel mean, Hz.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Mean {
    /// Vowel label as published (IPA or the study's own).
    pub label: String,
    /// Mean F1, Hz.
    pub f1: f64,
    /// Mean F2, Hz.
    pub f2: f64,
    /// Mean F3, Hz.
    pub f3: f64,
}

/// A published set of means (one language or study).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeanSet {
    /// Short name of the set, as given on the command line.
    pub name: String,
    /// The publication the means come from.
    pub source: String,
    /// The vowel means.
    pub vowels: Vec<Mean>,
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct MeansFile {
    set: Vec<MeanSet>,
}

/// The built-in sets, in file order.
pub fn reference_sets() -> Result<Vec<MeanSet>> {
    let f: MeansFile = GlossaError::parse_toml(MEANS_TOML, "data/vowels/means.toml")?;
    Ok(f.set)
}

/// A point (F1, F2), Hz.
pub type Pt = [f64; 2];

fn cross(o: Pt, a: Pt, b: Pt) -> f64 {
    (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
}

/// Convex hull, counter-clockwise, without repeated or collinear points (Andrew's monotone
/// chain). Fewer than three distinct points give what there is.
pub fn convex_hull(points: &[Pt]) -> Vec<Pt> {
    let mut p: Vec<Pt> = points
        .iter()
        .copied()
        .filter(|q| q[0].is_finite() && q[1].is_finite())
        .collect();
    p.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    p.dedup();
    if p.len() < 3 {
        return p;
    }
    let mut hull: Vec<Pt> = Vec::with_capacity(2 * p.len());
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &Pt>> = if pass == 0 {
            Box::new(p.iter())
        } else {
            Box::new(p.iter().rev())
        };
        for &q in iter {
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], q) <= 0.0
            {
                hull.pop();
            }
            hull.push(q);
        }
        hull.pop();
    }
    hull
}

/// Area of a simple polygon (absolute value of the shoelace sum).
pub fn polygon_area(poly: &[Pt]) -> f64 {
    let n = poly.len();
    if n < 3 {
        return 0.0;
    }
    let s: f64 = (0..n)
        .map(|i| {
            let (a, b) = (poly[i], poly[(i + 1) % n]);
            a[0] * b[1] - b[0] * a[1]
        })
        .sum();
    0.5 * s.abs()
}

/// `subject` clipped to the convex, counter-clockwise `clip` (Sutherland–Hodgman).
pub fn clip_convex(subject: &[Pt], clip: &[Pt]) -> Vec<Pt> {
    let mut out = subject.to_vec();
    let n = clip.len();
    for i in 0..n {
        if out.is_empty() {
            break;
        }
        let (a, b) = (clip[i], clip[(i + 1) % n]);
        let input = std::mem::take(&mut out);
        for j in 0..input.len() {
            let (p, q) = (input[j], input[(j + 1) % input.len()]);
            let (sp, sq) = (cross(a, b, p), cross(a, b, q));
            if sp >= 0.0 {
                out.push(p);
            }
            if (sp >= 0.0) != (sq >= 0.0) {
                let t = sp / (sp - sq);
                out.push([p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])]);
            }
        }
    }
    out
}

/// Whether `p` lies inside or on the convex, counter-clockwise `hull`.
pub fn inside_convex(hull: &[Pt], p: Pt) -> bool {
    hull.len() >= 3
        && (0..hull.len()).all(|i| cross(hull[i], hull[(i + 1) % hull.len()], p) >= -1e-9)
}

/// How much of a reference set the reachable hull covers.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Coverage {
    /// Name of the reference set.
    pub set: String,
    /// Area of (the set's hull ∩ the reachable hull) / area of the set's hull, %.
    pub coverage_pct: f64,
    /// The means inside the reachable hull.
    pub means_inside: Vec<String>,
    /// The set's convex hull [[F1, F2], …] (Hz).
    pub polygon: Vec<Pt>,
}

/// Coverage of `set` by the convex, counter-clockwise `reach_hull`.
pub fn coverage(set: &MeanSet, reach_hull: &[Pt]) -> Coverage {
    let pts: Vec<Pt> = set.vowels.iter().map(|v| [v.f1, v.f2]).collect();
    let poly = convex_hull(&pts);
    let a = polygon_area(&poly);
    let cut = polygon_area(&clip_convex(&poly, reach_hull));
    Coverage {
        set: set.name.clone(),
        coverage_pct: if a > 0.0 { 100.0 * cut / a } else { 0.0 },
        means_inside: set
            .vowels
            .iter()
            .filter(|v| inside_convex(reach_hull, [v.f1, v.f2]))
            .map(|v| v.label.clone())
            .collect(),
        polygon: poly,
    }
}

/// Sample counts on a `bins` × `bins` grid over [f1 range] × [f2 range] (row = F1 bin).
pub fn density(points: &[Pt], f1: (f64, f64), f2: (f64, f64), bins: usize) -> Vec<Vec<usize>> {
    let mut g = vec![vec![0usize; bins]; bins];
    let bin = |v: f64, (lo, hi): (f64, f64)| -> Option<usize> {
        let t = (v - lo) / (hi - lo);
        (t.is_finite() && (0.0..1.0).contains(&t)).then_some((t * bins as f64) as usize)
    };
    for p in points {
        if let (Some(i), Some(j)) = (bin(p[0], f1), bin(p[1], f2)) {
            g[i][j] += 1;
        }
    }
    g
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hull_area_clip_and_coverage() {
        let sq = [
            [0.0, 0.0],
            [2.0, 0.0],
            [2.0, 2.0],
            [0.0, 2.0],
            [1.0, 1.0],
            [1.0, 0.0],
        ];
        let h = convex_hull(&sq);
        assert_eq!(h.len(), 4, "{h:?}");
        assert!((polygon_area(&h) - 4.0).abs() < 1e-12);
        let shifted: Vec<Pt> = h.iter().map(|p| [p[0] + 1.0, p[1] + 1.0]).collect();
        assert!((polygon_area(&clip_convex(&shifted, &h)) - 1.0).abs() < 1e-12);
        assert!(inside_convex(&h, [1.0, 1.0]) && !inside_convex(&h, [3.0, 1.0]));
        let set = MeanSet {
            name: "t".into(),
            source: String::new(),
            vowels: shifted
                .iter()
                .enumerate()
                .map(|(k, p)| Mean {
                    label: k.to_string(),
                    f1: p[0],
                    f2: p[1],
                    f3: 0.0,
                })
                .collect(),
        };
        let c = coverage(&set, &h);
        assert!((c.coverage_pct - 25.0).abs() < 1e-9);
        assert_eq!(c.means_inside, vec!["0".to_string()]);
    }

    #[test]
    fn reference_sets_parse_with_japanese_first() {
        let s = reference_sets().unwrap();
        assert_eq!(s[0].name, "japanese");
        for (m, j) in s[0].vowels.iter().zip(super::super::JAPANESE_MALE) {
            assert_eq!((m.f1, m.f2, m.f3), (j.f1, j.f2, j.f3));
        }
        assert!(s.len() >= 3 && s.iter().all(|x| x.vowels.len() >= 5));
    }
}
