//! Integration tests of residual evaluation (method.md §5, decisions 7-8): the false-alarm
//! fraction of Monte Carlo thresholds on fresh seeds, the paper's single-record rule, verdict edge
//! cases, superposition against explicit fault injection through a linear observer, the minimal
//! detectable fault search on synthetic detectors with known answers, and bad input.

use fdd::evaluate::{
    Detector, EvalError, FalseAlarmTally, MdfAnswer, MdfConfig, Outcome, RecordSummary, RunWindow,
    ThresholdCalibration, ThresholdRule, Thresholds, Window, minimal_detectable_fault, superpose,
    unit_response, verdict_from_alarms,
};
use nalgebra::{DMatrix, Matrix2, Vector2};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

/// `n_components` independent AR(1) residuals `r(t) = a r(t-1) + e(t)`, `e ~ N(0, 1)`, from `seed`.
fn ar1_record(seed: u64, n_samples: usize, n_components: usize, a: f64) -> DMatrix<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let normal = Normal::new(0.0, 1.0).unwrap();
    let mut r = DMatrix::zeros(n_samples, n_components);
    for i in 0..n_components {
        let mut state = normal.sample(&mut rng) / (1.0 - a * a).sqrt();
        for t in 0..n_samples {
            state = a * state + normal.sample(&mut rng);
            r[(t, i)] = state;
        }
    }
    r
}

/// Calibrates on seeds `0..n_cal` and measures the alarmed fraction on seeds `offset..offset + n_val`.
fn measured_false_alarms(
    rule: &ThresholdRule,
    n_cal: u64,
    n_val: u64,
    n_components: usize,
) -> (FalseAlarmTally, Thresholds) {
    let len = 200;
    let mut calibration = ThresholdCalibration::new();
    for seed in 0..n_cal {
        calibration
            .add_record(
                &ar1_record(seed, len, n_components, 0.7),
                Window::whole(len),
            )
            .unwrap();
    }
    let thresholds = calibration.thresholds(rule).unwrap();
    let detector = Detector::new(thresholds.clone(), 1).unwrap();
    let mut tally = FalseAlarmTally::new();
    for seed in 1_000_000..1_000_000 + n_val {
        tally.add(
            &detector
                .alarms(
                    &ar1_record(seed, len, n_components, 0.7),
                    Window::whole(len),
                )
                .unwrap(),
        );
    }
    (tally, thresholds)
}

#[test]
fn monte_carlo_false_alarm_fraction_is_within_the_binomial_band_of_its_target() {
    // κ = 0 so that the target is the design value itself: P_fa = 0.05 over m = 2 components.
    let (p_fa, m, n_cal, n_val) = (0.05, 2, 4000, 4000);
    let rule = ThresholdRule::MonteCarlo {
        p_fa,
        kappa: 0.0,
        min_records: 300,
    };
    let (tally, thresholds) = measured_false_alarms(&rule, n_cal, n_val, m);
    assert_eq!(thresholds.quantile_rank(), Some(4000 - 100));
    // Band: binomial spread of the validation count plus the spread of the estimated quantile
    // (an order statistic: per component the exceedance probability has variance ≈ α(1-α)/(C+2)).
    let alpha = p_fa / m as f64;
    let var_val = p_fa * (1.0 - p_fa) / n_val as f64;
    let var_cal = m as f64 * alpha * (1.0 - alpha) / (n_cal as f64 + 2.0);
    let band = 3.0 * (var_val + var_cal).sqrt();
    let measured = tally.probability();
    eprintln!("Monte Carlo: measured {measured:.4}, target {p_fa} +- {band:.4}");
    assert!(
        (measured - p_fa).abs() < band,
        "measured {measured}, target {p_fa} ± {band}"
    );
    assert!(
        tally.rate() < measured,
        "sample rate {} must be below the record fraction",
        tally.rate()
    );
}

#[test]
fn default_monte_carlo_thresholds_keep_false_alarms_below_one_percent() {
    // The defaults of decision 7: C = 300, P_fa = 0.01, κ = 0.1, m = 6.
    let (tally, thresholds) = measured_false_alarms(&ThresholdRule::monte_carlo(), 300, 2000, 6);
    assert_eq!(thresholds.n_records(), 300);
    assert_eq!(thresholds.window_len(), 200);
    let upper = 0.01 + 3.0 * tally.binomial_sigma(0.01);
    eprintln!(
        "default Monte Carlo: measured {:.4} (bound {upper:.4})",
        tally.probability()
    );
    assert!(
        tally.probability() <= upper,
        "measured {} above {upper}",
        tally.probability()
    );
}

#[test]
fn the_paper_rule_is_crossed_by_a_record_as_long_as_the_calibration_record() {
    // One calibration record, κ = 0.1, six white residuals; test records of the same length.
    let (len, n_pairs) = (1000, 200);
    let mut alarmed = 0;
    for pair in 0..n_pairs {
        let cal = ar1_record(2 * pair, len, 6, 0.0);
        let test = ar1_record(2 * pair + 1, len, 6, 0.0);
        let thresholds = Thresholds::single_record(&cal, Window::whole(len), 0.1).unwrap();
        assert_eq!(
            thresholds.rule(),
            ThresholdRule::SingleRecordMax { kappa: 0.1 }
        );
        let detector = Detector::new(thresholds, 1).unwrap();
        alarmed += usize::from(
            detector
                .first_alarm(&test, Window::whole(len))
                .unwrap()
                .is_some(),
        );
    }
    let fraction = alarmed as f64 / n_pairs as f64;
    eprintln!("paper rule: {fraction:.3} of same-length fault-free records alarm");
    assert!(
        fraction > 0.25 && fraction < 0.9,
        "fraction of seeds alarming: {fraction}"
    );
}

#[test]
fn streaming_summaries_give_the_same_thresholds_as_whole_records() {
    let records: Vec<DMatrix<f64>> = (0..50).map(|s| ar1_record(s, 120, 3, 0.5)).collect();
    let window = Window::new(20, 100);
    let mut by_record = ThresholdCalibration::new();
    let mut by_summary = ThresholdCalibration::new();
    for r in &records {
        by_record.add_record(r, window).unwrap();
    }
    // Summaries may be computed elsewhere (e.g. in parallel) and fed in seed order.
    let summaries: Vec<RecordSummary> = records
        .iter()
        .map(|r| RecordSummary::new(r, window).unwrap())
        .collect();
    for s in summaries {
        by_summary.add_summary(s).unwrap();
    }
    let rule = ThresholdRule::MonteCarlo {
        p_fa: 0.3,
        kappa: 0.1,
        min_records: 1,
    };
    assert_eq!(
        by_record.thresholds(&rule).unwrap(),
        by_summary.thresholds(&rule).unwrap()
    );
    // The threshold is (1 + κ) times an order statistic of the per-record maxima of |r - μ|.
    let t = by_record.thresholds(&rule).unwrap();
    let mu = t.mean()[1];
    let mut maxima: Vec<f64> = records
        .iter()
        .map(|r| {
            (20..120)
                .map(|k| (r[(k, 1)] - mu).abs())
                .fold(0.0, f64::max)
        })
        .collect();
    maxima.sort_by(f64::total_cmp);
    let k = t.quantile_rank().unwrap();
    assert_eq!(k, 50 - 5);
    assert!((t.tau()[1] - 1.1 * maxima[k - 1]).abs() < 1e-12);
}

fn spikes(n_samples: usize, at: &[usize]) -> DMatrix<f64> {
    DMatrix::from_fn(n_samples, 1, |t, _| if at.contains(&t) { 5.0 } else { 0.0 })
}

fn verdicts(r: &DMatrix<f64>, run: &RunWindow, persistence: usize) -> Outcome {
    let detector = Detector::new(
        Thresholds::fixed(vec![0.0], vec![1.0]).unwrap(),
        persistence,
    )
    .unwrap();
    let direct = detector.verdict(r, run).unwrap();
    let series = detector
        .alarms(
            r,
            Window::new(run.inspect_start_idx, r.nrows() - run.inspect_start_idx),
        )
        .unwrap();
    assert_eq!(verdict_from_alarms(&series, run).unwrap(), direct);
    direct
}

#[test]
fn verdict_edge_cases() {
    let run = RunWindow {
        inspect_start_idx: 5,
        onset_idx: 10,
        horizon_samples: 5,
    };
    assert_eq!(
        verdicts(&spikes(30, &[10]), &run, 1),
        Outcome::Detected { delay_samples: 0 }
    );
    assert_eq!(
        verdicts(&spikes(30, &[7, 12]), &run, 1),
        Outcome::PreOnsetAlarm { alarm_idx: 7 }
    );
    // Before T0 nothing counts (the observer transient).
    assert_eq!(
        verdicts(&spikes(30, &[3, 12]), &run, 1),
        Outcome::Detected { delay_samples: 2 }
    );
    // The horizon includes t_f + T_h and nothing after it.
    assert_eq!(
        verdicts(&spikes(30, &[15]), &run, 1),
        Outcome::Detected { delay_samples: 5 }
    );
    assert_eq!(
        verdicts(&spikes(30, &[16]), &run, 1),
        Outcome::Missed {
            inspected_samples: 6
        }
    );
    // The record ends before the horizon: only what is left is inspected.
    let late = RunWindow {
        inspect_start_idx: 5,
        onset_idx: 17,
        horizon_samples: 10,
    };
    assert_eq!(
        verdicts(&spikes(20, &[]), &late, 1),
        Outcome::Missed {
            inspected_samples: 3
        }
    );
    assert_eq!(
        verdicts(&spikes(20, &[19]), &late, 1),
        Outcome::Detected { delay_samples: 2 }
    );
    // Persistence 3: a run of exceedances that starts before the onset alarms after it.
    assert_eq!(
        verdicts(&spikes(30, &[9, 10, 11]), &run, 3),
        Outcome::Detected { delay_samples: 1 }
    );
    assert_eq!(
        verdicts(&spikes(30, &[7, 8, 9]), &run, 3),
        Outcome::PreOnsetAlarm { alarm_idx: 9 }
    );
    // The onset must lie in [T0, N).
    let detector = Detector::new(Thresholds::fixed(vec![0.0], vec![1.0]).unwrap(), 1).unwrap();
    let bad = RunWindow {
        inspect_start_idx: 12,
        onset_idx: 10,
        horizon_samples: 5,
    };
    assert_eq!(
        detector.verdict(&spikes(30, &[]), &bad),
        Err(EvalError::OnsetOutOfRange {
            inspect_start_idx: 12,
            onset_idx: 10,
            n_samples: 30
        })
    );
    let bad = RunWindow {
        inspect_start_idx: 0,
        onset_idx: 30,
        horizon_samples: 5,
    };
    assert!(matches!(
        detector.verdict(&spikes(30, &[]), &bad),
        Err(EvalError::OnsetOutOfRange { .. })
    ));
}

/// A small linear plant and its Luenberger observer; returns the residual `y - C x̂` (`N x 2`)
/// for inputs `u`, process and sensor noise from `seed` (scaled by `noise`), and an additive
/// sensor fault of `size` on output 1 from sample `onset_idx` on.
fn observer_residual(
    seed: u64,
    n_samples: usize,
    noise: f64,
    size: f64,
    onset_idx: usize,
    u_amplitude: f64,
) -> DMatrix<f64> {
    let a = Matrix2::new(0.9, 0.2, -0.1, 0.7);
    let b = Vector2::new(0.5, 1.0);
    let k = Matrix2::new(0.5, 0.1, 0.0, 0.4);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let normal = Normal::new(0.0, 1.0).unwrap();
    let (mut x, mut x_hat) = (Vector2::zeros(), Vector2::zeros());
    let mut r = DMatrix::zeros(n_samples, 2);
    for t in 0..n_samples {
        let u = u_amplitude * ((t as f64) * 0.05).sin();
        let v = Vector2::new(normal.sample(&mut rng), normal.sample(&mut rng)) * noise;
        let w = Vector2::new(normal.sample(&mut rng), normal.sample(&mut rng)) * noise;
        let fault = if t >= onset_idx {
            Vector2::new(size, 0.0)
        } else {
            Vector2::zeros()
        };
        let y = x + v + fault;
        let residual = y - x_hat;
        r[(t, 0)] = residual[0];
        r[(t, 1)] = residual[1];
        x_hat = a * x_hat + b * u + k * residual;
        x = a * x + b * u + w;
    }
    r
}

#[test]
fn superposition_equals_explicit_injection_through_a_linear_observer() {
    let (n, onset) = (400, 200);
    // The unit response: the observer driven by the unit fault alone (no input, no noise).
    let unit = observer_residual(0, n, 0.0, 1.0, onset, 0.0);
    let zero = observer_residual(0, n, 0.0, 0.0, onset, 0.0);
    assert_eq!(unit_response(&unit, &zero).unwrap(), unit);
    let detector = Detector::new(
        Thresholds::fixed(vec![0.0, 0.0], vec![0.35, 0.35]).unwrap(),
        1,
    )
    .unwrap();
    let run = RunWindow {
        inspect_start_idx: 50,
        onset_idx: onset,
        horizon_samples: 100,
    };
    let mut n_detected = 0;
    for seed in 1..6 {
        let fault_free = observer_residual(seed, n, 0.05, 0.0, onset, 2.0);
        for size in [0.01, 0.1, 0.2, 0.5, 1.0, 3.0] {
            let explicit = observer_residual(seed, n, 0.05, size, onset, 2.0);
            let superposed = superpose(&fault_free, &unit, size).unwrap();
            let scale = explicit.amax().max(1.0);
            assert!(
                (&explicit - &superposed).amax() < 1e-12 * scale,
                "seed {seed} size {size}"
            );
            let outcome = detector.verdict(&explicit, &run).unwrap();
            assert_eq!(
                detector
                    .verdict_superposed(&fault_free, &unit, size, &run)
                    .unwrap(),
                outcome
            );
            n_detected += usize::from(outcome.is_detected());
        }
    }
    // The sizes span both sides of the detection limit.
    assert!(n_detected > 0 && n_detected < 30, "{n_detected} detected");
}

/// Error type of a synthetic experiment.
#[derive(Debug, PartialEq)]
enum RunError {
    Eval(EvalError),
    Plant { seed_idx: usize },
}

impl From<EvalError> for RunError {
    fn from(e: EvalError) -> Self {
        Self::Eval(e)
    }
}

fn threshold_detector(
    limit_pct: impl Fn(usize) -> f64,
) -> impl FnMut(f64, usize) -> Result<Outcome, RunError> {
    move |size, seed| {
        Ok(if size > limit_pct(seed) {
            Outcome::Detected {
                delay_samples: 3 + seed % 2,
            }
        } else {
            Outcome::Missed {
                inspected_samples: 601,
            }
        })
    }
}

fn detected_size(answer: &MdfAnswer) -> (f64, Option<f64>, f64) {
    match answer {
        MdfAnswer::Detected {
            size_pct,
            undetected_below_pct,
            median_delay_samples,
        } => (*size_pct, *undetected_below_pct, *median_delay_samples),
        MdfAnswer::NotDetected { .. } => panic!("expected a detection, got {answer:?}"),
    }
}

#[test]
fn mdf_search_finds_a_known_limit_to_one_percent() {
    let config = MdfConfig::standard(20);
    let report = minimal_detectable_fault(&config, threshold_detector(|_| 0.37)).unwrap();
    let (size, below, delay) = detected_size(&report.answer);
    let below = below.unwrap();
    assert!(size > 0.37 && below <= 0.37, "bracket ({below}, {size})");
    assert!(size - below <= 0.01 * size);
    assert!((size - 0.37) / 0.37 <= 0.01);
    assert_eq!(delay, 3.5);
    assert!(report.n_runs <= (config.n_scan_points + config.max_bisections) * config.n_seeds);
    // Deterministic: the same search gives the same report.
    assert_eq!(
        minimal_detectable_fault(&config, threshold_detector(|_| 0.37)).unwrap(),
        report
    );
    // Seed-dependent limits 0.37 (1 + 0.01 s): 19 of 20 seeds are detected above seed 18's limit.
    let report = minimal_detectable_fault(
        &config,
        threshold_detector(|s| 0.37 * (1.0 + 0.01 * s as f64)),
    )
    .unwrap();
    let (size, _, _) = detected_size(&report.answer);
    let expected = 0.37 * 1.18;
    assert!(
        size > expected && (size - expected) / expected <= 0.01,
        "{size} against {expected}"
    );
    let at_answer = report
        .bisection
        .iter()
        .chain(&report.scan)
        .find(|s| s.size_pct == size)
        .unwrap();
    assert_eq!((at_answer.n_detected, at_answer.n_evaluated), (19, 20));
    assert!((at_answer.detection_fraction() - 0.95).abs() < 1e-12);
}

#[test]
fn mdf_search_reports_not_detected_up_to_the_cap() {
    let config = MdfConfig::standard(20);
    let report = minimal_detectable_fault(&config, threshold_detector(|_| f64::INFINITY)).unwrap();
    assert_eq!(report.answer, MdfAnswer::NotDetected { cap_pct: 100.0 });
    // Stopped early: two misses at the cap decide it.
    assert_eq!(report.n_runs, 2);
    // Pre-onset alarms are misses: a fault so large that seeds alarm early is not detected.
    let pre_onset = |size: f64, _seed: usize| -> Result<Outcome, RunError> {
        Ok(if size > 50.0 {
            Outcome::PreOnsetAlarm { alarm_idx: 3 }
        } else {
            Outcome::Detected { delay_samples: 1 }
        })
    };
    let report = minimal_detectable_fault(&config, pre_onset).unwrap();
    assert_eq!(report.answer, MdfAnswer::NotDetected { cap_pct: 100.0 });
    assert_eq!(report.scan[0].n_pre_onset, 2);
    // Failed runs are misses too: two seeds that always fail make every size undetected.
    let failing = |size: f64, seed: usize| -> Result<Outcome, RunError> {
        Ok(if seed < 2 {
            Outcome::Failed { sample_idx: None }
        } else if size > 1.0 {
            Outcome::Detected { delay_samples: 1 }
        } else {
            Outcome::Missed {
                inspected_samples: 1,
            }
        })
    };
    assert!(matches!(
        minimal_detectable_fault(&config, failing).unwrap().answer,
        MdfAnswer::NotDetected { .. }
    ));
}

#[test]
fn mdf_search_guards_against_non_monotone_detection() {
    // Detected in a spurious band [0.01, 0.02] and above 5 %: the answer is just above 5 %.
    let detector = |size: f64, _seed: usize| -> Result<Outcome, RunError> {
        Ok(if (0.01..=0.02).contains(&size) || size > 5.0 {
            Outcome::Detected { delay_samples: 2 }
        } else {
            Outcome::Missed {
                inspected_samples: 10,
            }
        })
    };
    let mut config = MdfConfig::standard(20);
    let report = minimal_detectable_fault(&config, detector).unwrap();
    let (size, _, _) = detected_size(&report.answer);
    assert!(size > 5.0 && size <= 5.0 * 1.0102, "{size}");
    config.full_scan = true;
    let full = minimal_detectable_fault(&config, detector).unwrap();
    assert_eq!(full.answer, report.answer);
    assert_eq!(full.scan.len(), 26);
    assert!(full.scan.iter().any(|s| s.detected && s.size_pct < 0.1));
    // Detected at every size: the answer is the smallest scan size, with no bracket below.
    let always = |_: f64, _: usize| -> Result<Outcome, RunError> {
        Ok(Outcome::Detected { delay_samples: 0 })
    };
    let report = minimal_detectable_fault(&config, always).unwrap();
    assert_eq!(
        report.answer,
        MdfAnswer::Detected {
            size_pct: 0.001,
            undetected_below_pct: None,
            median_delay_samples: 0.0
        }
    );
}

#[test]
fn mdf_search_passes_experiment_errors_and_rejects_bad_settings() {
    let config = MdfConfig::standard(20);
    let broken = |size: f64, seed_idx: usize| -> Result<Outcome, RunError> {
        if size < 1.0 {
            Err(RunError::Plant { seed_idx })
        } else {
            Ok(Outcome::Detected { delay_samples: 0 })
        }
    };
    assert_eq!(
        minimal_detectable_fault(&config, broken),
        Err(RunError::Plant { seed_idx: 0 })
    );
    let few = MdfConfig::standard(19);
    assert_eq!(
        minimal_detectable_fault(&few, threshold_detector(|_| 1.0)),
        Err(RunError::Eval(EvalError::TooFewSeeds {
            found: 19,
            minimum: 20
        }))
    );
    let inverted = MdfConfig {
        min_size_pct: 10.0,
        max_size_pct: 1.0,
        ..config
    };
    assert!(matches!(
        minimal_detectable_fault(&inverted, threshold_detector(|_| 1.0)),
        Err(RunError::Eval(EvalError::Parameter {
            name: "max_size_pct",
            ..
        }))
    ));
}

#[test]
fn bad_input_gives_typed_errors() {
    let good = ar1_record(1, 50, 2, 0.5);
    let mut calibration = ThresholdCalibration::new();
    assert_eq!(
        calibration.add_record(&DMatrix::zeros(0, 2), Window::whole(0)),
        Err(EvalError::EmptyResiduals {
            n_samples: 0,
            n_components: 2
        })
    );
    assert_eq!(
        calibration.add_record(&good, Window::new(40, 20)),
        Err(EvalError::WindowOutOfRange {
            start_idx: 40,
            len: 20,
            n_samples: 50
        })
    );
    let mut nan = good.clone();
    nan[(5, 1)] = f64::NAN;
    assert_eq!(
        calibration.add_record(&nan, Window::whole(50)),
        Err(EvalError::NonFinite {
            component_idx: 1,
            sample_idx: 5
        })
    );
    calibration.add_record(&good, Window::whole(50)).unwrap();
    assert_eq!(
        calibration.add_record(&ar1_record(2, 50, 3, 0.5), Window::whole(50)),
        Err(EvalError::WidthMismatch {
            expected: 2,
            found: 3
        })
    );
    for p_fa in [0.0, 1.0, 1.5, f64::NAN] {
        let rule = ThresholdRule::MonteCarlo {
            p_fa,
            kappa: 0.1,
            min_records: 1,
        };
        assert!(matches!(
            calibration.thresholds(&rule),
            Err(EvalError::ProbabilityOutOfRange { .. })
        ));
    }
    assert!(matches!(
        calibration.thresholds(&ThresholdRule::SingleRecordMax { kappa: -0.1 }),
        Err(EvalError::Parameter { name: "kappa", .. })
    ));
    // Too few records for the quantile: the error names the minimum.
    let mut six = ThresholdCalibration::new();
    for seed in 0..299 {
        six.add_record(&ar1_record(seed, 20, 6, 0.0), Window::whole(20))
            .unwrap();
    }
    assert_eq!(
        six.thresholds(&ThresholdRule::monte_carlo()),
        Err(EvalError::TooFewRecords {
            found: 299,
            minimum: 300
        })
    );
    let lenient = ThresholdRule::MonteCarlo {
        p_fa: 0.01,
        kappa: 0.1,
        min_records: 10,
    };
    assert_eq!(
        six.thresholds(&lenient),
        Err(EvalError::TooFewRecords {
            found: 299,
            minimum: 300
        })
    );
    six.add_record(&ar1_record(299, 21, 6, 0.0), Window::whole(21))
        .unwrap();
    assert_eq!(
        six.thresholds(&lenient),
        Err(EvalError::LengthMismatch {
            expected: 20,
            found: 21
        })
    );
    // Residuals of another width than the thresholds, and a NaN inside the inspected span.
    let detector = Detector::new(
        calibration.thresholds(&ThresholdRule::k_sigma()).unwrap(),
        1,
    )
    .unwrap();
    assert_eq!(
        detector.alarms(&ar1_record(3, 50, 3, 0.5), Window::whole(50)),
        Err(EvalError::WidthMismatch {
            expected: 2,
            found: 3
        })
    );
    assert_eq!(
        detector.alarms(&nan, Window::whole(50)),
        Err(EvalError::NonFinite {
            component_idx: 1,
            sample_idx: 5
        })
    );
    assert!(matches!(
        Detector::new(Thresholds::fixed(vec![0.0], vec![1.0]).unwrap(), 0),
        Err(EvalError::Parameter { .. })
    ));
    assert_eq!(
        superpose(&good, &DMatrix::zeros(49, 2), 1.0),
        Err(EvalError::LengthMismatch {
            expected: 50,
            found: 49
        })
    );
}
