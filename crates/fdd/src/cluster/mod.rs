//! Fuzzy clustering of operating points into `M` regions (method.md §6, §1.5, decision 10):
//! fuzzy c-means and Gustafson-Kessel on standardised features, seeded restarts keeping the lowest
//! objective, deterministic relabelling, hard labels, region weights, membership prediction for
//! new data, and the adjusted Rand index to score a partition.
//!
//! Entry point: [`cluster`] with a [`ClusterConfig`]. The input is an `N x p` feature matrix, one
//! column per feature (by default `z(t) = [u(t); y(t)]`, `p = 8`).

mod ari;
mod error;
mod fcm;
mod features;
mod gk;
mod restarts;
mod sweep;
mod weights;

use nalgebra::DMatrix;

pub use ari::adjusted_rand_index;
pub use error::ClusterError;
pub use features::Standardisation;
pub use restarts::cluster;
pub use weights::hard_labels;

use sweep::{CholeskyFactors, Euclidean, Pass, Scratch};

/// Which algorithm runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Algorithm {
    /// Fuzzy c-means (Euclidean distance).
    Fcm,
    /// Gustafson-Kessel (adaptive norm per cluster), initialised from FCM in every restart.
    Gk(GkParams),
}

/// Covariance regularisation of Gustafson-Kessel (method.md §6, GK steps 2-3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GkParams {
    /// Weight `γ ∈ [0, 1]` of the identity-shaped prior `det(F_0)^{1/p} I` (default 0.01).
    pub gamma: f64,
    /// Largest allowed eigenvalue ratio `β ≥ 1` of a cluster covariance (default 1e15).
    pub beta: f64,
    /// Cluster volume `ρ_i > 0`, the same for all clusters (default 1): `det A_i = ρ_i`.
    pub rho: f64,
}

impl GkParams {
    /// The settings of method.md §6: `γ = 0.01`, `β = 1e15`, `ρ_i = 1`.
    #[must_use]
    pub fn standard() -> Self {
        Self {
            gamma: 0.01,
            beta: 1e15,
            rho: 1.0,
        }
    }
}

/// Settings of a clustering run. Build it with [`ClusterConfig::fcm`] or [`ClusterConfig::gk`]
/// (the defaults of method.md §6) and change fields as needed; [`cluster`] validates it.
#[derive(Debug, Clone, PartialEq)]
pub struct ClusterConfig {
    /// Number of clusters `M ≥ 1` (at most the number of samples).
    pub n_clusters: usize,
    /// FCM or GK.
    pub algorithm: Algorithm,
    /// Fuzzifier `m_f > 1` (default 2).
    pub fuzzifier: f64,
    /// Stop when `max |U - U_old| < tolerance` (default 1e-6).
    pub tolerance: f64,
    /// Iteration cap of each loop, FCM and GK separately (default 300).
    pub max_iterations: usize,
    /// Number of seeded restarts `≥ 1`; the one with the lowest final `J` is kept (default 10).
    pub n_restarts: usize,
    /// Seed of the random initial memberships (restart `r` uses stream `r` of this seed).
    pub seed: u64,
    /// Clusters are relabelled in increasing order of this coordinate of their centres (default 0).
    pub sort_feature_idx: usize,
}

impl ClusterConfig {
    /// FCM with `m_f = 2`, `ε = 1e-6`, 300 iterations, 10 restarts, sorted on feature 0.
    #[must_use]
    pub fn fcm(n_clusters: usize, seed: u64) -> Self {
        Self {
            n_clusters,
            algorithm: Algorithm::Fcm,
            fuzzifier: 2.0,
            tolerance: 1e-6,
            max_iterations: 300,
            n_restarts: 10,
            seed,
            sort_feature_idx: 0,
        }
    }

    /// GK with [`GkParams::standard`] and otherwise the settings of [`ClusterConfig::fcm`].
    #[must_use]
    pub fn gk(n_clusters: usize, seed: u64) -> Self {
        Self {
            algorithm: Algorithm::Gk(GkParams::standard()),
            ..Self::fcm(n_clusters, seed)
        }
    }
}

/// The result of [`cluster`]: the best restart, relabelled.
///
/// Centres, covariances and norm matrices are in standardised units (see
/// [`Clustering::standardisation`]; [`Clustering::centres_in_feature_units`] maps the centres back).
#[derive(Debug, Clone, PartialEq)]
pub struct Clustering {
    algorithm: Algorithm,
    fuzzifier: f64,
    standardisation: Standardisation,
    centres: DMatrix<f64>,
    norm_matrices: Option<Vec<DMatrix<f64>>>,
    covariances: Option<Vec<DMatrix<f64>>>,
    memberships: DMatrix<f64>,
    labels: Vec<usize>,
    objective_history: Vec<f64>,
    converged: bool,
    restart_objectives: Vec<f64>,
    best_restart: usize,
}

impl Clustering {
    /// A clustering rebuilt from its saved parts, to label new data with
    /// [`Clustering::predict_memberships`] and [`Clustering::predict_labels`]: the fuzzifier,
    /// the feature standardisation, the centres (`M x p`, standardised units) and, for
    /// Gustafson-Kessel, the norm matrices `A_i` (`p x p` each, symmetric positive definite).
    ///
    /// It holds no fitting data: [`Clustering::memberships`] is `0 x M`, the labels, objective
    /// history and restart objectives are empty, and it reports converged.
    ///
    /// # Errors
    /// [`ClusterError::Parameter`] for a fuzzifier not above 1, [`ClusterError::FeatureCount`]
    /// for centres or norm matrices of the wrong width, [`ClusterError::ClusterCount`] for no
    /// centre or a number of norm matrices other than `M`, [`ClusterError::NonFinite`] for a
    /// non-finite centre (its row as the sample) and [`ClusterError::Degenerate`] for a norm
    /// matrix that is not positive definite.
    pub fn from_parts(
        fuzzifier: f64,
        standardisation: Standardisation,
        centres: DMatrix<f64>,
        norm_matrices: Option<Vec<DMatrix<f64>>>,
    ) -> Result<Self, ClusterError> {
        if !(fuzzifier.is_finite() && fuzzifier > 1.0) {
            return Err(ClusterError::Parameter {
                name: "fuzzifier",
                value: fuzzifier,
                valid: "finite, above 1",
            });
        }
        let (n_clusters, p) = centres.shape();
        if n_clusters == 0 {
            return Err(ClusterError::ClusterCount {
                n_clusters,
                n_samples: 0,
            });
        }
        if p != standardisation.n_features() {
            return Err(ClusterError::FeatureCount {
                expected: standardisation.n_features(),
                found: p,
            });
        }
        for sample_idx in 0..n_clusters {
            for feature_idx in 0..p {
                if !centres[(sample_idx, feature_idx)].is_finite() {
                    return Err(ClusterError::NonFinite {
                        feature_idx,
                        sample_idx,
                    });
                }
            }
        }
        let algorithm = match &norm_matrices {
            None => Algorithm::Fcm,
            Some(norm) => {
                if norm.len() != n_clusters {
                    return Err(ClusterError::ClusterCount {
                        n_clusters: norm.len(),
                        n_samples: n_clusters,
                    });
                }
                for (cluster_idx, a) in norm.iter().enumerate() {
                    if a.shape() != (p, p) {
                        return Err(ClusterError::FeatureCount {
                            expected: p,
                            found: a.ncols(),
                        });
                    }
                    if gk::cholesky_rows(a).is_none() {
                        return Err(ClusterError::Degenerate {
                            cluster_idx,
                            iteration: 0,
                        });
                    }
                }
                Algorithm::Gk(GkParams::standard())
            }
        };
        Ok(Self {
            algorithm,
            fuzzifier,
            standardisation,
            centres,
            norm_matrices,
            covariances: None,
            memberships: DMatrix::zeros(0, n_clusters),
            labels: Vec::new(),
            objective_history: Vec::new(),
            converged: true,
            restart_objectives: Vec::new(),
            best_restart: 0,
        })
    }

    /// The algorithm that produced this result.
    #[must_use]
    pub fn algorithm(&self) -> Algorithm {
        self.algorithm
    }

    /// Fuzzifier `m_f` used.
    #[must_use]
    pub fn fuzzifier(&self) -> f64 {
        self.fuzzifier
    }

    /// Mean and std used to standardise the features.
    #[must_use]
    pub fn standardisation(&self) -> &Standardisation {
        &self.standardisation
    }

    /// Number of clusters `M`.
    #[must_use]
    pub fn n_clusters(&self) -> usize {
        self.centres.nrows()
    }

    /// Centres `v_i` (`M x p`, one row per cluster), standardised units.
    #[must_use]
    pub fn centres(&self) -> &DMatrix<f64> {
        &self.centres
    }

    /// Centres in the units of the input features (`M x p`).
    #[must_use]
    pub fn centres_in_feature_units(&self) -> DMatrix<f64> {
        // The shapes agree by construction, so the inversion cannot fail.
        self.standardisation
            .invert(&self.centres)
            .unwrap_or_else(|_| self.centres.clone())
    }

    /// GK norm matrices `A_i` (`p x p`, `det A_i = ρ_i`); `None` for FCM.
    #[must_use]
    pub fn norm_matrices(&self) -> Option<&[DMatrix<f64>]> {
        self.norm_matrices.as_deref()
    }

    /// GK fuzzy covariances `F_i` after regularisation and clipping; `None` for FCM.
    #[must_use]
    pub fn covariances(&self) -> Option<&[DMatrix<f64>]> {
        self.covariances.as_deref()
    }

    /// Memberships `μ_i(t)` (`N x M`, each row sums to 1).
    #[must_use]
    pub fn memberships(&self) -> &DMatrix<f64> {
        &self.memberships
    }

    /// Hard labels `ℓ(t) = argmax_i μ_i(t)`.
    #[must_use]
    pub fn labels(&self) -> &[usize] {
        &self.labels
    }

    /// `J` after every iteration of the final loop (GK's for GK), non-increasing.
    #[must_use]
    pub fn objective_history(&self) -> &[f64] {
        &self.objective_history
    }

    /// Final objective `J = Σ μ^{m_f} d²`.
    #[must_use]
    pub fn objective(&self) -> f64 {
        self.objective_history.last().copied().unwrap_or(f64::NAN)
    }

    /// Iterations of the final loop (GK's for GK).
    #[must_use]
    pub fn n_iterations(&self) -> usize {
        self.objective_history.len()
    }

    /// Whether the kept restart met the tolerance (for GK: both its FCM start and GK).
    #[must_use]
    pub fn converged(&self) -> bool {
        self.converged
    }

    /// Final `J` of every restart, in restart order (`NaN` for a restart that degenerated).
    #[must_use]
    pub fn restart_objectives(&self) -> &[f64] {
        &self.restart_objectives
    }

    /// Index of the kept restart.
    #[must_use]
    pub fn best_restart(&self) -> usize {
        self.best_restart
    }

    /// Memberships (`N' x M`) of new samples (`N' x p`, feature units) for the fitted centres (and
    /// GK norm matrices), by the membership formula of §6 with the d = 0 rule.
    pub fn predict_memberships(
        &self,
        features: &DMatrix<f64>,
    ) -> Result<DMatrix<f64>, ClusterError> {
        let z = self.standardisation.columns(features)?;
        let (n, p) = (z.n_samples, z.n_features);
        let n_clusters = self.n_clusters();
        let centres: Vec<f64> = self.centres.transpose().as_slice().to_vec();
        let mut u = vec![0.0; n * n_clusters];
        let mut scratch = Scratch::new(n_clusters, p);
        match &self.norm_matrices {
            None => {
                let pass = Pass {
                    z: &z,
                    centres: &centres,
                    metric: &Euclidean,
                    fuzzifier: self.fuzzifier,
                };
                pass.run(&mut u, false, None, &mut scratch);
            }
            Some(norm) => {
                let mut factors = Vec::with_capacity(n_clusters * p * p);
                for (cluster_idx, a) in norm.iter().enumerate() {
                    let l = gk::cholesky_rows(a).ok_or(ClusterError::Degenerate {
                        cluster_idx,
                        iteration: 0,
                    })?;
                    factors.extend(l);
                }
                let metric = CholeskyFactors { l: &factors };
                let pass = Pass {
                    z: &z,
                    centres: &centres,
                    metric: &metric,
                    fuzzifier: self.fuzzifier,
                };
                pass.run(&mut u, false, None, &mut scratch);
            }
        }
        Ok(DMatrix::from_vec(n, n_clusters, u))
    }

    /// Hard labels of new samples (`argmax` of [`Clustering::predict_memberships`]).
    pub fn predict_labels(&self, features: &DMatrix<f64>) -> Result<Vec<usize>, ClusterError> {
        Ok(hard_labels(&self.predict_memberships(features)?))
    }
}

/// Loop settings shared by FCM and GK.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Iteration {
    pub(crate) fuzzifier: f64,
    pub(crate) tolerance: f64,
    pub(crate) max_iterations: usize,
}

/// One run (one restart) in the flat layouts of the loops.
#[derive(Debug, Clone)]
pub(crate) struct RunOutput {
    /// Row-major `M x p`.
    pub(crate) centres: Vec<f64>,
    /// Cluster-major `u[i * N + t]` (the layout of an `N x M` `DMatrix`).
    pub(crate) u: Vec<f64>,
    pub(crate) history: Vec<f64>,
    pub(crate) converged: bool,
    /// `p x p` blocks (symmetric), one per cluster.
    pub(crate) norm_matrices: Option<Vec<f64>>,
    pub(crate) covariances: Option<Vec<DMatrix<f64>>>,
}
