//! Validation: the deserialised file ([`crate::spec::ScenarioToml`]) becomes a [`Scenario`] of
//! typed, range-checked values with every default resolved. One file per group of sections;
//! [`cross`] holds the rules that join sections, the plant's and fdd's own validation of the
//! settings a run builds, and the work limits.

mod cross;
pub(crate) mod detection;
mod faults;
pub(crate) mod isolation;
pub(crate) mod model;
mod plant;
mod records;
mod values;

use super::error::{Doc, Res};
use super::types::Scenario;
use crate::locate::KeyPath;
use crate::spec::{SCHEMA_VERSION, ScenarioToml};

/// Validates a whole deserialised scenario.
pub(crate) fn scenario(doc: &Doc<'_>, toml: ScenarioToml) -> Res<Scenario> {
    let root = KeyPath::root();
    if toml.schema_version != SCHEMA_VERSION {
        return Err(doc.err(
            &root.key("schema_version"),
            format!(
                "schema_version {} is not supported (this build reads {SCHEMA_VERSION})",
                toml.schema_version
            ),
        ));
    }
    doc.identifier(&root.key("name"), &toml.name)?;
    // Sections in the order of the schema (scenarios/README.md), so that the first problem
    // reported is the first in a file written in that order.
    let plant = plant::plant(doc, &root.key("plant"), toml.plant)?;
    let noise = plant::noise(doc, &root.key("noise"), toml.noise)?;
    let programme = plant::programme(doc, &root.key("programme"), toml.programme)?;
    let records = root.key("records");
    let identification_record = records::staircase(
        doc,
        &records.key("identification"),
        toml.records.identification,
    )?;
    let validation_record = match toml.records.validation {
        Some(rec) => records::staircase(doc, &records.key("validation"), rec)?,
        None => identification_record.clone(),
    };
    let calibration =
        records::calibration(doc, &records.key("calibration"), toml.records.calibration)?;
    let test = records::test(doc, &records.key("test"), toml.records.test)?;
    let clustering = model::clustering(doc, &root.key("clustering"), toml.clustering)?;
    let identification = model::identification(
        doc,
        &root.key("identification"),
        toml.identification,
        Some(identification_record.n_samples()),
        turbine::N_INPUTS,
    )?;
    let observers = model::observers(
        doc,
        &root.key("observers"),
        toml.observers,
        &identification,
        turbine::N_OUTPUTS,
    )?;
    let thresholds = detection::thresholds(doc, &root.key("thresholds"), toml.thresholds)?;
    let mdf = toml
        .mdf
        .map(|mdf| detection::mdf(doc, &root.key("mdf"), mdf))
        .transpose()?;
    let regimes = toml
        .regimes
        .map(|reg| detection::regimes(doc, &root.key("regimes"), reg, plant.process_noise.scale))
        .transpose()?;
    let detection = toml
        .detection
        .map(|det| detection::detection(doc, &root.key("detection"), det, mdf.as_ref()))
        .transpose()?;
    let isolation = toml
        .isolation
        .map(|iso| {
            let ctx = isolation::Context {
                test: &test,
                calibration: &calibration,
                thresholds: &thresholds,
                mdf: mdf.as_ref(),
            };
            isolation::isolation(doc, &root.key("isolation"), iso, &ctx)
        })
        .transpose()?;
    let faults = faults::faults(doc, &root.key("faults"), toml.faults, &test)?;
    let outputs = faults::outputs(doc, &root.key("outputs"), toml.outputs, &faults)?;
    let scenario = Scenario {
        name: toml.name,
        description: toml.description.unwrap_or_default(),
        seed: toml.seed,
        plant,
        noise,
        programme,
        identification_record,
        validation_record,
        calibration,
        test,
        clustering,
        identification,
        observers,
        thresholds,
        mdf,
        regimes,
        detection,
        isolation,
        faults,
        outputs,
    };
    cross::check(doc, &scenario)?;
    Ok(scenario)
}
