//! The `glr` isolator of the run's `models.json` (issue 13): the main cell's model file gets the
//! isolator `gtfdd identify` would calibrate, so that a model identified by a simulated run and
//! reused with `gtfdd diagnose --model models.json` can isolate.
//!
//! It is calibrated by the measured-data mode's own code ([`crate::measured::isolation::calibrate_model`]:
//! hypotheses a bias on each input, then on each output sensor, sized in the channel's unit;
//! the model's signatures; the noise model over `[T0, N)` of every record; margin and variance
//! inflation on disjoint windows opened by a pseudo-alarm at `T0 + D + j (D + L)`), with the
//! scenario's `[isolation]` settings ([`DataIsolation::of_scenario`]), on the run's own
//! fault-free data: the residuals of the first `[isolation].calibration_seeds` Monte Carlo
//! calibration records of every test load (the records the thresholds were calibrated on, kept
//! by [`crate::pipeline::calibrate::calibrate_keeping`], load-major then seed).
//!
//! Every calibration record holds at least one window (`D + L` is at most the horizon) and the
//! scenario's validation asks for `calibration_seeds x margin_alpha >= 1/2`, so a valid scenario
//! always gives the `⌈0.5 / α⌉` windows the margin needs; the note for too few windows is a
//! safeguard.
//!
//! This isolator is not the one the isolation study scores ([`super::setup`]): that one is per
//! test load (the operating point is known), with measured actuator signatures and one window per
//! record at the onset sample; a model file has one isolator per design for every operating
//! point, as from measured data.

use crate::measured::columns::DataIsolation;
use crate::measured::isolation::{self as measured_isolation, WindowSource};
use crate::pipeline::calibrate::KeptRecords;
use crate::pipeline::model::Identified;
use crate::results::ModelFile;
use crate::scenario::{IsolationScheme, Scenario};

/// The calibration records, as a message about too few windows names them.
const CALIBRATION_RECORDS: WindowSource<'static> = WindowSource {
    data: "the fault-free calibration records (isolation.calibration_seeds per test load)",
    more: "more isolation.calibration_seeds (and records.calibration.seeds)",
};

/// The calibration seeds per test load whose residuals the `models.json` isolator needs: the
/// `[isolation].calibration_seeds` with the `glr` scheme, 0 without it.
#[must_use]
pub fn kept_seeds(scn: &Scenario) -> usize {
    scn.isolation
        .as_ref()
        .filter(|iso| iso.schemes.contains(&IsolationScheme::Glr))
        .map_or(0, |iso| iso.calibration_seeds)
}

/// Calibrates `model.isolation` on the `kept` calibration residuals (of [`kept_seeds`] seeds per
/// load, first inspected sample `t0`) when the scenario has `[isolation]` with the `glr` scheme;
/// otherwise, or when the records give fewer windows than the margin needs, leaves it `None`
/// and returns why.
///
/// # Errors
/// On a calibration failure (naming the design).
pub fn calibrate(
    model: &mut ModelFile,
    ident: &Identified,
    kept: &KeptRecords,
    t0: usize,
    scn: &Scenario,
) -> anyhow::Result<Option<String>> {
    let Some(iso) = &scn.isolation else {
        return Ok(Some(
            "not calibrated: the scenario has no [isolation]".to_owned(),
        ));
    };
    if !iso.schemes.contains(&IsolationScheme::Glr) {
        return Ok(Some(
            "not calibrated: [isolation] schemes does not include `glr`".to_owned(),
        ));
    }
    let settings = DataIsolation::of_scenario(iso);
    let note = measured_isolation::calibrate_model(
        model,
        ident,
        kept,
        t0,
        &settings,
        &CALIBRATION_RECORDS,
    )?;
    Ok(note.map(|message| {
        format!(
            "not calibrated: {}",
            message.trim_start_matches("isolation: ")
        )
    }))
}
