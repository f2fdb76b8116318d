//! Small dense linear-algebra helpers shared by the realisation, the designs and the norms:
//! validated shapes, eigenvalues and spectral radius through a bounded Schur iteration, sorted
//! symmetric eigendecompositions, pseudo-inverses, the full left singular basis (nalgebra's SVD is
//! thin, method.md §7) and the discrete Lyapunov (Stein) solver of [`stein`]. All return `Option`
//! or the typed [`MatrixError`] instead of panicking or looping forever; every module converts
//! [`MatrixError`] into its own error type.

mod stein;

use nalgebra::{Complex, DMatrix, SVD, Schur, SymmetricEigen};

pub(crate) use stein::observability_gramian;

/// A matrix argument with the wrong shape or a non-finite entry.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum MatrixError {
    /// The matrix has the wrong shape.
    Shape {
        /// Which matrix.
        name: String,
        /// Rows found.
        rows: usize,
        /// Columns found.
        cols: usize,
        /// Rows expected.
        expected_rows: usize,
        /// Columns expected.
        expected_cols: usize,
    },
    /// The matrix has a NaN or infinite entry.
    NonFinite {
        /// Which matrix.
        name: String,
        /// Row of the first offending entry (0-based).
        row: usize,
        /// Column of the first offending entry (0-based).
        col: usize,
    },
}

/// Iteration cap of the Schur, SVD and symmetric eigen iterations.
const MAX_ITERATIONS: usize = 100_000;

/// `impl From<MatrixError> for $error`, for an error type with `Shape` and `NonFinite` variants
/// of the same fields as [`MatrixError`]'s.
macro_rules! from_matrix_error {
    ($error:ty) => {
        impl From<$crate::linalg::MatrixError> for $error {
            fn from(err: $crate::linalg::MatrixError) -> Self {
                match err {
                    $crate::linalg::MatrixError::Shape {
                        name,
                        rows,
                        cols,
                        expected_rows,
                        expected_cols,
                    } => Self::Shape {
                        name,
                        rows,
                        cols,
                        expected_rows,
                        expected_cols,
                    },
                    $crate::linalg::MatrixError::NonFinite { name, row, col } => {
                        Self::NonFinite { name, row, col }
                    }
                }
            }
        }
    };
}
pub(crate) use from_matrix_error;

/// Checks the shape and the finiteness of a matrix.
pub(crate) fn check_matrix(
    name: &str,
    mat: &DMatrix<f64>,
    expected_rows: usize,
    expected_cols: usize,
) -> Result<(), MatrixError> {
    if mat.nrows() != expected_rows || mat.ncols() != expected_cols {
        return Err(MatrixError::Shape {
            name: name.to_owned(),
            rows: mat.nrows(),
            cols: mat.ncols(),
            expected_rows,
            expected_cols,
        });
    }
    check_finite(name, mat)
}

/// Checks that every entry is finite; the error names the first offending row and column.
pub(crate) fn check_finite(name: &str, mat: &DMatrix<f64>) -> Result<(), MatrixError> {
    if all_finite(mat.as_slice()) {
        return Ok(());
    }
    match mat.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(idx) => Err(MatrixError::NonFinite {
            name: name.to_owned(),
            row: idx % mat.nrows().max(1),
            col: idx / mat.nrows().max(1),
        }),
    }
}

/// Whether every value is finite, without early exit so that the loop vectorises: `v * 0` is
/// 0 for a finite `v` and NaN otherwise, and a NaN survives the sums.
pub(crate) fn all_finite(values: &[f64]) -> bool {
    let (chunks, rest) = values.as_chunks::<8>();
    let mut acc = [0.0; 8];
    for chunk in chunks {
        for (a, v) in acc.iter_mut().zip(chunk) {
            *a += v * 0.0;
        }
    }
    let tail: f64 = rest.iter().map(|v| v * 0.0).sum();
    acc.iter().sum::<f64>() + tail == 0.0
}

/// Eigenvalues of a square matrix (Schur form with a bounded number of iterations).
pub(crate) fn eigenvalues(mat: &DMatrix<f64>) -> Option<Vec<Complex<f64>>> {
    if mat.is_empty() {
        return Some(Vec::new());
    }
    if mat.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let schur = Schur::try_new(mat.clone(), f64::EPSILON, MAX_ITERATIONS)?;
    Some(schur.complex_eigenvalues().iter().copied().collect())
}

/// Real Schur decomposition `mat = U T U^T` (`U` orthogonal, `T` upper quasi-triangular with
/// 1x1 and 2x2 diagonal blocks), with a bounded number of iterations; returns `(U, T)`.
pub(crate) fn real_schur(mat: &DMatrix<f64>) -> Option<(DMatrix<f64>, DMatrix<f64>)> {
    if mat.iter().any(|v| !v.is_finite()) {
        return None;
    }
    Schur::try_new(mat.clone(), f64::EPSILON, MAX_ITERATIONS).map(Schur::unpack)
}

/// Spectral radius `max |λ_i|` (0 for an empty matrix).
pub(crate) fn spectral_radius(mat: &DMatrix<f64>) -> Option<f64> {
    eigenvalues(mat).map(|eig| eig.iter().map(|z| z.norm()).fold(0.0, f64::max))
}

/// Symmetric eigendecomposition with the eigenvalues in ascending order and the eigenvectors as
/// matching columns. Only the lower triangle of `mat` is read.
pub(crate) fn symmetric_eigen_ascending(mat: &DMatrix<f64>) -> Option<(Vec<f64>, DMatrix<f64>)> {
    let n = mat.nrows();
    if n == 0 {
        return Some((Vec::new(), DMatrix::zeros(0, 0)));
    }
    let eig = SymmetricEigen::try_new(mat.clone(), f64::EPSILON, MAX_ITERATIONS)?;
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
    let values = order.iter().map(|&i| eig.eigenvalues[i]).collect();
    let vectors = DMatrix::from_fn(n, n, |row, col| eig.eigenvectors[(row, order[col])]);
    Some((values, vectors))
}

/// Thin SVD with `U` and `V^T`, singular values in descending order.
pub(crate) fn svd(mat: &DMatrix<f64>) -> Option<SVD<f64, nalgebra::Dyn, nalgebra::Dyn>> {
    SVD::try_new(mat.clone(), true, true, f64::EPSILON, MAX_ITERATIONS)
}

/// Singular values in descending order.
pub(crate) fn singular_values(mat: &DMatrix<f64>) -> Option<Vec<f64>> {
    if mat.is_empty() {
        return Some(Vec::new());
    }
    let svd = SVD::try_new(mat.clone(), false, false, f64::EPSILON, MAX_ITERATIONS)?;
    Some(svd.singular_values.iter().copied().collect())
}

/// Moore-Penrose pseudo-inverse; singular values below `max(rows, cols) ε σ_max` count as zero.
pub(crate) fn pseudo_inverse(mat: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    if mat.is_empty() {
        return Some(DMatrix::zeros(mat.ncols(), mat.nrows()));
    }
    let svd = svd(mat)?;
    let sigma_max = svd.singular_values.iter().copied().fold(0.0, f64::max);
    let eps = (mat.nrows().max(mat.ncols()) as f64) * f64::EPSILON * sigma_max;
    svd.pseudo_inverse(eps.max(f64::MIN_POSITIVE)).ok()
}

/// The full `rows x rows` left singular basis of `mat` and the `rows` singular values (padded with
/// zeros), both in descending order of the singular values. Wide or short matrices are padded
/// with zero columns first, because the thin SVD would miss the left null space.
pub(crate) fn full_left_singular(mat: &DMatrix<f64>) -> Option<(DMatrix<f64>, Vec<f64>)> {
    let rows = mat.nrows();
    let padded = if mat.ncols() < rows {
        mat.clone().resize_horizontally(rows, 0.0)
    } else {
        mat.clone()
    };
    let svd = svd(&padded)?;
    let u = svd.u?;
    let values = svd.singular_values.iter().copied().take(rows).collect();
    Some((u.columns(0, rows).into_owned(), values))
}

/// `n` equally spaced values from `start` to `end` inclusive (`[start]` for `n = 1`).
pub(crate) fn linspace(start: f64, end: f64, n: usize) -> Vec<f64> {
    match n {
        0 => Vec::new(),
        1 => vec![start],
        _ => (0..n)
            .map(|i| start + (end - start) * i as f64 / (n - 1) as f64)
            .collect(),
    }
}

/// Largest distance between two spectra after matching each requested value with its nearest
/// unused computed eigenvalue (greedy; exact for well-separated spectra).
pub(crate) fn spectrum_distance(computed: &[Complex<f64>], requested: &[Complex<f64>]) -> f64 {
    if computed.len() != requested.len() {
        return f64::INFINITY;
    }
    let mut used = vec![false; computed.len()];
    let mut worst: f64 = 0.0;
    for target in requested {
        let best = computed
            .iter()
            .enumerate()
            .filter(|(idx, _)| !used.get(*idx).copied().unwrap_or(true))
            .map(|(idx, z)| (idx, (z - target).norm()))
            .min_by(|a, b| a.1.total_cmp(&b.1));
        match best {
            Some((idx, dist)) => {
                if let Some(flag) = used.get_mut(idx) {
                    *flag = true;
                }
                worst = worst.max(dist);
            }
            None => return f64::INFINITY,
        }
    }
    worst
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn full_left_singular_includes_the_left_null_space() {
        let mat = DMatrix::from_row_slice(3, 1, &[1.0, 2.0, 2.0]);
        let (u, values) = full_left_singular(&mat).unwrap();
        assert_eq!(u.shape(), (3, 3));
        assert!((values[0] - 3.0).abs() < 1e-14);
        assert!(values[1].abs() < 1e-14 && values[2].abs() < 1e-14);
        assert!((u.transpose() * &u - DMatrix::identity(3, 3)).amax() < 1e-14);
        assert!((u.column(2).transpose() * &mat).amax() < 1e-14);
    }

    #[test]
    fn spectral_radius_of_a_rotation_is_one() {
        let rot = DMatrix::from_row_slice(3, 3, &[0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.5]);
        assert!((spectral_radius(&rot).unwrap() - 1.0).abs() < 1e-14);
        assert!(spectral_radius(&DMatrix::from_element(2, 2, f64::NAN)).is_none());
    }

    #[test]
    fn linspace_endpoints() {
        assert_eq!(linspace(0.5, 0.8, 1), vec![0.5]);
        let v = linspace(0.5, 0.8, 4);
        assert!((v[3] - 0.8).abs() < 1e-15 && (v[1] - 0.6).abs() < 1e-15);
    }
}
