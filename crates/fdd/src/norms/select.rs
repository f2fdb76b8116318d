//! Choice of the optimal disturbance distribution `E*` by the ratio criterion of eq. (10)
//! (method.md §3.6, decision 5).
//!
//! Each candidate `E_i` (one per region, then the mean `Ē`) defines the `decoupled` design
//! `K_i = E_i`, `W = I`. For it the table holds `||G_d(i,j)||` for every region `j` and
//! `||G_f(i)||` (whole matrix and per fault column), each under the H2, H-infinity and DC norms,
//! and the scores `J(i) = max_j ||G_d(i,j)|| / ||G_f(i)||` (or `Σ_j π_j ||G_d(i,j)|| / ||G_f(i)||`
//! for the region-weighted variant) under three criteria:
//! - [`NormKind::H2`]: H2 over H2 (the default selection);
//! - [`NormKind::HInf`]: H-infinity over H-infinity;
//! - [`NormKind::Dc`]: the H2 norm of `G_d` (the residual RMS under white disturbances) over the
//!   DC gain of `G_f` (the steady residual shift of a unit step fault). The DC gain of `G_d` is
//!   in the table too, but a DC gain does not measure a white disturbance.
//!
//! A ratio with a zero fault norm is `+inf` (the fault is invisible).

use nalgebra::DMatrix;

use crate::norms::dc::{dc_gain, spectral_norm};
use crate::norms::h2::h2_squared_columns;
use crate::norms::hinf::hinf_blocks;
use crate::norms::{NormError, TransferMatrix};
use crate::observer::{DesignError, FaultDirections, ResidualGenerator, decoupled};
use crate::realise::StateSpace;

/// A norm, and the criterion named after the fault norm it uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum NormKind {
    /// H2 norm (exact, by the Stein equation).
    H2,
    /// H-infinity norm (certified to [`crate::norms::HINF_RELATIVE_TOLERANCE`] by the level-set
    /// method; the grid is only its starting point).
    HInf,
    /// Step-response steady-state gain `G(1)`.
    Dc,
}

/// One value per norm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NormTriple {
    /// Under the H2 norm.
    pub h2: f64,
    /// Under the H-infinity norm.
    pub hinf: f64,
    /// Under the DC gain norm.
    pub dc: f64,
}

/// How the disturbance norms of the regions are combined.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum RegionAggregate {
    /// `max_j` (eq. 10).
    Max,
    /// `Σ_j π_j` with the region weights of [`SelectConfig::region_weights`].
    Weighted,
}

/// Which candidate a distribution is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum CandidateId {
    /// `E_i` of region `i` (0-based).
    Region(usize),
    /// The mean `Ē`.
    Mean,
}

/// Settings of the selection.
#[derive(Debug, Clone, PartialEq)]
pub struct SelectConfig {
    /// Criterion used for the choice.
    pub criterion: NormKind,
    /// Region aggregation used for the choice.
    pub aggregate: RegionAggregate,
    /// Region weights `π_j` (for example the fraction of data in each region; normalised to sum
    /// 1). When given, the weighted scores are reported whatever `aggregate` is.
    pub region_weights: Option<Vec<f64>>,
    /// The largest spectral radius of `A - E_i C` a candidate may have to be chosen (method.md
    /// §3.5a: the decoupled residual settles like `ρ(A - E* C)^t`, so a candidate with a zero
    /// of `D_i` next to the unit circle needs a warm-up of about `5 / -ln ρ` samples, longer
    /// than any record). Candidates above it are still scored and reported. `1.0` admits every
    /// stable candidate; [`DEFAULT_MAX_SPECTRAL_RADIUS`] is the default.
    pub max_spectral_radius: f64,
}

/// The default [`SelectConfig::max_spectral_radius`]: `0.9999`, a warm-up of at most about
/// 50,000 samples (5 time constants of the slowest observer mode).
pub const DEFAULT_MAX_SPECTRAL_RADIUS: f64 = 0.9999;

/// The scores of one design `(K_i, W_i)`.
#[derive(Debug, Clone, PartialEq)]
pub struct DesignScore {
    /// `||G_d(i,j)||` per region `j`.
    pub disturbance: Vec<NormTriple>,
    /// `||G_f(i)||` of the whole fault matrix.
    pub fault: NormTriple,
    /// `||G_f(i) e_s||` per fault column `s`.
    pub fault_columns: Vec<NormTriple>,
    /// `J(i)` with `max_j`, under each criterion.
    pub j_max: NormTriple,
    /// `J(i)` with `Σ_j π_j`, when weights were given.
    pub j_weighted: Option<NormTriple>,
    /// Per fault column `s`: `max_j ||G_d(i,j)|| / ||G_f(i) e_s||`, under each criterion.
    pub j_per_fault: Vec<NormTriple>,
}

/// One candidate distribution and its scores.
#[derive(Debug, Clone, PartialEq)]
pub struct Candidate {
    /// Which candidate.
    pub id: CandidateId,
    /// The distribution `E_i` (`n_x x m`).
    pub e: DMatrix<f64>,
    /// Spectral radius of `A - E_i C`.
    pub spectral_radius: f64,
    /// Scores, or `None` if `A - E_i C` is not strictly stable (the candidate is skipped).
    pub score: Option<DesignScore>,
}

/// The full score table and the chosen `E*`.
#[derive(Debug, Clone, PartialEq)]
pub struct Selection {
    /// Candidates `E_1 .. E_M`, then `Ē`.
    pub candidates: Vec<Candidate>,
    /// Index of the chosen candidate in `candidates`.
    pub chosen: usize,
    /// Criterion used.
    pub criterion: NormKind,
    /// Aggregation used.
    pub aggregate: RegionAggregate,
}

impl NormTriple {
    /// The value under `kind`.
    #[must_use]
    pub fn get(&self, kind: NormKind) -> f64 {
        match kind {
            NormKind::H2 => self.h2,
            NormKind::HInf => self.hinf,
            NormKind::Dc => self.dc,
        }
    }
}

impl SelectConfig {
    /// The default of decision 5: H2 criterion, maximum over regions, no weights.
    #[must_use]
    pub fn h2_max() -> Self {
        Self {
            criterion: NormKind::H2,
            aggregate: RegionAggregate::Max,
            region_weights: None,
            max_spectral_radius: DEFAULT_MAX_SPECTRAL_RADIUS,
        }
    }
}

impl Selection {
    /// The chosen candidate.
    #[must_use]
    pub fn chosen_candidate(&self) -> Option<&Candidate> {
        self.candidates.get(self.chosen)
    }

    /// The chosen distribution `E*`.
    #[must_use]
    pub fn e_star(&self) -> Option<&DMatrix<f64>> {
        self.chosen_candidate().map(|c| &c.e)
    }

    /// The score of candidate `idx` under the selection's criterion and aggregation (`None` for an
    /// unstable candidate).
    #[must_use]
    pub fn j(&self, idx: usize) -> Option<f64> {
        let score = self.candidates.get(idx)?.score.as_ref()?;
        match self.aggregate {
            RegionAggregate::Max => Some(score.j_max.get(self.criterion)),
            RegionAggregate::Weighted => score.j_weighted.map(|j| j.get(self.criterion)),
        }
    }
}

/// Scores the candidates `E_1 .. E_M` and `Ē` of `sys` against the faults and picks `E*`
/// (the first minimum on ties).
///
/// # Errors
/// [`NormError::MissingRegionWeights`], [`NormError::RegionWeightsLength`] or
/// [`NormError::RegionWeight`] for bad weights, [`NormError::NoStableCandidate`] if no candidate
/// has a spectral radius below [`SelectConfig::max_spectral_radius`], plus the errors of the
/// norms.
pub fn select_optimal_e(
    sys: &StateSpace,
    faults: &FaultDirections,
    config: &SelectConfig,
) -> Result<Selection, NormError> {
    if config.aggregate == RegionAggregate::Weighted && config.region_weights.is_none() {
        return Err(NormError::MissingRegionWeights);
    }
    let weights = config.region_weights.as_deref();
    let distributions = sys
        .e_all()
        .iter()
        .enumerate()
        .map(|(idx, e)| (CandidateId::Region(idx), e.clone()))
        .chain(std::iter::once((CandidateId::Mean, sys.e_mean())));
    let mut candidates = Vec::with_capacity(sys.n_regions() + 1);
    for (id, e) in distributions {
        let candidate = match decoupled(sys, &e) {
            Ok(generator) => {
                let score = score_design(sys, &generator, faults, weights)?;
                Candidate {
                    id,
                    e,
                    spectral_radius: generator.spectral_radius(),
                    score: Some(score),
                }
            }
            Err(DesignError::Unstable { spectral_radius }) => Candidate {
                id,
                e,
                spectral_radius,
                score: None,
            },
            Err(other) => return Err(other.into()),
        };
        candidates.push(candidate);
    }
    let mut selection = Selection {
        candidates,
        chosen: 0,
        criterion: config.criterion,
        aggregate: config.aggregate,
    };
    let eligible = |idx: usize| {
        selection
            .candidates
            .get(idx)
            .is_some_and(|c| c.spectral_radius < config.max_spectral_radius)
    };
    let best = (0..selection.candidates.len())
        .filter(|&idx| eligible(idx))
        .filter_map(|idx| selection.j(idx).map(|j| (idx, j)))
        .fold(None, |best: Option<(usize, f64)>, (idx, j)| match best {
            Some((_, best_j)) if j >= best_j => best,
            _ => Some((idx, j)),
        });
    match best {
        Some((idx, _)) => {
            selection.chosen = idx;
            Ok(selection)
        }
        None => Err(NormError::NoStableCandidate {
            n_candidates: selection.candidates.len(),
            max_spectral_radius: config.max_spectral_radius,
        }),
    }
}

/// The score table row of any design (for example `classical` or `dead_beat`, to compare with
/// the candidates).
///
/// # Errors
/// [`NormError::RegionWeightsLength`]/[`NormError::RegionWeight`] for bad weights,
/// [`NormError::Unstable`] for an unstable generator, plus shape and numerical errors.
pub fn score_design(
    sys: &StateSpace,
    generator: &ResidualGenerator,
    faults: &FaultDirections,
    region_weights: Option<&[f64]>,
) -> Result<DesignScore, NormError> {
    let weights = region_weights
        .map(|w| normalised_weights(w, sys.n_regions()))
        .transpose()?;
    let (mut block_norms, fault_columns) = block_norms(sys, generator, faults)?;
    let fault = block_norms.pop().ok_or(NormError::Numerical {
        what: "fault block of the score",
    })?;
    let disturbance = block_norms;
    let max_disturbance = NormTriple {
        h2: disturbance.iter().map(|d| d.h2).fold(0.0, f64::max),
        hinf: disturbance.iter().map(|d| d.hinf).fold(0.0, f64::max),
        dc: disturbance.iter().map(|d| d.dc).fold(0.0, f64::max),
    };
    let j_weighted = weights.map(|w| {
        let weighted = |f: fn(&NormTriple) -> f64| {
            disturbance
                .iter()
                .zip(&w)
                .map(|(d, &pi)| pi * f(d))
                .sum::<f64>()
        };
        criteria(
            &NormTriple {
                h2: weighted(|d| d.h2),
                hinf: weighted(|d| d.hinf),
                dc: weighted(|d| d.dc),
            },
            &fault,
        )
    });
    Ok(DesignScore {
        j_max: criteria(&max_disturbance, &fault),
        j_weighted,
        j_per_fault: fault_columns
            .iter()
            .map(|f| criteria(&max_disturbance, f))
            .collect(),
        disturbance,
        fault,
        fault_columns,
    })
}

/// The norms of `G_d(1) .. G_d(M)` and `G_f` (last), and of each fault column. One stacked system
/// `[G_d(1) .. G_d(M) | G_f]` shares `A_c` and `H`: one Stein solve and one LU per grid frequency
/// serve all blocks.
fn block_norms(
    sys: &StateSpace,
    generator: &ResidualGenerator,
    faults: &FaultDirections,
) -> Result<(Vec<NormTriple>, Vec<NormTriple>), NormError> {
    let n_regions = sys.n_regions();
    let g_f = TransferMatrix::fault(generator, faults)?;
    let g_d: Vec<TransferMatrix> = (0..n_regions)
        .map(|j| TransferMatrix::disturbance(sys, generator, j))
        .collect::<Result<_, _>>()?;
    let blocks: Vec<&TransferMatrix> = g_d.iter().chain(std::iter::once(&g_f)).collect();
    let stacked = TransferMatrix::hstack(&blocks).ok_or(NormError::Numerical {
        what: "stacking the score blocks",
    })?;
    let widths: Vec<usize> = blocks.iter().map(|g| g.n_inputs()).collect();
    let with_columns: Vec<bool> = (0..widths.len()).map(|idx| idx == n_regions).collect();
    let h2_sq = h2_squared_columns(&stacked)?;
    let hinf = hinf_blocks(&stacked, &widths, &with_columns)?;
    let dc = dc_gain(&stacked)?;
    let mut norms = Vec::with_capacity(widths.len());
    let mut fault_columns = Vec::new();
    let mut col = 0;
    for (block_idx, (&width, block_hinf)) in widths.iter().zip(&hinf).enumerate() {
        let h2_block = h2_sq.get(col..col + width).unwrap_or(&[]);
        let dc_block = dc.columns(col, width).into_owned();
        norms.push(NormTriple {
            h2: h2_block.iter().sum::<f64>().sqrt(),
            hinf: block_hinf.matrix.value,
            dc: spectral_norm(&dc_block)?,
        });
        if block_idx == n_regions {
            for (s, column) in dc_block.column_iter().enumerate() {
                fault_columns.push(NormTriple {
                    h2: h2_block.get(s).copied().unwrap_or(0.0).sqrt(),
                    hinf: block_hinf.columns.get(s).copied().unwrap_or(0.0),
                    dc: column.norm(),
                });
            }
        }
        col += width;
    }
    Ok((norms, fault_columns))
}

/// The three criteria for an aggregated disturbance norm and a fault norm.
fn criteria(disturbance: &NormTriple, fault: &NormTriple) -> NormTriple {
    NormTriple {
        h2: ratio(disturbance.h2, fault.h2),
        hinf: ratio(disturbance.hinf, fault.hinf),
        dc: ratio(disturbance.h2, fault.dc),
    }
}

/// `num / den`, `+inf` for a zero denominator.
fn ratio(num: f64, den: f64) -> f64 {
    if den > 0.0 { num / den } else { f64::INFINITY }
}

/// Validates the region weights and scales them to sum 1.
fn normalised_weights(weights: &[f64], n_regions: usize) -> Result<Vec<f64>, NormError> {
    if weights.len() != n_regions {
        return Err(NormError::RegionWeightsLength {
            len: weights.len(),
            expected: n_regions,
        });
    }
    if let Some((index, &value)) = weights
        .iter()
        .enumerate()
        .find(|(_, w)| !(w.is_finite() && **w >= 0.0))
    {
        return Err(NormError::RegionWeight { index, value });
    }
    let total: f64 = weights.iter().sum();
    if total <= 0.0 {
        return Err(NormError::RegionWeight {
            index: 0,
            value: total,
        });
    }
    Ok(weights.iter().map(|w| w / total).collect())
}
