//! A model file made ready to use: the residual generators, detectors, operating regions and
//! polynomial model rebuilt from a [`ModelFile`], with the checks that need `fdd`'s numerics (a
//! stable `A - K C` for every design, `Λ_i` positive semidefinite, a realisation `A, B, C, E_i`
//! that is the polynomial's, the stored spectral radii, a positive definite isolation noise
//! covariance). Every failure names the key to edit.

use std::path::Path;

use fdd::cluster::Standardisation;
use fdd::data::ChannelStats;
use fdd::evaluate::{Detector, Thresholds};
use fdd::isolate::Glr;
use fdd::model::MimoArmax;
use fdd::{Clustering, Normalisation, ResidualGenerator, StateSpace, realise};
use nalgebra::DMatrix;

use super::csv::{Bounded, read_bounded};
use crate::design::PerDesign;
use crate::pipeline::residuals::Residualiser;
use crate::results::{MAX_MODEL_BYTES, Matrix, ModelFile, ModelKeyError};
use crate::scenario::ThresholdChoice;

/// Relative tolerance of the realisation check (JSON keeps 17 significant digits).
const REALISATION_TOL: f64 = 1e-9;

/// A model file that cannot be used.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ModelError {
    /// The file cannot be read.
    #[error("{path}: cannot read the model: {source}")]
    Io {
        /// File as given.
        path: String,
        /// Cause.
        source: std::io::Error,
    },
    /// A key is wrong.
    #[error("{path}: {}", shown(.error))]
    Key {
        /// File as given.
        path: String,
        /// The key and what is wrong.
        error: ModelKeyError,
    },
}

fn shown(error: &ModelKeyError) -> String {
    if error.key.is_empty() {
        error.message.clone()
    } else {
        error.to_string()
    }
}

/// A model ready to evaluate data.
#[derive(Debug, Clone)]
pub struct Model {
    /// The file as read.
    pub file: ModelFile,
    /// The residual generators, with the normalisation and % of mean scaling.
    pub designs: PerDesign<Residualiser>,
    /// The rule of `detection.rule`.
    pub rule: ThresholdChoice,
    /// The detectors under that rule and `detection.consecutive_samples`.
    pub detectors: PerDesign<Detector>,
    /// The operating regions.
    pub regions: Clustering,
    /// The polynomial model (for validation).
    pub polynomial: MimoArmax,
    /// The `glr` isolator of every design (`None`: the file has no `isolation`).
    pub isolators: Option<PerDesign<Glr>>,
}

fn key_err(key: &str, message: impl Into<String>) -> ModelKeyError {
    ModelKeyError {
        key: key.to_owned(),
        message: message.into(),
    }
}

fn dmatrix(rows: &Matrix, n_cols: usize) -> DMatrix<f64> {
    DMatrix::from_fn(rows.len(), n_cols, |i, j| {
        rows.get(i)
            .and_then(|row| row.get(j))
            .copied()
            .unwrap_or(0.0)
    })
}

fn square(rows: &Matrix) -> DMatrix<f64> {
    dmatrix(rows, rows.first().map_or(0, Vec::len))
}

impl Model {
    /// Reads, parses and checks a model file (at most [`MAX_MODEL_BYTES`], checked before
    /// reading).
    ///
    /// # Errors
    /// [`ModelError::Io`] if it cannot be read, [`ModelError::Key`] naming the key at fault.
    pub fn load(path: &Path) -> Result<Self, ModelError> {
        let shown = path.display().to_string();
        let bytes = read_bounded(path, MAX_MODEL_BYTES as u64).map_err(|err| match err {
            Bounded::Io(source) => ModelError::Io {
                path: shown.clone(),
                source,
            },
            Bounded::TooLarge(len) => ModelError::Key {
                path: shown.clone(),
                error: key_err(
                    "",
                    format!(
                        "the file has {len} bytes, more than the limit of {MAX_MODEL_BYTES} bytes"
                    ),
                ),
            },
        })?;
        Self::parse(&shown, &bytes)
    }

    /// Parses and checks model JSON; `path` is only used in messages.
    ///
    /// # Errors
    /// [`ModelError::Key`] naming the key at fault.
    pub fn parse(path: &str, json: &[u8]) -> Result<Self, ModelError> {
        let key_error = |error| ModelError::Key {
            path: path.to_owned(),
            error,
        };
        let file = ModelFile::parse(json).map_err(key_error)?;
        Self::from_file(file).map_err(key_error)
    }

    /// Builds the model of a parsed file, checking what the structure checks cannot.
    ///
    /// # Errors
    /// A [`ModelKeyError`] naming the key at fault.
    pub fn from_file(file: ModelFile) -> Result<Self, ModelKeyError> {
        let (r, m) = (file.inputs.len(), file.outputs.len());
        let stats = |entries: &[crate::results::NormalisationEntry]| {
            entries
                .iter()
                .map(|e| ChannelStats {
                    mean: e.mean,
                    std: e.std,
                })
                .collect::<Vec<_>>()
        };
        let norm = Normalisation::from_stats(
            stats(&file.normalisation.inputs),
            stats(&file.normalisation.outputs),
        )
        .map_err(|err| key_err("normalisation", err.to_string()))?;
        let poly = &file.polynomial;
        let polynomial = MimoArmax::new(
            poly.q.iter().map(|q| dmatrix(q, m)).collect(),
            poly.p.iter().map(|p| dmatrix(p, r)).collect(),
            poly.d
                .iter()
                .map(|d_i| d_i.iter().map(|d| dmatrix(d, m)).collect())
                .collect(),
            poly.lambda.iter().map(|l| dmatrix(l, m)).collect(),
        )
        .map_err(|err| key_err("polynomial", err.to_string()))?;
        let realised =
            realise(&polynomial).map_err(|err| key_err("polynomial.Lambda", err.to_string()))?;
        let n_x = realised.n_states();
        let (a, b, c) = (
            dmatrix(&file.a, n_x),
            dmatrix(&file.b, r),
            dmatrix(&file.c, n_x),
        );
        let e: Vec<DMatrix<f64>> = file.e.iter().map(|e_i| dmatrix(e_i, m)).collect();
        same_as_realised("A", &a, realised.a())?;
        same_as_realised("B", &b, realised.b())?;
        same_as_realised("C", &c, realised.c())?;
        for (i, (e_i, realised_i)) in e.iter().zip(realised.e_all()).enumerate() {
            same_as_realised(&format!("E[{i}]"), e_i, realised_i)?;
        }
        let lambda = (0..polynomial.n_regions())
            .filter_map(|i| polynomial.lambda(i).cloned())
            .collect();
        let sys = StateSpace::new(a, b, c, DMatrix::identity(m, m), e, lambda)
            .map_err(|err| key_err("A", err.to_string()))?;
        let rule = ThresholdChoice::from_name(&file.detection.rule)
            .ok_or_else(|| key_err("detection.rule", "unknown rule"))?;
        let designs = PerDesign::try_from_fn(|design| -> Result<Residualiser, ModelKeyError> {
            let entry = &file.designs[design];
            let at = |key: &str| format!("designs.{}.{key}", design.name());
            let generator = ResidualGenerator::new(&sys, dmatrix(&entry.k, m), square(&entry.w))
                .map_err(|err| key_err(&at("K"), err.to_string()))?;
            let rho = generator.spectral_radius();
            if rho.is_nan() || rho >= 1.0 {
                return Err(key_err(
                    &at("K"),
                    format!("the observer A - K C is not stable: spectral radius {rho}"),
                ));
            }
            if (rho - entry.spectral_radius_a_minus_kc).abs() > 1e-6 {
                return Err(key_err(
                    &at("spectral_radius_a_minus_kc"),
                    format!(
                        "is {}, but A - K C has spectral radius {rho}",
                        entry.spectral_radius_a_minus_kc
                    ),
                ));
            }
            Residualiser::new(generator, &norm).map_err(|err| key_err(&at("W"), format!("{err:#}")))
        })?;
        let detectors = PerDesign::try_from_fn(|design| -> Result<Detector, ModelKeyError> {
            let set = file.designs[design].thresholds.get(rule);
            let key = format!("designs.{}.thresholds.{}", design.name(), rule.name());
            let thresholds = Thresholds::fixed(set.mean_pct.clone(), set.tau_pct.clone())
                .map_err(|err| key_err(&key, err.to_string()))?;
            Detector::new(thresholds, file.detection.consecutive_samples)
                .map_err(|err| key_err("detection.consecutive_samples", err.to_string()))
        })?;
        let regions = regions(&file)?;
        let isolators = super::isolation::isolators(&file, &designs, &sys, &norm)?;
        Ok(Self {
            file,
            designs,
            rule,
            detectors,
            regions,
            polynomial,
            isolators,
        })
    }

    /// Number of inputs `r`.
    #[must_use]
    pub fn n_inputs(&self) -> usize {
        self.file.inputs.len()
    }

    /// Number of outputs `m`.
    #[must_use]
    pub fn n_outputs(&self) -> usize {
        self.file.outputs.len()
    }

    /// The thresholds of the detection rule, per design.
    #[must_use]
    pub fn thresholds(&self) -> PerDesign<&Thresholds> {
        self.detectors.map(|_, d| d.thresholds())
    }
}

/// The operating regions of `regions`.
fn regions(file: &ModelFile) -> Result<Clustering, ModelKeyError> {
    let spec = &file.regions;
    let p = spec.feature_mean.len();
    let standardisation = Standardisation::new(spec.feature_mean.clone(), spec.feature_std.clone())
        .map_err(|err| key_err("regions.feature_std", err.to_string()))?;
    let norm_matrices = spec
        .norm_matrices
        .as_ref()
        .map(|list| list.iter().map(|a| dmatrix(a, p)).collect());
    Clustering::from_parts(
        spec.fuzzifier,
        standardisation,
        dmatrix(&spec.centres, p),
        norm_matrices,
    )
    .map_err(|err| {
        let key = if matches!(err, fdd::ClusterError::Degenerate { .. }) {
            "regions.norm_matrices"
        } else {
            "regions.centres"
        };
        key_err(key, err.to_string())
    })
}

/// `stored` equals `realised` to [`REALISATION_TOL`] relative.
fn same_as_realised(
    key: &str,
    stored: &DMatrix<f64>,
    realised: &DMatrix<f64>,
) -> Result<(), ModelKeyError> {
    if stored.shape() != realised.shape() {
        return Err(key_err(
            key,
            format!(
                "is {} x {}, the realisation of polynomial is {} x {}",
                stored.nrows(),
                stored.ncols(),
                realised.nrows(),
                realised.ncols()
            ),
        ));
    }
    for i in 0..stored.nrows() {
        for j in 0..stored.ncols() {
            let (s, e) = (stored[(i, j)], realised[(i, j)]);
            if (s - e).abs() > REALISATION_TOL * (1.0 + e.abs()) {
                return Err(key_err(
                    &format!("{key}[{i}][{j}]"),
                    format!(
                        "is {s}, but the block observer realisation of polynomial (method.md §2) gives {e}"
                    ),
                ));
            }
        }
    }
    Ok(())
}
