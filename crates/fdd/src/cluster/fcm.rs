//! Fuzzy c-means (Bezdek 1981; method.md §6, FCM steps 1-4).
//!
//! Alternating optimisation of `J = Σ_t Σ_i μ_it^{m_f} ||z_t - v_i||²` from a seeded random `U`
//! (entries uniform on [0, 1), drawn sample by sample, each sample's memberships normalised to
//! sum 1): centres `v_i = Σ_t μ_it^{m_f} z_t / Σ_t μ_it^{m_f}` (step 1), memberships from the
//! distances (steps 2-3, see [`super::sweep`]), until `max |U - U_old| < ε` (step 4) or the
//! iteration cap. One iteration is one pass over the data; the history holds `J(U_k, V_k)` of
//! every pass, which the alternating optimisation makes non-increasing.

use rand::RngExt;
use rand_chacha::ChaCha8Rng;

use super::features::FeatureColumns;
use super::sweep::{Euclidean, Pass, Scratch, Sums, accumulate};
use super::{ClusterError, Iteration, RunOutput};

/// Runs FCM with `n_clusters` clusters from a random `U` drawn with `rng`.
pub(crate) fn fcm(
    z: &FeatureColumns,
    n_clusters: usize,
    iteration: &Iteration,
    rng: &mut ChaCha8Rng,
) -> Result<RunOutput, ClusterError> {
    let (n, p) = (z.n_samples, z.n_features);
    let mut u = vec![0.0; n * n_clusters];
    for t in 0..n {
        let mut total = 0.0;
        for i in 0..n_clusters {
            // Strictly positive, so that no sample starts with all-zero memberships.
            let draw = rng.random::<f64>() + f64::EPSILON;
            u[i * n + t] = draw;
            total += draw;
        }
        for i in 0..n_clusters {
            u[i * n + t] /= total;
        }
    }
    let mut centres = vec![0.0; n_clusters * p];
    let mut sums = Sums::new(n_clusters, p, false);
    let mut scratch = Scratch::new(n_clusters, p);
    accumulate(
        z,
        &u,
        &centres,
        iteration.fuzzifier,
        &mut sums,
        &mut scratch,
    );
    shift_centres(&mut centres, &sums, 0)?;
    let mut history = Vec::new();
    let mut converged = false;
    for k in 1..=iteration.max_iterations {
        let pass = Pass {
            z,
            centres: &centres,
            metric: &Euclidean,
            fuzzifier: iteration.fuzzifier,
        };
        let stats = pass.run(&mut u, true, Some(&mut sums), &mut scratch);
        history.push(stats.objective);
        if stats.max_change < iteration.tolerance {
            converged = true;
            break;
        }
        if k < iteration.max_iterations {
            shift_centres(&mut centres, &sums, k)?;
        }
    }
    Ok(RunOutput {
        centres,
        u,
        history,
        converged,
        norm_matrices: None,
        covariances: None,
    })
}

/// Moves every centre by `s1_i / s0_i` (the weighted mean of `z - v_i` of the last pass).
pub(crate) fn shift_centres(
    centres: &mut [f64],
    sums: &Sums,
    iteration: usize,
) -> Result<(), ClusterError> {
    let p = sums.s1.len() / sums.s0.len();
    for (cluster_idx, ((v, s1), s0)) in centres
        .chunks_exact_mut(p)
        .zip(sums.s1.chunks_exact(p))
        .zip(&sums.s0)
        .enumerate()
    {
        if !(*s0 > 0.0 && s0.is_finite()) || s1.iter().any(|s| !s.is_finite()) {
            return Err(ClusterError::Degenerate {
                cluster_idx,
                iteration,
            });
        }
        for (v_k, s) in v.iter_mut().zip(s1) {
            *v_k += s / s0;
        }
    }
    Ok(())
}
