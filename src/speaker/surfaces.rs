//! Rigid surfaces from midsagittal outlines: each outline is swept laterally into a triangle
//! ribbon (vocal-tract wall, mandible, hyoid). Contact and the area function read these.
use super::mesh::TriSurface;
use nalgebra::Vector3;

/// Sweep a polyline (cm, midsagittal) from z = −hw to +hw in `nz` strips; returns metres.
pub fn sweep(outline: &[[f64; 2]], half_width: f64, nz: usize, closed: bool) -> TriSurface {
    let nz = nz.max(1);
    let mut s = TriSurface::default();
    let m = outline.len();
    for k in 0..=nz {
        let z = -half_width + 2.0 * half_width * k as f64 / nz as f64;
        for p in outline {
            s.vertices.push(Vector3::new(p[0], p[1], z) * 0.01);
        }
    }
    let segs = if closed { m } else { m - 1 };
    for k in 0..nz {
        for i in 0..segs {
            let a = k * m + i;
            let b = k * m + (i + 1) % m;
            let (c, d) = (a + m, b + m);
            s.triangles.push([a, b, d]);
            s.triangles.push([a, d, c]);
        }
    }
    s
}

/// Append `other` to `s`.
pub fn merge(s: &mut TriSurface, other: TriSurface) {
    let off = s.vertices.len();
    s.vertices.extend(other.vertices);
    s.triangles.extend(
        other
            .triangles
            .into_iter()
            .map(|t| [t[0] + off, t[1] + off, t[2] + off]),
    );
}
