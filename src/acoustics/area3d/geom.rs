//! 2D helpers for the area function: line–segment crossings in the midsagittal plane.
use nalgebra::Vector2;

/// A point or vector in the midsagittal plane (m).
pub type P2 = Vector2<f64>;

/// z-component of the 2D cross product.
#[inline]
pub fn cross(a: &P2, b: &P2) -> f64 {
    a.x * b.y - a.y * b.x
}

/// Where the line `o + v·d` crosses the segment `a → b` (half-open at `b`, so a polyline's shared
/// vertex counts once): the line parameter `v`, or None if parallel or missed.
#[inline]
pub fn line_segment(o: &P2, d: &P2, a: &P2, b: &P2) -> Option<f64> {
    let e = b - a;
    let den = cross(d, &e);
    if den.abs() < 1e-300 {
        return None;
    }
    let ao = a - o;
    let s = cross(&ao, d) / den;
    if (0.0..1.0).contains(&s) {
        Some(cross(&ao, &e) / den)
    } else {
        None
    }
}

/// All crossings of the line `o + v·d` with a polyline (closed polygons repeat their first point).
pub fn line_polyline(o: &P2, d: &P2, pts: &[P2], out: &mut Vec<f64>) {
    for w in pts.windows(2) {
        if let Some(v) = line_segment(o, d, &w[0], &w[1]) {
            out.push(v);
        }
    }
}

/// Rotation of a jaw point about the hinge by θ about −z (θ > 0 opens), as
/// `system::points::Hinge::place` does in 3D.
pub fn hinge_place(p: &P2, hinge: &P2, theta: f64) -> P2 {
    let (s, c) = theta.sin_cos();
    let r = p - hinge;
    hinge + P2::new(c * r.x + s * r.y, -s * r.x + c * r.y)
}

/// Unit vector rotated +90° (counter-clockwise): the side of the upper/posterior wall when
/// travelling glottis → lips (up the pharynx the wall is behind, along the palate it is above).
#[inline]
pub fn left(t: &P2) -> P2 {
    P2::new(-t.y, t.x)
}
