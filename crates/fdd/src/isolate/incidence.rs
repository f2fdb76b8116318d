//! The signature (incidence) matrix of a residual set: entry `(i, j)` is 1 when residual `i`
//! responds to fault hypothesis `j` (Gertler 1998, ch. 6 "structured residuals"; Chen & Patton
//! 1999, §2.4), decided from a numeric gain by a stated threshold rule.
//!
//! The gain of entry `(i, j)` is the static gain `|G_f(1)_ij|` ([`GainKind::Static`], the
//! steady-state shift per unit step fault) or the peak of the step response over the window,
//! `max_τ |g_ij(τ)|` ([`GainKind::Peak`], which also marks a residual that responds only
//! transiently). The threshold is either
//! - **relative to the column's largest entry** ([`IncidenceRule::ColumnFraction`]):
//!   `1` iff `|G_ij| >= fraction · max_k |G_kj|` and `max_k |G_kj| > 0` (default fraction 0.1:
//!   a residual that moves less than a tenth of the most sensitive one counts as insensitive);
//! - **relative to the residual noise level** ([`IncidenceRule::NoiseLevel`]): `1` iff
//!   `|G_ij| · f_ref >= level_i`, with `level_i` a noise level of residual `i` (its standard
//!   deviation, or its detection threshold `τ_i`) and `f_ref` a reference fault size in the
//!   units of the direction: with `level_i = τ_i` the column is the steady-state firing pattern
//!   of a fault of size `f_ref`.

use nalgebra::DMatrix;

use crate::isolate::error::check_parameter;
use crate::isolate::{FaultResponse, IsolateError};

/// Which gain of the fault response fills the incidence matrix.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum GainKind {
    /// `|G_f(1)_ij|`, the static (DC) gain.
    Static,
    /// `max_τ |g_ij(τ)|`, the peak of the step response over the response window.
    Peak,
}

/// The numeric threshold that turns gains into a 0/1 incidence.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum IncidenceRule {
    /// `1` iff `|G_ij| >= fraction · max_k |G_kj|` (and the column is not zero), `0 < fraction <= 1`.
    ColumnFraction {
        /// Fraction of the column's largest entry.
        fraction: f64,
    },
    /// `1` iff `|G_ij| · reference_size >= levels[i]`, `levels[i] > 0`, `reference_size > 0`.
    NoiseLevel {
        /// Noise level of each residual component (standard deviation or threshold), in
        /// residual units.
        levels: Vec<f64>,
        /// Reference fault size, in the units of the fault direction.
        reference_size: f64,
    },
}

impl IncidenceRule {
    /// `ColumnFraction { fraction: 0.1 }`.
    #[must_use]
    pub fn standard() -> Self {
        Self::ColumnFraction { fraction: 0.1 }
    }
}

/// A `p x s` signature (incidence) matrix with the gains it was decided from.
#[derive(Debug, Clone, PartialEq)]
pub struct IncidenceMatrix {
    gains: DMatrix<f64>,
    /// Column-major `p x s`.
    pattern: Vec<bool>,
    kind: GainKind,
    rule: IncidenceRule,
}

impl IncidenceMatrix {
    /// The incidence of `response` by `rule` on the gains of `kind`.
    ///
    /// # Errors
    /// [`IsolateError::Parameter`] for a fraction outside `(0, 1]`, a non-positive reference
    /// size or level, [`IsolateError::Length`] for a level list of the wrong length.
    pub fn new(
        response: &FaultResponse,
        kind: GainKind,
        rule: &IncidenceRule,
    ) -> Result<Self, IsolateError> {
        let gains = match kind {
            GainKind::Static => response.dc_gain().abs(),
            GainKind::Peak => response.peak_gain(),
        };
        let pattern = pattern(&gains, rule)?;
        Ok(Self {
            gains,
            pattern,
            kind,
            rule: rule.clone(),
        })
    }

    /// The gains `|G_ij|` (`p x s`).
    #[must_use]
    pub fn gains(&self) -> &DMatrix<f64> {
        &self.gains
    }

    /// Whether residual `component_idx` responds to hypothesis `hypothesis_idx` (`false` out of
    /// range).
    #[must_use]
    pub fn fires(&self, component_idx: usize, hypothesis_idx: usize) -> bool {
        component_idx < self.n_components()
            && self
                .column(hypothesis_idx)
                .is_some_and(|col| col.get(component_idx).copied().unwrap_or(false))
    }

    /// The 0/1 column of hypothesis `hypothesis_idx` (one entry per residual component).
    #[must_use]
    pub fn column(&self, hypothesis_idx: usize) -> Option<&[bool]> {
        let p = self.n_components();
        self.pattern
            .get(hypothesis_idx * p..(hypothesis_idx + 1) * p)
    }

    /// Number of residual components `p` (rows).
    #[must_use]
    pub fn n_components(&self) -> usize {
        self.gains.nrows()
    }

    /// Number of hypotheses `s` (columns).
    #[must_use]
    pub fn n_hypotheses(&self) -> usize {
        self.gains.ncols()
    }

    /// The gain used.
    #[must_use]
    pub fn kind(&self) -> GainKind {
        self.kind
    }

    /// The threshold rule used.
    #[must_use]
    pub fn rule(&self) -> &IncidenceRule {
        &self.rule
    }
}

/// The column-major 0/1 pattern of `gains` (non-negative) under `rule`.
pub(crate) fn pattern(
    gains: &DMatrix<f64>,
    rule: &IncidenceRule,
) -> Result<Vec<bool>, IsolateError> {
    let (p, s) = gains.shape();
    let mut res = Vec::with_capacity(p * s);
    match rule {
        IncidenceRule::ColumnFraction { fraction } => {
            check_parameter("fraction", *fraction, "0 < fraction <= 1", |v| {
                v > 0.0 && v <= 1.0
            })?;
            for col in gains.column_iter() {
                let max = col.max();
                res.extend(col.iter().map(|&v| max > 0.0 && v >= fraction * max));
            }
        }
        IncidenceRule::NoiseLevel {
            levels,
            reference_size,
        } => {
            check_parameter("reference_size", *reference_size, "positive", |v| v > 0.0)?;
            if levels.len() != p {
                return Err(IsolateError::Length {
                    name: "noise levels",
                    len: levels.len(),
                    expected: p,
                });
            }
            for &level in levels {
                check_parameter("noise level", level, "positive", |v| v > 0.0)?;
            }
            for col in gains.column_iter() {
                res.extend(
                    col.iter()
                        .zip(levels)
                        .map(|(&v, &level)| v * reference_size >= level),
                );
            }
        }
    }
    Ok(res)
}
