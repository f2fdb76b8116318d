//! Cohen's kappa (Cohen 1960) of a confusion matrix: the agreement between the true and the
//! decided classes beyond chance,
//!
//! `κ = (p_o - p_e) / (1 - p_e)`,  `p_o = Σ_c n_cc / N`,  `p_e = Σ_c (n_c. / N) (n_.c / N)`,
//!
//! over the classes `c` (each fault and "no fault"), with `n_c.` the row total and `n_.c` the
//! column total. The "unknown" column matches no true class: its runs count as disagreement in
//! `p_o` and contribute nothing to `p_e`. `κ = 1` for perfect classification, 0 for agreement at
//! chance level; undefined (`None`) for no runs or `p_e = 1`.

use crate::stats::{Class, ConfusionMatrix};

/// Cohen's kappa of `matrix`, `None` if undefined.
#[must_use]
pub fn cohen_kappa(matrix: &ConfusionMatrix) -> Option<f64> {
    let n = matrix.n_runs();
    if n == 0 {
        return None;
    }
    let n = n as f64;
    let p_o = matrix.n_correct() as f64 / n;
    let p_e: f64 = matrix
        .classes()
        .into_iter()
        .map(|c: Class| {
            (matrix.row_total(c) as f64 / n) * (matrix.column_total(c.into()) as f64 / n)
        })
        .sum();
    (p_e < 1.0).then(|| (p_o - p_e) / (1.0 - p_e))
}
