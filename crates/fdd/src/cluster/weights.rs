//! Hard labels of a fuzzy partition: `ℓ(t) = argmax_i μ_i(t)` (method.md §6). The region weights
//! built from memberships (§1.5) live with the identification that uses them
//! ([`crate::ident::RegionWeights`]).

use nalgebra::DMatrix;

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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_are_the_argmax_with_the_lowest_index_on_ties() {
        let u = DMatrix::from_row_slice(3, 3, &[0.4, 0.35, 0.25, 0.2, 0.5, 0.3, 0.4, 0.2, 0.4]);
        assert_eq!(hard_labels(&u), vec![0, 1, 0]);
    }
}
