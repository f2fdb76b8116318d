//! Gustafson-Kessel clustering (Gustafson & Kessel 1979, with the covariance fixes of Babuška et
//! al. 2002; method.md §6, GK steps 1-4), initialised from an FCM result.
//!
//! Per iteration, for each cluster:
//! 1. fuzzy covariance `F_i = Σ_t μ^{m_f} (z_t - v_i)(z_t - v_i)^T / Σ_t μ^{m_f}`;
//! 2. regularisation `F_i ← (1 - γ) F_i + γ det(F_0)^{1/p} I` (`F_0` the covariance of all the
//!    standardised data, the power `1/p` applied once), then eigenvalues clipped to
//!    `≥ λ_max / β`;
//! 3. norm matrix `A_i = (ρ_i det F_i)^{1/p} F_i^{-1}`, so that `det A_i = ρ_i`;
//! 4. distances `d²_it = (z_t - v_i)^T A_i (z_t - v_i)` and the FCM membership update.
//!
//! The determinant and inverse come from the symmetric eigen-decomposition of the clipped `F_i`
//! (`det^{1/p}` as the exponential of the mean log-eigenvalue, so it cannot overflow).

use nalgebra::{Cholesky, DMatrix, SymmetricEigen};

use super::fcm::shift_centres;
use super::features::FeatureColumns;
use super::sweep::{CholeskyFactors, Pass, Scratch, Sums, accumulate, dot};
use super::{ClusterError, GkParams, Iteration, RunOutput};

/// `det(F_0)^{1/p}` of the covariance of all standardised samples (divisor `N - 1`; 0 when
/// `F_0` is singular).
pub(crate) fn volume_scale(z: &FeatureColumns) -> f64 {
    let (n, p) = (z.n_samples, z.n_features);
    let columns: Vec<&[f64]> = z.values.chunks_exact(n).collect();
    let mut cov = DMatrix::<f64>::zeros(p, p);
    let centred: Vec<Vec<f64>> = columns
        .iter()
        .map(|c| {
            let mean = c.iter().sum::<f64>() / n as f64;
            c.iter().map(|v| v - mean).collect()
        })
        .collect();
    let denom = (n.max(2) - 1) as f64;
    for j in 0..p {
        for k in j..p {
            let value = dot(&centred[j], &centred[k]) / denom;
            cov[(j, k)] = value;
            cov[(k, j)] = value;
        }
    }
    let eig = SymmetricEigen::new(cov);
    if eig.eigenvalues.iter().any(|l| l.is_nan() || *l <= 0.0) {
        return 0.0;
    }
    (eig.eigenvalues.iter().map(|l| l.ln()).sum::<f64>() / p as f64).exp()
}

/// Runs GK from the memberships and centres of `init` (an FCM run).
pub(crate) fn gk(
    z: &FeatureColumns,
    init: RunOutput,
    params: &GkParams,
    volume: f64,
    iteration: &Iteration,
) -> Result<RunOutput, ClusterError> {
    let p = z.n_features;
    let RunOutput {
        mut centres, mut u, ..
    } = init;
    let n_clusters = centres.len() / p;
    let mut sums = Sums::new(n_clusters, p, true);
    let mut scratch = Scratch::new(n_clusters, p);
    let mut norm = vec![0.0; n_clusters * p * p];
    let mut factors = vec![0.0; n_clusters * p * p];
    let mut covariances = vec![DMatrix::zeros(p, p); n_clusters];
    accumulate(
        z,
        &u,
        &centres,
        iteration.fuzzifier,
        &mut sums,
        &mut scratch,
    );
    let mut history = Vec::new();
    let mut converged = false;
    for k in 0..iteration.max_iterations {
        update_covariances(&sums, &mut covariances, k)?;
        shift_centres(&mut centres, &sums, k)?;
        for (cluster_idx, f) in covariances.iter_mut().enumerate() {
            let degenerate = ClusterError::Degenerate {
                cluster_idx,
                iteration: k,
            };
            let a = norm_matrix(f, params, volume).ok_or(degenerate.clone())?;
            let block = cluster_idx * p * p..(cluster_idx + 1) * p * p;
            norm[block.clone()].copy_from_slice(a.as_slice());
            factors[block].copy_from_slice(cholesky_rows(&a).ok_or(degenerate)?.as_slice());
        }
        let metric = CholeskyFactors { l: &factors };
        let pass = Pass {
            z,
            centres: &centres,
            metric: &metric,
            fuzzifier: iteration.fuzzifier,
        };
        let stats = pass.run(&mut u, true, Some(&mut sums), &mut scratch);
        history.push(stats.objective);
        if stats.max_change < iteration.tolerance {
            converged = true;
            break;
        }
    }
    Ok(RunOutput {
        centres,
        u,
        history,
        converged,
        norm_matrices: Some(norm),
        covariances: Some(covariances),
    })
}

/// The lower Cholesky factor `L` of a symmetric positive definite `A = L L^T`, as a row-major
/// flat vector (`None` if `A` is not positive definite).
pub(crate) fn cholesky_rows(a: &DMatrix<f64>) -> Option<Vec<f64>> {
    let l = Cholesky::new(a.clone())?.l();
    Some(l.transpose().as_slice().to_vec())
}

/// `F_i = s2_i / s0_i - δ δ^T` with `δ = s1_i / s0_i`: the covariance about the new centre from
/// sums taken about the old one (the upper triangle of `s2` is read and mirrored, so that `F_i` is
/// exactly symmetric).
fn update_covariances(
    sums: &Sums,
    covariances: &mut [DMatrix<f64>],
    iteration: usize,
) -> Result<(), ClusterError> {
    let p = sums.s1.len() / sums.s0.len();
    let Some(s2) = &sums.s2 else {
        return Err(ClusterError::Degenerate {
            cluster_idx: 0,
            iteration,
        });
    };
    for (cluster_idx, f) in covariances.iter_mut().enumerate() {
        let s0 = sums.s0[cluster_idx];
        if !(s0 > 0.0 && s0.is_finite()) {
            return Err(ClusterError::Degenerate {
                cluster_idx,
                iteration,
            });
        }
        let s1 = &sums.s1[cluster_idx * p..(cluster_idx + 1) * p];
        let block = &s2[cluster_idx * p * p..(cluster_idx + 1) * p * p];
        for j in 0..p {
            for k in j..p {
                let value = block[j * p + k] / s0 - (s1[j] / s0) * (s1[k] / s0);
                f[(j, k)] = value;
                f[(k, j)] = value;
            }
        }
        if f.iter().any(|v| !v.is_finite()) {
            return Err(ClusterError::Degenerate {
                cluster_idx,
                iteration,
            });
        }
    }
    Ok(())
}

/// Regularises and clips `f` in place (GK step 2) and returns `A = (ρ det F)^{1/p} F^{-1}` (step 3),
/// or `None` when the covariance has no positive eigenvalue.
pub(crate) fn norm_matrix(
    f: &mut DMatrix<f64>,
    params: &GkParams,
    volume: f64,
) -> Option<DMatrix<f64>> {
    let p = f.nrows();
    let mut reg = f.scale(1.0 - params.gamma);
    for j in 0..p {
        reg[(j, j)] += params.gamma * volume;
    }
    let eig = SymmetricEigen::new(reg);
    let lambda_max = eig.eigenvalues.max();
    if !(lambda_max > 0.0 && lambda_max.is_finite()) {
        return None;
    }
    let floor = lambda_max / params.beta;
    let lambda = eig.eigenvalues.map(|l| l.max(floor));
    let det_root = (lambda.iter().map(|l| l.ln()).sum::<f64>() / p as f64).exp();
    let scale = params.rho.powf(1.0 / p as f64) * det_root;
    let q = &eig.eigenvectors;
    *f = q * DMatrix::from_diagonal(&lambda) * q.transpose();
    let a = q * DMatrix::from_diagonal(&lambda.map(|l| scale / l)) * q.transpose();
    // Exact symmetry, so that the quadratic form over the upper triangle equals the full one.
    Some((&a + a.transpose()).scale(0.5))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn norm_matrix_has_determinant_rho_and_inverts_the_covariance_shape() {
        let mut f = DMatrix::from_row_slice(3, 3, &[2.0, 0.3, 0.1, 0.3, 0.5, 0.0, 0.1, 0.0, 0.05]);
        let f0 = f.clone();
        let params = GkParams {
            gamma: 0.0,
            beta: 1e15,
            rho: 2.5,
        };
        let a = norm_matrix(&mut f, &params, 1.0).unwrap();
        assert!((a.determinant() - 2.5).abs() < 1e-12);
        assert!((&f - &f0).amax() < 1e-14);
        let product = &a * &f0;
        let c = product[(0, 0)];
        assert!((product - DMatrix::identity(3, 3).scale(c)).amax() < 1e-12);
    }

    #[test]
    fn clipping_bounds_the_condition_number() {
        let mut f = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![1.0, 0.0]));
        let params = GkParams {
            gamma: 0.0,
            beta: 1e6,
            rho: 1.0,
        };
        let a = norm_matrix(&mut f, &params, 1.0).unwrap();
        assert!((f[(1, 1)] - 1e-6).abs() < 1e-20);
        assert!((a.determinant() - 1.0).abs() < 1e-9);
        let mut zero = DMatrix::zeros(2, 2);
        assert!(norm_matrix(&mut zero, &params, 1.0).is_none());
    }
}
