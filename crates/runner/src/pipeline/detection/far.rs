//! False alarms per hour: at every test load one fault-free measured record of `far_hours` (after
//! the observer transient), simulated once (open or closed loop, as the scenario runs) and shared by
//! every design and detector. Per design and detector, calibrated as in the protocol:
//!
//! - the renewal count of alarms (the detector restarts after each alarm, so each alarm is one
//!   event of a point process whose rate is `1 / ARL`), reported per hour with the exact Poisson
//!   95 % interval;
//! - the run cut into consecutive pieces as long as a test window, the detector restarted at each:
//!   the fraction of pieces with an alarm is a direct measure of the per-window `P_fa` the
//!   calibration targets (Wilson 95 % interval).

use anyhow::Context as _;
use fdd::evaluate::{Detect, Window};
use fdd::stats::{poisson_interval, wilson_interval};
use rayon::prelude::*;

use super::super::Progress;
use super::super::bench::Bench;
use super::super::records::{self, PlantRun, ProcessDraw, Realisation};
use super::detectors::Detectors;
use crate::design::Design;
use crate::results::{FarEntry, LoadFar};
use crate::scenario::{DetectionStudy, SAMPLE_SECS, Scenario};
use crate::seeds::{Stream, derive};

/// The seed index of the false-alarm-rate run of a load in the false-alarm streams (the
/// false-alarm seeds of step 4 use `0..F`).
const FAR_SEED_INDEX: u64 = u64::MAX;

/// The false alarms per hour of every load.
pub fn far(
    bench: &Bench<'_>,
    scn: &Scenario,
    study: &DetectionStudy,
    detectors: &Detectors,
    progress: &dyn Progress,
) -> anyhow::Result<Vec<LoadFar>> {
    let n_loads = scn.test.loads_pct.len();
    let ticker = progress.stage("detection: false alarms per hour", n_loads as u64);
    let mut out = Vec::with_capacity(n_loads);
    // One load at a time: a day of residuals is large.
    for l in 0..n_loads {
        out.push(load_far(bench, scn, study, detectors, l).with_context(|| {
            format!("false alarms per hour at {} % load", scn.test.loads_pct[l])
        })?);
        ticker.tick();
    }
    Ok(out)
}

fn load_far(
    bench: &Bench<'_>,
    scn: &Scenario,
    study: &DetectionStudy,
    detectors: &Detectors,
    l: usize,
) -> anyhow::Result<LoadFar> {
    let layout = bench.layout();
    let t0 = layout.t0_idx;
    let inspected = study.far_samples().max(1);
    let n_samples = t0 + inspected;
    let indices = [l as u64, FAR_SEED_INDEX];
    let ctx = bench.context();
    let record = match records::steady_record(
        scn,
        &ctx.setup,
        bench.sigmas(),
        n_samples,
        l,
        (
            Realisation::Test,
            ProcessDraw {
                scale: bench.process_scale(),
                stream: Stream::FalseAlarmProcess,
                indices: &indices,
            },
        ),
        &[],
        derive(scn.seed, Stream::FalseAlarmNoise, &indices),
    )? {
        PlantRun::Simulated(record) => record,
        PlantRun::Unphysical { t_secs, what } => {
            anyhow::bail!("the fault-free plant left its physical domain ({what} at {t_secs} s)")
        }
    };
    let hours = inspected as f64 * SAMPLE_SECS / 3600.0;
    let piece = layout.n_samples - t0;
    let window = Window::new(t0, inspected);
    let mut entries = Vec::new();
    for d in Design::ALL {
        let residuals = bench.ident().design(d).run_record(&record)?;
        let per_detector = detectors.per_design[d]
            .par_iter()
            .zip(&detectors.choices)
            .map(|(det, choice)| -> anyhow::Result<FarEntry> {
                let alarms = det.renewal_alarms(&residuals, window)?.len() as u64;
                let rate = poisson_interval(alarms, 0.95)?.rate(hours)?;
                let mut windows = 0_u64;
                let mut alarmed = 0_u64;
                let mut start = t0;
                while start + piece <= n_samples {
                    windows += 1;
                    if det
                        .first_alarm(&residuals, Window::new(start, piece))?
                        .is_some()
                    {
                        alarmed += 1;
                    }
                    start += piece;
                }
                let (low, high) = if windows > 0 {
                    let w = wilson_interval(alarmed, windows, 0.95)?;
                    (w.lower, w.upper)
                } else {
                    (0.0, 1.0)
                };
                Ok(FarEntry {
                    design: d.name().to_owned(),
                    detector: choice.name().to_owned(),
                    alarms,
                    per_hour: rate.rate,
                    per_hour_low: rate.lower,
                    per_hour_high: rate.upper,
                    windows,
                    alarmed_windows: alarmed,
                    window_p_fa_low: low,
                    window_p_fa_high: high,
                })
            })
            .collect::<anyhow::Result<Vec<_>>>()?;
        entries.extend(per_detector);
    }
    Ok(LoadFar {
        load_pct: scn.test.loads_pct[l],
        hours,
        entries,
    })
}
