//! Minimal detectable fault search (method.md §5, decision 8).
//!
//! The minimal detectable fault (MDF) is the smallest fault size, in % of the signal's mean,
//! detected in at least 95 % of `S ≥ 20` noise seeds (a seed that alarms before the onset, misses
//! or fails counts as not detected). The search knows no plant: the caller supplies
//! `evaluate(size_pct, seed_idx) -> Result<Outcome, E>`, which runs one experiment (for sensor
//! faults typically [`super::Detector::verdict_superposed`], or for any detector
//! [`super::Superposed::verdict`], prepared once per seed; for actuator faults a simulation of
//! the non-linear plant).
//!
//! Algorithm (every step bounded, so the search always ends):
//! 1. **Scan** the sizes `s_0 < .. < s_{K-1}`, logarithmically spaced from `min_size_pct`
//!    (0.001 %) to `max_size_pct` (100 %), `K = n_scan_points` (26: five per decade).
//! 2. **Non-monotone guard (the suffix rule)**: detection need not be monotone in the size because
//!    of noise, so the bracket is taken at the *last* undetected scan size: `α_lo = s_j` with `j`
//!    the largest index whose size is not detected, `α_hi = s_{j+1}`; every scanned size above
//!    `α_lo` is detected. If the largest size is not detected the answer is
//!    [`MdfAnswer::NotDetected`] ("not detected up to the cap"); if no size is undetected, the
//!    answer is the smallest scan size. By default the scan runs downwards from the cap and stops
//!    at the first undetected size, which gives the same bracket with fewer runs; `full_scan`
//!    evaluates every scan size (for plots of the detection fraction against the size).
//! 3. **Bisection** on the log scale (`mid = sqrt(α_lo α_hi)`), keeping `α_lo` undetected and
//!    `α_hi` detected, until `α_hi - α_lo ≤ rel_tol · α_hi` (1 %) or `max_bisections` steps.
//!    The answer is `α_hi`, with the median detection delay of its detected seeds.
//!
//! With `stop_early`, the seeds of a size stop as soon as the misses exceed `S - ⌈0.95 S⌉`
//! (the size can no longer be detected); its counts then cover the seeds run so far. At most
//! `(n_scan_points + max_bisections) · S` experiments run.

use super::{EvalError, Outcome};

/// Settings of the search. [`MdfConfig::standard`] gives those of decision 8.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MdfConfig {
    /// Smallest scanned size, % of the mean (default 0.001).
    pub min_size_pct: f64,
    /// Largest scanned size, the cap, % of the mean (default 100).
    pub max_size_pct: f64,
    /// Number of logarithmically spaced scan sizes, both bounds included (default 26).
    pub n_scan_points: usize,
    /// Relative width at which bisection stops (default 0.01).
    pub rel_tol: f64,
    /// Fraction of seeds that must be detected (default 0.95).
    pub required_fraction: f64,
    /// Number of noise seeds `S ≥ 20`; seeds `0..S` are passed to the experiment.
    pub n_seeds: usize,
    /// Cap on bisection steps (default 40).
    pub max_bisections: usize,
    /// Stop the seeds of a size once it can no longer be detected (default true).
    pub stop_early: bool,
    /// Evaluate every scan size instead of stopping the downward scan (default false).
    pub full_scan: bool,
}

impl MdfConfig {
    /// Decision 8: 0.001 % to 100 %, 26 scan sizes, 1 % bisection, 95 % of `n_seeds` seeds.
    #[must_use]
    pub fn standard(n_seeds: usize) -> Self {
        Self {
            min_size_pct: 0.001,
            max_size_pct: 100.0,
            n_scan_points: 26,
            rel_tol: 0.01,
            required_fraction: 0.95,
            n_seeds,
            max_bisections: 40,
            stop_early: true,
            full_scan: false,
        }
    }

    /// Seeds that must be detected: `⌈required_fraction · S⌉`.
    #[must_use]
    pub fn required_detections(&self) -> usize {
        ((self.required_fraction * self.n_seeds as f64) - 1e-9)
            .ceil()
            .max(1.0) as usize
    }

    fn validate(&self) -> Result<(), EvalError> {
        let param = |name, value: f64, valid| Err(EvalError::Parameter { name, value, valid });
        if self.n_seeds < MIN_SEEDS {
            return Err(EvalError::TooFewSeeds {
                found: self.n_seeds,
                minimum: MIN_SEEDS,
            });
        }
        if !(self.min_size_pct > 0.0 && self.min_size_pct.is_finite()) {
            return param("min_size_pct", self.min_size_pct, "finite, positive");
        }
        if !(self.max_size_pct > self.min_size_pct && self.max_size_pct.is_finite()) {
            return param(
                "max_size_pct",
                self.max_size_pct,
                "finite, above min_size_pct",
            );
        }
        if self.n_scan_points < 2 {
            return param("n_scan_points", self.n_scan_points as f64, "at least 2");
        }
        if !(self.rel_tol > 0.0 && self.rel_tol < 1.0) {
            return param("rel_tol", self.rel_tol, "0 < rel_tol < 1");
        }
        if !(self.required_fraction > 0.0 && self.required_fraction <= 1.0) {
            return param(
                "required_fraction",
                self.required_fraction,
                "0 < fraction <= 1",
            );
        }
        Ok(())
    }
}

/// Fewest seeds of a search (decision 8).
const MIN_SEEDS: usize = 20;

/// The seeds' outcomes at one size.
#[derive(Debug, Clone, PartialEq)]
pub struct SizeStats {
    /// Fault size, % of the mean.
    pub size_pct: f64,
    /// Seeds run (all `S` unless stopped early).
    pub n_evaluated: usize,
    /// Seeds detected.
    pub n_detected: usize,
    /// Seeds with no alarm in the horizon.
    pub n_missed: usize,
    /// Seeds that alarmed before the onset.
    pub n_pre_onset: usize,
    /// Seeds whose run failed.
    pub n_failed: usize,
    /// Whether at least `⌈0.95 S⌉` seeds were detected.
    pub detected: bool,
    /// Median detection delay of the detected seeds, in samples.
    pub median_delay_samples: Option<f64>,
}

impl SizeStats {
    /// Detected seeds over seeds run.
    #[must_use]
    pub fn detection_fraction(&self) -> f64 {
        if self.n_evaluated == 0 {
            0.0
        } else {
            self.n_detected as f64 / self.n_evaluated as f64
        }
    }
}

/// The answer of the search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MdfAnswer {
    /// The minimal detectable fault.
    Detected {
        /// `α_hi`, % of the mean.
        size_pct: f64,
        /// `α_lo`, the largest size found undetected below it (`None`: detected at the smallest
        /// scan size, so the MDF may be smaller still).
        undetected_below_pct: Option<f64>,
        /// Median detection delay at `size_pct`, in samples.
        median_delay_samples: f64,
    },
    /// Not detected up to the cap (`max_size_pct`).
    NotDetected {
        /// The cap, % of the mean.
        cap_pct: f64,
    },
}

/// Result of [`minimal_detectable_fault`].
#[derive(Debug, Clone, PartialEq)]
pub struct MdfReport {
    /// The answer.
    pub answer: MdfAnswer,
    /// Scan sizes evaluated, in increasing size.
    pub scan: Vec<SizeStats>,
    /// Bisection sizes, in evaluation order.
    pub bisection: Vec<SizeStats>,
    /// Experiments run in total.
    pub n_runs: usize,
}

/// The scan sizes `min · (max / min)^{k / (K - 1)}`, `k = 0..K` (validated).
pub fn scan_sizes(config: &MdfConfig) -> Result<Vec<f64>, EvalError> {
    config.validate()?;
    let ratio = config.max_size_pct / config.min_size_pct;
    let last = config.n_scan_points - 1;
    Ok((0..config.n_scan_points)
        .map(|k| match k {
            0 => config.min_size_pct,
            k if k == last => config.max_size_pct,
            k => config.min_size_pct * ratio.powf(k as f64 / last as f64),
        })
        .collect())
}

/// Searches the minimal detectable fault with `evaluate(size_pct, seed_idx)` (see the module docs).
///
/// Errors: the configuration is invalid (as `E::from(EvalError)`), or `evaluate` failed (its error
/// is returned unchanged and the search stops).
pub fn minimal_detectable_fault<E, F>(config: &MdfConfig, mut evaluate: F) -> Result<MdfReport, E>
where
    F: FnMut(f64, usize) -> Result<Outcome, E>,
    E: From<EvalError>,
{
    let sizes = scan_sizes(config)?;
    let mut n_runs = 0;
    let mut run_size = |size_pct: f64| -> Result<SizeStats, E> {
        let stats = evaluate_size(config, size_pct, &mut evaluate)?;
        n_runs += stats.n_evaluated;
        Ok(stats)
    };
    let mut scan: Vec<SizeStats> = Vec::new();
    if config.full_scan {
        for size in &sizes {
            scan.push(run_size(*size)?);
        }
    } else {
        for size in sizes.iter().rev() {
            let stats = run_size(*size)?;
            let detected = stats.detected;
            scan.push(stats);
            if !detected {
                break;
            }
        }
        scan.reverse();
    }
    let Some(top) = scan.last() else {
        return Err(E::from(EvalError::Parameter {
            name: "n_scan_points",
            value: 0.0,
            valid: "at least 2",
        }));
    };
    if !top.detected {
        return Ok(MdfReport {
            answer: MdfAnswer::NotDetected {
                cap_pct: config.max_size_pct,
            },
            scan,
            bisection: Vec::new(),
            n_runs,
        });
    }
    // The suffix rule: the last undetected scan size and the detected size just above it.
    let hi_idx = scan.iter().rposition(|s| !s.detected).map_or(0, |j| j + 1);
    let mut hi = scan[hi_idx].clone();
    let mut lo = hi_idx.checked_sub(1).map(|j| scan[j].size_pct);
    let mut bisection = Vec::new();
    if let Some(mut lo_size) = lo {
        for _ in 0..config.max_bisections {
            if hi.size_pct - lo_size <= config.rel_tol * hi.size_pct {
                break;
            }
            let mid = (lo_size * hi.size_pct).sqrt();
            let stats = run_size(mid)?;
            bisection.push(stats.clone());
            if stats.detected {
                hi = stats;
            } else {
                lo_size = mid;
            }
        }
        lo = Some(lo_size);
    }
    let answer = MdfAnswer::Detected {
        size_pct: hi.size_pct,
        undetected_below_pct: lo,
        median_delay_samples: hi.median_delay_samples.unwrap_or(f64::NAN),
    };
    Ok(MdfReport {
        answer,
        scan,
        bisection,
        n_runs,
    })
}

/// Runs the seeds at one size.
fn evaluate_size<E, F>(config: &MdfConfig, size_pct: f64, evaluate: &mut F) -> Result<SizeStats, E>
where
    F: FnMut(f64, usize) -> Result<Outcome, E>,
{
    let required = config.required_detections();
    let allowed_misses = config.n_seeds - required.min(config.n_seeds);
    let mut stats = SizeStats {
        size_pct,
        n_evaluated: 0,
        n_detected: 0,
        n_missed: 0,
        n_pre_onset: 0,
        n_failed: 0,
        detected: false,
        median_delay_samples: None,
    };
    let mut delays = Vec::with_capacity(config.n_seeds);
    for seed_idx in 0..config.n_seeds {
        stats.n_evaluated += 1;
        match evaluate(size_pct, seed_idx)? {
            Outcome::Detected { delay_samples } => {
                stats.n_detected += 1;
                delays.push(delay_samples);
            }
            Outcome::Missed { .. } => stats.n_missed += 1,
            Outcome::PreOnsetAlarm { .. } => stats.n_pre_onset += 1,
            Outcome::Failed { .. } => stats.n_failed += 1,
        }
        if config.stop_early && stats.n_evaluated - stats.n_detected > allowed_misses {
            break;
        }
    }
    stats.detected = stats.n_detected >= required;
    delays.sort_unstable();
    stats.median_delay_samples = match delays.len() {
        0 => None,
        n if n % 2 == 1 => Some(delays[n / 2] as f64),
        n => Some(0.5 * (delays[n / 2 - 1] + delays[n / 2]) as f64),
    };
    Ok(stats)
}
