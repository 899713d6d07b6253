//! Frames buffered on the writer thread and sent columnar: one `send_columns` chunk per entity
//! per batch instead of one row per entity per frame. Most of the encoder's cost is per chunk
//! (the IPC schema, the footer's manifest row), not per byte, so small entities wait for many
//! rows ([`SMALL_ROWS`]) and the fibres' colours and radii are sent only on the frames whose
//! activations changed (the viewer shows the latest at any time). The entities, components and
//! time stamps are those of a row-wise log of each frame.
use super::columns::{colours, column, f32s, strips, vec3s};
use super::file::{Out, WriteResult};
use super::geometry::Scene;
use super::state::{activation_colour, surface_colours, unit, FrameAcoustics};
use super::{Field, Frame, ITERATION_TIMELINE, TIME_TIMELINE};
use crate::muscle::units::N_UNITS;
use nalgebra::{Matrix3, Vector3};
use rerun::components::TensorData;
use rerun::TimeColumn;

/// Rows of the tongue and the fibres (a few kB per frame at level 1) per chunk: what is left
/// to encode when a run ends is at most this many frames of them.
pub const BIG_ROWS: usize = 64;
/// Rows per chunk of the small per-frame entities and the scalar series (≈ 0.1 kB each): not
/// more, since what is left of them at the end is encoded while the run waits.
pub const SMALL_ROWS: usize = 128;

/// The time stamps of the rows of one entity (both timelines, or the one a frame has).
#[derive(Default)]
struct Rows {
    t: Vec<f64>,
    i: Vec<i64>,
    n: usize,
}

impl Rows {
    fn push(&mut self, f: &Frame) {
        self.t.extend(f.time_s);
        self.i.extend(f.iteration);
        self.n += 1;
    }
    fn indexes(&self) -> Vec<TimeColumn> {
        let mut v = Vec::with_capacity(2);
        if !self.t.is_empty() {
            v.push(TimeColumn::new_duration_secs(
                TIME_TIMELINE,
                self.t.iter().copied(),
            ));
        }
        if !self.i.is_empty() {
            v.push(TimeColumn::new_sequence(
                ITERATION_TIMELINE,
                self.i.iter().copied(),
            ));
        }
        v
    }
    fn due(&self, at: usize, force: bool) -> bool {
        self.n > 0 && (force || self.n >= at)
    }
    fn clear(&mut self) {
        self.t.clear();
        self.i.clear();
        self.n = 0;
    }
}

/// One scalar entity (`distance_cm`, `activation` with its 18 instances, F1–F4, …): a row only
/// for frames whose values are all finite (no NaN in the file, and the instances stay what they
/// name), so its rows are a subset of the frames.
#[derive(Default)]
struct Series {
    path: &'static str,
    rows: Rows,
    v: Vec<f64>,
    lens: Vec<usize>,
}

impl Series {
    fn push(&mut self, f: &Frame, v: &[f64]) {
        if !v.is_empty() && v.iter().all(|x| x.is_finite()) {
            self.rows.push(f);
            self.v.extend_from_slice(v);
            self.lens.push(v.len());
        }
    }
    fn send(&mut self, out: &mut Out) -> WriteResult<()> {
        if self.rows.n > 0 {
            let lens = std::mem::take(&mut self.lens);
            let cols = rerun::Scalars::new(self.v.drain(..)).columns(lens)?;
            out.send_columns(self.path, self.rows.indexes(), cols)?;
        }
        self.rows.clear();
        Ok(())
    }
}

/// The scalar entities, in the order of [`Batch::series`].
const SERIES: [&str; 8] = [
    "distance_cm",
    "jaw_angle_deg",
    "solver/newton_iterations",
    "solver/wall_ms",
    "solver/residual_n",
    "controller/accepted",
    "activation",
    "acoustics/formants",
];
const DISTANCE: usize = 0;
const JAW_ANGLE: usize = 1;
const NEWTON: usize = 2;
const WALL_MS: usize = 3;
const RESIDUAL: usize = 4;
const ACCEPTED: usize = 5;
const ACTIVATION: usize = 6;
const FORMANTS: usize = 7;

/// The frames not yet sent, per entity. `key`: which timelines the buffered frames carry (a
/// chunk's index columns cover every row, so a frame with another set sends the batch first).
/// `big` and `small`: the rows of the entities every frame has, sent at two cadences. Positions
/// are flat xyz in cm, colours packed RGBA. The fibres' colours and radii (`style`) are buffered
/// only on frames whose activations differ, bitwise, from the shown ones (`last_act`). An area
/// function row is its section areas (cm²) and centres (cm from the glottis) as 1-D tensors and
/// `width_lens[k]` section lengths (cm).
#[derive(Default)]
pub struct Batch {
    key: Option<(bool, bool)>,
    big: Rows,
    small: Rows,
    tongue_pos: Vec<f32>,
    tongue_col: Vec<u32>,
    fibre_pts: Vec<f32>,
    strip_lens: Vec<usize>,
    style: Rows,
    fibre_col: Vec<u32>,
    fibre_r: Vec<f32>,
    last_act: Option<[u64; N_UNITS]>,
    jaw_t: Vec<[f32; 3]>,
    jaw_m: Vec<rerun::datatypes::Mat3x3>,
    hyoid: Vec<[f32; 3]>,
    posture: Vec<f32>,
    contour: Vec<f32>,
    contour_len: Vec<usize>,
    target_rows: Rows,
    target: Vec<f32>,
    area: Rows,
    area_values: Vec<TensorData>,
    area_centres: Vec<TensorData>,
    widths: Vec<f32>,
    width_lens: Vec<usize>,
    series: Vec<Series>,
    segs: Vec<crate::acoustics::area3d::Seg>,
}

/// The buffer's contents, leaving an empty one of the same capacity (the arrays take the
/// buffers without copying; the next batch then grows no vectors).
/// An area function profile (section centre cm, area cm²) as bar-chart columns: the centres,
/// the areas and each section's length (from the centres, the first starting at the glottis).
pub fn area_bars(profile: &[[f64; 2]]) -> (Vec<f64>, Vec<f64>, Vec<f32>) {
    let x: Vec<f64> = profile.iter().map(|p| p[0]).collect();
    let y: Vec<f64> = profile.iter().map(|p| p[1]).collect();
    let mut start = 0.0;
    let widths = x
        .iter()
        .map(|c| {
            let len = 2.0 * (c - start);
            start += len;
            len as f32
        })
        .collect();
    (x, y, widths)
}

fn renew<T>(v: &mut Vec<T>) -> Vec<T> {
    std::mem::replace(v, Vec::with_capacity(v.capacity()))
}

/// m → cm, appended as three f32.
fn push_cm(out: &mut Vec<f32>, x: &Vector3<f64>) {
    out.extend(x.iter().map(|v| (v * 100.0) as f32));
}

/// Posture points (cm, midsagittal) at z = 0.
fn points2(p: &crate::posture::Posture, out: &mut Vec<f32>) {
    for q in &p.0 {
        out.extend_from_slice(&[q[0] as f32, q[1] as f32, 0.0]);
    }
}

impl Batch {
    /// An empty batch for the frames of `scene`.
    pub fn new(scene: &Scene) -> Batch {
        let series = SERIES.map(|path| Series {
            path,
            ..Series::default()
        });
        let strip_lens = scene.fibres().iter().flatten().map(|fb| fb.points.len());
        Batch {
            strip_lens: strip_lens.collect(),
            series: series.into(),
            ..Batch::default()
        }
    }

    /// Buffer one frame (sending the batch first if its timelines differ).
    pub fn push(
        &mut self,
        out: &mut Out,
        scene: &Scene,
        f: &Frame,
        field: Field,
    ) -> WriteResult<()> {
        let key = (f.time_s.is_some(), f.iteration.is_some());
        if self.key.is_some_and(|k| k != key) {
            // Data on one timeline is not seen on the other: the fibres' style is sent again.
            self.finish(out)?;
        }
        self.key = Some(key);
        self.big.push(f);
        self.small.push(f);
        // Tongue surface: vertex positions and colours (triangles are static).
        for &n in &scene.surface_nodes {
            push_cm(&mut self.tongue_pos, &f.x[n]);
        }
        surface_colours(scene, f, field, &mut self.tongue_col);
        // Jaw: rotation by θ about the hinge axis (z); `Hinge::place` turns by −θ in the xy plane.
        let th = f.jaw_angle_rad;
        let (s, c) = th.sin_cos();
        let r = Matrix3::new(c, s, 0.0, -s, c, 0.0, 0.0, 0.0, 1.0);
        let h = scene.hinge() * 100.0;
        let t = h - r * h;
        self.jaw_t.push([t.x as f32, t.y as f32, t.z as f32]);
        // Column-major, as rerun's Mat3x3.
        let m = std::array::from_fn(|k| r[(k % 3, k / 3)] as f32);
        self.jaw_m.push(rerun::datatypes::Mat3x3(m));
        let hc = scene.model.hyoid_com;
        let hy = (f.x[hc] - scene.rest()[hc]) * 100.0;
        self.hyoid.push([hy.x as f32, hy.y as f32, hy.z as f32]);
        // Fibres: one strip per fibre (the unit names are static labels), coloured and
        // thickened by its unit's activation when that changed.
        for fb in scene.fibres().iter().flatten() {
            for p in &fb.points {
                push_cm(&mut self.fibre_pts, &p.position(&f.x));
            }
        }
        let act = f.activations.map(f64::to_bits);
        if self.last_act != Some(act) {
            self.last_act = Some(act);
            self.style.push(f);
            for (u, fs) in scene.fibres().iter().enumerate() {
                let a = f.activations[u];
                let ar = unit(a);
                let c = activation_colour(a).0 .0;
                for _ in fs {
                    self.fibre_col.push(c);
                    self.fibre_r.push(0.02 + 0.04 * ar as f32);
                }
            }
        }
        // Posture points, target, midsagittal contour (their styles are static).
        points2(&f.posture, &mut self.posture);
        if let Some(tg) = &f.target {
            self.target_rows.push(f);
            points2(tg, &mut self.target);
            self.series[DISTANCE].push(f, &[f.posture.distance(tg)]);
        }
        self.segs.clear();
        scene
            .extractor
            .surface
            .cut_midsagittal(&f.x, &mut self.segs);
        for sg in &self.segs {
            for q in [sg.a, sg.b] {
                self.contour.extend_from_slice(&[
                    (q[0] * 100.0) as f32,
                    (q[1] * 100.0) as f32,
                    0.0,
                ]);
            }
        }
        self.contour_len.push(self.segs.len());
        self.series[ACTIVATION].push(f, &f.activations);
        self.series[JAW_ANGLE].push(f, &[th.to_degrees()]);
        if let Some(s) = &f.solver {
            self.series[NEWTON].push(f, &[s.newton_iterations as f64]);
            self.series[WALL_MS].push(f, &[s.wall_ms]);
            if let Some(r) = s.residual {
                self.series[RESIDUAL].push(f, &[r]);
            }
        }
        if let Some(a) = f.accepted {
            self.series[ACCEPTED].push(f, &[a as u8 as f64]);
        }
        Ok(())
    }

    /// Buffer a frame's area function and formants (`state::acoustics`), stamped with the
    /// frame's own times: they may come after later frames (the last frame's, at finish). A
    /// tract that could not be extracted is logged at once as a text entry.
    pub fn push_acoustics(
        &mut self,
        out: &mut Out,
        f: &Frame,
        a: &FrameAcoustics,
    ) -> WriteResult<()> {
        let (profile, hz) = match a {
            Ok(a) => a,
            Err(e) => {
                // A warning text entry at the frame's times, not fatal.
                let mut at = Rows::default();
                at.push(f);
                let warn = rerun::TextLog::new(e.as_str()).with_level(rerun::TextLogLevel::WARN);
                let cols = warn.columns_of_unit_batches()?;
                return out.send_columns("acoustics/error", at.indexes(), cols);
            }
        };
        let (x, y, widths) = area_bars(profile);
        self.widths.extend(widths);
        self.width_lens.push(x.len());
        self.area_values.push(y.as_slice().into());
        self.area_centres.push(x.as_slice().into());
        self.area.push(f);
        self.series[FORMANTS].push(f, hz);
        Ok(())
    }

    /// Send everything buffered and forget the fibres' shown style (at the end of the recording
    /// or when the timelines change: data on one timeline is not seen on the other).
    pub fn finish(&mut self, out: &mut Out) -> WriteResult<()> {
        self.last_act = None;
        self.send(out, true)?;
        self.key = None;
        Ok(())
    }

    /// Send the entities whose buffers are due as one chunk each (all of them when `force`):
    /// the tongue, the fibres and their styles every [`BIG_ROWS`] rows, the small per-frame
    /// entities and the scalar series every [`SMALL_ROWS`].
    pub fn send(&mut self, out: &mut Out, force: bool) -> WriteResult<()> {
        if self.big.due(BIG_ROWS, force) {
            let (n, idx) = (self.big.n, self.big.indexes());
            let per = |total: usize| std::iter::repeat_n(total / n, n);
            let nv = self.tongue_col.len();
            let pos = rerun::Mesh3D::descriptor_vertex_positions();
            let col = rerun::Mesh3D::descriptor_vertex_colors();
            let tongue = [
                column(vec3s(renew(&mut self.tongue_pos)), pos, per(nv))?,
                column(colours(renew(&mut self.tongue_col)), col, per(nv))?,
            ];
            out.send_columns("world/tongue", idx.clone(), tongue)?;
            let ns = self.strip_lens.len();
            let lens = (0..n).flat_map(|_| self.strip_lens.iter().copied());
            let fibres = strips(renew(&mut self.fibre_pts), lens);
            let d = rerun::LineStrips3D::descriptor_strips();
            out.send_columns("world/fibres", idx, [column(fibres, d, per(ns * n))?])?;
            self.big.clear();
        }
        if self.style.due(BIG_ROWS, force) {
            let per = std::iter::repeat_n(self.strip_lens.len(), self.style.n);
            let (col, rad) = (
                rerun::LineStrips3D::descriptor_colors(),
                rerun::LineStrips3D::descriptor_radii(),
            );
            let style = [
                column(colours(renew(&mut self.fibre_col)), col, per.clone())?,
                column(f32s(renew(&mut self.fibre_r)), rad, per)?,
            ];
            out.send_columns("world/fibres", self.style.indexes(), style)?;
            self.style.clear();
        }
        if self.small.due(SMALL_ROWS, force) {
            self.send_small(out)?;
        }
        if self.target_rows.due(SMALL_ROWS, force) {
            let nt = self.target_rows.n;
            let per = std::iter::repeat_n(self.target.len() / 3 / nt, nt);
            let d = rerun::Points3D::descriptor_positions();
            let target = [column(vec3s(renew(&mut self.target)), d, per)?];
            out.send_columns("world/target", self.target_rows.indexes(), target)?;
            self.target_rows.clear();
        }
        if self.area.due(SMALL_ROWS, force) {
            let bars = rerun::BarChart::update_fields()
                .with_many_values(self.area_values.drain(..))
                .with_many_abscissa(self.area_centres.drain(..))
                .columns_of_unit_batches()?;
            let widths = rerun::BarChart::update_fields()
                .with_widths(self.widths.drain(..))
                .columns(std::mem::take(&mut self.width_lens))?;
            out.send_columns(
                "acoustics/area_function",
                self.area.indexes(),
                bars.chain(widths),
            )?;
            self.area.clear();
        }
        for sr in &mut self.series {
            if sr.rows.due(SMALL_ROWS, force) {
                sr.send(out)?;
            }
        }
        Ok(())
    }

    /// The jaw's and the hyoid's transforms, the posture points and the midsagittal contour.
    fn send_small(&mut self, out: &mut Out) -> WriteResult<()> {
        let (n, idx) = (self.small.n, self.small.indexes());
        let jaw = rerun::Transform3D::update_fields()
            .with_many_translation(self.jaw_t.drain(..))
            .with_many_mat3x3(self.jaw_m.drain(..))
            .columns_of_unit_batches()?;
        out.send_columns("world/jaw", idx.clone(), jaw)?;
        let hyoid = rerun::Transform3D::update_fields()
            .with_many_translation(self.hyoid.drain(..))
            .columns_of_unit_batches()?;
        out.send_columns("world/hyoid", idx.clone(), hyoid)?;
        let per = std::iter::repeat_n(self.posture.len() / 3 / n, n);
        let d = rerun::Points3D::descriptor_positions();
        let posture = [column(vec3s(renew(&mut self.posture)), d, per)?];
        out.send_columns("world/posture", idx.clone(), posture)?;
        let segs = self.contour.len() / 6;
        let contour = strips(renew(&mut self.contour), std::iter::repeat_n(2, segs));
        let d = rerun::LineStrips3D::descriptor_strips();
        let contour = [column(contour, d, self.contour_len.drain(..))?];
        out.send_columns("world/contour", idx, contour)?;
        self.small.clear();
        Ok(())
    }
}
