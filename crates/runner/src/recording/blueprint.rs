//! The default blueprint of a recording: its [`Layout`] sent as a Rerun blueprint store inside the
//! `.rrd` file, activated when the file is opened.
//!
//! Built from the blueprint archetypes of the Rerun 0.36 SDK rather than its `rerun::blueprint`
//! builder, for two reasons: the builder draws a random UUID per view and container (so two runs
//! would differ in their blueprints), and its time-series view does not expose the time-axis and
//! legend properties. Ids here are derived from each block's position in the tree, and every time
//! series view shows the whole timeline (the viewer's default is a window of about 60 s around the
//! time cursor, which leaves the fault off screen).

use rerun::external::re_log_types::StoreKind;
use rerun::external::re_sdk_types::blueprint::archetypes::{
    ContainerBlueprint, PlotLegend, TimeAxis, TimePanelBlueprint, ViewBlueprint, ViewContents,
    ViewportBlueprint,
};
use rerun::external::re_sdk_types::blueprint::components::{
    AbsoluteTimeRange, AutoLayout, AutoViews, ContainerKind, Corner2D, IncludedContent, LinkAxis,
    PlayState, RootContainer, TimeRange, TimelineName, ViewClass,
};
use rerun::external::re_sdk_types::datatypes;
use rerun::time::{TimeInt, TimePoint, Timeline};

use super::TIMELINE;
use super::content::LoggedRun;
use super::layout::{Arrangement, Block, ViewKind};
use super::write::Store;

/// The Rerun view class of a view kind.
#[must_use]
pub fn view_class(kind: ViewKind) -> &'static str {
    match kind {
        ViewKind::TimeSeries { .. } => "TimeSeries",
        ViewKind::States => "StateTimeline",
        ViewKind::TextLog => "TextLog",
        ViewKind::Document => "TextDocument",
    }
}

/// Builds the blueprint of `run` as its own blueprint store (application `run.application_id`,
/// recording id `<recording id>-blueprint`), for [`super::write`] to send after the data with
/// the command that makes it the active and default layout when the file is opened.
pub(super) fn build(run: &LoggedRun) -> anyhow::Result<Store> {
    let mut bp = Store::new(
        StoreKind::Blueprint,
        run.application_id,
        &format!("{}-blueprint", run.recording_id),
        1 << 32,
    );
    // Blueprint data lives on the `blueprint` timeline (what the viewer expects of a blueprint).
    let now = || TimePoint::default().with(Timeline::new_sequence("blueprint"), TimeInt::ZERO);
    let root_id = log_block(&mut bp, &now, &run.layout.root, "0")?;
    let viewport = ViewportBlueprint::new()
        .with_root_container(RootContainer(uuid(&root_id)))
        .with_auto_layout(AutoLayout(datatypes::Bool(false)))
        .with_auto_views(AutoViews(datatypes::Bool(false)));
    bp.rows("viewport", [(now(), viewport)])?;
    let mut panel = TimePanelBlueprint::new().with_timeline(TimelineName::from(TIMELINE));
    if let Some((start, end)) = run.layout.selection_secs {
        panel = panel.with_time_selection(AbsoluteTimeRange(datatypes::AbsoluteTimeRange {
            min: datatypes::TimeInt(TimeInt::from_secs(start).as_i64()),
            max: datatypes::TimeInt(TimeInt::from_secs(end).as_i64()),
        }));
    }
    bp.rows("time_panel", [(now(), panel)])?;
    // The play state is static (as the Python SDK logs it): the recording opens paused.
    bp.rows(
        "time_panel",
        [(
            TimePoint::default(),
            TimePanelBlueprint::new().with_play_state(PlayState::Paused),
        )],
    )?;
    Ok(bp)
}

/// The blueprint path of a block (`view/<uuid>` or `container/<uuid>`).
fn block_path(block: &Block, key: &str) -> String {
    let prefix = match block {
        Block::Container { .. } => "container",
        Block::View { .. } => "view",
    };
    format!("{prefix}/{}", uuid_string(key))
}

/// Logs `block` (children first) and returns its key.
fn log_block(
    bp: &mut Store,
    now: &dyn Fn() -> TimePoint,
    block: &Block,
    key: &str,
) -> anyhow::Result<String> {
    let path = block_path(block, key);
    match block {
        Block::Container {
            arrangement,
            name,
            shares,
            children,
        } => {
            let mut contents = Vec::with_capacity(children.len());
            for (i, child) in children.iter().enumerate() {
                let child_key = format!("{key}.{i}");
                log_block(bp, now, child, &child_key)?;
                contents.push(IncludedContent::from(block_path(child, &child_key)));
            }
            let kind = match arrangement {
                Arrangement::Columns => ContainerKind::Horizontal,
                Arrangement::Rows => ContainerKind::Vertical,
                Arrangement::Tabs => ContainerKind::Tabs,
            };
            let mut arch = ContainerBlueprint::new(kind)
                .with_display_name(name.as_str())
                .with_contents(contents);
            if !shares.is_empty() {
                arch = match arrangement {
                    Arrangement::Columns => arch.with_col_shares(shares.iter().copied()),
                    Arrangement::Rows => arch.with_row_shares(shares.iter().copied()),
                    Arrangement::Tabs => arch,
                };
            }
            bp.rows(path.as_str(), [(now(), arch)])?;
        }
        Block::View { kind, name, origin } => {
            bp.rows(
                format!("{path}/ViewContents").as_str(),
                [(now(), ViewContents::new(["$origin/**"]))],
            )?;
            let arch = ViewBlueprint::new(ViewClass::from(view_class(*kind)))
                .with_display_name(name.as_str())
                .with_space_origin(format!("/{}", origin.trim_start_matches('/')));
            bp.rows(path.as_str(), [(now(), arch)])?;
            if let ViewKind::TimeSeries { legend } = *kind {
                let whole_timeline = datatypes::TimeRange {
                    start: datatypes::TimeRangeBoundary::Infinite,
                    end: datatypes::TimeRangeBoundary::Infinite,
                };
                let axis = TimeAxis::new()
                    .with_link(LinkAxis::Independent)
                    .with_view_range(TimeRange(whole_timeline));
                bp.rows(format!("{path}/TimeAxis").as_str(), [(now(), axis)])?;
                let legend = PlotLegend::new()
                    .with_corner(Corner2D::RightBottom)
                    .with_visible(legend);
                bp.rows(format!("{path}/PlotLegend").as_str(), [(now(), legend)])?;
            }
        }
    }
    Ok(key.to_owned())
}

/// 64-bit FNV-1a of `bytes` from the offset `basis`.
fn fnv1a(basis: u64, bytes: &[u8]) -> u64 {
    bytes.iter().fold(basis, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// A stable UUID (version 8, RFC 9562 variant) for the block key `key`.
fn uuid_bytes(key: &str) -> [u8; 16] {
    let hi = fnv1a(0xcbf2_9ce4_8422_2325, key.as_bytes());
    let lo = fnv1a(0x6c62_272e_07bb_0142, key.as_bytes());
    let mut bytes = [0_u8; 16];
    bytes[..8].copy_from_slice(&hi.to_be_bytes());
    bytes[8..].copy_from_slice(&lo.to_be_bytes());
    bytes[6] = (bytes[6] & 0x0f) | 0x80;
    bytes[8] = (bytes[8] & 0x3f) | 0x80;
    bytes
}

fn uuid(key: &str) -> datatypes::Uuid {
    datatypes::Uuid {
        bytes: uuid_bytes(key),
    }
}

/// The canonical text form (`8-4-4-4-12` hex digits) of the UUID of `key`.
fn uuid_string(key: &str) -> String {
    let bytes = uuid_bytes(key);
    let hex = |range: std::ops::Range<usize>| -> String {
        bytes
            .iter()
            .take(range.end)
            .skip(range.start)
            .map(|b| format!("{b:02x}"))
            .collect()
    };
    format!(
        "{}-{}-{}-{}-{}",
        hex(0..4),
        hex(4..6),
        hex(6..8),
        hex(8..10),
        hex(10..16)
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn block_ids_are_stable_distinct_uuids() {
        let a = uuid_string("0.1");
        assert_eq!(a, uuid_string("0.1"));
        assert_ne!(a, uuid_string("0.2"));
        assert_eq!(a.len(), 36);
        let parts: Vec<&str> = a.split('-').collect();
        assert_eq!(
            parts.iter().map(|p| p.len()).collect::<Vec<_>>(),
            [8, 4, 4, 4, 12]
        );
        // Version 8, RFC variant.
        assert!(parts[2].starts_with('8'));
        assert!(matches!(&parts[3][..1], "8" | "9" | "a" | "b"));
    }
}
