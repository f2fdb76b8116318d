//! Cross-module tests of the whole pipeline (method.md §7 T3 from clustering labels, T13, and the
//! superposition identities of decision 8 through the real observers), on the simulated
//! three-region plant of `common`: clustering of `[u; y]`, hard region weights, the regional PEM
//! (common `Q`, `P`, per-region `D_i`), realisation, the choice of `E*`, the three residual
//! generators, thresholds, alarms and the minimal detectable fault search.

mod common;

use std::sync::OnceLock;

use common::{N_INPUTS, N_OUTPUTS, N_REGIONS, ORDER, Record};
use fdd::cluster::{ClusterConfig, Clustering, adjusted_rand_index, cluster};
use fdd::data::{IoData, Normalisation};
use fdd::evaluate::{
    Detector, MdfAnswer, MdfConfig, Outcome, RunWindow, ThresholdCalibration, ThresholdRule,
    Thresholds, Window, minimal_detectable_fault, superpose, unit_response,
};
use fdd::ident::{HardWeightRule, RegionWeights, RegionalConfig, RegionalFit, regional_armax};
use fdd::norms::{CandidateId, SelectConfig, select_optimal_e};
use fdd::observer::{
    FaultDirections, InputFaultKind, ResidualGenerator, classical, dead_beat, decoupled,
    default_poles,
};
use fdd::realise::{StateSpace, realise};
use nalgebra::DMatrix;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

/// Identification schedule: every region twice for 2000 samples, not in index order.
const IDENT_SCHEDULE: [(usize, usize); 6] = [
    (1, 2000),
    (0, 2000),
    (2, 2000),
    (1, 2000),
    (2, 2000),
    (0, 2000),
];
/// Validation and single-record calibration schedule: each region for 1500 samples.
const VAL_SCHEDULE: [(usize, usize); 3] = [(0, 1500), (1, 1500), (2, 1500)];
/// Samples after each entry into a region left out of the Table-1 mean squares.
const SETTLE: usize = 100;

/// The identification of the shared record: FCM clusters of `[u; y]`, hard weights, regional PEM.
struct Identified {
    record: Record,
    norm: Normalisation,
    data: IoData,
    fcm: Clustering,
    fit: RegionalFit,
}

/// FCM or GK with the defaults of method.md §6 (`M = 3`, `m_f = 2`, 10 seeded restarts).
fn cluster_config(gk: bool) -> ClusterConfig {
    let mut config = if gk {
        ClusterConfig::gk(N_REGIONS, 11)
    } else {
        ClusterConfig::fcm(N_REGIONS, 11)
    };
    // Feature 0 is u_1, whose level increases with the region index: clusters keep its index.
    config.sort_feature_idx = 0;
    config
}

/// The hard weights of method.md §1.5 (`μ >= 0.5`, runs of at least 20, `2n` transient samples).
fn hard_region_weights(clustering: &Clustering) -> RegionWeights {
    RegionWeights::hard(clustering.memberships(), &HardWeightRule::standard(ORDER)).unwrap()
}

/// The identification of [`IDENT_SCHEDULE`] (seed 1, noise scale 1), computed once per test run.
fn identified() -> &'static Identified {
    static CELL: OnceLock<Identified> = OnceLock::new();
    CELL.get_or_init(|| {
        let record = common::record(&IDENT_SCHEDULE, 1, 1.0);
        let norm = Normalisation::fit(&record.raw).unwrap();
        let data = norm.apply(&record.raw).unwrap();
        let fcm = cluster(&common::features(&record.raw), &cluster_config(false)).unwrap();
        let fit = regional_armax(
            &data,
            &hard_region_weights(&fcm),
            &RegionalConfig::standard(ORDER),
        )
        .unwrap();
        Identified {
            record,
            norm,
            data,
            fcm,
            fit,
        }
    })
}

/// Largest `|D_{i,j,kk} - truth|` over regions, lags and outputs of a regional fit.
fn max_d_error(fit: &RegionalFit) -> f64 {
    let mut worst: f64 = 0.0;
    for i in 0..N_REGIONS {
        let d_i = fit.model.d(i).unwrap();
        for k in 0..N_OUTPUTS {
            let truth = common::noise_coeffs(i, k);
            for j in 0..ORDER {
                worst = worst.max((d_i[j][(k, k)] - truth[j]).abs());
            }
        }
    }
    worst
}

/// method.md §7 T3 from clustering labels: FCM and GK on `[u; y]` find the three operating
/// regions (adjusted Rand index > 0.95, cluster `i` is mostly region `i` by the centre order of
/// `u_1`), the two hard-weight rules (ident and cluster) agree, and the regional PEM on the hard
/// weights recovers every `D_i` within 0.05 (and the common `Q` within 0.05).
#[test]
fn t3_regional_d_recovered_from_fcm_and_gk_labels() {
    let id = identified();
    let gk = cluster(&common::features(&id.record.raw), &cluster_config(true)).unwrap();
    let gk_fit = regional_armax(
        &id.data,
        &hard_region_weights(&gk),
        &RegionalConfig::standard(ORDER),
    )
    .unwrap();
    for (name, clustering, fit) in [("FCM", &id.fcm, &id.fit), ("GK", &gk, &gk_fit)] {
        let labels = clustering.labels();
        let ari = adjusted_rand_index(labels, &id.record.labels).unwrap();
        let n_wrong = labels
            .iter()
            .zip(&id.record.labels)
            .filter(|(a, b)| a != b)
            .count();
        assert!(ari > 0.95, "{name}: ARI {ari}");
        // The relabelling by centre order gives every cluster the index of its region.
        assert!(
            n_wrong * 50 < labels.len(),
            "{name}: {n_wrong} samples in another cluster than their region"
        );
        let d_error = max_d_error(fit);
        let q_error = (0..N_OUTPUTS)
            .flat_map(|k| (0..ORDER).map(move |j| (k, j)))
            .map(|(k, j)| (fit.model.q()[j][(k, k)] - common::q_coeffs(k)[j]).abs())
            .fold(0.0, f64::max);
        println!(
            "T3 {name}: ARI {ari:.5}, {n_wrong} mislabelled samples, max |D_i error| {d_error:.4}, \
             max |Q error| {q_error:.4}"
        );
        assert!(d_error < 0.05, "{name}: max D_i error {d_error}");
        assert!(q_error < 0.05, "{name}: max Q error {q_error}");
    }
}

/// The three designs of decision 4 on a realisation, with `E*` for `decoupled`.
fn designs(sys: &StateSpace, e_star: &DMatrix<f64>) -> Vec<(&'static str, ResidualGenerator)> {
    vec![
        (
            "classical",
            classical(sys, &default_poles(sys.n_states())).unwrap(),
        ),
        ("decoupled", decoupled(sys, e_star).unwrap()),
        ("dead_beat", dead_beat(sys).unwrap()),
    ]
}

/// An `n x channels` matrix that is `size` on `channel` from `onset_idx` on and zero elsewhere.
fn step(n: usize, channels: usize, channel: usize, onset_idx: usize, size: f64) -> DMatrix<f64> {
    DMatrix::from_fn(n, channels, |t, c| {
        if c == channel && t >= onset_idx {
            size
        } else {
            0.0
        }
    })
}

/// `|a - b|_max <= tol · |a|_max`.
fn assert_close(a: &DMatrix<f64>, b: &DMatrix<f64>, tol: f64, what: &str) {
    let err = (a - b).amax();
    let scale = a.amax();
    assert!(err <= tol * scale, "{what}: error {err:e}, scale {scale:e}");
}

/// Decision 8 through the real observers of the known model and of the identified one: for
/// `classical`, `decoupled` (`E* = E_1`) and `dead_beat`, the residual of a record with a step of any size on output `k` (or on the
/// measurement of input `l`) equals the fault-free residual plus size times the unit response,
/// to 1e-9 relative, the superposed verdict equals the explicit one at sizes on both sides of the
/// detection limit, and the residual of clean plus noise is the sum of the two residuals.
#[test]
fn superposition_and_linearity_through_the_real_observers() {
    let model = common::true_model();
    let known = realise(&model).unwrap();
    let identified = realise(&identified().fit.model).unwrap();
    let (n, onset) = (1000, 500);
    let labels = vec![0; n];
    let signals = |seed: u64| {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let u = DMatrix::from_fn(
            n,
            N_INPUTS,
            |_, _| {
                if rng.random::<bool>() { 1.0 } else { -1.0 }
            },
        );
        let d = DMatrix::from_fn(n, N_OUTPUTS, |_, k| {
            common::LAMBDA[k].sqrt() * rng.sample::<f64, _>(StandardNormal)
        });
        let clean = common::simulate(&model, &u, &DMatrix::zeros(n, N_OUTPUTS), &labels);
        let noise = common::simulate(&model, &DMatrix::zeros(n, N_INPUTS), &d, &labels);
        (u, clean, noise)
    };
    let (u, clean, noise) = signals(1);
    let y = &clean + &noise;
    let zero_u = DMatrix::zeros(n, N_INPUTS);
    let zero_y = DMatrix::zeros(n, N_OUTPUTS);
    let generators = designs(&known, known.e(0).unwrap())
        .into_iter()
        .map(|(name, g)| (format!("known {name}"), g))
        .chain(
            designs(&identified, identified.e(0).unwrap())
                .into_iter()
                .map(|(name, g)| (format!("identified {name}"), g)),
        );
    for (name, generator) in generators {
        let run = |u: &DMatrix<f64>, y: &DMatrix<f64>| generator.run(u, y).unwrap();
        let r = run(&u, &y);
        // Linearity from x̂(0) = 0: r(clean + noise) = r(clean) + r(noise).
        let r_sum = run(&u, &clean) + run(&zero_u, &noise);
        assert_close(&r, &r_sum, 1e-9, &format!("{name}: linearity"));
        let t0 = generator.transient_samples().unwrap();
        let window = RunWindow {
            inspect_start_idx: t0,
            onset_idx: onset,
            horizon_samples: 200,
        };
        let span = Window::new(t0, onset + 200 + 1 - t0);
        // The paper's rule on the fault-free record itself: no alarm without a fault.
        let detector = Detector::new(Thresholds::single_record(&r, span, 0.1).unwrap(), 1).unwrap();
        let tau_max = detector
            .thresholds()
            .tau()
            .iter()
            .copied()
            .fold(0.0, f64::max);
        let (mut n_detected, mut n_judged) = (0, 0);
        let mut check =
            |what: String, unit: &DMatrix<f64>, faulty: &dyn Fn(f64) -> DMatrix<f64>| {
                // The unit response from the helper equals the response to the fault alone.
                assert_close(
                    &unit_response(&faulty(1.0), &r).unwrap(),
                    unit,
                    1e-9,
                    &format!("{what}: unit response"),
                );
                let peak = unit.rows(onset, 201).amax();
                for factor in [0.01, 0.03, 0.1, 0.3, 1.0, 3.0, 10.0] {
                    let size = factor * tau_max / peak;
                    let explicit = faulty(size);
                    let superposed = superpose(&r, unit, size).unwrap();
                    assert_close(&explicit, &superposed, 1e-9, &format!("{what} size {size}"));
                    let outcome = detector.verdict(&explicit, &window).unwrap();
                    assert_eq!(
                        detector
                            .verdict_superposed(&r, unit, size, &window)
                            .unwrap(),
                        outcome,
                        "{what} size {size}"
                    );
                    n_detected += usize::from(outcome.is_detected());
                    n_judged += 1;
                }
            };
        for k in 0..N_OUTPUTS {
            let unit = run(&zero_u, &step(n, N_OUTPUTS, k, onset, 1.0));
            check(format!("{name}: sensor {k}"), &unit, &|size| {
                run(&u, &(&y + step(n, N_OUTPUTS, k, onset, size)))
            });
        }
        for l in 0..N_INPUTS {
            let unit = run(&step(n, N_INPUTS, l, onset, 1.0), &zero_y);
            check(format!("{name}: input {l}"), &unit, &|size| {
                run(&(&u + step(n, N_INPUTS, l, onset, size)), &y)
            });
        }
        println!("superposition {name}: {n_detected} of {n_judged} faulty runs detected");
        // The sizes straddle the detection limit, so the verdict comparison is not vacuous.
        assert!(
            n_detected > 0 && n_detected < n_judged,
            "{name}: {n_detected}/{n_judged}"
        );
    }
}

/// Residuals of `generator` on normalised `data`, in percent of the raw output means
/// (decision 6).
fn residuals_pct(
    norm: &Normalisation,
    generator: &ResidualGenerator,
    data: &IoData,
) -> DMatrix<f64> {
    let r = generator.run(data.inputs(), data.outputs()).unwrap();
    norm.residuals_pct_of_mean(&r).unwrap()
}

/// Per-output mean of `r_k^2` over the samples of `region` that are at least [`SETTLE`] samples
/// after each entry into it (the start of the record counts as an entry).
fn region_mse(r: &DMatrix<f64>, labels: &[usize], region: usize) -> Vec<f64> {
    let mut entry = 0;
    let mut sums = vec![0.0; r.ncols()];
    let mut count = 0;
    for t in 0..labels.len() {
        if t > 0 && labels[t] != labels[t - 1] {
            entry = t;
        }
        if labels[t] == region && t >= entry + SETTLE {
            for (k, s) in sums.iter_mut().enumerate() {
                *s += r[(t, k)] * r[(t, k)];
            }
            count += 1;
        }
    }
    sums.iter().map(|s| s / count as f64).collect()
}

/// Samples per record of the minimal detectable fault study, fault onset and horizon.
const MDF_LEN: usize = 520;
const MDF_ONSET: usize = 300;
const MDF_HORIZON: usize = 200;
/// Calibration records (the API minimum for `P_fa = 0.01`) and noise seeds (decision 8 minimum).
const N_CAL: usize = 300;
const N_SEEDS: usize = 20;

/// method.md §7 T13 end to end on the simulated three-region plant: FCM clusters and the
/// regional PEM identify the model, it is realised, `E*` is selected by the H2 ratio criterion,
/// and the three designs run on fresh records:
/// - Table 1: in the matched region (the region whose `E` is `E*`) the `decoupled` mean square is
///   at most the `classical` and the `dead_beat` one on every output, and within 10 % of the
///   innovation variance (`r = d`);
/// - the paper's max-based thresholds (κ = 0.1, one calibration record as long as the validation
///   records) give a per-sample false-alarm rate below 1e-3 on 20 fault-free validation records;
/// - the minimal detectable sensor fault (Monte Carlo thresholds from 300 records, 20 seeds,
///   superposition fast path) is found at noise scale 1 and grows when the noise std triples, for
///   every design and output (by a factor between 2.5 and 3.5: the residuals are linear and the
///   model mismatch is small); the fast path equals raw-unit injection followed by normalisation.
#[test]
fn t13_end_to_end_table_1_false_alarms_and_minimal_detectable_faults() {
    let id = identified();
    let norm = &id.norm;
    let sys = realise(&id.fit.model).unwrap();
    let faults = FaultDirections::all(&sys, InputFaultKind::Actuator);
    let selection = select_optimal_e(&sys, &faults, &SelectConfig::h2_max()).unwrap();
    for (idx, candidate) in selection.candidates.iter().enumerate() {
        println!(
            "T13 candidate {:?}: J_H2 = {:?}",
            candidate.id,
            selection.j(idx)
        );
    }
    let CandidateId::Region(matched) = selection.chosen_candidate().unwrap().id else {
        panic!("E* is not a region's E: {:?}", selection.chosen_candidate())
    };
    let gens = designs(&sys, selection.e_star().unwrap());
    let t0 = gens
        .iter()
        .map(|(_, g)| g.transient_samples().unwrap())
        .max()
        .unwrap();
    let idx_of = |name: &str| gens.iter().position(|(n, _)| *n == name).unwrap();
    let (cls, dec, db) = (
        idx_of("classical"),
        idx_of("decoupled"),
        idx_of("dead_beat"),
    );

    // Table 1 on a fresh validation record (seed 0 of the validation records below).
    let val_records: Vec<(Vec<usize>, IoData)> = (0..N_SEEDS as u64)
        .map(|s| {
            let rec = common::record(&VAL_SCHEDULE, 2001 + s, 1.0);
            (rec.labels, norm.apply(&rec.raw).unwrap())
        })
        .collect();
    let (val_labels, val_data) = &val_records[0];
    let mse: Vec<Vec<Vec<f64>>> = gens
        .iter()
        .map(|(_, g)| {
            let r = residuals_pct(norm, g, val_data);
            (0..N_REGIONS)
                .map(|i| region_mse(&r, val_labels, i))
                .collect()
        })
        .collect();
    for ((name, _), design_mse) in gens.iter().zip(&mse) {
        for (i, region_mse) in design_mse.iter().enumerate() {
            println!("T13 Table 1 {name:9} region {i}: MSE %² {region_mse:.5?}");
        }
    }
    let (mse_cls, mse_dec, mse_db) = (&mse[cls][matched], &mse[dec][matched], &mse[db][matched]);
    for (k, ((&c, &e), &b)) in mse_cls.iter().zip(mse_dec).zip(mse_db).enumerate() {
        assert!(
            e <= c && e <= b,
            "output {k}: decoupled {e}, classical {c}, dead_beat {b}"
        );
        let innovation_pct2 = common::LAMBDA[k] * (100.0 / norm.outputs()[k].mean).powi(2);
        assert!(
            (e / innovation_pct2 - 1.0).abs() < 0.1,
            "output {k}: decoupled MSE {e} vs innovation variance {innovation_pct2}"
        );
    }

    // False alarms with the paper's rule: one calibration record as long as each validation record.
    let cal = common::record(&VAL_SCHEDULE, 3001, 1.0);
    let cal_data = norm.apply(&cal.raw).unwrap();
    let window = Window::new(t0, cal_data.n_samples() - t0);
    for (name, g) in &gens {
        let thresholds =
            Thresholds::single_record(&residuals_pct(norm, g, &cal_data), window, 0.1).unwrap();
        let detector = Detector::new(thresholds, 1).unwrap();
        let (mut n_alarm_samples, mut n_alarmed_records) = (0, 0);
        for (_, data) in &val_records {
            let alarms = detector
                .alarms(&residuals_pct(norm, g, data), window)
                .unwrap();
            n_alarm_samples += alarms.n_alarm_samples();
            n_alarmed_records += usize::from(alarms.n_alarm_samples() > 0);
        }
        let far = n_alarm_samples as f64 / (N_SEEDS * window.len) as f64;
        println!(
            "T13 paper thresholds {name:9}: per-sample FAR {far:.2e}, {n_alarmed_records} of \
             {N_SEEDS} records with an alarm"
        );
        assert!(far < 1e-3, "{name}: per-sample false-alarm rate {far}");
    }

    // Minimal detectable sensor faults at two noise levels, in the matched region.
    let schedule = [(matched, MDF_LEN)];
    let run = RunWindow {
        inspect_start_idx: t0,
        onset_idx: MDF_ONSET,
        horizon_samples: MDF_HORIZON,
    };
    let cal_window = Window::new(t0, MDF_ONSET + MDF_HORIZON + 1 - t0);
    let pct_per_unit: Vec<f64> = (0..N_OUTPUTS)
        .map(|k| norm.output_pct_per_unit(k).unwrap())
        .collect();
    let zero_u = DMatrix::zeros(MDF_LEN, N_INPUTS);
    let units: Vec<Vec<DMatrix<f64>>> = gens
        .iter()
        .map(|(_, g)| {
            (0..N_OUTPUTS)
                .map(|k| {
                    let r = g.run(&zero_u, &step(MDF_LEN, N_OUTPUTS, k, MDF_ONSET, 1.0));
                    norm.residuals_pct_of_mean(&r.unwrap()).unwrap()
                })
                .collect()
        })
        .collect();
    let mut mdf = vec![vec![vec![f64::INFINITY; N_OUTPUTS]; gens.len()]; 2];
    for (level, noise_scale) in [1.0, 3.0].into_iter().enumerate() {
        let mut calibrations = vec![ThresholdCalibration::new(); gens.len()];
        for c in 0..N_CAL as u64 {
            let data = norm
                .apply(&common::record(&schedule, 10_000 + c, noise_scale).raw)
                .unwrap();
            for ((_, g), calibration) in gens.iter().zip(&mut calibrations) {
                calibration
                    .add_record(&residuals_pct(norm, g, &data), cal_window)
                    .unwrap();
            }
        }
        let test_raw: Vec<IoData> = (0..N_SEEDS as u64)
            .map(|s| common::record(&schedule, 20_000 + s, noise_scale).raw)
            .collect();
        for (d, (name, g)) in gens.iter().enumerate() {
            let thresholds = calibrations[d]
                .thresholds(&ThresholdRule::monte_carlo())
                .unwrap();
            let detector = Detector::new(thresholds, 1).unwrap();
            let fault_free: Vec<DMatrix<f64>> = test_raw
                .iter()
                .map(|raw| residuals_pct(norm, g, &norm.apply(raw).unwrap()))
                .collect();
            let n_pre_onset = fault_free
                .iter()
                .filter(|r| {
                    matches!(
                        detector.verdict(r, &run).unwrap(),
                        Outcome::PreOnsetAlarm { .. }
                    )
                })
                .count();
            for k in 0..N_OUTPUTS {
                let report =
                    minimal_detectable_fault(&MdfConfig::standard(N_SEEDS), |size_pct, seed| {
                        detector.verdict_superposed(
                            &fault_free[seed],
                            &units[d][k],
                            size_pct / pct_per_unit[k],
                            &run,
                        )
                    })
                    .unwrap();
                if let MdfAnswer::Detected { size_pct, .. } = report.answer {
                    mdf[level][d][k] = size_pct;
                }
                println!(
                    "T13 MDF {name:9} noise x{noise_scale} sensor {k}: {:?} ({} runs, {n_pre_onset} \
                     of {N_SEEDS} fault-free seeds alarm before the onset)",
                    report.answer, report.n_runs
                );
                // The fast path equals the explicit raw-unit injection at the answer's size.
                if level == 0 && k == 0 {
                    let size_pct = mdf[level][d][k];
                    let raw = &test_raw[0];
                    let bias = size_pct / 100.0 * norm.outputs()[k].mean.abs();
                    let faulty = IoData::unnamed(
                        raw.inputs().clone(),
                        raw.outputs() + step(MDF_LEN, N_OUTPUTS, k, MDF_ONSET, bias),
                        1.0,
                    )
                    .unwrap();
                    let explicit = residuals_pct(norm, g, &norm.apply(&faulty).unwrap());
                    let superposed =
                        superpose(&fault_free[0], &units[d][k], size_pct / pct_per_unit[k])
                            .unwrap();
                    assert_close(
                        &explicit,
                        &superposed,
                        1e-9,
                        &format!("{name}: raw injection"),
                    );
                    assert_eq!(
                        detector.verdict(&explicit, &run).unwrap(),
                        detector
                            .verdict_superposed(
                                &fault_free[0],
                                &units[d][k],
                                size_pct / pct_per_unit[k],
                                &run
                            )
                            .unwrap()
                    );
                }
            }
        }
    }
    for (d, (name, _)) in gens.iter().enumerate() {
        for (k, (&low, &high)) in mdf[0][d].iter().zip(&mdf[1][d]).enumerate() {
            assert!(
                low.is_finite(),
                "{name} sensor {k}: not detected at noise x1"
            );
            assert!(
                high > low,
                "{name} sensor {k}: MDF {low} % at noise x1, {high} % at x3"
            );
            // The residuals are linear and the model mismatch is small next to the noise, so
            // tripling the noise (same seeds) about triples the minimal detectable fault.
            let ratio = high / low;
            assert!(
                ratio > 2.5 && ratio < 3.5,
                "{name} sensor {k}: MDF ratio {ratio}"
            );
        }
    }
}
