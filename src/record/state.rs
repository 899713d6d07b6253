//! The surface and fibre colours of a frame (sent columnar by the batcher), and the area
//! function and formants of the frames that get them.
use super::geometry::Scene;
use super::{Field, Frame};
use crate::acoustics::area3d::{neutral_lips, Walls};
use crate::acoustics::{AreaFunction, LIP_SECTION_CM};
use nalgebra::{Matrix3, Vector3};
use rerun::Color;

/// Displacement at the top of the colour range (cm; larger values saturate).
pub const DISPLACEMENT_TOP_CM: f64 = 1.0;
/// Equivalent strain at the top of the colour range.
pub const STRAIN_TOP: f64 = 0.3;

/// `t` clamped to [0, 1], NaN to 0.
pub fn unit(t: f64) -> f64 {
    if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    }
}

/// A perceptual blue → green → yellow ramp (viridis anchors), t clamped to [0, 1].
pub fn ramp(t: f64) -> Color {
    const A: [[f64; 3]; 5] = [
        [68.0, 1.0, 84.0],
        [59.0, 82.0, 139.0],
        [33.0, 145.0, 140.0],
        [94.0, 201.0, 98.0],
        [253.0, 231.0, 37.0],
    ];
    let s = unit(t) * 4.0;
    let i = (s.floor() as usize).min(3);
    let f = s - i as f64;
    // Channels are ≥ 0, so `+ 0.5` then truncation is `round()` without its libm call.
    let c = |k: usize| (A[i][k] + (A[i + 1][k] - A[i][k]) * f + 0.5) as u8;
    Color::from_rgb(c(0), c(1), c(2))
}

/// Fibre colour: grey at rest, red at full activation.
pub fn activation_colour(a: f64) -> Color {
    let a = unit(a);
    let l = |from: f64, to: f64| (from + (to - from) * a + 0.5) as u8;
    Color::from_rgb(l(150.0, 230.0), l(150.0, 20.0), l(150.0, 20.0))
}

/// Von Mises equivalent of the Green–Lagrange strain E = ½(FᵀF − I): √(⅔ e:e) with e the
/// deviatoric part of E. Zero under any rigid rotation; (2/3)|E11 − E22| under an isochoric
/// uniaxial stretch.
pub fn equivalent_strain(f: &Matrix3<f64>) -> f64 {
    let e = (f.transpose() * f - Matrix3::identity()) * 0.5;
    let dev = e - Matrix3::identity() * (e.trace() / 3.0);
    (2.0 / 3.0 * dev.component_mul(&dev).sum()).sqrt()
}

/// Per mesh node the mean over its elements of the element's Gauss-point mean strain.
pub fn node_strain(scene: &Scene, x: &[Vector3<f64>]) -> Vec<f64> {
    let mut sum = vec![0.0; scene.model.n_nodes];
    let mut count = vec![0u32; scene.model.n_nodes];
    for e in scene.model.elements.iter() {
        let xe: [Vector3<f64>; 8] = std::array::from_fn(|a| x[e.nodes[a]]);
        let s = (0..8)
            .map(|g| equivalent_strain(&e.deformation_gradient(&xe, g)))
            .sum::<f64>()
            / 8.0;
        for &n in &e.nodes {
            sum[n] += s;
            count[n] += 1;
        }
    }
    sum.iter()
        .zip(&count)
        .map(|(s, &c)| if c > 0 { s / c as f64 } else { 0.0 })
        .collect()
}

/// The field's colour per surface node, packed RGBA, appended to `out`.
pub fn surface_colours(scene: &Scene, f: &Frame, field: Field, out: &mut Vec<u32>) {
    let colour = |t: f64| ramp(t).0 .0;
    let rest = scene.rest();
    match field {
        Field::Displacement => {
            let d = |n: usize| (f.x[n] - rest[n]).norm() * 100.0 / DISPLACEMENT_TOP_CM;
            out.extend(scene.surface_nodes.iter().map(|&n| colour(d(n))));
        }
        Field::Strain => {
            let s = node_strain(scene, &f.x);
            let nodes = scene.surface_nodes.iter();
            out.extend(nodes.map(|&n| colour(s[n] / STRAIN_TOP)));
        }
        Field::Activation => {
            let a = |u: &Option<usize>| u.map_or(0.0, |u| f.activations[u]);
            out.extend(scene.nearest_unit.iter().map(|u| colour(a(u))));
        }
    }
}

/// A frame's area function (cm from the glottis, cm²; lip tube included) and F1–F4 (Hz), or
/// why its tract could not be extracted.
pub type FrameAcoustics = std::result::Result<(Vec<[f64; 2]>, Vec<f64>), String>;

/// The expensive part of a frame (the 3D area function, thesis §2.5.2, then the formants),
/// which touches no file.
pub fn acoustics(scene: &Scene, f: &Frame) -> FrameAcoustics {
    tract(scene, f).map(|af| (af.profile_cm(), tract_formants(&af)))
}

/// The frame's area function, lip tube included, or why its tract could not be extracted.
pub fn tract(scene: &Scene, f: &Frame) -> std::result::Result<AreaFunction, String> {
    (|| -> crate::error::Result<_> {
        let table = scene.lips.as_ref().ok_or_else(|| {
            crate::error::GlossaError::Invalid("built-in lip table unavailable".into())
        })?;
        let tube = match f.lips.as_deref() {
            None | Some("neutral") => neutral_lips(table)?,
            Some(v) => table.get(v)?,
        };
        let walls = Walls::from_speaker(&scene.model.speaker, f.jaw_angle_rad);
        scene
            .extractor
            .extract(&walls, &f.x)?
            .area_function()?
            .with_lips(&tube, LIP_SECTION_CM)
    })()
    .map_err(|e| e.to_string())
}

/// F1–F4 (Hz) of a tract.
pub fn tract_formants(af: &AreaFunction) -> Vec<f64> {
    crate::acoustics::formant_frequencies(af, 4)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strain_is_zero_under_rotation_and_closed_form_under_stretch() {
        let r = nalgebra::Rotation3::from_euler_angles(0.3, -0.7, 1.1).into_inner();
        assert!(equivalent_strain(&r) < 1e-12);
        let l: f64 = 1.3;
        let f = Matrix3::from_diagonal(&Vector3::new(l, l.powf(-0.5), l.powf(-0.5)));
        let e11 = 0.5 * (l * l - 1.0);
        let e22 = 0.5 * (1.0 / l - 1.0);
        assert!((equivalent_strain(&f) - 2.0 / 3.0 * (e11 - e22).abs()).abs() < 1e-12);
    }

    #[test]
    fn ramp_ends_and_clamps() {
        assert_eq!(ramp(0.0), Color::from_rgb(68, 1, 84));
        assert_eq!(ramp(1.0), Color::from_rgb(253, 231, 37));
        assert_eq!(ramp(7.0), ramp(1.0));
        assert_eq!(ramp(f64::NAN), ramp(0.0));
    }
}
