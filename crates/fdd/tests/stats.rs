//! Integration tests of the classification statistics against hand-worked examples and
//! defining identities.

use fdd::stats::{
    Class, ConfusionMatrix, Decided, QuantileSummary, StatsError, cohen_kappa, poisson_interval,
    quantile, wilson_interval,
};

/// `z = Φ^{-1}(0.975)`.
const Z: f64 = 1.959_963_984_540_054;

#[test]
fn wilson_intervals_match_hand_computation() {
    // x = 0, n = 20: the interval is [0, z² / (n + z²)] = [0, 3.841459 / 23.841459] = [0, 0.161125].
    let zero = wilson_interval(0, 20, 0.95).unwrap();
    assert_eq!(zero.lower, 0.0);
    assert!((zero.upper - Z * Z / (20.0 + Z * Z)).abs() < 1e-12);
    assert!((zero.upper - 0.161_125_158).abs() < 1e-8);
    // x = 19, n = 20: p̂ = 0.95, 1 + z²/n = 1.1920729, centre = (0.95 + z²/40) / 1.1920729
    // = 1.0460365 / 1.1920729 = 0.8774937, half = z / 1.1920729 * sqrt(0.95 * 0.05 / 20 + z²/1600)
    // = 1.6441659 * 0.0691082 = 0.1136249: [0.7638688, 0.9911186].
    let high = wilson_interval(19, 20, 0.95).unwrap();
    assert!((high.estimate - 0.95).abs() < 1e-15);
    assert!((high.lower - 0.763_868_807).abs() < 1e-8, "{}", high.lower);
    assert!((high.upper - 0.991_118_551).abs() < 1e-8, "{}", high.upper);
    // x = n = 20: [n / (n + z²), 1].
    let all = wilson_interval(20, 20, 0.95).unwrap();
    assert!((all.lower - 20.0 / (20.0 + Z * Z)).abs() < 1e-12 && all.upper == 1.0);
    // x = 7, n = 10: [0.3967781, 0.8922087].
    let mid = wilson_interval(7, 10, 0.95).unwrap();
    assert!((mid.lower - 0.396_778_147).abs() < 1e-8 && (mid.upper - 0.892_208_733).abs() < 1e-8);
    // Symmetry: the interval of n - x is the mirror image.
    let low = wilson_interval(1, 20, 0.95).unwrap();
    assert!((low.lower - (1.0 - high.upper)).abs() < 1e-12);
    assert!((low.upper - (1.0 - high.lower)).abs() < 1e-12);
    assert_eq!(wilson_interval(0, 0, 0.95), Err(StatsError::NoTrials));
    assert!(matches!(
        wilson_interval(3, 2, 0.95),
        Err(StatsError::Count { .. })
    ));
    assert!(matches!(
        wilson_interval(1, 2, 1.0),
        Err(StatsError::Parameter { .. })
    ));
}

#[test]
fn kappa_and_rates_match_hand_computation() {
    // Rows: true F0, F1, no fault; columns: F0, F1, no fault, unknown.
    //   F0: 8 1 0 1   (10)
    //   F1: 2 6 0 2   (10)
    //   NF: 0 1 9 0   (10)
    // N = 30, diagonal 8 + 6 + 9 = 23: p_o = 23/30. Column totals F0 10, F1 8, NF 9 (unknown 3,
    // matching no class): p_e = (10·10 + 10·8 + 10·9) / 900 = 9/30.
    // κ = (23/30 - 9/30) / (1 - 9/30) = 14/21 = 2/3.
    let mut matrix = ConfusionMatrix::new(2);
    let rows = [
        (Class::Fault(0), [8, 1, 0, 1]),
        (Class::Fault(1), [2, 6, 0, 2]),
        (Class::NoFault, [0, 1, 9, 0]),
    ];
    let columns = [
        Decided::Fault(0),
        Decided::Fault(1),
        Decided::NoFault,
        Decided::Unknown,
    ];
    let mut n_added = 0;
    for (truth, counts) in rows {
        for (decided, count) in columns.iter().zip(counts) {
            for _ in 0..count {
                matrix.add(truth, *decided).unwrap();
                n_added += 1;
            }
        }
    }
    assert_eq!(matrix.n_runs(), n_added);
    assert_eq!(matrix.n_runs(), 30);
    assert_eq!(matrix.column_total(Decided::Unknown), 3);
    assert_eq!(matrix.classes().len(), 3);
    assert_eq!(matrix.decisions(), columns.to_vec());
    let kappa = cohen_kappa(&matrix).unwrap();
    assert!((kappa - 2.0 / 3.0).abs() < 1e-14, "kappa {kappa}");
    let f1 = matrix.correct_rate(Class::Fault(1), 0.95).unwrap();
    assert_eq!((f1.successes, f1.trials), (6, 10));
    let overall = matrix.overall_correct_rate(0.95).unwrap();
    assert_eq!((overall.successes, overall.trials), (23, 30));
    let faults = matrix.fault_correct_rate(0.95).unwrap();
    assert_eq!((faults.successes, faults.trials), (14, 20));
    // Perfect classification: κ = 1; every run "unknown": p_o = 0, p_e = 0, κ = 0.
    let mut perfect = ConfusionMatrix::new(2);
    let mut unknown = ConfusionMatrix::new(2);
    for truth in [Class::Fault(0), Class::Fault(1), Class::NoFault] {
        perfect.add_count(truth, truth.into(), 5).unwrap();
        unknown.add_count(truth, Decided::Unknown, 5).unwrap();
    }
    assert_eq!(cohen_kappa(&perfect), Some(1.0));
    assert_eq!(cohen_kappa(&unknown), Some(0.0));
    assert_eq!(cohen_kappa(&ConfusionMatrix::new(2)), None);
    // Merging sums counts; a class out of range is an error.
    let mut merged = matrix.clone();
    merged.merge(&perfect).unwrap();
    assert_eq!(merged.n_runs(), 45);
    assert!(matches!(
        matrix.add(Class::Fault(2), Decided::Unknown),
        Err(StatsError::Class { index: 2, .. })
    ));
    assert_eq!(
        ConfusionMatrix::new(1).correct_rate(Class::NoFault, 0.95),
        Err(StatsError::NoTrials)
    );
}

/// `P(X <= k)` of a Poisson variable of mean `lambda`.
fn poisson_cdf(k: u64, lambda: f64) -> f64 {
    let mut term = (-lambda).exp();
    let mut sum = term;
    for i in 1..=k {
        term *= lambda / i as f64;
        sum += term;
    }
    sum
}

#[test]
fn poisson_intervals_are_the_exact_garwood_bounds() {
    // k = 0: [0, -ln(0.025)] = [0, 3.6888795]; k = 1: [-ln(0.975), 5.5716434] (the upper bound
    // solves 1 - e^{-λ}(1 + λ) = 0.975).
    let zero = poisson_interval(0, 0.95).unwrap();
    assert_eq!(zero.lower, 0.0);
    assert!((zero.upper - 3.688_879_454).abs() < 1e-7, "{}", zero.upper);
    let one = poisson_interval(1, 0.95).unwrap();
    assert!((one.lower - 0.025_317_808).abs() < 1e-8, "{}", one.lower);
    assert!((one.upper - 5.571_643_391).abs() < 1e-7, "{}", one.upper);
    // For any k the bounds invert the one-sided tests: P(X >= k; lower) = P(X <= k; upper) = 2.5 %.
    for k in [2_u64, 5, 10, 37, 120] {
        let interval = poisson_interval(k, 0.95).unwrap();
        assert!(
            (1.0 - poisson_cdf(k - 1, interval.lower) - 0.025).abs() < 1e-8,
            "k {k}"
        );
        assert!(
            (poisson_cdf(k, interval.upper) - 0.025).abs() < 1e-8,
            "k {k}"
        );
        assert!(interval.lower < k as f64 && (k as f64) < interval.upper);
    }
    let rate = poisson_interval(3, 0.95).unwrap().rate(2.0).unwrap();
    assert!((rate.rate - 1.5).abs() < 1e-15 && rate.lower < 1.5 && rate.upper > 1.5);
    assert!(matches!(
        poisson_interval(3, 0.95).unwrap().rate(0.0),
        Err(StatsError::Parameter { .. })
    ));
}

#[test]
fn quantiles_interpolate_the_order_statistics() {
    // Sorted [1, 2, 3, 4]: h = 3 p, median at h = 1.5 -> 2.5, 90 % at h = 2.7 -> 3 + 0.7 = 3.7.
    let summary = QuantileSummary::new(&[4.0, 1.0, 3.0, 2.0]).unwrap();
    assert_eq!(summary.n, 4);
    assert!((summary.median - 2.5).abs() < 1e-15);
    assert!((summary.p90 - 3.7).abs() < 1e-12);
    assert_eq!(quantile(&[5.0], 0.9).unwrap(), 5.0);
    assert_eq!(quantile(&[1.0, 2.0, 3.0], 0.0).unwrap(), 1.0);
    assert_eq!(quantile(&[1.0, 2.0, 3.0], 1.0).unwrap(), 3.0);
    assert_eq!(quantile(&[], 0.5), Err(StatsError::Empty));
    assert_eq!(
        quantile(&[1.0, f64::NAN], 0.5),
        Err(StatsError::NonFinite { index: 1 })
    );
    assert!(matches!(
        quantile(&[1.0], 1.5),
        Err(StatsError::Parameter { .. })
    ));
}
