//! The adjusted Rand index (Hubert & Arabie 1985) between two partitions of the same samples.
//!
//! `ARI = (Σ_ij C(n_ij, 2) - E) / (½ [Σ_i C(a_i, 2) + Σ_j C(b_j, 2)] - E)` with
//! `E = Σ_i C(a_i, 2) Σ_j C(b_j, 2) / C(N, 2)`, where `n_ij` is the contingency table and `a_i`,
//! `b_j` its row and column sums. It is 1 for identical partitions (up to renaming the labels), about
//! 0 for independent ones, and can be negative.

use std::collections::BTreeMap;

use super::ClusterError;

/// Adjusted Rand index of two labelings of the same samples (labels are arbitrary integers).
///
/// When both partitions are trivial (the denominator vanishes, e.g. one cluster each), returns 1
/// if they are identical and 0 otherwise. Errors on different lengths or fewer than 2 samples.
pub fn adjusted_rand_index(labels_a: &[usize], labels_b: &[usize]) -> Result<f64, ClusterError> {
    if labels_a.len() != labels_b.len() {
        return Err(ClusterError::LengthMismatch {
            left: labels_a.len(),
            right: labels_b.len(),
        });
    }
    let n = labels_a.len();
    if n < 2 {
        return Err(ClusterError::TooFewSamples {
            n_samples: n,
            minimum: 2,
        });
    }
    let mut table: BTreeMap<(usize, usize), u64> = BTreeMap::new();
    let mut rows: BTreeMap<usize, u64> = BTreeMap::new();
    let mut cols: BTreeMap<usize, u64> = BTreeMap::new();
    for (a, b) in labels_a.iter().zip(labels_b) {
        *table.entry((*a, *b)).or_insert(0) += 1;
        *rows.entry(*a).or_insert(0) += 1;
        *cols.entry(*b).or_insert(0) += 1;
    }
    let pairs = |k: u64| (k as f64) * (k as f64 - 1.0) / 2.0;
    let index: f64 = table.values().map(|k| pairs(*k)).sum();
    let sum_a: f64 = rows.values().map(|k| pairs(*k)).sum();
    let sum_b: f64 = cols.values().map(|k| pairs(*k)).sum();
    let expected = sum_a * sum_b / pairs(n as u64);
    let max_index = 0.5 * (sum_a + sum_b);
    let denom = max_index - expected;
    if denom == 0.0 {
        return Ok(if index == max_index { 1.0 } else { 0.0 });
    }
    Ok((index - expected) / denom)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identical_partitions_up_to_renaming_score_one() {
        let a = [0, 0, 1, 1, 2, 2];
        let b = [5, 5, 3, 3, 9, 9];
        assert!((adjusted_rand_index(&a, &b).unwrap() - 1.0).abs() < 1e-15);
    }

    #[test]
    fn known_value_from_the_literature() {
        // sklearn's documented example: adjusted_rand_score([0, 0, 1, 2], [0, 0, 1, 1]) = 0.5714...
        let ari = adjusted_rand_index(&[0, 0, 1, 2], &[0, 0, 1, 1]).unwrap();
        assert!((ari - 4.0 / 7.0).abs() < 1e-12);
        // And a split of one cluster into singletons is scored 0.
        let ari = adjusted_rand_index(&[0, 0, 0, 0], &[0, 1, 2, 3]).unwrap();
        assert!(ari.abs() < 1e-15);
    }

    #[test]
    fn mismatched_lengths_are_an_error() {
        assert_eq!(
            adjusted_rand_index(&[0, 1], &[0]),
            Err(ClusterError::LengthMismatch { left: 2, right: 1 })
        );
    }
}
