//! The size sweeps of abrupt faults: for every design and `[mdf]` signal, runs at multiples of the
//! reference minimal detectable fault (the `threshold` detector's, worst load, so that every
//! detector faces the same faults) over every test load and seed; per detector the detection
//! probability with its Wilson 95 % interval, the delay distribution, and at 1x the ROC curve.
//!
//! **ROC protocol.** At threshold `h`, `P_fa(h)` is the fraction of the `C L` fault-free
//! calibration records whose statistic exceeds `h` somewhere in the inspected window (the
//! calibration distribution of decision 7), and `P_d(h)` the fraction of the 1x faulty runs whose
//! statistic exceeds `h` within the horizon after the onset (one pass per run gives its maxima:
//! [`fdd::evaluate::RunMaxima`]). The thresholds sweep the order statistics of the calibration
//! maxima at evenly spaced ranks, from the largest one down, between `h = +∞` (the point (0, 0)) and
//! `h = -∞` (the point (1, 1)),
//! so both coordinates grow monotonically; the area is by trapezoids.

use anyhow::Context as _;
use fdd::evaluate::{AnyDetector, Outcome, RunReduction};
use fdd::stats::{QuantileSummary, wilson_interval};
use rayon::prelude::*;

use super::super::Progress;
use super::super::bench::Bench;
use super::super::table2::TestSeeds;
use super::SIZE_MULTIPLES;
use super::detectors::Detectors;
use super::faulty::Group;
use crate::design::Design;
use crate::results::{DelayStats, DetectorSweep, ShapeMdf, SignalSweep, SummaryRow, SweepPoint};
use crate::scenario::{DetectionStudy, FaultShape, MdfSearch, SAMPLE_SECS, Scenario};

/// Outcomes of one task `(design, signal, load)`: `[multiple][seed]`, `None` for a failed plant
/// run, else one reduction per detector.
type TaskRuns = Vec<Vec<Option<Vec<RunReduction>>>>;

/// The sweeps of every design and signal whose reference MDF exists, and the summary rows
/// (without their false positive rates, which the long fault-free runs give).
pub fn sweeps(
    bench: &Bench<'_>,
    seeds: &TestSeeds,
    (scn, mdf, study): (&Scenario, &MdfSearch, &DetectionStudy),
    detectors: &Detectors,
    (abrupt, reference_k): (&ShapeMdf, usize),
    progress: &dyn Progress,
) -> anyhow::Result<(Vec<SignalSweep>, Vec<SummaryRow>)> {
    let n_loads = scn.test.loads_pct.len();
    let reference = |d: Design, s: usize| -> Option<f64> {
        abrupt
            .rows
            .get(reference_k)
            .and_then(|row| row[d].get(s))
            .and_then(|cell| cell.mdf_pct)
            .filter(|v| *v != 0.0)
    };
    let pairs: Vec<(Design, usize, f64)> = Design::ALL
        .iter()
        .flat_map(|&d| (0..mdf.signals.len()).filter_map(move |s| Some((d, s, reference(d, s)?))))
        .collect();
    let tasks: Vec<(usize, usize)> = (0..pairs.len())
        .flat_map(|p| (0..n_loads).map(move |l| (p, l)))
        .collect();
    let ticker = progress.stage("detection: size sweeps and ROC", tasks.len() as u64);
    let runs: Vec<TaskRuns> = tasks
        .par_iter()
        .map(|&(p, l)| {
            let (d, s, mdf_pct) = pairs[p];
            let sig = mdf.signals[s];
            let group = Group::new(
                bench,
                seeds,
                study,
                (FaultShape::Abrupt, sig, l),
                mdf_pct.signum(),
            )?;
            // [seed][multiple], then transposed.
            let per_seed = (0..scn.test.seeds)
                .map(|seed| seed_runs(&group, &detectors.per_design[d], d, mdf_pct.abs(), seed))
                .collect::<anyhow::Result<Vec<_>>>()
                .with_context(|| format!("size sweep of {} ({} design)", sig.name(), d.name()))?;
            let out: TaskRuns = (0..SIZE_MULTIPLES.len())
                .map(|m| {
                    per_seed
                        .iter()
                        .map(|runs| runs.get(m).cloned().flatten())
                        .collect()
                })
                .collect();
            ticker.tick();
            Ok(out)
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    drop(ticker);
    let summary = summary_rows(detectors, &pairs, &tasks, &runs)?;
    let sweeps = pairs
        .iter()
        .enumerate()
        .map(|(p, &(d, s, mdf_pct))| {
            let per_load: Vec<&TaskRuns> = tasks
                .iter()
                .zip(&runs)
                .filter(|((tp, _), _)| *tp == p)
                .map(|(_, r)| r)
                .collect();
            let per_detector = (0..detectors.choices.len())
                .map(|k| detector_sweep(detectors, study, d, k, mdf_pct, &per_load))
                .collect::<anyhow::Result<Vec<_>>>()?;
            Ok(SignalSweep {
                design: d.name().to_owned(),
                signal: mdf.signals[s].name().to_owned(),
                reference_mdf_pct: mdf_pct,
                detectors: per_detector,
            })
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    Ok((sweeps, summary))
}

/// Per design and detector: true positive rates and median latencies at 1x and 2x, pooled over
/// every signal, load and seed.
fn summary_rows(
    detectors: &Detectors,
    pairs: &[(Design, usize, f64)],
    tasks: &[(usize, usize)],
    runs: &[TaskRuns],
) -> anyhow::Result<Vec<SummaryRow>> {
    let at = |m: f64| SIZE_MULTIPLES.iter().position(|x| *x == m);
    let (one, two) = (at(1.0), at(2.0));
    let mut rows = Vec::new();
    for d in Design::ALL {
        for (k, choice) in detectors.choices.iter().enumerate() {
            let pooled = |m_idx: Option<usize>| -> anyhow::Result<(f64, u64, Option<f64>)> {
                let Some(m_idx) = m_idx else {
                    return Ok((f64::NAN, 0, None));
                };
                let reductions: Vec<RunReduction> = tasks
                    .iter()
                    .zip(runs)
                    .filter(|((p, _), _)| pairs.get(*p).is_some_and(|pair| pair.0 == d))
                    .filter_map(|(_, task)| task.get(m_idx))
                    .flatten()
                    .filter_map(|run| run.as_ref().and_then(|r| r.get(k)).copied())
                    .collect();
                let p = point(SIZE_MULTIPLES[m_idx], 0.0, &reductions)?;
                let tpr = if p.runs == 0 { f64::NAN } else { p.p_d };
                Ok((tpr, p.runs, p.delay.map(|delay| delay.median_secs)))
            };
            let (tpr_1x, runs_1x, median_latency_1x_secs) = pooled(one)?;
            let (tpr_2x, runs_2x, median_latency_2x_secs) = pooled(two)?;
            rows.push(SummaryRow {
                design: d.name().to_owned(),
                detector: choice.name().to_owned(),
                tpr_1x,
                runs_1x,
                median_latency_1x_secs,
                tpr_2x,
                runs_2x,
                median_latency_2x_secs,
                fpr: f64::NAN,
                fpr_low: f64::NAN,
                fpr_high: f64::NAN,
                fpr_windows: 0,
            });
        }
    }
    Ok(rows)
}

/// The runs of one seed at every multiple of `mdf_abs` (the superposition fast path when the
/// group has one: the pre-onset part once per detector).
fn seed_runs(
    group: &Group<'_>,
    detectors: &[AnyDetector],
    d: Design,
    mdf_abs: f64,
    seed: usize,
) -> anyhow::Result<Vec<Option<Vec<RunReduction>>>> {
    let fast = detectors
        .iter()
        .map(|det| group.superposed(d, det, seed))
        .collect::<anyhow::Result<Option<Vec<_>>>>()?;
    SIZE_MULTIPLES
        .iter()
        .map(|m| {
            let size = m * mdf_abs;
            match &fast {
                Some(fast) => fast
                    .iter()
                    .map(|sp| Ok(sp.reduce(group.scale(size))?))
                    .collect::<anyhow::Result<Vec<_>>>()
                    .map(Some),
                None => group.reduce(d, detectors, size, seed),
            }
        })
        .collect()
}

/// The sweep of detector `k` of design `d` over the runs of every load.
fn detector_sweep(
    detectors: &Detectors,
    study: &DetectionStudy,
    d: Design,
    k: usize,
    mdf_pct: f64,
    per_load: &[&TaskRuns],
) -> anyhow::Result<DetectorSweep> {
    let mut points = Vec::with_capacity(SIZE_MULTIPLES.len());
    let mut roc = Vec::new();
    for (m_idx, &multiple) in SIZE_MULTIPLES.iter().enumerate() {
        let reductions: Vec<RunReduction> = per_load
            .iter()
            .filter_map(|task| task.get(m_idx))
            .flatten()
            .filter_map(|run| run.as_ref().and_then(|r| r.get(k)).copied())
            .collect();
        points.push(point(multiple, multiple * mdf_pct, &reductions)?);
        if multiple == 1.0 {
            let calibration = detectors.maxima[d].get(k).map_or(&[][..], Vec::as_slice);
            let horizon: Vec<f64> = reductions.iter().map(|r| r.maxima.horizon).collect();
            roc = roc_curve(calibration, &horizon, study.roc_points);
        }
    }
    Ok(DetectorSweep {
        detector: detectors.choices[k].name().to_owned(),
        points,
        auc: auc(&roc),
        roc,
    })
}

/// The statistics of the runs at one size.
fn point(multiple: f64, size_pct: f64, runs: &[RunReduction]) -> anyhow::Result<SweepPoint> {
    let n = runs.len() as u64;
    let delays: Vec<f64> = runs
        .iter()
        .filter_map(|r| match r.outcome {
            Outcome::Detected { delay_samples } => Some(delay_samples as f64 * SAMPLE_SECS),
            _ => None,
        })
        .collect();
    let pre_onset = runs
        .iter()
        .filter(|r| matches!(r.outcome, Outcome::PreOnsetAlarm { .. }))
        .count() as u64;
    let detected = delays.len() as u64;
    let (p_d, low, high) = if n == 0 {
        (0.0, 0.0, 1.0)
    } else {
        let w = wilson_interval(detected, n, 0.95)?;
        (w.estimate, w.lower, w.upper)
    };
    let delay = if delays.is_empty() {
        None
    } else {
        let q = QuantileSummary::new(&delays)?;
        Some(DelayStats {
            median_secs: q.median,
            p90_secs: q.p90,
            max_secs: delays.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        })
    };
    Ok(SweepPoint {
        multiple,
        size_pct,
        runs: n,
        detected,
        pre_onset,
        p_d,
        p_d_low: low,
        p_d_high: high,
        delay,
    })
}

/// The ROC curve of `n_points` thresholds (see the module docs): `calibration` holds the sorted
/// calibration maxima, `horizon` the faulty runs' maxima within the horizon. Empty when either
/// is.
#[must_use]
pub fn roc_curve(calibration: &[f64], horizon: &[f64], n_points: usize) -> Vec<[f64; 2]> {
    let c = calibration.len();
    if c == 0 || horizon.is_empty() || n_points < 2 {
        return Vec::new();
    }
    let fraction_above = |values: &[f64], h: f64| {
        values.iter().filter(|v| **v > h).count() as f64 / values.len() as f64
    };
    let last = n_points - 1;
    (0..n_points)
        .map(|j| {
            let h = match j {
                0 => f64::INFINITY,
                j if j == last => f64::NEG_INFINITY,
                // Rank from the top: (j - 1) / (last - 1) of the way down the sorted maxima, the
                // first finite threshold being the largest calibration maximum (P_fa = 0).
                j => {
                    let from_top = ((j - 1) * c) / (last - 1);
                    calibration
                        .get(c.saturating_sub(1 + from_top).min(c - 1))
                        .copied()
                        .unwrap_or(f64::NEG_INFINITY)
                }
            };
            [fraction_above(calibration, h), fraction_above(horizon, h)]
        })
        .collect()
}

/// The area under a ROC curve by trapezoids (NaN for an empty curve).
#[must_use]
pub fn auc(curve: &[[f64; 2]]) -> f64 {
    if curve.is_empty() {
        return f64::NAN;
    }
    curve
        .windows(2)
        .map(|w| match w {
            [a, b] => (b[0] - a[0]) * 0.5 * (a[1] + b[1]),
            _ => 0.0,
        })
        .sum()
}

#[cfg(test)]
mod tests {
    use fdd::evaluate::RunMaxima;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    use super::*;

    fn run(pre_onset: f64, horizon: f64, outcome: Outcome) -> RunReduction {
        RunReduction {
            maxima: RunMaxima { pre_onset, horizon },
            outcome,
        }
    }

    #[test]
    fn roc_curves_are_monotone_from_origin_to_one_one() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for shift in [0.0, 0.5, 2.0, -1.0] {
            let mut calibration: Vec<f64> = (0..200).map(|_| rng.random_range(0.0..1.0)).collect();
            calibration.sort_by(f64::total_cmp);
            let horizon: Vec<f64> = (0..60)
                .map(|_| rng.random_range(0.0..1.0) + shift)
                .collect();
            for n_points in [20, 41, 333] {
                let curve = roc_curve(&calibration, &horizon, n_points);
                assert_eq!(curve.len(), n_points);
                assert_eq!(curve.first(), Some(&[0.0, 0.0]));
                assert_eq!(curve.last(), Some(&[1.0, 1.0]));
                for w in curve.windows(2) {
                    assert!(w[1][0] >= w[0][0] && w[1][1] >= w[0][1], "{w:?}");
                }
                let area = auc(&curve);
                assert!((0.0..=1.0).contains(&area), "{area}");
            }
        }
        assert!(roc_curve(&[], &[1.0], 20).is_empty());
        assert!(auc(&[]).is_nan());
    }

    #[test]
    fn auc_is_one_half_on_the_diagonal_and_one_for_separated_classes() {
        let diagonal: Vec<[f64; 2]> = (0..=10).map(|k| [k as f64 / 10.0; 2]).collect();
        assert!((auc(&diagonal) - 0.5).abs() < 1e-12);
        // Every faulty maximum above every calibration maximum: P_d = 1 already at the first
        // finite threshold, the largest calibration maximum (P_fa = 0).
        let calibration: Vec<f64> = (0..100).map(f64::from).collect();
        let horizon = vec![1000.0; 30];
        let curve = roc_curve(&calibration, &horizon, 21);
        assert_eq!(curve[1], [0.0, 1.0]);
        assert!((auc(&curve) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn sweep_points_count_outcomes_and_their_wilson_band_contains_the_estimate() {
        let runs: Vec<RunReduction> = (0..40)
            .map(|k| match k % 4 {
                0 => run(
                    0.1,
                    0.2,
                    Outcome::Missed {
                        inspected_samples: 10,
                    },
                ),
                1 => run(2.0, 3.0, Outcome::PreOnsetAlarm { alarm_idx: 3 }),
                _ => run(0.1, 5.0, Outcome::Detected { delay_samples: k }),
            })
            .collect();
        let p = point(1.0, 2.5, &runs).unwrap();
        assert_eq!((p.runs, p.detected, p.pre_onset), (40, 20, 10));
        assert!((p.p_d - 0.5).abs() < 1e-12);
        assert!(p.p_d_low < p.p_d && p.p_d < p.p_d_high);
        let delay = p.delay.unwrap();
        // Delays 2, 3, 6, 7, ..., 38, 39 samples of 0.1 s.
        assert!((delay.max_secs - 3.9).abs() < 1e-9);
        assert!(delay.median_secs <= delay.p90_secs && delay.p90_secs <= delay.max_secs);
        for detected in [0, 1, 39, 40] {
            let runs: Vec<RunReduction> = (0..40)
                .map(|k| {
                    if k < detected {
                        run(0.0, 1.0, Outcome::Detected { delay_samples: 1 })
                    } else {
                        run(
                            0.0,
                            0.0,
                            Outcome::Missed {
                                inspected_samples: 1,
                            },
                        )
                    }
                })
                .collect();
            let p = point(1.0, 1.0, &runs).unwrap();
            assert!(p.p_d_low <= p.p_d && p.p_d <= p.p_d_high, "{p:?}");
        }
    }
}
