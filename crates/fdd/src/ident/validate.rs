//! Model validation on a separate record (decision 2): one-step-ahead and simulation fit per
//! output and per region, `fit = 100 (1 - ||y - ŷ|| / ||y - mean(y)||)` in percent (NRMSE), and the
//! residual whiteness statistic: the autocorrelation of the one-step errors over lags `1..20`
//! against the band `±2.58/√N`. Order 2 cannot capture every slow mode of the plant, so whiteness
//! is reported, never used as a gate.

use super::error::IdentError;
use super::predict::{prediction_errors, simulate};
use crate::data::IoData;
use crate::model::MimoArmax;

/// Settings of [`validate`].
#[derive(Debug, Clone, PartialEq)]
pub struct ValidationConfig {
    /// Samples skipped at the start (initial-condition transient of the filters).
    pub transient_samples: usize,
    /// Largest autocorrelation lag of the whiteness statistic.
    pub whiteness_lags: usize,
}

impl ValidationConfig {
    /// 50 transient samples (as `T0` of method.md §5) and lags `1..20`.
    #[must_use]
    pub fn standard() -> Self {
        Self {
            transient_samples: 50,
            whiteness_lags: 20,
        }
    }
}

/// Residual autocorrelation against the 99 % band of white noise.
#[derive(Debug, Clone, PartialEq)]
pub struct Whiteness {
    /// Normalised autocorrelation `r(τ) / r(0)` for `τ = 1..L`.
    pub autocorrelation: Vec<f64>,
    /// The band `2.58 / √N`.
    pub band: f64,
    /// Lags whose `|r(τ)/r(0)|` exceeds the band.
    pub n_outside: usize,
}

impl Whiteness {
    /// Largest `|r(τ)/r(0)|` over the lags.
    #[must_use]
    pub fn max_abs(&self) -> f64 {
        self.autocorrelation
            .iter()
            .fold(0.0, |acc, v| acc.max(v.abs()))
    }

    /// `true` if every lag lies inside the band.
    #[must_use]
    pub fn is_white(&self) -> bool {
        self.n_outside == 0
    }
}

/// Fits of one output inside one region.
#[derive(Debug, Clone, PartialEq)]
pub struct RegionFit {
    /// Samples of the region after the transient.
    pub n_samples: usize,
    /// One-step fit in percent, `None` if the region has fewer than 2 samples or a constant output.
    pub one_step_fit_pct: Option<f64>,
    /// Simulation fit in percent, as above.
    pub simulation_fit_pct: Option<f64>,
}

/// Validation of one output.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputValidation {
    /// One-step-ahead fit over the record, percent (`None` for a constant output).
    pub one_step_fit_pct: Option<f64>,
    /// Noise-free simulation fit over the record, percent.
    pub simulation_fit_pct: Option<f64>,
    /// Per-region fits (empty without labels).
    pub regions: Vec<RegionFit>,
    /// Whiteness of the one-step errors.
    pub whiteness: Whiteness,
}

/// Validation of a model on a record.
#[derive(Debug, Clone, PartialEq)]
pub struct ValidationReport {
    /// One entry per output.
    pub outputs: Vec<OutputValidation>,
}

/// `100 (1 - ||y - ŷ|| / ||y - mean(y)||)`, or `None` if the lengths differ, `y` is empty or constant.
#[must_use]
pub fn fit_pct(y: &[f64], y_hat: &[f64]) -> Option<f64> {
    if y.len() != y_hat.len() || y.is_empty() {
        return None;
    }
    let mean = y.iter().sum::<f64>() / y.len() as f64;
    let spread = y.iter().map(|v| (v - mean).powi(2)).sum::<f64>().sqrt();
    let error = y
        .iter()
        .zip(y_hat)
        .map(|(a, b)| (a - b).powi(2))
        .sum::<f64>()
        .sqrt();
    (spread > 0.0).then(|| 100.0 * (1.0 - error / spread))
}

/// Autocorrelation of `residual` (mean removed) at lags `1..=max_lag` against `±2.58/√N`.
pub fn whiteness(residual: &[f64], max_lag: usize) -> Result<Whiteness, IdentError> {
    let n = residual.len();
    if n <= max_lag || max_lag == 0 {
        return Err(IdentError::TooFewSamples {
            output_idx: 0,
            region_idx: None,
            n_rows: n,
            required: max_lag.max(1) + 1,
        });
    }
    let mean = residual.iter().sum::<f64>() / n as f64;
    let centred: Vec<f64> = residual.iter().map(|v| v - mean).collect();
    let r0: f64 = centred.iter().map(|v| v * v).sum();
    let band = 2.58 / (n as f64).sqrt();
    let autocorrelation: Vec<f64> = (1..=max_lag)
        .map(|lag| {
            let r: f64 = centred[lag..]
                .iter()
                .zip(&centred)
                .map(|(a, b)| a * b)
                .sum();
            if r0 > 0.0 { r / r0 } else { 0.0 }
        })
        .collect();
    let n_outside = autocorrelation.iter().filter(|v| v.abs() > band).count();
    Ok(Whiteness {
        autocorrelation,
        band,
        n_outside,
    })
}

/// One-step and simulation fits per output (and per region with `labels`, one per sample, using
/// the switched predictor of [`prediction_errors`]) and the whiteness of the one-step errors.
pub fn validate(
    model: &MimoArmax,
    data: &IoData,
    labels: Option<&[usize]>,
    config: &ValidationConfig,
) -> Result<ValidationReport, IdentError> {
    let eps = prediction_errors(model, data, labels)?;
    let sim = simulate(model, data.inputs())?;
    let n = data.n_samples();
    let skip = config.transient_samples;
    if n <= skip + config.whiteness_lags {
        return Err(IdentError::TooFewSamples {
            output_idx: 0,
            region_idx: None,
            n_rows: n,
            required: skip + config.whiteness_lags + 1,
        });
    }
    let mut outputs = Vec::with_capacity(data.n_outputs());
    for k in 0..data.n_outputs() {
        let y = data.output(k).unwrap_or_default();
        let e = crate::data::column(&eps, k).unwrap_or_default();
        let s = crate::data::column(&sim, k).unwrap_or_default();
        let y_pred: Vec<f64> = y.iter().zip(e).map(|(a, b)| a - b).collect();
        let regions = match labels {
            Some(labels) => (0..model.n_regions())
                .map(|region| {
                    let idx: Vec<usize> = (skip..n).filter(|&t| labels[t] == region).collect();
                    let pick = |x: &[f64]| idx.iter().map(|&t| x[t]).collect::<Vec<f64>>();
                    let y_r = pick(y);
                    RegionFit {
                        n_samples: idx.len(),
                        one_step_fit_pct: fit_pct(&y_r, &pick(&y_pred)),
                        simulation_fit_pct: fit_pct(&y_r, &pick(s)),
                    }
                })
                .collect(),
            None => Vec::new(),
        };
        let whiteness = whiteness(&e[skip..], config.whiteness_lags).map_err(|_| {
            IdentError::TooFewSamples {
                output_idx: k,
                region_idx: None,
                n_rows: n - skip,
                required: config.whiteness_lags + 1,
            }
        })?;
        outputs.push(OutputValidation {
            one_step_fit_pct: fit_pct(&y[skip..], &y_pred[skip..]),
            simulation_fit_pct: fit_pct(&y[skip..], &s[skip..]),
            regions,
            whiteness,
        });
    }
    Ok(ValidationReport { outputs })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fit_of_perfect_and_mean_predictions() {
        let y = [1.0, 3.0, 2.0, 6.0];
        assert_eq!(fit_pct(&y, &y), Some(100.0));
        assert_eq!(fit_pct(&y, &[3.0; 4]), Some(0.0));
        assert_eq!(fit_pct(&[2.0; 3], &[2.0; 3]), None);
        assert_eq!(fit_pct(&y, &y[..2]), None);
    }

    #[test]
    fn whiteness_detects_a_coloured_sequence() {
        // A deterministic pseudo-random white sequence and its moving average.
        let mut state = 12345u64;
        let white: Vec<f64> = (0..4000)
            .map(|_| {
                state = state
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
            })
            .collect();
        let coloured: Vec<f64> = (1..white.len())
            .map(|t| white[t] + 0.8 * white[t - 1])
            .collect();
        let w = whiteness(&coloured, 20).unwrap();
        assert!(!w.is_white());
        // Lag-1 autocorrelation of 1 + 0.8 z^-1 is 0.8 / 1.64.
        assert!(
            (w.autocorrelation[0] - 0.8 / 1.64).abs() < 0.05,
            "{}",
            w.autocorrelation[0]
        );
        assert!(whiteness(&white, 20).unwrap().max_abs() < 0.1);
        assert!(whiteness(&white[..10], 20).is_err());
    }
}
