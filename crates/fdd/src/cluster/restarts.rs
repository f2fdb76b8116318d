//! Seeded restarts, selection of the lowest objective and deterministic relabelling (method.md §6).
//!
//! Restart `r` draws its initial memberships from `ChaCha8Rng::seed_from_u64(seed)` on stream `r`,
//! runs FCM (and, for GK, GK from the FCM result), and the restart with the lowest final `J` is
//! kept (the earliest on ties). A restart whose clusters degenerate is skipped; if all do, the
//! first error is returned. The kept clusters are then sorted by increasing centre coordinate
//! `sort_feature_idx` (the earliest on ties), so that labels do not depend on the random start.

use nalgebra::DMatrix;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::fcm::fcm;
use super::features::Standardisation;
use super::gk::{gk, volume_scale};
use super::weights::hard_labels;
use super::{Algorithm, ClusterConfig, ClusterError, Clustering, Iteration, RunOutput};

/// Clusters the rows of an `N x p` feature matrix (one column per feature) into `M` fuzzy
/// clusters: standardise, run the seeded restarts, keep the lowest `J`, relabel.
///
/// Errors: `M < 1` or `M > N`, an empty matrix or `N < 2`, a non-finite feature (column and
/// sample named), a constant feature, out-of-range settings, or a degenerate cluster in every
/// restart. Not converging within `max_iterations` is reported by [`Clustering::converged`].
pub fn cluster(
    features: &DMatrix<f64>,
    config: &ClusterConfig,
) -> Result<Clustering, ClusterError> {
    let (n_samples, n_features) = features.shape();
    validate(config, n_samples, n_features)?;
    let standardisation = Standardisation::fit(features)?;
    let z = standardisation.columns(features)?;
    let iteration = Iteration {
        fuzzifier: config.fuzzifier,
        tolerance: config.tolerance,
        max_iterations: config.max_iterations,
    };
    let volume = match config.algorithm {
        Algorithm::Fcm => 0.0,
        Algorithm::Gk(_) => volume_scale(&z),
    };
    let mut best: Option<(usize, RunOutput)> = None;
    let mut first_error = None;
    let mut restart_objectives = Vec::with_capacity(config.n_restarts);
    for restart_idx in 0..config.n_restarts {
        let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
        rng.set_stream(restart_idx as u64);
        let run = fcm(&z, config.n_clusters, &iteration, &mut rng).and_then(|init| {
            match config.algorithm {
                Algorithm::Fcm => Ok(init),
                Algorithm::Gk(params) => {
                    let init_converged = init.converged;
                    gk(&z, init, &params, volume, &iteration).map(|mut run| {
                        run.converged &= init_converged;
                        run
                    })
                }
            }
        });
        match run {
            Ok(run) => {
                let objective = run.history.last().copied().unwrap_or(f64::INFINITY);
                restart_objectives.push(objective);
                let better = match &best {
                    None => true,
                    Some((_, kept)) => {
                        objective < kept.history.last().copied().unwrap_or(f64::INFINITY)
                    }
                };
                if better {
                    best = Some((restart_idx, run));
                }
            }
            Err(error) => {
                restart_objectives.push(f64::NAN);
                first_error.get_or_insert(error);
            }
        }
    }
    let Some((best_restart, run)) = best else {
        return Err(first_error.unwrap_or(ClusterError::Degenerate {
            cluster_idx: 0,
            iteration: 0,
        }));
    };
    Ok(relabel(
        run,
        config,
        standardisation,
        restart_objectives,
        best_restart,
    ))
}

fn validate(
    config: &ClusterConfig,
    n_samples: usize,
    n_features: usize,
) -> Result<(), ClusterError> {
    if n_samples == 0 || n_features == 0 {
        return Err(ClusterError::Empty {
            n_samples,
            n_features,
        });
    }
    if config.n_clusters < 1 || config.n_clusters > n_samples {
        return Err(ClusterError::ClusterCount {
            n_clusters: config.n_clusters,
            n_samples,
        });
    }
    let param = |name, value: f64, valid| Err(ClusterError::Parameter { name, value, valid });
    if !(config.fuzzifier > 1.0 && config.fuzzifier.is_finite()) {
        return param("fuzzifier", config.fuzzifier, "m_f > 1");
    }
    if !(config.tolerance > 0.0 && config.tolerance.is_finite()) {
        return param("tolerance", config.tolerance, "positive");
    }
    if config.max_iterations == 0 {
        return param("max_iterations", 0.0, "at least 1");
    }
    if config.n_restarts == 0 {
        return param("n_restarts", 0.0, "at least 1");
    }
    if config.sort_feature_idx >= n_features {
        return param(
            "sort_feature_idx",
            config.sort_feature_idx as f64,
            "a feature column index",
        );
    }
    if let Algorithm::Gk(params) = config.algorithm {
        if !(0.0..=1.0).contains(&params.gamma) {
            return param("gamma", params.gamma, "0 <= gamma <= 1");
        }
        if !(params.beta >= 1.0 && params.beta.is_finite()) {
            return param("beta", params.beta, "finite, at least 1");
        }
        if !(params.rho > 0.0 && params.rho.is_finite()) {
            return param("rho", params.rho, "positive");
        }
    }
    Ok(())
}

/// Sorts the clusters of the kept run and converts it to the public result.
fn relabel(
    run: RunOutput,
    config: &ClusterConfig,
    standardisation: Standardisation,
    restart_objectives: Vec<f64>,
    best_restart: usize,
) -> Clustering {
    let p = standardisation.n_features();
    let n_clusters = config.n_clusters;
    let mut order: Vec<usize> = (0..n_clusters).collect();
    order.sort_by(|a, b| {
        run.centres[a * p + config.sort_feature_idx]
            .total_cmp(&run.centres[b * p + config.sort_feature_idx])
    });
    let n_samples = run.u.len() / n_clusters;
    let centres = DMatrix::from_fn(n_clusters, p, |i, k| run.centres[order[i] * p + k]);
    let memberships = DMatrix::from_fn(n_samples, n_clusters, |t, i| {
        run.u[order[i] * n_samples + t]
    });
    let norm_matrices = run.norm_matrices.map(|a| {
        order
            .iter()
            .map(|&i| DMatrix::from_row_slice(p, p, &a[i * p * p..(i + 1) * p * p]))
            .collect()
    });
    let covariances = run
        .covariances
        .map(|f| order.iter().map(|&i| f[i].clone()).collect());
    let labels = hard_labels(&memberships);
    Clustering {
        algorithm: config.algorithm,
        fuzzifier: config.fuzzifier,
        standardisation,
        centres,
        norm_matrices,
        covariances,
        memberships,
        labels,
        objective_history: run.history,
        converged: run.converged,
        restart_objectives,
        best_restart,
    }
}
