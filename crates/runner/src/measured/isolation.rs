//! Fault isolation from measured data: the `glr` scheme of `fdd::isolate` calibrated on the same
//! held-out fault-free data as the thresholds, through the pipeline's own calibration
//! ([`crate::pipeline::isolation::glr`]).
//!
//! **Hypotheses.** An additive bias on each input (an actuator fault, `FaultSignal::Actuator`),
//! then on each output sensor (`FaultSignal::Sensor`), named as the channels; sizes are in the
//! channel's own unit (a fault of 1 unit is `1 / σ` normalised units, `σ` the channel's standard
//! deviation over the identification data), residuals in % of the output means.
//!
//! **Signatures.** The identified model's (`FaultResponse::from_generator` over `L + D` lags):
//! with no plant to measure, an actuator signature is the model's response to a bias on its
//! input, exact only as far as the model is (a strongly non-linear or saturated actuator is
//! isolated less reliably than a sensor).
//!
//! **Calibration.** The noise model (mean and covariance of the residual) on every held-out record
//! from the observer transient `T0` on; the margin and the variance inflation of the size
//! intervals on disjoint fault-free windows opened by a pseudo-alarm at `T0 + D + j (D + L)`
//! (`D` samples before it, `L` from it). The margin is the quantile `1 - α` of the windows'
//! largest best-to-second gap (times `1 + κ`), so it needs `⌈0.5 / α⌉` windows (10 for
//! `α = 0.05`). *Assumptions*: those of the thresholds (fault-free, stationary held-out data
//! covering the conditions diagnosed), and windows nearly independent.
//!
//! At load ([`isolators`]), the signatures are rebuilt from the model and the stored noise model,
//! margin and inflation give back the calibrated isolator.
//!
//! `gtfdd run` calibrates the `models.json` isolator of its main cell the same way
//! ([`calibrate_model`]), on the residuals of its fault-free Monte Carlo calibration records (the
//! first `[isolation].calibration_seeds` of every test load) with the scenario's `[isolation]`
//! settings ([`DataIsolation::of_scenario`]).

use anyhow::Context as _;
use fdd::evaluate::Window;
use fdd::isolate::{EstimatorConfig, Glr, MarginRule, NoiseModel, SizeEstimator};
use fdd::observer::FaultSignal;
use fdd::{Normalisation, StateSpace};
use nalgebra::DMatrix;

use super::columns::DataIsolation;
use crate::design::PerDesign;
use crate::pipeline::isolation::glr::{self, calibrate_glr, model_response};
use crate::pipeline::model::Identified;
use crate::pipeline::residuals::Residualiser;
use crate::results::{
    GLR_SCHEME, GlrDesign, HypothesisEntry, IsolationModel, ModelFile, ModelKeyError,
    standard_hypotheses,
};
use crate::scenario::{GlrSettings, IsolationConfig};

impl DataIsolation {
    /// The `glr` settings of a scenario's `[isolation]` (`L`, `D` in samples of
    /// [`crate::scenario::SAMPLE_SECS`], the confidence, `[isolation.glr]`), for the isolator of
    /// the run's `models.json`; held-out data too short for it give a model without isolation
    /// (`required_by` is `None`).
    #[must_use]
    pub fn of_scenario(iso: &IsolationConfig) -> Self {
        Self {
            window_samples: iso.window_samples(),
            max_onset_lag_samples: iso.max_onset_lag_samples(),
            confidence: iso.confidence,
            glr: iso.glr,
            required_by: None,
        }
    }

    /// The size estimator's window `L`, onset lags `D` and confidence.
    #[must_use]
    pub fn estimator_config(&self) -> EstimatorConfig {
        EstimatorConfig {
            window_samples: self.window_samples,
            max_onset_lag: self.max_onset_lag_samples,
            confidence: self.confidence,
        }
    }

    /// The settings of a `glr` calibration ([`calibrate_glr`]): the estimator's, `n_min` and the
    /// margin rule `(α, κ)`.
    #[must_use]
    pub fn glr_settings(&self) -> glr::GlrSettings {
        glr::GlrSettings {
            estimator: self.estimator_config(),
            min_samples: self.glr.min_samples,
            margin: MarginRule {
                alpha: self.glr.margin_alpha,
                kappa: self.glr.margin_kappa,
            },
        }
    }
}

/// The fault signals of a model with `r` inputs and `m` outputs, in hypothesis order.
#[must_use]
pub fn fault_signals(r: usize, m: usize) -> Vec<FaultSignal> {
    (0..r)
        .map(FaultSignal::Actuator)
        .chain((0..m).map(FaultSignal::Sensor))
        .collect()
}

/// The model's signatures of `residualiser`: residuals in % of the output means, sizes in the
/// channels' units.
fn response(
    residualiser: &Residualiser,
    sys: &StateSpace,
    norm: &Normalisation,
    n_taps: usize,
) -> anyhow::Result<fdd::isolate::FaultResponse> {
    let (r, m) = (norm.inputs().len(), norm.outputs().len());
    let residual_scale = (0..m)
        .map(|k| {
            norm.output_pct_per_unit(k)
                .with_context(|| format!("output {k}"))
        })
        .collect::<anyhow::Result<Vec<f64>>>()?;
    let fault_scale: Vec<f64> = norm
        .inputs()
        .iter()
        .chain(norm.outputs())
        .map(|s| 1.0 / s.std)
        .collect();
    model_response(
        &residualiser.generator,
        sys,
        &fault_signals(r, m),
        n_taps,
        &residual_scale,
        &fault_scale,
    )
}

/// The pseudo-alarms of the calibration windows on records of `lengths` samples: `T0 + D + j (D
/// + L)` while the window ends inside the record.
fn pseudo_alarms(lengths: &[usize], t0: usize, d: usize, l: usize) -> Vec<(usize, usize)> {
    let mut alarms = Vec::new();
    for (record_idx, &n) in lengths.iter().enumerate() {
        let mut alarm = t0 + d;
        while alarm + l <= n {
            alarms.push((record_idx, alarm));
            alarm += d + l;
        }
    }
    alarms
}

/// Where the calibration windows come from, as a message about too few of them names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct WindowSource<'a> {
    /// The records the windows are cut from (`the held-out data`).
    pub data: &'a str,
    /// What to give for more windows (`more held-out data`).
    pub more: &'a str,
}

/// The held-out data of `gtfdd identify`.
pub const HELD_OUT: WindowSource<'static> = WindowSource {
    data: "the held-out data",
    more: "more held-out data",
};

/// Why `n_windows` windows of `source` cannot calibrate the margin (`None`: they can): the
/// quantile at `1 - α` needs `⌈0.5 / α⌉` windows.
#[must_use]
pub fn too_few_windows(
    n_windows: usize,
    settings: &DataIsolation,
    source: &WindowSource<'_>,
) -> Option<String> {
    let required = (0.5 / settings.glr.margin_alpha).ceil() as usize;
    (n_windows < required).then(|| {
        format!(
            "isolation: {} give {n_windows} fault-free windows of D + L = {} + {} samples \
             after the observer transient, but the margin quantile at 1 - margin_alpha = 1 - {} needs at \
             least {required}: give {}, a shorter isolation.window_secs or a larger \
             isolation.glr.margin_alpha",
            source.data,
            settings.max_onset_lag_samples,
            settings.window_samples,
            settings.glr.margin_alpha,
            source.more
        )
    })
}

/// Calibrates the isolator of every design of `identified` on the fault-free residuals
/// `held[design][record]` (% of mean, each run from the record's first sample), `t0` samples
/// discarded at the start of every record, with the margin and inflation windows opened by the
/// pseudo-alarms `alarms` (record, alarm sample; enough of them, as [`calibrate_model`] checks).
///
/// # Errors
/// On a calibration failure (naming the design).
fn calibrate(
    identified: &Identified,
    held: &PerDesign<Vec<DMatrix<f64>>>,
    t0: usize,
    settings: &DataIsolation,
    alarms: &[(usize, usize)],
    hypotheses: Vec<HypothesisEntry>,
) -> anyhow::Result<IsolationModel> {
    let (d, l) = (settings.max_onset_lag_samples, settings.window_samples);
    let glr_settings = settings.glr_settings();
    let stored = PerDesign::try_from_fn(|design| -> anyhow::Result<GlrDesign> {
        let records = &held[design];
        let response = response(
            &identified.designs[design],
            &identified.sys,
            &identified.norm,
            l + d,
        )?;
        let noise_windows: Vec<_> = records
            .iter()
            .filter(|r| r.nrows() > t0)
            .map(|r| (r, Window::new(t0, r.nrows() - t0)))
            .collect();
        let windows: Vec<_> = alarms
            .iter()
            .filter_map(|&(idx, alarm)| records.get(idx).map(|r| (r, alarm)))
            .collect();
        let calibrated = calibrate_glr(&response, &noise_windows, &windows, &glr_settings)
            .with_context(|| format!("isolation of the {} design", design.name()))?;
        let estimator = calibrated.glr.estimator();
        Ok(GlrDesign {
            noise_mean: calibrated.noise.mean().to_vec(),
            noise_covariance: rows(calibrated.noise.covariance()),
            margin: calibrated.glr.margin(),
            inflation: (0..estimator.n_hypotheses())
                .map(|j| {
                    (0..=l)
                        .map(|n| estimator.inflation(j, n).unwrap_or(1.0))
                        .collect()
                })
                .collect(),
        })
    })?;
    Ok(IsolationModel {
        scheme: GLR_SCHEME.to_owned(),
        hypotheses,
        window_samples: l,
        max_onset_lag_samples: d,
        confidence: settings.confidence,
        min_samples: settings.glr.min_samples,
        margin_alpha: settings.glr.margin_alpha,
        margin_kappa: settings.glr.margin_kappa,
        calibration_windows: alarms.len(),
        designs: stored,
    })
}

/// Calibrates the isolator of the model file `file` (identified as `identified`) into
/// `file.isolation` (on the hypotheses of [`standard_hypotheses`] over the file's channels and
/// units; the noise model over `[t0, N)` of every record of `held`, the margin and the variance
/// inflation on its disjoint pseudo-alarm windows), unless the fault-free residuals `held` (of
/// `source`) give too few windows: then `file` is left as it is and the reason returned (the
/// message of [`too_few_windows`]).
///
/// # Errors
/// On a calibration failure (naming the design).
pub fn calibrate_model(
    file: &mut ModelFile,
    identified: &Identified,
    held: &PerDesign<Vec<DMatrix<f64>>>,
    t0: usize,
    settings: &DataIsolation,
    source: &WindowSource<'_>,
) -> anyhow::Result<Option<String>> {
    let lengths: Vec<usize> = held.classical.iter().map(DMatrix::nrows).collect();
    let alarms = pseudo_alarms(
        &lengths,
        t0,
        settings.max_onset_lag_samples,
        settings.window_samples,
    );
    if let Some(message) = too_few_windows(alarms.len(), settings, source) {
        return Ok(Some(message));
    }
    let hypotheses = standard_hypotheses(
        &file.inputs,
        &file.input_units,
        &file.outputs,
        &file.output_units,
    );
    file.isolation = Some(calibrate(
        identified, held, t0, settings, &alarms, hypotheses,
    )?);
    Ok(None)
}

/// A matrix as rows.
fn rows(mat: &DMatrix<f64>) -> Vec<Vec<f64>> {
    mat.row_iter()
        .map(|row| row.iter().copied().collect())
        .collect()
}

/// The isolators a model file stores (`None` without `isolation`), rebuilt on the model's
/// generators.
///
/// # Errors
/// A [`ModelKeyError`] naming the `isolation` key at fault (e.g. a covariance that is not
/// positive definite).
pub fn isolators(
    file: &ModelFile,
    designs: &PerDesign<Residualiser>,
    sys: &StateSpace,
    norm: &Normalisation,
) -> Result<Option<PerDesign<Glr>>, ModelKeyError> {
    let Some(iso) = &file.isolation else {
        return Ok(None);
    };
    let err = |key: String, message: String| ModelKeyError { key, message };
    let settings = DataIsolation {
        window_samples: iso.window_samples,
        max_onset_lag_samples: iso.max_onset_lag_samples,
        confidence: iso.confidence,
        glr: GlrSettings {
            margin_alpha: iso.margin_alpha,
            margin_kappa: iso.margin_kappa,
            min_samples: iso.min_samples,
        },
        required_by: None,
    };
    let n_taps = iso.window_samples + iso.max_onset_lag_samples;
    PerDesign::try_from_fn(|design| {
        let at = |key: &str| format!("isolation.designs.{}.{key}", design.name());
        let stored = &iso.designs[design];
        let response = response(&designs[design], sys, norm, n_taps)
            .map_err(|e| err("isolation".to_owned(), format!("{e:#}")))?;
        let m = stored.noise_mean.len();
        let covariance = DMatrix::from_fn(m, m, |i, j| {
            stored
                .noise_covariance
                .get(i)
                .and_then(|row| row.get(j))
                .copied()
                .unwrap_or(f64::NAN)
        });
        let noise = NoiseModel::new(stored.noise_mean.clone(), covariance)
            .map_err(|e| err(at("noise_covariance"), e.to_string()))?;
        let estimator = SizeEstimator::new(&response, noise, &settings.estimator_config())
            .map_err(|e| err("isolation".to_owned(), e.to_string()))?
            .with_inflation(stored.inflation.iter().flatten().copied().collect())
            .map_err(|e| err(at("inflation"), e.to_string()))?;
        Glr::new(estimator, stored.margin, iso.min_samples)
            .map_err(|e| err(at("margin"), e.to_string()))
    })
    .map(Some)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pseudo_alarms_open_disjoint_windows_inside_each_record() {
        // Records of 100 and 30 samples, T0 = 10, D = 5, L = 20: windows [15 - 5, 35), [40, 60),
        // [65, 85) in the first (the next would end at 110), none in the second (15 + 20 > 30).
        assert_eq!(
            pseudo_alarms(&[100, 30], 10, 5, 20),
            vec![(0, 15), (0, 40), (0, 65)]
        );
        assert_eq!(fault_signals(1, 2).len(), 3);
    }
}
