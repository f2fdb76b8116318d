//! The per-sample kernel of the residual generator: small dense matrix-vector products in a
//! 4-row panel layout (each panel column is a `[f64; 4]`, so the inner loop has a fixed width
//! that the compiler keeps in vector registers, with two interleaved accumulators to shorten the
//! floating-point dependency chains). Fixed accumulation order: the result is deterministic and
//! the same for online steps and whole records.

use nalgebra::DMatrix;

/// Rows per panel.
const PANEL: usize = 4;

/// A dense matrix stored as 4-row panels: panel `p`, column `j` is `panels[p * n_cols + j]`,
/// rows past `n_rows` padded with zeros.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct PanelMatrix {
    n_rows: usize,
    n_cols: usize,
    panels: Vec<[f64; PANEL]>,
}

impl PanelMatrix {
    /// Packs a matrix.
    pub(crate) fn new(mat: &DMatrix<f64>) -> Self {
        let n_rows = mat.nrows();
        let n_cols = mat.ncols();
        let n_panels = n_rows.div_ceil(PANEL);
        let mut panels = vec![[0.0; PANEL]; n_panels * n_cols];
        for (idx, &value) in mat.iter().enumerate() {
            let (row, col) = (idx % n_rows, idx / n_rows);
            if let Some(slot) = panels.get_mut((row / PANEL) * n_cols + col) {
                slot[row % PANEL] = value;
            }
        }
        Self {
            n_rows,
            n_cols,
            panels,
        }
    }

    /// `out = M z` (`z` has `n_cols` entries, `out` `n_rows`), columns accumulated in order with
    /// two interleaved accumulators (even and odd columns) summed at the end.
    #[inline]
    pub(crate) fn mul_into(&self, z: &[f64], out: &mut [f64]) {
        debug_assert!(z.len() == self.n_cols && out.len() >= self.n_rows);
        if self.n_cols == 0 {
            out.fill(0.0);
            return;
        }
        let (z_pairs, z_rest) = z.as_chunks::<2>();
        // Panels are walked with `split_at_checked` rather than `chunks_exact(n_cols)`, whose
        // length is a division by a runtime value on every call.
        let mut remaining = self.panels.as_slice();
        for out_chunk in out.chunks_mut(PANEL) {
            let Some((panel, rest)) = remaining.split_at_checked(self.n_cols) else {
                break;
            };
            remaining = rest;
            let (col_pairs, col_rest) = panel.as_chunks::<2>();
            let mut acc_a = [0.0; PANEL];
            let mut acc_b = [0.0; PANEL];
            for ([col_a, col_b], [z_a, z_b]) in col_pairs.iter().zip(z_pairs) {
                for i in 0..PANEL {
                    acc_a[i] += col_a[i] * z_a;
                    acc_b[i] += col_b[i] * z_b;
                }
            }
            for (col, z_j) in col_rest.iter().zip(z_rest) {
                for i in 0..PANEL {
                    acc_a[i] += col[i] * z_j;
                }
            }
            let sum: [f64; PANEL] = std::array::from_fn(|i| acc_a[i] + acc_b[i]);
            match <&mut [f64; PANEL]>::try_from(&mut *out_chunk) {
                Ok(full) => *full = sum,
                Err(_) => {
                    for (o, s) in out_chunk.iter_mut().zip(sum) {
                        *o = s;
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn panel_product_equals_the_dense_product() {
        for (rows, cols) in [(12, 14), (5, 3), (1, 1), (7, 8), (4, 0)] {
            let mat = DMatrix::from_fn(rows, cols, |i, j| {
                (i as f64 + 1.0) * 0.3 - (j as f64) * 0.7 + (i * j) as f64 * 0.01
            });
            let z: Vec<f64> = (0..cols).map(|j| (j as f64 * 0.37).sin()).collect();
            let mut out = vec![f64::NAN; rows];
            PanelMatrix::new(&mat).mul_into(&z, &mut out);
            let expected = &mat * nalgebra::DVector::from_column_slice(&z);
            for (o, e) in out.iter().zip(expected.iter()) {
                assert!((o - e).abs() < 1e-13, "{rows}x{cols}");
            }
        }
    }
}
