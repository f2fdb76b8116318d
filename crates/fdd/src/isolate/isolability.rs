//! Isolability analysis: which fault hypotheses a residual set can tell apart, and why not when it
//! cannot (Gertler 1998, §6.2 "isolability"; Chen & Patton 1999, §2.4).
//!
//! Two notions, one per scheme:
//! - **structural** (the `signature` scheme): hypothesis `j` is isolable iff its incidence
//!   column is not zero ([`NotIsolable::ZeroColumn`]: no residual responds, the fault is not
//!   even detectable by the matrix) and differs from every other column
//!   ([`NotIsolable::SameIncidence`]);
//! - **directional** (the `glr` scheme): with the whitened dynamic signatures
//!   `γ_j = [g̃_j(0); ..; g̃_j(L-1)]` stacked over the response window (`g̃ = L^{-1} g`,
//!   `Σ = L L^T` from a [`NoiseModel`], or `g̃ = g` without one), `j` is isolable iff
//!   `γ_j ≠ 0` ([`NotIsolable::ZeroResponse`]) and, for every other `k`, the cosine
//!   `c_jk = |γ_j^T γ_k| / (||γ_j|| ||γ_k||)` satisfies `1 - c_jk > tol`
//!   ([`NotIsolable::ParallelDynamic`]): parallel signatures give equal likelihood ratios for
//!   any data, since a step of size `f` along `γ_k = a γ_j` fits exactly as well as one of size
//!   `a f` along `γ_j`. The default `tol = 1e-6` means numerically parallel; the cosines are
//!   reported so that near-parallel pairs (hard, not impossible, to separate at a given size)
//!   can be stated too. The static cosine of the whitened DC columns is reported beside it: two
//!   hypotheses with parallel static signatures and different transients are separable only in
//!   the transient.
//!
//! The incidence and the response may belong to different residual sets (the bank outputs of
//! the `signature` scheme and the design residuals of `glr`); they must share the hypotheses.

use nalgebra::DVector;

use crate::isolate::error::check_parameter;
use crate::isolate::{FaultResponse, IncidenceMatrix, IsolateError, NoiseModel};

/// Settings of the isolability analysis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IsolabilityConfig {
    /// Two signatures are parallel when `1 - |cos| <= tol` (default 1e-6).
    pub parallel_tolerance: f64,
}

impl IsolabilityConfig {
    /// `tol = 1e-6`.
    #[must_use]
    pub fn standard() -> Self {
        Self {
            parallel_tolerance: 1e-6,
        }
    }
}

/// Why a hypothesis is not isolable.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum NotIsolable {
    /// Its incidence column is zero: no residual responds (structural).
    ZeroColumn,
    /// Its incidence column equals that of `other` (structural).
    SameIncidence {
        /// The other hypothesis.
        other: usize,
    },
    /// Its dynamic signature is zero (directional).
    ZeroResponse,
    /// Its dynamic signature is parallel to that of `other` (directional).
    ParallelDynamic {
        /// The other hypothesis.
        other: usize,
        /// `|cos|` of the two whitened signatures.
        cosine: f64,
    },
}

/// The comparison of two hypotheses `first < second`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairIsolability {
    /// The first hypothesis.
    pub first: usize,
    /// The second hypothesis.
    pub second: usize,
    /// Whether their incidence columns are equal.
    pub same_incidence: bool,
    /// `|cos|` of the whitened static signatures (NaN if one is zero).
    pub static_cosine: f64,
    /// `|cos|` of the whitened dynamic signatures (NaN if one is zero).
    pub dynamic_cosine: f64,
    /// Whether the dynamic signatures are parallel (`1 - |cos| <= tol`).
    pub parallel: bool,
}

/// The verdict for one hypothesis.
#[derive(Debug, Clone, PartialEq)]
pub struct HypothesisIsolability {
    /// The hypothesis.
    pub hypothesis_idx: usize,
    /// Isolable by the incidence matrix.
    pub structurally_isolable: bool,
    /// Isolable by the directions of the dynamic signatures.
    pub directionally_isolable: bool,
    /// Every reason found (empty iff isolable both ways).
    pub reasons: Vec<NotIsolable>,
}

/// The isolability of every hypothesis and pair.
#[derive(Debug, Clone, PartialEq)]
pub struct Isolability {
    pairs: Vec<PairIsolability>,
    hypotheses: Vec<HypothesisIsolability>,
}

impl Isolability {
    /// Analyses `incidence` (structural) and `response` (directional, whitened by `noise` if
    /// given).
    ///
    /// # Errors
    /// [`IsolateError::Length`] if the hypothesis or component counts differ,
    /// [`IsolateError::Parameter`] for a tolerance outside `[0, 1)`.
    pub fn new(
        incidence: &IncidenceMatrix,
        response: &FaultResponse,
        noise: Option<&NoiseModel>,
        config: &IsolabilityConfig,
    ) -> Result<Self, IsolateError> {
        check_parameter(
            "parallel_tolerance",
            config.parallel_tolerance,
            "0 <= tol < 1",
            |v| (0.0..1.0).contains(&v),
        )?;
        let s = response.n_hypotheses();
        if incidence.n_hypotheses() != s {
            return Err(IsolateError::Length {
                name: "incidence hypotheses",
                len: incidence.n_hypotheses(),
                expected: s,
            });
        }
        let p = response.n_components();
        if let Some(noise) = noise
            && noise.n_components() != p
        {
            return Err(IsolateError::Length {
                name: "noise model components",
                len: noise.n_components(),
                expected: p,
            });
        }
        let whiten = |g: &[f64]| {
            let mut out = vec![0.0; p];
            match noise {
                Some(noise) => noise.whiten_direction(g, &mut out),
                None => out.copy_from_slice(g),
            }
            out
        };
        let mut dynamic = Vec::with_capacity(s);
        let mut stat = Vec::with_capacity(s);
        for j in 0..s {
            let step = response
                .step_response(j)
                .ok_or(IsolateError::NoHypothesis)?;
            let mut stacked = Vec::with_capacity(step.len());
            for row in step.row_iter() {
                let g: Vec<f64> = row.iter().copied().collect();
                stacked.extend(whiten(&g));
            }
            dynamic.push(DVector::from_vec(stacked));
            let dc: Vec<f64> = response.dc_gain().column(j).iter().copied().collect();
            stat.push(DVector::from_vec(whiten(&dc)));
        }
        let column = |j: usize| incidence.column(j).unwrap_or(&[]);
        let mut pairs = Vec::new();
        let mut hypotheses: Vec<HypothesisIsolability> = (0..s)
            .map(|j| {
                let zero_column = !column(j).iter().any(|&b| b);
                let zero_response = dynamic.get(j).is_none_or(|g| g.norm() == 0.0);
                let mut reasons = Vec::new();
                if zero_column {
                    reasons.push(NotIsolable::ZeroColumn);
                }
                if zero_response {
                    reasons.push(NotIsolable::ZeroResponse);
                }
                HypothesisIsolability {
                    hypothesis_idx: j,
                    structurally_isolable: !zero_column,
                    directionally_isolable: !zero_response,
                    reasons,
                }
            })
            .collect();
        for first in 0..s {
            for second in first + 1..s {
                let same_incidence = column(first) == column(second);
                let dynamic_cosine = abs_cosine(&dynamic[first], &dynamic[second]);
                let static_cosine = abs_cosine(&stat[first], &stat[second]);
                let parallel = 1.0 - dynamic_cosine <= config.parallel_tolerance;
                pairs.push(PairIsolability {
                    first,
                    second,
                    same_incidence,
                    static_cosine,
                    dynamic_cosine,
                    parallel,
                });
                for (this, other) in [(first, second), (second, first)] {
                    let Some(h) = hypotheses.get_mut(this) else {
                        continue;
                    };
                    if same_incidence {
                        h.structurally_isolable = false;
                        h.reasons.push(NotIsolable::SameIncidence { other });
                    }
                    if parallel {
                        h.directionally_isolable = false;
                        h.reasons.push(NotIsolable::ParallelDynamic {
                            other,
                            cosine: dynamic_cosine,
                        });
                    }
                }
            }
        }
        Ok(Self { pairs, hypotheses })
    }

    /// Every pair `first < second`, in lexicographic order.
    #[must_use]
    pub fn pairs(&self) -> &[PairIsolability] {
        &self.pairs
    }

    /// The pair of `a` and `b` (either order), `None` out of range or for `a = b`.
    #[must_use]
    pub fn pair(&self, a: usize, b: usize) -> Option<&PairIsolability> {
        let (first, second) = (a.min(b), a.max(b));
        self.pairs
            .iter()
            .find(|pair| pair.first == first && pair.second == second)
    }

    /// The verdict of every hypothesis.
    #[must_use]
    pub fn hypotheses(&self) -> &[HypothesisIsolability] {
        &self.hypotheses
    }

    /// The verdict of hypothesis `j`, `None` out of range.
    #[must_use]
    pub fn hypothesis(&self, hypothesis_idx: usize) -> Option<&HypothesisIsolability> {
        self.hypotheses.get(hypothesis_idx)
    }
}

/// `|a^T b| / (||a|| ||b||)`, NaN if either is zero.
fn abs_cosine(a: &DVector<f64>, b: &DVector<f64>) -> f64 {
    let denom = a.norm() * b.norm();
    if denom > 0.0 {
        (a.dot(b).abs() / denom).min(1.0)
    } else {
        f64::NAN
    }
}
