//! Checks of single values shared by every section: identifiers, finite numbers and ranges,
//! counts with their limits, choices among names, signals, load lists and record lengths. Each
//! error names the key and states the rule with the value found.

use super::super::error::{Doc, Res, count_text, grouped, quoted};
use super::super::limits;
use super::super::types::SAMPLE_SECS;
use crate::locate::KeyPath;
use crate::signal::{self, Signal};

/// Lowest and highest load set-point, % of base load.
pub(super) const LOAD_RANGE_PCT: (f64, f64) = (20.0, 100.0);

impl Doc<'_> {
    /// `value` is 1-64 characters of `a-z`, `0-9`, `_` or `-`.
    pub(crate) fn identifier(&self, key: &KeyPath, value: &str) -> Res<()> {
        let ok = !value.is_empty()
            && value.len() <= 64
            && value
                .chars()
                .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_' || c == '-');
        if ok {
            Ok(())
        } else {
            Err(self.err(
                key,
                format!(
                    "{} must be 1-64 characters of a-z, 0-9, `_` or `-`",
                    quoted(value)
                ),
            ))
        }
    }

    /// `value` is finite.
    pub(crate) fn finite(&self, key: &KeyPath, value: f64) -> Res<f64> {
        if value.is_finite() {
            Ok(value)
        } else {
            Err(self.err(key, format!("must be a finite number, got {value}")))
        }
    }

    /// `lo <= value <= hi` (use infinities for open ends).
    pub(crate) fn range(&self, key: &KeyPath, value: f64, lo: f64, hi: f64) -> Res<f64> {
        let value = self.finite(key, value)?;
        if value < lo || value > hi {
            let bounds = match (lo.is_finite(), hi.is_finite()) {
                (true, true) => format!("between {lo} and {hi}"),
                (true, false) => format!("at least {lo}"),
                (false, true) => format!("at most {hi}"),
                (false, false) => "finite".to_owned(),
            };
            return Err(self.err(key, format!("must be {bounds}, got {value}")));
        }
        Ok(value)
    }

    /// `lo < value <= hi` (use an infinity for an open upper end).
    pub(crate) fn above(&self, key: &KeyPath, value: f64, lo: f64, hi: f64) -> Res<f64> {
        let value = self.finite(key, value)?;
        if value <= lo || value > hi {
            let upper = if hi.is_finite() {
                format!(" and at most {hi}")
            } else {
                String::new()
            };
            return Err(self.err(
                key,
                format!("must be greater than {lo}{upper}, got {value}"),
            ));
        }
        Ok(value)
    }

    /// `lo < value < hi`.
    pub(crate) fn between_open(&self, key: &KeyPath, value: f64, lo: f64, hi: f64) -> Res<f64> {
        let value = self.finite(key, value)?;
        if value <= lo || value >= hi {
            return Err(self.err(
                key,
                format!("must be greater than {lo} and less than {hi}, got {value}"),
            ));
        }
        Ok(value)
    }

    /// `lo <= value <= hi` for a count of `what`, `hi` being a work limit.
    pub(crate) fn count(
        &self,
        key: &KeyPath,
        value: u64,
        lo: u64,
        hi: u64,
        what: &str,
    ) -> Res<usize> {
        if value < lo {
            return Err(self.err(key, format!("must be at least {lo}, got {value}")));
        }
        if value > hi {
            return Err(self.err(key, format!("{value} {what} exceeds the limit of {hi}")));
        }
        usize::try_from(value)
            .map_err(|_| self.err(key, format!("{value} does not fit this machine")))
    }

    /// The option named `value` among `options`, `default` when absent.
    pub(crate) fn choice<T: Copy>(
        &self,
        key: &KeyPath,
        value: Option<&str>,
        default: T,
        options: &[(&str, T)],
    ) -> Res<T> {
        let Some(value) = value else {
            return Ok(default);
        };
        options
            .iter()
            .find(|(name, _)| *name == value)
            .map(|(_, v)| *v)
            .ok_or_else(|| {
                let names: Vec<String> = options
                    .iter()
                    .map(|(name, _)| format!("`{name}`"))
                    .collect();
                self.err(
                    key,
                    format!(
                        "unknown value {}, expected one of {}",
                        quoted(value),
                        names.join(", ")
                    ),
                )
            })
    }

    /// The signal named `name`.
    pub(crate) fn signal(&self, key: &KeyPath, name: &str) -> Res<Signal> {
        Signal::from_name(name).ok_or_else(|| {
            self.err(
                key,
                format!(
                    "unknown signal {}, expected one of {}",
                    quoted(name),
                    signal::names()
                ),
            )
        })
    }

    /// 1 to [`limits::MAX_LOADS`] load set-points in [`LOAD_RANGE_PCT`]; with `distinct`, none
    /// listed twice.
    pub(crate) fn loads(&self, key: &KeyPath, loads: &[f64], distinct: bool) -> Res<Vec<f64>> {
        self.list_length(key, loads.len(), limits::MAX_LOADS, ("one load", "loads"))?;
        let (lo, hi) = LOAD_RANGE_PCT;
        let mut checked: Vec<f64> = Vec::with_capacity(loads.len());
        for (idx, &load) in loads.iter().enumerate() {
            let load = self.range(&key.index(idx), load, lo, hi)?;
            if distinct && checked.contains(&load) {
                return Err(self.err(&key.index(idx), format!("load {load} % is listed twice")));
            }
            checked.push(load);
        }
        Ok(checked)
    }

    /// A list of `len` entries has at least one and at most `max` (a work limit); `what` names
    /// one entry and several (`("one load", "loads")`).
    pub(crate) fn list_length(
        &self,
        key: &KeyPath,
        len: usize,
        max: usize,
        what: (&str, &str),
    ) -> Res<()> {
        if len == 0 {
            return Err(self.err(key, format!("needs at least {}", what.0)));
        }
        self.list_limit(key, len, max, what.1)
    }

    /// A list of `len` `what` has at most `max` (a work limit).
    pub(crate) fn list_limit(&self, key: &KeyPath, len: usize, max: usize, what: &str) -> Res<()> {
        if len > max {
            return Err(self.err(key, format!("{len} {what} exceed the limit of {max}")));
        }
        Ok(())
    }

    /// A span of at least one sample: `SAMPLE_SECS <= value <= hi`, s.
    pub(crate) fn span_secs(&self, key: &KeyPath, value: f64, hi: f64) -> Res<f64> {
        let value = self.finite(key, value)?;
        if value < SAMPLE_SECS || value > hi {
            return Err(self.err(
                key,
                format!("must be between {SAMPLE_SECS} (one sample) and {hi} s, got {value}"),
            ));
        }
        Ok(value)
    }

    /// A record of `samples` samples (`parts`: what they are made of, for the message) fits
    /// [`limits::MAX_RECORD_SAMPLES`]; `key` is the key whose value makes it long.
    pub(crate) fn record_length(&self, key: &KeyPath, samples: f64, parts: &str) -> Res<()> {
        if samples > limits::MAX_RECORD_SAMPLES as f64 {
            return Err(self.err(
                key,
                format!(
                    "the record would have {} samples{parts}, more than the limit of {} (about {} days)",
                    count_text(samples),
                    grouped(limits::MAX_RECORD_SAMPLES as u128),
                    (limits::MAX_RECORD_SAMPLES as f64 * SAMPLE_SECS / 86_400.0).round()
                ),
            ));
        }
        Ok(())
    }
}
