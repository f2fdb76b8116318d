//! The `[detection]` study of issue 15 on the main cell: every detector of `fdd::evaluate`
//! calibrated to the same per-window false-alarm target (`detectors`), the minimal detectable
//! fault of every fault shape, detector, design and signal (`search`), the size sweeps at
//! multiples of the reference MDF with P_d, Wilson bands, delays and ROC curves (`sweep`), and the
//! false alarms per hour over a long fault-free run per test load (`far`). Faulty runs come from
//! `faulty` (superposition wherever the plant is linear in the fault).

pub mod detectors;
pub mod far;
pub mod faulty;
pub mod search;
pub mod sweep;

use anyhow::Context as _;
use fdd::evaluate::Detect;

use super::bench::Bench;
use super::calibrate::Calibrated;
use super::table2::TestSeeds;
use super::{Progress, Timings};
use crate::design::PerDesign;
use crate::results::{DetectionResults, DetectorThreshold, StageTime};
use crate::scenario::{DetectorChoice, FaultShape, Scenario};

/// Multiples of the reference MDF at which the size sweeps run (1x gives the ROC curves; 1x and
/// 2x the summary table).
pub const SIZE_MULTIPLES: [f64; 6] = [0.5, 0.75, 1.0, 1.5, 2.0, 3.0];

/// The study, when the scenario asks for it, and the wall times of its stages.
pub fn study(
    bench: &Bench<'_>,
    scn: &Scenario,
    calibrated: &Calibrated,
    progress: &dyn Progress,
) -> anyhow::Result<(Option<DetectionResults>, Vec<StageTime>)> {
    let (Some(study), Some(mdf)) = (&scn.detection, &scn.mdf) else {
        return Ok((None, Vec::new()));
    };
    let mut clock = Timings::counting(&bench.context().setup);
    let detectors = clock
        .time("detection: calibration", || {
            detectors::calibrate(bench, scn, study, calibrated, progress)
        })
        .context("calibrating the detectors")?;
    let seeds = TestSeeds::new(bench, scn)?;
    let mut shapes = Vec::with_capacity(study.shapes.len());
    for &shape in &study.shapes {
        shapes.push(
            clock.time(&format!("detection: {} searches", shape.name()), || {
                search::shape_mdf(
                    bench,
                    &seeds,
                    (scn, mdf, study),
                    &detectors,
                    shape,
                    progress,
                )
            })?,
        );
    }
    let reference_k = detectors.index(DetectorChoice::Threshold).unwrap_or(0);
    let abrupt_idx = study
        .shapes
        .iter()
        .position(|s| *s == FaultShape::Abrupt)
        .context("the study has no abrupt shape")?;
    let (sweeps, mut summary) = clock.time("detection: size sweeps and ROC", || {
        sweep::sweeps(
            bench,
            &seeds,
            (scn, mdf, study),
            &detectors,
            (&shapes[abrupt_idx], reference_k),
            progress,
        )
    })?;
    drop(seeds);
    let far = clock.time("detection: false alarms per hour", || {
        far::far(bench, scn, study, &detectors, progress)
    })?;
    for row in &mut summary {
        let (windows, alarmed) = far
            .iter()
            .flat_map(|load| &load.entries)
            .filter(|e| e.design == row.design && e.detector == row.detector)
            .fold((0, 0), |(w, a), e| (w + e.windows, a + e.alarmed_windows));
        if windows > 0 {
            let w = fdd::stats::wilson_interval(alarmed, windows, 0.95)?;
            row.fpr = w.estimate;
            row.fpr_low = w.lower;
            row.fpr_high = w.upper;
            row.fpr_windows = windows;
        }
    }
    let thresholds = detectors
        .choices
        .iter()
        .enumerate()
        .map(|(k, choice)| DetectorThreshold {
            detector: choice.name().to_owned(),
            h: PerDesign::from_fn(|d| {
                detectors.per_design[d]
                    .get(k)
                    .and_then(Detect::threshold)
                    .unwrap_or(f64::NAN)
            }),
        })
        .collect();
    let results = DetectionResults {
        detectors: detectors
            .choices
            .iter()
            .map(|c| c.name().to_owned())
            .collect(),
        signals: mdf.signals.clone(),
        loads_pct: scn.test.loads_pct.clone(),
        p_fa_target: scn.thresholds.false_alarm_probability,
        kappa: scn.thresholds.kappa,
        calibration_records: calibrated.summaries.classical.len(),
        closed_loop: !bench.is_open_loop(),
        thresholds,
        mdf: shapes,
        multiples: SIZE_MULTIPLES.to_vec(),
        sweeps,
        far,
        summary,
    };
    Ok((Some(results), clock.0))
}
