//! The viewer layout sent with every recording, so opening the file shows the 3D scene, the
//! area function, the activations and the distance curve without arranging anything by hand.
use super::file::{Out, WriteError, WriteResult};
use super::APP_ID;
use rerun::blueprint::{
    BarChartView, Blueprint, BlueprintActivation, ContainerLike, Horizontal, Spatial3DView, Tabs,
    TimeSeriesView, Vertical,
};
use rerun::external::re_log_types::{LogMsg, StoreKind};
use std::sync::OnceLock;

/// The layout: left the 3D view (tongue, jaw, hyoid, wall, fibres, points); right, from top,
/// the area function, the activations, the distance D, and tabs for formants, jaw and solver.
pub fn layout() -> Blueprint {
    let view3d: ContainerLike = Spatial3DView::new("vocal tract (cm)")
        .with_origin("/world")
        .into();
    let area: ContainerLike = BarChartView::new("area function (cm² vs cm from glottis)")
        .with_origin("/acoustics/area_function")
        .into();
    let acts: ContainerLike = TimeSeriesView::new("activations")
        .with_origin("/activation")
        .into();
    let dist: ContainerLike = TimeSeriesView::new("distance D to target (cm)")
        .with_origin("/distance_cm")
        .into();
    let formants: ContainerLike = TimeSeriesView::new("formants (Hz)")
        .with_origin("/acoustics/formants")
        .into();
    let jaw: ContainerLike = TimeSeriesView::new("jaw angle (°)")
        .with_origin("/jaw_angle_deg")
        .into();
    let solver: ContainerLike = TimeSeriesView::new("solver").with_origin("/solver").into();
    let more: ContainerLike = Tabs::new([formants, jaw, solver]).into();
    let right: ContainerLike = Vertical::new([area, acts, dist, more])
        .with_row_shares([1.0, 1.2, 0.8, 0.8])
        .into();
    Blueprint::new(Horizontal::new([view3d, right]).with_column_shares([1.4, 1.0]))
}

/// Send the layout into the recording (stored first in the file, activated on open).
pub fn send(out: &mut Out) -> WriteResult<()> {
    out.send_blueprint(messages().map_err(WriteError::Blueprint)?)
}

/// Makes the layout's messages on a thread of their own, once per process, and encodes them as
/// a recording writes them ([`super::file::write_layout_ahead`]), so that a recording started
/// later finds both done: the SDK makes the messages through its own threads, 1–7 ms on this VM
/// (timed; most of it waiting for those threads), and their encoding is ≈ 9.8 M instructions,
/// which the writer otherwise spent at its start, beside the run's first steps, with frames
/// queueing.
pub fn warm_up() {
    static STARTED: OnceLock<()> = OnceLock::new();
    STARTED.get_or_init(|| {
        // Also the Ctrl-C handler's thread, which the first recording of a process otherwise
        // starts (0.06–0.17 ms on the solver's thread, once 1.3 ms; timed), and the frames'
        // position buffers, touched once here rather than by the solver's copies.
        super::sink::install_signal_handler();
        let _ = std::thread::Builder::new()
            .name("glossa-record-layout".into())
            .spawn(|| {
                super::pool::fill();
                if let Ok(msgs) = messages() {
                    // Only time is lost if it fails: the recording then encodes the layout.
                    let _ = super::file::write_layout_ahead(msgs);
                }
            });
    });
}

/// The layout's messages — the blueprint store's info and chunks and the activation command —
/// made once per process: the layout is the same for every recording (and so, within a process,
/// are its ids). `Blueprint::send` makes them through two in-memory SDK streams whose threads are
/// never joined (a memory sink holds its own stream), so each recording left four idle threads
/// behind, and spent ≈ 6 M instructions on them. Disconnecting the outer stream breaks its cycle
/// (its threads are joined when it drops); the SDK's inner one stays, once.
fn messages() -> std::result::Result<&'static [LogMsg], String> {
    static MSGS: OnceLock<std::result::Result<Vec<LogMsg>, String>> = OnceLock::new();
    MSGS.get_or_init(|| {
        let (mem, storage) = rerun::RecordingStreamBuilder::new(APP_ID)
            .send_properties(false)
            .memory()
            .map_err(|e| e.to_string())?;
        layout()
            .send(&mem, BlueprintActivation::default())
            .map_err(|e| e.to_string())?;
        let msgs = storage.take();
        mem.disconnect();
        Ok(msgs
            .into_iter()
            .filter(|m| match m {
                LogMsg::BlueprintActivationCommand(_) => true,
                m => m.store_id().kind() == StoreKind::Blueprint,
            })
            .collect())
    })
    .as_deref()
    .map_err(Clone::clone)
}
