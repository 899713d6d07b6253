//! The viewer layout sent with every recording, so opening the file shows the 3D scene, the
//! area function, the activations and the distance curve without arranging anything by hand.
use super::file::{Out, WriteResult};
use rerun::blueprint::{
    BarChartView, Blueprint, BlueprintActivation, ContainerLike, Horizontal, Spatial3DView, Tabs,
    TimeSeriesView, Vertical,
};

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
    out.send_blueprint(&layout(), BlueprintActivation::default())
}
