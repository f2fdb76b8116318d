//! What a recording holds, independent of Rerun: line and point series on the simulation
//! timeline, state lanes, text events, Markdown documents, the recording's name and properties, and
//! the layout it opens on ([`super::layout`]). The report builds it ([`crate::report::runs`]);
//! [`super::write`] turns it into an `.rrd` file.
//!
//! Every time is in seconds on the timeline [`super::TIMELINE`], which counts from the first
//! inspected sample T0 (the end of the observer warm-up), so a fault onset reads as in `faults.csv`.

use super::layout::Layout;

/// One recording.
#[derive(Debug, Clone, PartialEq)]
pub struct LoggedRun {
    /// Application id (the viewer keeps one layout per application id).
    pub application_id: &'static str,
    /// Stable recording id (scenario, run and seed): the same run always has the same id.
    pub recording_id: String,
    /// Human-readable name, shown in the viewer's sources panel.
    pub name: String,
    /// Recording properties (scenario, fault, size, seed, threshold rule, ...), in display order.
    pub properties: Vec<Property>,
    /// Time series, one entity each.
    pub series: Vec<Series>,
    /// State lanes (fault active, alarms), one entity each.
    pub lanes: Vec<Lane>,
    /// Text events, logged in order on the entity [`EVENTS_ENTITY`].
    pub events: Vec<Event>,
    /// Static Markdown documents.
    pub documents: Vec<Document>,
    /// The layout the viewer opens on.
    pub layout: Layout,
}

/// Entity of the text events.
pub const EVENTS_ENTITY: &str = "events";

/// A recording property: one key of the viewer's properties panel.
#[derive(Debug, Clone, PartialEq)]
pub struct Property {
    /// Key (snake case).
    pub key: String,
    /// Value.
    pub value: PropertyValue,
}

/// The value of a [`Property`].
#[derive(Debug, Clone, PartialEq)]
pub enum PropertyValue {
    /// Text.
    Text(String),
    /// A number (the key names its unit).
    Number(f64),
}

impl Property {
    /// A text property.
    #[must_use]
    pub fn text(key: &str, value: impl Into<String>) -> Self {
        Self {
            key: key.to_owned(),
            value: PropertyValue::Text(value.into()),
        }
    }

    /// A numeric property.
    #[must_use]
    pub fn number(key: &str, value: f64) -> Self {
        Self {
            key: key.to_owned(),
            value: PropertyValue::Number(value),
        }
    }
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Style {
    /// A line of the given width (UI points).
    Line {
        /// Width, points.
        width: f32,
    },
    /// Markers of the given shape and size (UI points).
    Points {
        /// Shape.
        marker: Marker,
        /// Size, points.
        size: f32,
    },
}

/// Marker shapes of [`Style::Points`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Marker {
    /// A cross (×).
    Cross,
    /// A filled circle.
    Circle,
    /// A diamond.
    Diamond,
}

/// One scalar series with a fixed legend name and colour.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Entity path, e.g. `fdi/classical/p_oc/residual`.
    pub entity: String,
    /// Legend name, with the unit.
    pub name: String,
    /// RGB colour.
    pub color: [u8; 3],
    /// Line or points.
    pub style: Style,
    /// Sample times, s from T0 (non-decreasing; two equal times draw a vertical segment).
    pub time_secs: Vec<f64>,
    /// One value per entry of `time_secs`.
    pub values: Vec<f64>,
}

/// A state lane: a step function of named states over time (drawn as coloured bands).
#[derive(Debug, Clone, PartialEq)]
pub struct Lane {
    /// Entity path, e.g. `markers/fault`.
    pub entity: String,
    /// The states the lane can take, with their colours (in legend order).
    pub states: Vec<StateStyle>,
    /// `(time, state)`: the lane takes `state` from `time` on, s from T0 (non-decreasing).
    pub changes: Vec<(f64, String)>,
}

/// A state of a [`Lane`] and its colour.
#[derive(Debug, Clone, PartialEq)]
pub struct StateStyle {
    /// State value (as logged).
    pub value: String,
    /// RGB colour.
    pub color: [u8; 3],
}

/// The level of an [`Event`], chosen for a diagnosis engineer reading the run: what went as the
/// detector should is information, what the detector got wrong is a warning.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Level {
    /// Facts of the experiment (T0, the fault onset) and correct detections.
    Info,
    /// A finding against the detector: a miss within the horizon, a false alarm before the onset.
    Warn,
    /// A run without a verdict (the plant left its physical domain).
    Error,
}

/// A text event at a time.
#[derive(Debug, Clone, PartialEq)]
pub struct Event {
    /// Time, s from T0.
    pub t_secs: f64,
    /// Level.
    pub level: Level,
    /// Message.
    pub text: String,
}

/// A static Markdown document.
#[derive(Debug, Clone, PartialEq)]
pub struct Document {
    /// Entity path, e.g. `summary`.
    pub entity: String,
    /// Markdown text.
    pub markdown: String,
}
