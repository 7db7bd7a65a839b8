//! The layout written into every recording: the cell on the left with the branch-vector rose
//! below it, the time series of [`RrdOptions::series`](super::RrdOptions::series) stacked on
//! the right (one view per entity path below `series/`, so `series/angles/*` share one); the
//! time panel on the `step` timeline, following the latest frame (so the file opens on the
//! end of the run); the blueprint, selection and time panels collapsed to leave the room to
//! the data (one click expands them; the collapsed time panel keeps its time slider).
//!
//! Every time-series view opens on the **whole run**: its time axis (`TimeAxis:view_range`)
//! is set to the whole timeline. Without it the viewer shows only the 2 000 steps around the
//! time cursor of any sequence timeline longer than that, which for a shear run is its last
//! few hundredths of strain.
//!
//! Rerun 0.36's Rust blueprint builder (`rerun::blueprint`) has no setter for a view's
//! properties, so this module writes the blueprint store itself, with the blueprint
//! archetypes, entity paths and activation that builder uses (`container/<id>`,
//! `view/<id>`, `view/<id>/TimeAxis`, `viewport`, the three panels). The ids are fixed (the
//! node's place in the layout), so every recording carries the same blueprint.

use rerun::external::re_log_types::{BlueprintActivationCommand, LogMsg};
use rerun::external::re_sdk_types::blueprint::archetypes::{
    ContainerBlueprint, PanelBlueprint, TimeAxis, TimePanelBlueprint, ViewBlueprint, ViewContents, ViewportBlueprint,
};
use rerun::external::re_sdk_types::blueprint::components::{
    ColumnShare, ContainerKind, IncludedContent, PanelState, PlayState, QueryExpression, RootContainer, RowShare,
    TimeRange, TimelineName, ViewClass,
};
use rerun::external::re_sdk_types::components::Name;
use rerun::external::re_sdk_types::datatypes;
use rerun::{RecordingStream, RecordingStreamBuilder, RecordingStreamResult};

use super::SeriesLine;

/// A node of the layout: a container of nodes, or a view.
enum Node {
    Container { kind: ContainerKind, shares: Vec<f32>, children: Vec<Node> },
    View { class: &'static str, name: String, origin: String },
}

impl Node {
    fn view(class: &'static str, name: impl Into<String>, origin: impl Into<String>) -> Self {
        Self::View { class, name: name.into(), origin: origin.into() }
    }
}

/// The layout of a polydem recording with these series.
fn layout(lines: &[SeriesLine]) -> Node {
    // One view per second path component: (origin, labels).
    let mut views: Vec<(String, Vec<&str>)> = Vec::new();
    for l in lines {
        let origin = format!("/{}", l.path.split('/').take(2).collect::<Vec<_>>().join("/"));
        match views.iter_mut().find(|v| v.0 == origin) {
            Some(v) => v.1.push(&l.label),
            None => views.push((origin, vec![&l.label])),
        }
    }
    let plots = views.into_iter().map(|(origin, labels)| Node::view("TimeSeries", labels.join(", "), origin));
    let left = Node::Container {
        kind: ContainerKind::Vertical,
        shares: vec![3.0, 2.0],
        children: vec![Node::view("2D", "cell", "/cell"), Node::view("2D", "branch-vector rose", "/rose")],
    };
    let right = Node::Container { kind: ContainerKind::Vertical, shares: Vec::new(), children: plots.collect() };
    Node::Container { kind: ContainerKind::Horizontal, shares: vec![3.0, 2.0], children: vec![left, right] }
}

/// The fixed id of the `k`-th node, and its hyphenated form.
fn id(k: u16) -> ([u8; 16], String) {
    let mut b = *b"polydem-layout\0\0";
    b[14..].copy_from_slice(&k.to_be_bytes());
    let hex: String = b.iter().map(|x| format!("{x:02x}")).collect();
    let text = format!("{}-{}-{}-{}-{}", &hex[..8], &hex[8..12], &hex[12..16], &hex[16..20], &hex[20..]);
    (b, text)
}

/// Log `node` and its children (numbered depth-first from `*next`) into the blueprint
/// stream; its entity path and id bytes.
fn log_node(bp: &RecordingStream, node: &Node, next: &mut u16) -> RecordingStreamResult<(String, [u8; 16])> {
    let (bytes, text) = id(*next);
    *next += 1;
    match node {
        Node::Container { kind, shares, children } => {
            let mut paths = Vec::new();
            for child in children {
                paths.push(IncludedContent(datatypes::EntityPath::from(log_node(bp, child, next)?.0)));
            }
            let mut arch = ContainerBlueprint::new(*kind).with_contents(paths);
            let shares = shares.iter().map(|&s| datatypes::Float32(s));
            arch = match kind {
                ContainerKind::Horizontal => arch.with_col_shares(shares.map(ColumnShare)),
                _ => arch.with_row_shares(shares.map(RowShare)),
            };
            let path = format!("container/{text}");
            bp.log(path.as_str(), &arch)?;
            Ok((path, bytes))
        }
        Node::View { class, name, origin } => {
            let path = format!("view/{text}");
            bp.log(format!("{path}/ViewContents"), &ViewContents::new([QueryExpression("$origin/**".into())]))?;
            let arch = ViewBlueprint::new(ViewClass((*class).into()))
                .with_display_name(Name(name.as_str().into()))
                .with_space_origin(origin.as_str());
            bp.log(path.as_str(), &arch)?;
            if *class == "TimeSeries" {
                let whole = TimeRange(datatypes::TimeRange::EVERYTHING);
                bp.log(format!("{path}/TimeAxis"), &TimeAxis::new().with_view_range(whole))?;
            }
            Ok((path, bytes))
        }
    }
}

/// Write the blueprint of a recording with these series into `stream`, activated and made
/// the application's default.
pub fn send(stream: &RecordingStream, lines: &[SeriesLine]) -> RecordingStreamResult<()> {
    let (bp, storage) = RecordingStreamBuilder::new("polydem").blueprint().memory()?;
    bp.set_time_sequence("blueprint", 0);
    let (_, root) = log_node(&bp, &layout(lines), &mut 0)?;
    bp.log("viewport", &ViewportBlueprint::new().with_root_container(RootContainer(root.into())))?;
    bp.log("blueprint_panel", &PanelBlueprint::new().with_state(PanelState::Collapsed))?;
    bp.log("selection_panel", &PanelBlueprint::new().with_state(PanelState::Collapsed))?;
    let time = TimePanelBlueprint::new()
        .with_timeline(TimelineName("step".into()))
        .with_play_state(PlayState::Following)
        .with_state(PanelState::Collapsed);
    bp.log("time_panel", &time)?;
    let msgs: Vec<LogMsg> = storage.take();
    if let Some(blueprint_id) = msgs.first().map(|m| m.store_id().clone()) {
        let activation = BlueprintActivationCommand { blueprint_id, make_active: true, make_default: true };
        stream.send_blueprint(msgs, activation);
    }
    Ok(())
}
