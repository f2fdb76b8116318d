//! Region weights from memberships (method.md §1.5), used to weight the regional PEM cost.
//!
//! - Fuzzy weights: `w_i(t) = μ_i(t)^{m_f}`.
//! - Hard weights: `w_i(t) = 1[argmax_j μ_j(t) = i and μ_i(t) ≥ 0.5]`, then every maximal run of
//!   consecutive samples with `w_i = 1` shorter than `L_min` (default 20) is set to 0, and the first
//!   `2n` samples of every remaining run (each entry into the region, the start of the record
//!   included) are set to 0 to skip the predictor transient. The filters still run over the whole
//!   record; only the cost is weighted, so non-contiguous regions need no special handling.

use nalgebra::DMatrix;

use super::ClusterError;
use super::sweep::weight;

/// Settings of the hard-weight rule.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct HardWeightConfig {
    /// Runs shorter than this many samples get weight 0 (`L_min`, default 20).
    pub min_run_samples: usize,
    /// Samples zeroed after each entry into a region (`2n` for a model of order `n`).
    pub transient_samples: usize,
}

impl HardWeightConfig {
    /// The rule of §1.5 for a model of polynomial order `order` (`L_min = 20`, `2n` transient samples).
    #[must_use]
    pub fn for_order(order: usize) -> Self {
        Self {
            min_run_samples: 20,
            transient_samples: 2 * order,
        }
    }
}

/// Hard labels `ℓ(t) = argmax_i μ_i(t)` of an `N x M` membership matrix (the lowest index wins ties).
#[must_use]
pub fn hard_labels(memberships: &DMatrix<f64>) -> Vec<usize> {
    memberships
        .row_iter()
        .map(|row| {
            let mut best = 0;
            for (i, mu) in row.iter().enumerate() {
                if *mu > row[best] {
                    best = i;
                }
            }
            best
        })
        .collect()
}

/// Fuzzy weights `μ^{m_f}` (`N x M`), method.md §1.5. Errors when `m_f ≤ 1` or not finite.
pub fn fuzzy_weights(
    memberships: &DMatrix<f64>,
    fuzzifier: f64,
) -> Result<DMatrix<f64>, ClusterError> {
    if !(fuzzifier > 1.0 && fuzzifier.is_finite()) {
        return Err(ClusterError::Parameter {
            name: "fuzzifier",
            value: fuzzifier,
            valid: "m_f > 1",
        });
    }
    Ok(memberships.map(|mu| weight(mu, fuzzifier)))
}

/// Hard 0/1 weights (`N x M`) with the run-length and transient rules of method.md §1.5.
///
/// Errors when `min_run_samples` is 0.
pub fn hard_weights(
    memberships: &DMatrix<f64>,
    config: &HardWeightConfig,
) -> Result<DMatrix<f64>, ClusterError> {
    if config.min_run_samples == 0 {
        return Err(ClusterError::Parameter {
            name: "min_run_samples",
            value: 0.0,
            valid: "at least 1",
        });
    }
    let (n_samples, n_regions) = memberships.shape();
    let labels = hard_labels(memberships);
    let mut w = DMatrix::zeros(n_samples, n_regions);
    for region_idx in 0..n_regions {
        let member = |t: usize| labels[t] == region_idx && memberships[(t, region_idx)] >= 0.5;
        let mut t = 0;
        while t < n_samples {
            if !member(t) {
                t += 1;
                continue;
            }
            let start = t;
            while t < n_samples && member(t) {
                t += 1;
            }
            if t - start >= config.min_run_samples {
                for s in (start + config.transient_samples).min(t)..t {
                    w[(s, region_idx)] = 1.0;
                }
            }
        }
    }
    Ok(w)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn memberships_from_labels(labels: &[usize], n_regions: usize) -> DMatrix<f64> {
        DMatrix::from_fn(labels.len(), n_regions, |t, i| {
            if labels[t] == i {
                0.8
            } else {
                0.2 / (n_regions - 1) as f64
            }
        })
    }

    #[test]
    fn short_runs_are_dropped_and_entries_lose_their_transient() {
        // Region 0 for 30 samples, a 5-sample blip of region 1, region 0 for 25, region 1 for 40.
        let mut labels = vec![0; 30];
        labels.extend([1; 5]);
        labels.extend([0; 25]);
        labels.extend([1; 40]);
        let u = memberships_from_labels(&labels, 2);
        let w = hard_weights(&u, &HardWeightConfig::for_order(2)).unwrap();
        let count = |i: usize| w.column(i).iter().filter(|v| **v == 1.0).count();
        assert_eq!(count(0), (30 - 4) + (25 - 4));
        assert_eq!(count(1), 40 - 4);
        assert_eq!(w[(3, 0)], 0.0);
        assert_eq!(w[(4, 0)], 1.0);
        assert!((30..35).all(|t| w[(t, 1)] == 0.0));
        assert_eq!(w[(35 + 3, 0)], 0.0);
        assert_eq!(w[(35 + 4, 0)], 1.0);
    }

    #[test]
    fn memberships_below_one_half_give_no_hard_weight() {
        let u = DMatrix::from_row_slice(1, 3, &[0.4, 0.35, 0.25]);
        let config = HardWeightConfig {
            min_run_samples: 1,
            transient_samples: 0,
        };
        assert_eq!(hard_weights(&u, &config).unwrap().sum(), 0.0);
        let fuzzy = fuzzy_weights(&u, 2.0).unwrap();
        assert!((fuzzy[(0, 0)] - 0.16).abs() < 1e-15);
        assert_eq!(hard_labels(&u), vec![0]);
    }
}
