//! The viewer layout sent with every recording, so opening the file shows the 3D scene, the
//! area function, the activations and the distance curve without arranging anything by hand.
use super::file::{Out, WriteError, WriteResult};
use super::APP_ID;
use rerun::blueprint::{
    BarChartView, Blueprint, BlueprintActivation, ContainerLike, Horizontal, Spatial2DView,
    Spatial3DView, Tabs, TextLogView, TimeSeriesView, Vertical,
};
use rerun::external::re_log_types::{LogMsg, StoreKind};
use std::sync::OnceLock;

/// The layout: left the 3D view (tongue, jaw, hyoid, wall, fibres, points); right, from top,
/// the area function, the activations, the distance D, and tabs for formants, jaw and solver.
pub fn layout() -> Blueprint {
    let series = |name: &str, origin: &str| -> ContainerLike {
        TimeSeriesView::new(name).with_origin(origin).into()
    };
    let view2d = |name: &str, origin: &str| -> ContainerLike {
        Spatial2DView::new(name).with_origin(origin).into()
    };
    let view3d = Spatial3DView::new("vocal tract (cm)").with_origin("/world");
    let area = BarChartView::new("area function (cm² vs cm from glottis)");
    let area: ContainerLike = area.with_origin("/acoustics/area_function").into();
    let acts = series("activations", "/activation");
    let dist = series("distance D to target (cm)", "/distance_cm");
    let more = [
        series("formants (Hz)", "/acoustics/formants"),
        series("jaw angle (°)", "/jaw_angle_deg"),
        series("solver", "/solver"),
        // What `speak` and `reach --formants` add (empty tabs in other recordings).
        view2d("EPG (62 electrodes, front up)", "/epg"),
        series("audio (Pa at 1 m)", "/audio"),
        TextLogView::new("segments").with_origin("/segments").into(),
        series("formant targets (Hz, %)", "/formants"),
        view2d("F1 (down) vs F2 (Hz)", "/f1_f2"),
    ];
    let right = Vertical::new([area, acts, dist, Tabs::new(more).into()]);
    let right: ContainerLike = right.with_row_shares([1.0, 1.2, 0.8, 0.8]).into();
    Blueprint::new(Horizontal::new([view3d.into(), right]).with_column_shares([1.4, 1.0]))
}

/// Send the layout into the recording (stored first in the file, activated on open).
pub fn send(out: &mut Out) -> WriteResult<()> {
    out.send_messages(messages().map_err(WriteError::Blueprint)?)
}

/// Makes the layout's messages on a thread of their own, once per process, and runs the encoder
/// once on them into a file that goes nowhere, so that a recording started later finds both
/// done: the SDK makes the messages through its own threads, and the encoder's first use pays
/// for code not yet run in the process — time the writer would otherwise spend at the start
/// of the run, with frames queueing. Also installs the Ctrl-C handler, which the first
/// recording would otherwise do on the solver's thread.
pub fn warm_up() {
    static STARTED: OnceLock<()> = OnceLock::new();
    STARTED.get_or_init(|| {
        super::writer::install_signal_handler();
        let _ = std::thread::Builder::new()
            .name("glossa-record-layout".into())
            .spawn(|| {
                // Only time is lost if it fails: the recording then does it.
                #[cfg(unix)]
                if let Ok(msgs) = messages() {
                    let _ = Out::create(std::path::Path::new("/dev/null")).and_then(|mut out| {
                        out.send_messages(msgs)?;
                        out.finish()
                    });
                }
            });
    });
}

/// The layout's messages — the blueprint store's info and chunks and the activation command —
/// made once per process: the layout is the same for every recording. `Blueprint::send` makes
/// them through in-memory SDK streams whose threads are never joined (a memory sink holds its
/// own stream), so making them per recording left idle threads behind. Disconnecting the outer
/// stream breaks its cycle (its threads are joined when it drops); the SDK's inner one stays,
/// once.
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
