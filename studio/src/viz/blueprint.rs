//! The default layout the viewer opens with: the 3D scene on the left; the contact-mode
//! timeline, the force plots (in tabs with the tracking errors and the tracking's reference vs
//! actual series), the planner's progress (search tree and counts) and the diagnostics
//! stacked on the right. The search tree view draws nodes at (base x, base y,
//! first object coordinate or base yaw); see [`super::progress`].
//! An explicit layout (not the viewer's heuristics) also makes screenshots reproducible. The time
//! panel follows the plan's timeline, and every view shows data on it: the planner's progress
//! is logged on `plan_time` too, at the search's elapsed seconds (a view cannot follow its own
//! timeline in Rerun 0.36; see [`super::progress`]), so its plot is titled by its x axis.

use rerun::blueprint::components::PanelState;
use rerun::blueprint::{
    Blueprint, BlueprintPanel, ContainerLike, Horizontal, SelectionPanel, Spatial3DView,
    StateTimelineView, Tabs, TextLogView, TimePanel, TimeSeriesView, Vertical,
};

/// The blueprint sent with every recording.
pub fn default_blueprint() -> Blueprint {
    let right: Vec<ContainerLike> = vec![
        StateTimelineView::new("contact modes")
            .with_origin("/modes")
            .into(),
        Tabs::new([
            TimeSeriesView::new("contact forces (N)")
                .with_origin("/forces")
                .into(),
            TimeSeriesView::new("tracking errors (m)")
                .with_origin("/tracking/errors")
                .into(),
            TimeSeriesView::new("tracking: reference vs actual")
                .with_origin("/tracking")
                .with_contents(["+ /tracking/**", "- /tracking/errors/**"])
                .into(),
        ])
        .into(),
        Horizontal::new([
            Spatial3DView::new("search tree")
                .with_origin("/planner/search_tree")
                .into(),
            TimeSeriesView::new("planner (x: search time, s)")
                .with_origin("/planner")
                .with_contents(["+ /planner/**", "- /planner/search_tree/**"])
                .into(),
        ])
        .into(),
        TextLogView::new("diagnostics")
            .with_origin("/diagnostics")
            .into(),
    ];
    let root = Horizontal::new([
        Spatial3DView::new("scene").with_origin("/world").into(),
        Vertical::new(right).into(),
    ])
    .with_column_shares([0.6, 0.4]);
    Blueprint::new(root)
        .with_auto_layout(false)
        .with_auto_views(false)
        .with_blueprint_panel(BlueprintPanel::new().with_state(PanelState::Collapsed))
        .with_selection_panel(SelectionPanel::new().with_state(PanelState::Collapsed))
        .with_time_panel(TimePanel::new().with_timeline(super::PLAN_TIME))
}
