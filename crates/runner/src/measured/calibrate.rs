//! Thresholds from the data itself (no simulator, so no Monte Carlo over noise seeds): the
//! residuals of held-out fault-free data stand in for the calibration seeds of decision 7.
//!
//! # Methods
//!
//! Each held-out record is run through every design from its first sample; its first `T0`
//! samples (the observer transient of method.md §5) are discarded. A *calibration record* is then
//! a window of `W` residual samples (`calibration.window_secs`, the span a diagnosis inspects), and
//! the thresholds follow fdd's rules on those records: the quantile rule (`monte_carlo`,
//! `τ_i = (1 + κ)` × the quantile at level `1 - P_fa / m` of the per-record maxima of
//! `|r_i - μ_i|`), the paper's single-record maximum (`paper`, each held-out record whole as one
//! record) and `k σ` (`sigma`).
//!
//! - `held_out`: the records are the disjoint windows `[T0 + j W, T0 + (j + 1) W)` of every
//!   held-out record. *Assumptions*: the held-out data are fault-free and cover the operating
//!   conditions of the data to be diagnosed (the residual distribution is stationary over them);
//!   successive windows are nearly independent (`W` much longer than the residuals' correlation
//!   time). It needs `⌈m / (2 P_fa)⌉` windows (60 for `m = 6`, `P_fa = 0.05`).
//! - `block_bootstrap`: `B` records (`calibration.replicates`) are assembled from blocks of `b`
//!   consecutive residual samples whose starts are drawn uniformly (seeded ChaCha8) among all the
//!   positions of the held-out records (a moving-block bootstrap, Künsch 1989). *Assumptions*:
//!   fault-free, stationary held-out residuals, whose dependence is shorter than a block; `b` is
//!   `calibration.block_secs`, by default `max(T0, ⌈N^{1/3}⌉)` samples (`N` the held-out samples
//!   after the transients; `T0` spans five time constants of the slowest observer mode). It
//!   reaches any number of records from little data, but cannot create events the data lack:
//!   the quantile is that of the held-out data's own extremes.

use anyhow::Context as _;
use fdd::evaluate::{
    RecordSummary, ThresholdCalibration as Calibration, ThresholdRule as FddRule, Thresholds,
    Window, minimum_records,
};
use nalgebra::DMatrix;
use rand::{RngExt as _, SeedableRng as _};
use rand_chacha::ChaCha8Rng;

use super::columns::{CalibrationMethod, DataCalibration};
use crate::design::PerDesign;
use crate::results::{CalibrationInfo, PerRule};
use crate::scenario::{ThresholdChoice, ThresholdConfig};
use crate::seeds::{Stream, derive};

/// What [`calibrate`] returns: thresholds of every design under every rule, and the model file's
/// account of how they were set.
#[derive(Debug, Clone)]
pub struct DataThresholds {
    /// Per design and rule.
    pub thresholds: PerDesign<PerRule<Thresholds>>,
    /// The `calibration` object of the model file.
    pub info: CalibrationInfo,
}

/// The assumptions of each method, in words (for the model file).
#[must_use]
pub fn assumptions(method: CalibrationMethod) -> &'static str {
    match method {
        CalibrationMethod::HeldOut => {
            "held-out data fault-free and covering the operating conditions to be diagnosed (stationary residuals); \
             disjoint windows nearly independent (window much longer than the residual correlation time)"
        }
        CalibrationMethod::BlockBootstrap => {
            "held-out data fault-free and covering the operating conditions to be diagnosed (stationary residuals); \
             residual dependence shorter than a block; the quantile is that of the held-out data's own extremes"
        }
    }
}

/// Thresholds from held-out residuals: `residuals[design][record]` (`N_s x m`, % of mean, each
/// run from the record's first sample), `t0` samples discarded at the start of every record.
///
/// # Errors
/// When the held-out data are too short (fewer than one window after the transient, or fewer
/// windows than the quantile needs with `held_out`), and on fdd's threshold errors.
pub fn calibrate(
    residuals: &PerDesign<Vec<DMatrix<f64>>>,
    t0: usize,
    thresholds: &ThresholdConfig,
    cal: &DataCalibration,
    seed: u64,
) -> anyhow::Result<DataThresholds> {
    let w = cal.window_samples;
    let lengths: Vec<usize> = residuals
        .classical
        .iter()
        .map(|r| r.nrows().saturating_sub(t0))
        .collect();
    let n_after: usize = lengths.iter().sum();
    let m = residuals.classical.first().map_or(0, DMatrix::ncols);
    if n_after < w {
        anyhow::bail!(
            "the held-out data have {n_after} samples after the observer transient of {t0} samples, \
             fewer than one calibration window of {w} samples (calibration.window_secs): give more \
             held-out data or a shorter window"
        );
    }
    let p_fa = thresholds.false_alarm_probability;
    let minimum = minimum_records(p_fa, m)?;
    let (records, block, replicates) = match cal.method {
        CalibrationMethod::HeldOut => {
            let n_windows: usize = lengths.iter().map(|len| len / w).sum();
            if n_windows < minimum {
                anyhow::bail!(
                    "the held-out data give {n_windows} disjoint windows of {w} samples after the transient, \
                     but the quantile at 1 - P_fa/m = 1 - {p_fa}/{m} needs at least {minimum}: give more \
                     held-out data, a shorter calibration.window_secs, a larger thresholds.false_alarm_probability, \
                     or calibration.method = \"block_bootstrap\""
                );
            }
            (n_windows, None, None)
        }
        CalibrationMethod::BlockBootstrap => {
            let auto = t0.max((n_after as f64).cbrt().ceil() as usize);
            let b = cal.block_samples.unwrap_or(auto).clamp(1, w);
            if lengths.iter().all(|len| *len < b) {
                anyhow::bail!(
                    "no held-out record has {b} samples after the transient for one bootstrap block \
                     (calibration.block_secs)"
                );
            }
            (cal.replicates, Some(b), Some(cal.replicates))
        }
    };
    let draws = match block {
        None => Vec::new(),
        Some(b) => block_draws(&lengths, b, w, records, seed),
    };
    let thresholds_per_design = PerDesign::try_from_fn(|design| {
        let per_record = &residuals[design];
        let mut windows = Calibration::new();
        let mut whole = Calibration::new();
        for (res, len) in per_record.iter().zip(&lengths) {
            if *len > 0 {
                whole.add_record(res, Window::new(t0, *len))?;
            }
        }
        match block {
            None => {
                for (res, len) in per_record.iter().zip(&lengths) {
                    for j in 0..len / w {
                        windows.add_record(res, Window::new(t0 + j * w, w))?;
                    }
                }
            }
            Some(_) => {
                let mut buffer = DMatrix::zeros(w, m);
                for replicate in draws.chunks(draws.len() / records.max(1)) {
                    let mut row = 0;
                    for &(record_idx, start, len) in replicate {
                        let src = per_record[record_idx].rows(t0 + start, len);
                        buffer.rows_mut(row, len).copy_from(&src);
                        row += len;
                    }
                    windows.add_summary(RecordSummary::new(&buffer, Window::whole(w))?)?;
                }
            }
        }
        PerRule::try_from_fn(|rule| -> anyhow::Result<Thresholds> {
            let (fdd_rule, source) = match rule {
                ThresholdChoice::MonteCarlo => (
                    FddRule::MonteCarlo {
                        p_fa,
                        kappa: thresholds.kappa,
                        min_records: minimum,
                    },
                    &windows,
                ),
                ThresholdChoice::Paper => (
                    FddRule::SingleRecordMax {
                        kappa: thresholds.kappa,
                    },
                    &whole,
                ),
                ThresholdChoice::Sigma => (
                    FddRule::KSigma {
                        k: thresholds.sigma_k,
                    },
                    &windows,
                ),
            };
            source.thresholds(&fdd_rule).with_context(|| {
                format!("{} thresholds of the {} design", rule.name(), design.name())
            })
        })
    })?;
    Ok(DataThresholds {
        thresholds: thresholds_per_design,
        info: CalibrationInfo {
            method: cal.method.name().to_owned(),
            assumptions: assumptions(cal.method).to_owned(),
            records,
            window_samples: w,
            false_alarm_probability: p_fa,
            kappa: thresholds.kappa,
            sigma_k: thresholds.sigma_k,
            block_samples: block,
            replicates,
            seed: block.map(|_| seed),
            held_out_samples: Some(n_after),
        },
    })
}

/// The blocks of every bootstrap replicate, replicate after replicate: `(record, start, len)`
/// with `start` counted after the transient; each replicate's lengths sum to `w`. The starts
/// are uniform over every position of every record that holds a whole block.
fn block_draws(
    lengths: &[usize],
    b: usize,
    w: usize,
    replicates: usize,
    seed: u64,
) -> Vec<(usize, usize, usize)> {
    let starts: Vec<(usize, usize)> = lengths
        .iter()
        .enumerate()
        .filter(|(_, len)| **len >= b)
        .map(|(idx, len)| (idx, len - b + 1))
        .collect();
    let n_positions: usize = starts.iter().map(|(_, n)| n).sum();
    let mut rng = ChaCha8Rng::seed_from_u64(derive(seed, Stream::Bootstrap, &[]));
    let blocks_per_replicate = w.div_ceil(b);
    let mut draws = Vec::with_capacity(replicates * blocks_per_replicate);
    for _ in 0..replicates {
        let mut remaining = w;
        while remaining > 0 {
            let mut pick = rng.random_range(0..n_positions);
            let mut chosen = (0, 0);
            for &(idx, n) in &starts {
                if pick < n {
                    chosen = (idx, pick);
                    break;
                }
                pick -= n;
            }
            let len = b.min(remaining);
            draws.push((chosen.0, chosen.1, len));
            remaining -= len;
        }
    }
    draws
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `N x m` standard normal samples (Box-Muller).
    fn white(n: usize, m: usize, seed: u64) -> DMatrix<f64> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        DMatrix::from_fn(n, m, |_, _| {
            let (u1, u2): (f64, f64) = (1.0 - rng.random::<f64>(), rng.random::<f64>());
            (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
        })
    }

    fn config(method: CalibrationMethod) -> DataCalibration {
        DataCalibration {
            method,
            holdout_fraction: 0.3,
            window_samples: 200,
            block_samples: Some(20),
            replicates: 2_000,
        }
    }

    fn thresholds() -> ThresholdConfig {
        ThresholdConfig {
            rule: ThresholdChoice::MonteCarlo,
            kappa: 0.0,
            false_alarm_probability: 0.05,
            consecutive_samples: 1,
            sigma_k: 4.0,
        }
    }

    #[test]
    fn every_replicate_fills_one_window_from_whole_blocks() {
        let draws = block_draws(&[30, 500, 10], 20, 50, 100, 7);
        assert_eq!(draws.len(), 300);
        for replicate in draws.chunks(3) {
            assert_eq!(replicate.iter().map(|d| d.2).sum::<usize>(), 50);
            for &(record, start, len) in replicate {
                assert_ne!(record, 2, "record 2 is shorter than a block");
                assert!(start + 20 <= [30, 500, 10][record] && len <= 20);
            }
        }
        // The same seed draws the same blocks.
        assert_eq!(draws, block_draws(&[30, 500, 10], 20, 50, 100, 7));
    }

    #[test]
    fn thresholds_of_white_noise_match_the_gaussian_maximum() {
        // For N(0, 1) residuals, m = 2 components and windows of 200 samples, the quantile of the
        // window maximum of |r| at 1 - 0.05/2 solves (1 - 2 Q(x))^200 = 0.975: x = 3.84.
        // Both methods estimate it from 300,000 held-out samples (1,500 windows, 2,000 bootstrap
        // replicates): the estimate's standard deviation is about 0.04 (held out) and 0.04
        // (bootstrap), so 0.2 is 5 sigma (a false failure below 1e-6). The 4σ rule gives 4 within
        // 0.005 (one sigma of a pooled std over 300,000 samples is 0.0013).
        let res = PerDesign::from_fn(|d| vec![white(300_050, 2, d as u64)]);
        for method in [
            CalibrationMethod::HeldOut,
            CalibrationMethod::BlockBootstrap,
        ] {
            let out = calibrate(&res, 50, &thresholds(), &config(method), 3).unwrap();
            for (_, per_rule) in out.thresholds.iter() {
                for &tau in per_rule.monte_carlo.tau() {
                    assert!((tau - 3.84).abs() < 0.2, "{method:?}: tau {tau}");
                }
                for &tau in per_rule.sigma.tau() {
                    assert!((tau - 4.0).abs() < 0.05, "{method:?}: 4 sigma {tau}");
                }
            }
            assert_eq!(out.info.held_out_samples, Some(300_000));
            assert_eq!(out.info.method, method.name());
        }
    }

    #[test]
    fn too_little_held_out_data_is_refused_with_the_minimum() {
        let res = PerDesign::from_fn(|_| vec![white(1_050, 2, 1)]);
        let err = calibrate(
            &res,
            50,
            &thresholds(),
            &config(CalibrationMethod::HeldOut),
            1,
        )
        .unwrap_err()
        .to_string();
        assert!(err.contains("5 disjoint windows"), "{err}");
        assert!(err.contains("needs at least 20"), "{err}");
        let short = PerDesign::from_fn(|_| vec![white(100, 2, 1)]);
        let err = calibrate(
            &short,
            50,
            &thresholds(),
            &config(CalibrationMethod::BlockBootstrap),
            1,
        )
        .unwrap_err()
        .to_string();
        assert!(err.contains("fewer than one calibration window"), "{err}");
    }
}
