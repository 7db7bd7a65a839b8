//! The layout written into every recording (Rerun 0.36's Rust blueprint API,
//! `rerun::blueprint`): the cell on the left with the branch-vector rose below it, the
//! time series of [`RrdOptions::series`](super::RrdOptions::series) stacked on the right (one
//! view per entity path below `series/`, so `series/angles/*` share one); the time panel on the `step` timeline, following the
//! latest frame (so the file opens on the end of the run); the blueprint, selection and
//! time panels collapsed to leave the room to the data (one click expands them; the
//! collapsed time panel keeps its time slider).

use rerun::blueprint::components::{PanelState, PlayState};
use rerun::blueprint::{
    Blueprint, BlueprintPanel, Horizontal, SelectionPanel, Spatial2DView, TimePanel, TimeSeriesView, Vertical,
};

/// The blueprint of a polydem recording.
pub fn blueprint(lines: &[super::SeriesLine]) -> Blueprint {
    let cell = Spatial2DView::new("cell").with_origin("/cell");
    let rose = Spatial2DView::new("branch-vector rose").with_origin("/rose");
    // One view per second path component: (origin, labels).
    let mut views: Vec<(String, Vec<&str>)> = Vec::new();
    for l in lines {
        let origin = format!("/{}", l.path.split('/').take(2).collect::<Vec<_>>().join("/"));
        match views.iter_mut().find(|v| v.0 == origin) {
            Some(v) => v.1.push(&l.label),
            None => views.push((origin, vec![&l.label])),
        }
    }
    let plots = Vertical::new(
        views.iter().map(|(origin, labels)| TimeSeriesView::new(labels.join(", ")).with_origin(origin.as_str()).into()),
    );
    let left = Vertical::new([cell.into(), rose.into()]).with_row_shares([3.0, 2.0]);
    Blueprint::new(Horizontal::new([left.into(), plots.into()]).with_column_shares([3.0, 2.0]))
        .with_time_panel(
            TimePanel::new()
                .with_timeline("step")
                .with_play_state(PlayState::Following)
                .with_state(PanelState::Collapsed),
        )
        .with_blueprint_panel(BlueprintPanel::new().with_state(PanelState::Collapsed))
        .with_selection_panel(SelectionPanel::new().with_state(PanelState::Collapsed))
}
