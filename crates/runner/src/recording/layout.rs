//! The layout a recording opens on, independent of Rerun: a tree of containers (columns, rows,
//! tabs) whose leaves are views of entity subtrees. [`super::blueprint`] sends it as the
//! recording's default blueprint.
//!
//! A layout names views and entity paths only, never a number of the run (a threshold, a delay):
//! the viewer keeps one layout per application id, so a layout must read right for every recording
//! of that application opened beside it. Run-specific facts go into the data (series names,
//! events, the summary document).

/// The layout of a recording.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    /// The root container.
    pub root: Block,
    /// The span highlighted in the time panel, s from T0 (e.g. the detection horizon).
    pub selection_secs: Option<(f64, f64)>,
}

/// How a container arranges its children.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Arrangement {
    /// Side by side, left to right.
    Columns,
    /// Stacked, top to bottom.
    Rows,
    /// One at a time, as tabs.
    Tabs,
}

/// What a view shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ViewKind {
    /// Scalar series against time, the whole timeline visible; with its legend or without (a
    /// legend covers most of a small plot: the series names then show on hover).
    TimeSeries {
        /// Show the legend.
        legend: bool,
    },
    /// State lanes against time.
    States,
    /// A text log.
    TextLog,
    /// A Markdown document.
    Document,
}

/// A node of the layout tree.
#[derive(Debug, Clone, PartialEq)]
pub enum Block {
    /// A container.
    Container {
        /// How the children are arranged.
        arrangement: Arrangement,
        /// Name shown in the viewer's blueprint panel.
        name: String,
        /// Relative sizes of the children (empty: equal).
        shares: Vec<f32>,
        /// Children, in display order.
        children: Vec<Block>,
    },
    /// A view of the entity subtree at `origin`.
    View {
        /// What it shows.
        kind: ViewKind,
        /// Title.
        name: String,
        /// Entity path whose subtree the view shows.
        origin: String,
    },
}

impl Block {
    /// A container of `arrangement` with equal shares.
    #[must_use]
    pub fn container(arrangement: Arrangement, name: &str, children: Vec<Block>) -> Self {
        Self::Container {
            arrangement,
            name: name.to_owned(),
            shares: Vec::new(),
            children,
        }
    }

    /// The same container with the relative sizes `shares` (one per child).
    #[must_use]
    pub fn with_shares(self, new_shares: &[f32]) -> Self {
        match self {
            Self::Container {
                arrangement,
                name,
                children,
                ..
            } => Self::Container {
                arrangement,
                name,
                shares: new_shares.to_vec(),
                children,
            },
            view @ Self::View { .. } => view,
        }
    }

    /// A view.
    #[must_use]
    pub fn view(kind: ViewKind, name: &str, origin: &str) -> Self {
        Self::View {
            kind,
            name: name.to_owned(),
            origin: origin.to_owned(),
        }
    }

    /// Every view of the tree, depth first: `(kind, name, origin)`.
    #[must_use]
    pub fn views(&self) -> Vec<(ViewKind, &str, &str)> {
        let mut out = Vec::new();
        self.collect_views(&mut out);
        out
    }

    fn collect_views<'a>(&'a self, out: &mut Vec<(ViewKind, &'a str, &'a str)>) {
        match self {
            Self::Container { children, .. } => {
                for child in children {
                    child.collect_views(out);
                }
            }
            Self::View { kind, name, origin } => out.push((*kind, name, origin)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn views_are_listed_depth_first() {
        let layout = Block::container(
            Arrangement::Rows,
            "root",
            vec![
                Block::container(
                    Arrangement::Columns,
                    "a",
                    vec![
                        Block::view(ViewKind::TimeSeries { legend: false }, "x", "fdi/x"),
                        Block::view(ViewKind::TimeSeries { legend: true }, "y", "fdi/y"),
                    ],
                ),
                Block::view(ViewKind::TextLog, "events", "events"),
            ],
        )
        .with_shares(&[3.0, 1.0]);
        let names: Vec<&str> = layout.views().iter().map(|v| v.1).collect();
        assert_eq!(names, ["x", "y", "events"]);
        let Block::Container { shares, .. } = &layout else {
            panic!("a container");
        };
        assert_eq!(shares, &[3.0, 1.0]);
    }
}
