//! Integration tests of the detectors (issue 15; Basseville and Nikiforov 1993) on white Gaussian
//! residuals of known covariance: the chi-square threshold against the analytic quantile, the
//! CUSUM run lengths against Siegmund's approximation, the GLR onset and size estimates, the
//! false-alarm target of every detector with `κ = 0`, online against batch bit for bit, the
//! superposition fast path against explicit injection, per-run reductions against verdicts at
//! every threshold, and determinism.
//!
//! Every statistical test states its false-failure rate (the probability that a correct
//! implementation fails it, from the Monte Carlo error); all use fixed seeds, so a given build
//! either always passes or always fails.

use fdd::evaluate::{
    AnyDetector, Chi2Config, CusumConfig, CusumDetector, CusumInput, Detect, DetectorConfig,
    DetectorKind, GlrConfig, GlrDetector, MonteCarloRule, Online, Outcome, RecordSummary,
    Reference, RunWindow, ScalarThreshold, ThresholdConfig, ThresholdRule, Window, superpose,
};
use nalgebra::DMatrix;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use statrs::distribution::{ChiSquared, Continuous, ContinuousCDF};

/// A lower-triangular factor `A` of the test covariance `Σ = A A^T` (`p = 6`, correlations up to
/// about 0.6).
fn factor() -> DMatrix<f64> {
    DMatrix::from_fn(6, 6, |i, j| match i.cmp(&j) {
        std::cmp::Ordering::Less => 0.0,
        std::cmp::Ordering::Equal => 1.0 + 0.2 * i as f64,
        std::cmp::Ordering::Greater => 0.5 / (1.0 + (i - j) as f64),
    })
}

fn mean() -> Vec<f64> {
    vec![0.3, -1.0, 2.0, 0.0, 0.5, -0.2]
}

/// A white Gaussian record `r(t) = μ + A z(t)`, `z ~ N(0, I)`, plus `step` from `onset_idx` on.
fn record(
    seed: u64,
    n_samples: usize,
    a: &DMatrix<f64>,
    mu: &[f64],
    step: Option<(usize, &[f64])>,
) -> DMatrix<f64> {
    let p = a.nrows();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut r = DMatrix::zeros(n_samples, p);
    let mut z = vec![0.0; p];
    for t in 0..n_samples {
        z.iter_mut()
            .for_each(|v| *v = StandardNormal.sample(&mut rng));
        for i in 0..p {
            let mut v = mu[i];
            for (j, zj) in z.iter().enumerate().take(i + 1) {
                v += a[(i, j)] * zj;
            }
            if let Some((onset, delta)) = step
                && t >= onset
            {
                v += delta[i];
            }
            r[(t, i)] = v;
        }
    }
    r
}

/// Detectors tested everywhere (the standard ones plus non-default windows and inputs).
fn configs() -> Vec<DetectorConfig> {
    vec![
        DetectorConfig::standard(DetectorKind::Threshold),
        DetectorConfig::Threshold(ThresholdConfig {
            rule: ThresholdRule::k_sigma(),
            persistence: 3,
        }),
        DetectorConfig::standard(DetectorKind::Chi2),
        DetectorConfig::Chi2(Chi2Config { window_len: 8 }),
        DetectorConfig::standard(DetectorKind::Cusum),
        DetectorConfig::Cusum(CusumConfig::for_shift(CusumInput::ChiSquare, 1.0)),
        DetectorConfig::standard(DetectorKind::Glr),
        DetectorConfig::Glr(GlrConfig {
            window_len: 40,
            lag_ratio: 1.0,
        }),
    ]
}

/// The calibration protocol of `detector.rs` on in-memory records, sequentially.
fn calibrate(
    config: &DetectorConfig,
    records: &[DMatrix<f64>],
    window: Window,
    rule: &MonteCarloRule,
) -> AnyDetector {
    let summaries: Vec<RecordSummary> = records
        .iter()
        .map(|r| RecordSummary::new(r, window).unwrap())
        .collect();
    let detector = AnyDetector::from_summaries(config, &summaries).unwrap();
    if detector.is_calibrated() {
        return detector;
    }
    let maxima: Vec<f64> = records
        .iter()
        .map(|r| detector.max_statistic(r, window).unwrap())
        .collect();
    detector.calibrate(&maxima, rule).unwrap()
}

#[test]
fn chi2_threshold_matches_the_chi_square_quantile_of_the_window_maximum() {
    // C records of n samples, μ and Σ estimated on them, P_fa = 0.05, κ = 0. Fault-free the
    // window maximum of n independent χ²_6 has distribution F^n, so the calibrated threshold
    // estimates q = F^{-1}((1 - P_fa)^{1/n}).
    let (n_records, n_samples, p_fa) = (2000, 100, 0.05);
    let (a, mu) = (factor(), mean());
    let records: Vec<DMatrix<f64>> = (0..n_records)
        .map(|c| record(c, n_samples, &a, &mu, None))
        .collect();
    let rule = MonteCarloRule {
        p_fa,
        kappa: 0.0,
        min_records: 1,
    };
    let config = DetectorConfig::standard(DetectorKind::Chi2);
    let detector = calibrate(&config, &records, Window::whole(n_samples), &rule);
    let h = detector.scalar_threshold().unwrap().value();
    let chi2 = ChiSquared::new(6.0).unwrap();
    let level = (1.0 - p_fa).powf(1.0 / n_samples as f64);
    let q = chi2.inverse_cdf(level);
    // Monte Carlo error of the empirical quantile (asymptotic order statistic):
    // sqrt(α(1-α)/C) / f_max(q), f_max = n F^{n-1} f; plus the error of estimating Σ from
    // C n samples, which scales the statistic by about sqrt(2 / (C n)) in relative terms.
    let f_max = n_samples as f64 * chi2.cdf(q).powi(n_samples as i32 - 1) * chi2.pdf(q);
    let se_quantile = (p_fa * (1.0 - p_fa) / n_records as f64).sqrt() / f_max;
    let se_covariance = q * (2.0 / (n_records * n_samples as u64) as f64).sqrt();
    let se = se_quantile.hypot(se_covariance);
    eprintln!("chi2: h = {h:.3}, analytic {q:.3} ± {se:.3} (1 SE)");
    // False-failure rate: |z| > 4 for a normal order statistic, about 6e-5.
    assert!((h - q).abs() < 4.0 * se, "h = {h}, q = {q}, se = {se}");
}

/// Siegmund's approximation of a one-sided CUSUM's average run length for unit-variance Gaussian
/// increments whose mean exceeds the drift by `delta` (Basseville and Nikiforov eq. 5.2.44).
fn siegmund_arl(delta: f64, h: f64) -> f64 {
    let b = h + 1.166;
    if delta == 0.0 {
        b * b
    } else {
        ((-2.0 * delta * b).exp() + 2.0 * delta * b - 1.0) / (2.0 * delta * delta)
    }
}

/// Mean run length (samples up to and including the alarm) of `detector` on `N(shift, 1)` input,
/// from a fresh state, over `n_runs` runs.
fn mean_run_length(detector: &CusumDetector, shift: f64, n_runs: u64) -> f64 {
    let mut total = 0_u64;
    for run in 0..n_runs {
        let mut rng = ChaCha8Rng::seed_from_u64(1_000 + run);
        let mut online = Online::new(detector);
        loop {
            let z: f64 = StandardNormal.sample(&mut rng);
            if online.push(&[z + shift]).unwrap().alarm {
                break;
            }
        }
        total += online.n_samples() as u64;
    }
    total as f64 / n_runs as f64
}

#[test]
fn cusum_run_lengths_match_siegmund() {
    // One component, known μ = 0 and σ = 1, ν = 0.5 (the default), h = 4.
    let reference = Reference::new(vec![0.0], &DMatrix::identity(1, 1)).unwrap();
    let detector = CusumDetector::new(&reference, &CusumConfig::standard())
        .unwrap()
        .with_threshold(ScalarThreshold::fixed(4.0).unwrap());
    let nu = 0.5;
    // Fault-free: two sides of ARL⁺ = ARL⁻ = Siegmund(-ν), 1/ARL = 2/ARL⁺ (≈ 169 samples).
    let arl0_theory = siegmund_arl(-nu, 4.0) / 2.0;
    // A 1 σ shift from the first sample: the upper side, Siegmund(1 - ν) (≈ 8.3 samples).
    let arl1_theory = siegmund_arl(1.0 - nu, 4.0);
    let n_runs = 4000;
    let arl0 = mean_run_length(&detector, 0.0, n_runs);
    // The delay through the verdict: onset at the first inspected sample, delay + 1 = run length.
    let mut total_delay = 0;
    for run in 0..n_runs {
        let r = record(
            50_000 + run,
            200,
            &DMatrix::identity(1, 1),
            &[0.0],
            Some((0, &[1.0])),
        );
        let window = RunWindow {
            inspect_start_idx: 0,
            onset_idx: 0,
            horizon_samples: 199,
        };
        match detector.verdict(&r, &window).unwrap() {
            Outcome::Detected { delay_samples } => total_delay += delay_samples + 1,
            other => panic!("run {run}: {other:?}"),
        }
    }
    let arl1 = total_delay as f64 / n_runs as f64;
    eprintln!(
        "CUSUM: ARL0 {arl0:.1} (Siegmund {arl0_theory:.1}), delay {arl1:.2} (Siegmund {arl1_theory:.2})"
    );
    // False-failure rate: the Monte Carlo standard errors are about 1.6 % (ARL0, run lengths
    // nearly geometric) and 0.5 % (delay) and Siegmund's approximation is within 1 % of the exact
    // values here (168 and 8.38, Lucas and Crosier 1982), so a 10 % miss is more than 5 standard
    // errors away: below 1e-6.
    assert!(
        (arl0 / arl0_theory - 1.0).abs() < 0.1,
        "ARL0 {arl0} vs {arl0_theory}"
    );
    assert!(
        (arl1 / arl1_theory - 1.0).abs() < 0.1,
        "delay {arl1} vs {arl1_theory}"
    );
}

#[test]
fn glr_onset_and_size_estimates_are_unbiased() {
    // p = 6, known μ and Σ; a step of whitened norm 1.5 from sample 150 of 300; the exact GLR
    // (every lag up to 250) estimated at the last sample, 150 samples after the onset.
    let (a, mu) = (factor(), mean());
    let sigma = &a * a.transpose();
    let reference = Reference::new(mu.clone(), &sigma).unwrap();
    let glr = GlrDetector::new(
        &reference,
        &GlrConfig {
            window_len: 250,
            lag_ratio: 1.0,
        },
    )
    .unwrap();
    let white_step = [0.9, -0.6, 0.5, 0.0, 0.7, -0.4];
    let norm: f64 = white_step.iter().map(|v| v * v).sum::<f64>().sqrt();
    let delta: Vec<f64> = reference
        .colour(&white_step.map(|v| 1.5 * v / norm))
        .unwrap();
    let (n_samples, onset_idx, n_runs) = (300, 150, 1000);
    let mut onset_err = Vec::with_capacity(n_runs);
    let mut sizes = vec![Vec::new(); 6];
    for run in 0..n_runs {
        let r = record(
            90_000 + run as u64,
            n_samples,
            &a,
            &mu,
            Some((onset_idx, &delta)),
        );
        let est = glr
            .estimate_at(&r, Window::whole(n_samples), n_samples - 1)
            .unwrap();
        let onset_hat = n_samples - est.n_samples;
        onset_err.push(onset_hat as f64 - onset_idx as f64);
        for (s, v) in sizes.iter_mut().zip(&est.size) {
            s.push(*v);
        }
    }
    let mean_se = |v: &[f64]| {
        let n = v.len() as f64;
        let m = v.iter().sum::<f64>() / n;
        let var = v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (n - 1.0);
        (m, (var / n).sqrt())
    };
    // False-failure rate: seven means each within 4.5 standard errors, about 5e-5 in all.
    let (m, se) = mean_se(&onset_err);
    eprintln!("GLR onset error: mean {m:.3} ± {se:.3} samples");
    assert!(m.abs() < 4.5 * se, "onset bias {m} (SE {se})");
    assert!(se > 0.0 && se < 0.2, "onset spread {se}");
    for (i, s) in sizes.iter().enumerate() {
        let (m, se) = mean_se(s);
        eprintln!("GLR size {i}: mean {m:.4} ± {se:.4}, true {:.4}", delta[i]);
        assert!(
            (m - delta[i]).abs() < 4.5 * se,
            "component {i}: {m} vs {}",
            delta[i]
        );
    }
}

#[test]
fn every_detector_meets_its_false_alarm_target_with_kappa_zero() {
    // C calibration and V validation records of 200 samples, P_fa = 0.05, κ = 0.
    let (n_cal, n_val, n_samples, p_fa) = (2000, 2000, 200, 0.05);
    let (a, mu) = (factor(), mean());
    let window = Window::whole(n_samples);
    let cal: Vec<DMatrix<f64>> = (0..n_cal)
        .map(|c| record(c, n_samples, &a, &mu, None))
        .collect();
    let val: Vec<DMatrix<f64>> = (0..n_val)
        .map(|v| record(10_000_000 + v, n_samples, &a, &mu, None))
        .collect();
    let rule = MonteCarloRule {
        p_fa,
        kappa: 0.0,
        min_records: 1,
    };
    let mut configs = configs();
    configs[0] = DetectorConfig::Threshold(ThresholdConfig {
        rule: ThresholdRule::MonteCarlo {
            p_fa,
            kappa: 0.0,
            min_records: 1,
        },
        persistence: 1,
    });
    configs.remove(1); // k sigma has no false-alarm target.
    for config in &configs {
        let detector = calibrate(config, &cal, window, &rule);
        let alarmed = val
            .iter()
            .filter(|r| detector.first_alarm(r, window).unwrap().is_some())
            .count();
        let measured = alarmed as f64 / n_val as f64;
        // Spread: binomial over the validation records plus the coverage of the estimated
        // quantile, an order statistic whose exceedance probability has variance ≈ α(1-α)/(C+2).
        let var = p_fa * (1.0 - p_fa) * (1.0 / n_val as f64 + 1.0 / (n_cal as f64 + 2.0));
        let band = 4.0 * var.sqrt();
        // The order statistic's expected coverage, (⌊αC⌋ + 1) / (C + 1).
        let expected = ((p_fa * n_cal as f64).floor() + 1.0) / (n_cal as f64 + 1.0);
        eprintln!(
            "{}: measured {measured:.4}, target {expected:.4} ± {band:.4}",
            config.name()
        );
        // False-failure rate: |z| > 4 per detector, about 6e-5, 4e-4 over the seven. The band
        // (Bonferroni over correlated components) only bounds its probability from above.
        if config.kind() == DetectorKind::Threshold {
            assert!(measured < p_fa + band, "threshold: {measured}");
        } else {
            assert!(
                (measured - expected).abs() < band,
                "{}: measured {measured}, expected {expected} ± {band}",
                config.name()
            );
        }
    }
}

/// Calibrated detectors of every config on a few records (fast; thresholds are not the point).
fn calibrated_detectors() -> Vec<AnyDetector> {
    let (a, mu) = (factor(), mean());
    let cal: Vec<DMatrix<f64>> = (0..400).map(|c| record(c, 150, &a, &mu, None)).collect();
    configs()
        .iter()
        .map(|c| calibrate(c, &cal, Window::new(20, 130), &MonteCarloRule::standard()))
        .collect()
}

#[test]
fn online_and_batch_agree_bit_for_bit_for_every_detector() {
    let (a, mu) = (factor(), mean());
    let delta = [0.0, 0.4, 0.0, -0.8, 0.0, 0.3];
    let r = record(77, 400, &a, &mu, Some((250, &delta)));
    let window = Window::new(30, 370);
    for detector in calibrated_detectors() {
        let batch = detector.statistics(&r, window).unwrap();
        let alarms = detector.alarms(&r, window).unwrap();
        let mut online = Online::new(&detector);
        let mut first = None;
        for (k, t) in (window.start_idx..window.end_idx()).enumerate() {
            let sample: Vec<f64> = r.row(t).iter().copied().collect();
            let step = online.push(&sample).unwrap();
            assert_eq!(
                step.statistic.to_bits(),
                batch[k].to_bits(),
                "{} at {t}",
                detector.name()
            );
            assert_eq!(step.alarm, alarms.alarms()[k], "{} at {t}", detector.name());
            if step.alarm && first.is_none() {
                first = Some(t);
            }
        }
        assert_eq!(detector.first_alarm(&r, window).unwrap(), first);
        assert_eq!(
            detector.max_statistic(&r, window).unwrap().to_bits(),
            batch
                .iter()
                .copied()
                .fold(f64::NEG_INFINITY, f64::max)
                .to_bits()
        );
        // The concrete detector's own online form gives the same bits as the enum's.
        let concrete = match &detector {
            AnyDetector::Threshold(d) => d.statistics(&r, window).unwrap(),
            AnyDetector::Chi2(d) => d.statistics(&r, window).unwrap(),
            AnyDetector::Cusum(d) => d.statistics(&r, window).unwrap(),
            AnyDetector::Glr(d) => d.statistics(&r, window).unwrap(),
        };
        assert_eq!(concrete, batch);
        // Renewal alarms are the first alarms of successive restarts.
        let renewal = detector.renewal_alarms(&r, window).unwrap();
        let mut from = window.start_idx;
        for t in &renewal {
            let next = detector
                .first_alarm(&r, Window::new(from, window.end_idx() - from))
                .unwrap();
            assert_eq!(next, Some(*t), "{}", detector.name());
            from = t + 1;
        }
    }
}

#[test]
fn the_superposition_fast_path_equals_explicit_injection() {
    let (a, mu) = (factor(), mean());
    let base = record(5, 300, &a, &mu, None);
    // A causal unit response (zero before the onset) and one that is not.
    let causal = DMatrix::from_fn(300, 6, |t, i| {
        if t >= 180 {
            (1.0 - 0.9f64.powi((t - 179) as i32)) * (i as f64 - 2.5) * 0.4
        } else {
            0.0
        }
    });
    let leaky = DMatrix::from_fn(300, 6, |t, i| 0.01 * ((t * (i + 1)) as f64).sin());
    let run = RunWindow {
        inspect_start_idx: 20,
        onset_idx: 180,
        horizon_samples: 100,
    };
    for detector in calibrated_detectors() {
        for (unit, cached) in [(&causal, true), (&leaky, false)] {
            let fast = detector.superposed(&base, unit, &run).unwrap();
            assert_eq!(fast.reuses_pre_onset(), cached);
            for size in [0.0, 0.3, -1.0, 2.0, 7.5] {
                let explicit = superpose(&base, unit, size).unwrap();
                let verdict = detector.verdict(&explicit, &run).unwrap();
                assert_eq!(fast.verdict(size).unwrap(), verdict, "{}", detector.name());
                assert_eq!(
                    detector
                        .verdict_superposed(&base, unit, size, &run)
                        .unwrap(),
                    verdict
                );
                let reduced = detector.reduce_run(&explicit, &run).unwrap();
                assert_eq!(fast.reduce(size).unwrap(), reduced, "{}", detector.name());
                assert_eq!(
                    detector
                        .reduce_run_superposed(&base, unit, size, &run)
                        .unwrap(),
                    reduced
                );
                assert_eq!(reduced.outcome, verdict);
            }
        }
    }
}

#[test]
fn run_maxima_give_the_outcome_at_every_threshold() {
    // The ROC guarantee: the outcome at threshold h is fixed by the two maxima of one pass.
    let (a, mu) = (factor(), mean());
    let reference = Reference::new(mu.clone(), &(&a * a.transpose())).unwrap();
    let run = RunWindow {
        inspect_start_idx: 10,
        onset_idx: 110,
        horizon_samples: 60,
    };
    let delta = [0.5, 0.0, 0.0, 0.0, 0.0, -0.5];
    for config in configs()
        .iter()
        .filter(|c| c.kind() != DetectorKind::Threshold)
    {
        let uncalibrated = AnyDetector::from_reference(config, &reference).unwrap();
        for seed in 0..20 {
            let r = record(300 + seed, 200, &a, &mu, Some((110, &delta)));
            let probe = uncalibrated
                .clone()
                .with_threshold(ScalarThreshold::fixed(0.0).unwrap())
                .unwrap();
            let maxima = probe.reduce_run(&r, &run).unwrap().maxima;
            let top = maxima.pre_onset.max(maxima.horizon);
            for k in 0..=24 {
                let h = top * k as f64 / 20.0;
                let at_h = uncalibrated
                    .clone()
                    .with_threshold(ScalarThreshold::fixed(h).unwrap())
                    .unwrap();
                let outcome = at_h.verdict(&r, &run).unwrap();
                assert_eq!(
                    outcome.is_detected(),
                    maxima.detected_at(h),
                    "{}",
                    config.name()
                );
                assert_eq!(
                    matches!(outcome, Outcome::PreOnsetAlarm { .. }),
                    maxima.pre_onset_alarm_at(h)
                );
            }
        }
    }
}

#[test]
fn calibration_is_pure_and_order_fixed() {
    // Summaries computed in any order (here: on two threads, in reverse) and put back in record
    // order give the same bits; so do maxima.
    let (a, mu) = (factor(), mean());
    let window = Window::new(10, 140);
    // 300 records: the floor of the standard band rule.
    let records: Vec<DMatrix<f64>> = (0..300).map(|c| record(c, 150, &a, &mu, None)).collect();
    let one_thread: Vec<RecordSummary> = records
        .iter()
        .map(|r| RecordSummary::new(r, window).unwrap())
        .collect();
    let (left, right) = records.split_at(150);
    let two_threads: Vec<RecordSummary> = std::thread::scope(|scope| {
        let summarise = |part: &[DMatrix<f64>]| -> Vec<RecordSummary> {
            part.iter()
                .rev()
                .map(|r| RecordSummary::new(r, window).unwrap())
                .rev()
                .collect()
        };
        let l = scope.spawn(move || summarise(left));
        let r = scope.spawn(move || summarise(right));
        let mut all = l.join().unwrap();
        all.extend(r.join().unwrap());
        all
    });
    assert_eq!(one_thread, two_threads);
    let rule = MonteCarloRule {
        p_fa: 0.05,
        kappa: 0.1,
        min_records: 1,
    };
    for config in configs() {
        let d1 = AnyDetector::from_summaries(&config, &one_thread).unwrap();
        let d2 = AnyDetector::from_summaries(&config, &two_threads).unwrap();
        assert_eq!(d1, d2);
        if d1.is_calibrated() {
            continue;
        }
        let maxima: Vec<f64> = records
            .iter()
            .map(|r| d1.max_statistic(r, window).unwrap())
            .collect();
        let mut reversed: Vec<f64> = records
            .iter()
            .rev()
            .map(|r| d2.max_statistic(r, window).unwrap())
            .collect();
        reversed.reverse();
        let c1 = d1.calibrate(&maxima, &rule).unwrap();
        let c2 = d2.calibrate(&reversed, &rule).unwrap();
        assert_eq!(
            c1.scalar_threshold().unwrap().value().to_bits(),
            c2.scalar_threshold().unwrap().value().to_bits()
        );
    }
}

#[test]
fn bad_input_gives_typed_errors() {
    use fdd::evaluate::{EvalError, Thresholds};
    let (a, mu) = (factor(), mean());
    let reference = Reference::new(mu.clone(), &(&a * a.transpose())).unwrap();
    let chi2 =
        AnyDetector::from_reference(&DetectorConfig::standard(DetectorKind::Chi2), &reference)
            .unwrap();
    let r = record(1, 50, &a, &mu, None);
    let run = RunWindow {
        inspect_start_idx: 0,
        onset_idx: 25,
        horizon_samples: 10,
    };
    // Not calibrated: statistics yes, alarms no.
    assert!(chi2.max_statistic(&r, Window::whole(50)).is_ok());
    assert_eq!(
        chi2.verdict(&r, &run),
        Err(EvalError::NotCalibrated { detector: "chi2" })
    );
    assert!(chi2.superposed(&r, &r, &run).is_err());
    // The band is set by its rule, not by a scalar threshold.
    assert!(
        AnyDetector::from_reference(
            &DetectorConfig::standard(DetectorKind::Threshold),
            &reference
        )
        .is_err()
    );
    let band = AnyDetector::from(
        fdd::evaluate::Detector::new(Thresholds::fixed(vec![0.0; 6], vec![1.0; 6]).unwrap(), 1)
            .unwrap(),
    );
    assert!(
        band.calibrate(&[1.0; 400], &MonteCarloRule::standard())
            .is_err()
    );
    // Too few maxima for the rule.
    assert_eq!(
        chi2.clone()
            .calibrate(&[1.0; 10], &MonteCarloRule::standard()),
        Err(EvalError::TooFewRecords {
            found: 10,
            minimum: 300
        })
    );
    let chi2 = chi2
        .with_threshold(ScalarThreshold::fixed(20.0).unwrap())
        .unwrap();
    // Width, non-finite values (record and stream positions), sizes and windows.
    assert_eq!(
        chi2.statistics(&DMatrix::zeros(10, 5), Window::whole(10)),
        Err(EvalError::WidthMismatch {
            expected: 6,
            found: 5
        })
    );
    let mut bad = r.clone();
    bad[(30, 4)] = f64::NAN;
    // A verdict stops at its first alarm (as the band's does); a reduction reads the whole span.
    assert_eq!(
        chi2.reduce_run(&bad, &run),
        Err(EvalError::NonFinite {
            component_idx: 4,
            sample_idx: 30
        })
    );
    let mut online = Online::new(&chi2);
    online.push(&[0.0; 6]).unwrap();
    assert_eq!(
        online.push(&[0.0, 0.0, f64::INFINITY, 0.0, 0.0, 0.0]),
        Err(EvalError::NonFinite {
            component_idx: 2,
            sample_idx: 1
        })
    );
    assert!(online.push(&[0.0; 3]).is_err());
    assert_eq!(online.n_samples(), 1);
    let fast = chi2.superposed(&r, &r, &run).unwrap();
    assert!(fast.verdict(f64::NAN).is_err());
    assert!(chi2.superposed(&r, &DMatrix::zeros(40, 6), &run).is_err());
    assert!(chi2.max_statistic(&r, Window::new(45, 10)).is_err());
    let glr = GlrDetector::new(&reference, &GlrConfig::standard()).unwrap();
    assert!(glr.estimate_at(&r, Window::new(10, 20), 5).is_err());
    assert!(glr.estimate(&glr.start()).is_none());
    // Non-finite calibration maxima name the record.
    assert_eq!(
        MonteCarloRule {
            p_fa: 0.5,
            kappa: 0.0,
            min_records: 1
        }
        .threshold(&[1.0, f64::INFINITY]),
        Err(EvalError::NonFiniteStatistic { record_idx: 1 })
    );
}
