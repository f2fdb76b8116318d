//! Region weights of the regional fits (method.md §1.5), from a plain membership matrix or from
//! hard labels, so identification does not depend on the clustering module.
//!
//! - Fuzzy: `w_i(t) = μ_i(t)^{m_f}`.
//! - Hard: `w_i(t) = 1` where `argmax_j μ_j(t) = i` and `μ_i(t) >= 0.5`; runs shorter than
//!   `L_min = 20` samples get `w = 0`, and so do the first `2n` samples after each entry into a
//!   region (predictor transients; the start of the record counts as an entry).

use nalgebra::DMatrix;

use super::error::IdentError;

/// The hard-weight rule of method.md §1.5.
#[derive(Debug, Clone, PartialEq)]
pub struct HardWeightRule {
    /// A sample belongs to a region only if its membership is at least this (0.5).
    pub min_membership: f64,
    /// Runs shorter than this get zero weight (`L_min = 20`).
    pub min_run: usize,
    /// Samples masked after each entry into a region (`2n`).
    pub transient: usize,
}

impl HardWeightRule {
    /// The rule of method.md §1.5 for model order `order`: `0.5`, `L_min = 20`, `2n`.
    #[must_use]
    pub fn standard(order: usize) -> Self {
        Self {
            min_membership: 0.5,
            min_run: 20,
            transient: 2 * order,
        }
    }
}

/// Non-negative cost weights `w_i(t)`, an `N x M` matrix with one column per region.
#[derive(Debug, Clone, PartialEq)]
pub struct RegionWeights {
    weights: DMatrix<f64>,
}

impl RegionWeights {
    /// Wraps an `N x M` matrix of finite non-negative weights.
    pub fn new(weights: DMatrix<f64>) -> Result<Self, IdentError> {
        if weights.ncols() == 0 {
            return Err(IdentError::Dimension {
                what: "regions in the weight matrix",
                expected: 1,
                found: 0,
            });
        }
        for (region_idx, col) in weights.column_iter().enumerate() {
            if let Some((sample_idx, &value)) = col
                .iter()
                .enumerate()
                .find(|(_, v)| !(v.is_finite() && **v >= 0.0))
            {
                return Err(IdentError::InvalidWeight {
                    region_idx,
                    sample_idx,
                    value,
                });
            }
        }
        Ok(Self { weights })
    }

    /// Fuzzy weights `μ^{m_f}` from an `N x M` membership matrix (one row per sample).
    pub fn fuzzy(memberships: &DMatrix<f64>, fuzzifier: f64) -> Result<Self, IdentError> {
        check_memberships(memberships)?;
        if !(fuzzifier >= 1.0 && fuzzifier.is_finite()) {
            return Err(IdentError::InvalidConfig {
                name: "fuzzifier",
                value: fuzzifier,
            });
        }
        Self::new(memberships.map(|mu| mu.powf(fuzzifier)))
    }

    /// Hard weights from an `N x M` membership matrix (one row per sample) by `rule`.
    pub fn hard(memberships: &DMatrix<f64>, rule: &HardWeightRule) -> Result<Self, IdentError> {
        check_memberships(memberships)?;
        let labels: Vec<Option<usize>> = memberships
            .row_iter()
            .map(|row| {
                let (i, mu) =
                    row.iter()
                        .enumerate()
                        .fold((0, f64::NEG_INFINITY), |best, (i, &mu)| {
                            if mu > best.1 { (i, mu) } else { best }
                        });
                (mu >= rule.min_membership).then_some(i)
            })
            .collect();
        Ok(Self::from_optional_labels(
            &labels,
            memberships.ncols(),
            rule,
        ))
    }

    /// Hard weights from one label per sample (`0..n_regions`) by `rule` (the membership
    /// threshold does not apply).
    pub fn from_labels(
        labels: &[usize],
        n_regions: usize,
        rule: &HardWeightRule,
    ) -> Result<Self, IdentError> {
        if n_regions == 0 {
            return Err(IdentError::Dimension {
                what: "regions",
                expected: 1,
                found: 0,
            });
        }
        if let Some((sample_idx, &label)) =
            labels.iter().enumerate().find(|(_, l)| **l >= n_regions)
        {
            return Err(IdentError::Label {
                sample_idx,
                label,
                n_regions,
            });
        }
        let labels: Vec<Option<usize>> = labels.iter().map(|&l| Some(l)).collect();
        Ok(Self::from_optional_labels(&labels, n_regions, rule))
    }

    fn from_optional_labels(
        labels: &[Option<usize>],
        n_regions: usize,
        rule: &HardWeightRule,
    ) -> Self {
        let mut weights = DMatrix::zeros(labels.len(), n_regions);
        let mut start = 0;
        while start < labels.len() {
            let label = labels[start];
            let len = labels[start..].iter().take_while(|l| **l == label).count();
            if let Some(i) = label
                && len >= rule.min_run
            {
                for t in start + rule.transient.min(len)..start + len {
                    weights[(t, i)] = 1.0;
                }
            }
            start += len;
        }
        Self { weights }
    }

    /// Number of samples `N`.
    #[must_use]
    pub fn n_samples(&self) -> usize {
        self.weights.nrows()
    }

    /// Number of regions `M`.
    #[must_use]
    pub fn n_regions(&self) -> usize {
        self.weights.ncols()
    }

    /// The weights of region `region_idx`, or `None` out of range.
    #[must_use]
    pub fn region(&self, region_idx: usize) -> Option<&[f64]> {
        crate::data::column(&self.weights, region_idx)
    }

    /// The `N x M` weight matrix.
    #[must_use]
    pub fn matrix(&self) -> &DMatrix<f64> {
        &self.weights
    }
}

fn check_memberships(memberships: &DMatrix<f64>) -> Result<(), IdentError> {
    if memberships.ncols() == 0 {
        return Err(IdentError::Dimension {
            what: "regions in the membership matrix",
            expected: 1,
            found: 0,
        });
    }
    for (region_idx, col) in memberships.column_iter().enumerate() {
        if let Some((sample_idx, &value)) = col
            .iter()
            .enumerate()
            .find(|(_, v)| !(0.0..=1.0).contains(*v))
        {
            return Err(IdentError::InvalidMembership {
                region_idx,
                sample_idx,
                value,
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hard_weights_drop_short_runs_and_transients() {
        // Region 0 for 30 samples, region 1 for 10 (too short), region 0 for 25.
        let labels: Vec<usize> = (0..65)
            .map(|t| usize::from((30..40).contains(&t)))
            .collect();
        let w = RegionWeights::from_labels(&labels, 2, &HardWeightRule::standard(2)).unwrap();
        let w0 = w.region(0).unwrap();
        let w1 = w.region(1).unwrap();
        assert!(w1.iter().all(|&v| v == 0.0));
        assert!(w0[..4].iter().all(|&v| v == 0.0) && w0[4..30].iter().all(|&v| v == 1.0));
        assert!(w0[30..44].iter().all(|&v| v == 0.0) && w0[44..].iter().all(|&v| v == 1.0));
        assert!(matches!(
            RegionWeights::from_labels(&[0, 2], 2, &HardWeightRule::standard(2)),
            Err(IdentError::Label { .. })
        ));
    }

    #[test]
    fn memberships_give_fuzzy_and_hard_weights() {
        let n = 50;
        let mu = DMatrix::from_fn(n, 2, |t, i| {
            let m0 = if t < 25 {
                0.9
            } else if t < 30 {
                0.45
            } else {
                0.2
            };
            if i == 0 { m0 } else { 1.0 - m0 }
        });
        let fuzzy = RegionWeights::fuzzy(&mu, 2.0).unwrap();
        assert!((fuzzy.matrix()[(0, 0)] - 0.81).abs() < 1e-15);
        let rule = HardWeightRule {
            min_membership: 0.5,
            min_run: 20,
            transient: 4,
        };
        let hard = RegionWeights::hard(&mu, &rule).unwrap();
        // Samples 25..30 have max membership 0.55 in region 1, so region 1 runs over 25..50.
        assert_eq!(hard.matrix()[(24, 0)], 1.0);
        assert_eq!(hard.matrix()[(28, 1)], 0.0);
        assert_eq!(hard.matrix()[(29, 1)], 1.0);
        let strict = HardWeightRule {
            min_membership: 0.6,
            ..rule
        };
        let hard = RegionWeights::hard(&mu, &strict).unwrap();
        assert_eq!(hard.matrix()[(27, 1)], 0.0);
        assert_eq!(hard.matrix()[(34, 1)], 1.0);
        let bad = DMatrix::from_element(3, 2, 1.5);
        assert!(matches!(
            RegionWeights::fuzzy(&bad, 2.0),
            Err(IdentError::InvalidMembership { .. })
        ));
    }
}
