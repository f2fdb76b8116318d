//! `gtfdd simulate`: any record a run uses, simulated through the run's own recipes
//! ([`crate::pipeline::records`]) and written as CSV.
//!
//! The identification and validation records are the run's (their noise streams have no seed
//! index). A calibration, test or false-alarm record is a steady record at a test load, with the
//! run's excitation realisation and noise stream and seed; its length is the run's test layout,
//! which lengthens the transient to the slowest observer (method.md §5), so the model is
//! identified first, as the run does. A test record may carry a `[[faults]]` entry at one of its
//! sizes, placed as the run places it (onset `T0 + onset_secs`). Options that do not select a
//! record of the run are refused.

use std::cell::RefCell;
use std::path::Path;

use anyhow::Context as _;
use turbine::{FaultTarget, Record, ResolvedFault, Signal};

use crate::faults;
use crate::measured::columns::SIMULATE_TIME_COLUMN;
use crate::output::write_atomic;
use crate::pipeline::records::{self, PlantRun, ProcessDraw, Scales, SteadyId};
use crate::pipeline::{self, Context, model};
use crate::results::Layout;
use crate::scenario::Scenario;

/// Which kind of record of a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RecordKind {
    /// The identification record.
    Identification,
    /// The validation record (Table 1).
    Validation,
    /// A calibration seed (thresholds).
    Calibration,
    /// A test seed (fault runs, Table 2), fault-free or with a `[[faults]]` entry.
    Test,
    /// A false-alarm seed.
    FalseAlarm,
}

impl RecordKind {
    /// Name on the command line.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            RecordKind::Identification => "identification",
            RecordKind::Validation => "validation",
            RecordKind::Calibration => "calibration",
            RecordKind::Test => "test",
            RecordKind::FalseAlarm => "false-alarm",
        }
    }
}

/// The options of `gtfdd simulate`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RecordRequest {
    /// The kind of record (identification when `None`).
    pub kind: Option<RecordKind>,
    /// `--load-pct`: the test load (steady records).
    pub load_pct: Option<f64>,
    /// `--seed-idx`: the seed index within the record's noise stream (steady records).
    pub seed_idx: Option<usize>,
    /// `--fault`: a `[[faults]]` entry (test records).
    pub fault: Option<String>,
    /// `--size-idx`: which size of the fault (sweeps).
    pub size_idx: Option<usize>,
    /// `--noise-scale`: the cell of the run (1, or a `[regimes]` noise scale).
    pub noise_scale: Option<f64>,
    /// `--process-scale`: the cell of the run (`[plant.process_noise].scale`, or a `[regimes]`
    /// process scale).
    pub process_scale: Option<f64>,
}

/// A simulated record and the faults it carries (named).
#[derive(Debug, Clone)]
pub struct Exported {
    /// The record.
    pub record: Record,
    /// The `[[faults]]` entries it carries, with the plant fault.
    pub faults: Vec<(String, ResolvedFault)>,
}

fn refuse(option: &str, kind: RecordKind, why: &str) -> anyhow::Error {
    anyhow::anyhow!(
        "{option} does not apply to the {} record: {why}",
        kind.name()
    )
}

/// The records of one scenario's run: the plant and the reference means once, and the test
/// layout of each cell once it is needed (it needs the model identified at the cell's scales).
pub struct Simulator<'s> {
    ctx: Context<'s>,
    layouts: RefCell<Vec<((u64, u64), Layout)>>,
}

impl<'s> Simulator<'s> {
    /// The plant and reference means of `scn`.
    ///
    /// # Errors
    /// When the plant cannot be built or the reference record fails.
    pub fn new(scn: &'s Scenario) -> anyhow::Result<Self> {
        Ok(Self {
            ctx: Context::new(scn)?,
            layouts: RefCell::new(Vec::new()),
        })
    }

    /// The run's context (plant and means).
    #[must_use]
    pub fn context(&self) -> &Context<'s> {
        &self.ctx
    }

    /// The test layout of the cell at `scales`, identifying its model on first use.
    ///
    /// # Errors
    /// When identification fails.
    pub fn layout(&self, scales: Scales) -> anyhow::Result<Layout> {
        let key = (scales.noise.to_bits(), scales.process.to_bits());
        let known = self
            .layouts
            .borrow()
            .iter()
            .find(|(bits, _)| *bits == key)
            .map(|(_, layout)| *layout);
        if let Some(layout) = known {
            return Ok(layout);
        }
        let (ident, _, _) = model::identify(self.ctx.scn, &self.ctx.setup, scales)
            .context("identifying the model for the test layout")?;
        let layout = pipeline::layout(self.ctx.scn, &ident)?;
        self.layouts.borrow_mut().push((key, layout));
        Ok(layout)
    }

    /// The record of the run selected by `request`.
    ///
    /// # Errors
    /// When an option does not apply to the record or names nothing of the run (a load that is not a
    /// test load, a seed index beyond the run's seeds, an unknown fault, a size the fault does not
    /// have, a noise scale the run does not use), and on simulation failures (a plant that leaves
    /// its domain is reported: the run counts such a record as failed).
    pub fn record(&self, request: &RecordRequest) -> anyhow::Result<Exported> {
        let scn = self.ctx.scn;
        let kind = request.kind.unwrap_or(RecordKind::Identification);
        let noise_scale = request.noise_scale.unwrap_or(1.0);
        let process_scale = request
            .process_scale
            .unwrap_or(scn.plant.process_noise.scale);
        let plan = pipeline::plan(scn);
        let cell = plan
            .iter()
            .find(|c| c.is(noise_scale, process_scale))
            .with_context(|| {
                let cells: Vec<String> = plan
                    .iter()
                    .map(|c| format!("(noise {}, process {})", c.noise_scale, c.process_scale))
                    .collect();
                format!(
                    "--noise-scale {noise_scale} --process-scale {process_scale}: the run has no such cell; its cells are {}",
                    cells.join(", ")
                )
            })?;
        let (scales, main) = (
            Scales {
                noise: cell.noise_scale,
                process: cell.process_scale,
            },
            cell.main,
        );
        if request.fault.is_none() && request.size_idx.is_some() {
            anyhow::bail!("--size-idx selects a size of --fault, which is not given");
        }
        let ctx = &self.ctx;
        match kind {
            RecordKind::Identification | RecordKind::Validation => {
                let why = "the run simulates it once, with no load, seed index or fault";
                for (given, option) in [
                    (request.load_pct.is_some(), "--load-pct"),
                    (request.seed_idx.is_some(), "--seed-idx"),
                    (request.fault.is_some(), "--fault"),
                ] {
                    if given {
                        return Err(refuse(option, kind, why));
                    }
                }
                let record = if kind == RecordKind::Identification {
                    records::identification(scn, &ctx.setup, scales)?
                } else {
                    records::validation(scn, &ctx.setup, scales)?
                };
                Ok(Exported {
                    record,
                    faults: Vec::new(),
                })
            }
            RecordKind::Calibration | RecordKind::FalseAlarm | RecordKind::Test => {
                self.steady(scales, main, kind, request)
            }
        }
    }

    /// A calibration, false-alarm or test record.
    fn steady(
        &self,
        scales: Scales,
        main: bool,
        kind: RecordKind,
        request: &RecordRequest,
    ) -> anyhow::Result<Exported> {
        let ctx = &self.ctx;
        let scn = ctx.scn;
        let fault = match (&request.fault, kind) {
            (None, _) => None,
            (Some(_), RecordKind::Calibration | RecordKind::FalseAlarm) => {
                return Err(refuse(
                    "--fault",
                    kind,
                    "the run's calibration and false-alarm records are fault-free",
                ));
            }
            (Some(name), _) => {
                if !main {
                    anyhow::bail!(
                        "--fault with --noise-scale {} --process-scale {}: the run's explicit fault runs are in the main cell only",
                        scales.noise,
                        scales.process
                    );
                }
                Some(
                    scn.faults
                        .iter()
                        .find(|f| &f.name == name)
                        .with_context(|| {
                            let known: Vec<&str> =
                                scn.faults.iter().map(|f| f.name.as_str()).collect();
                            format!(
                                "the scenario has no fault named `{name}` (known: {})",
                                if known.is_empty() {
                                    "none".to_owned()
                                } else {
                                    known.join(", ")
                                }
                            )
                        })?,
                )
            }
        };
        let loads = &scn.test.loads_pct;
        let load_idx = match (request.load_pct, fault) {
            (Some(load), Some(f)) if (load - f.load_pct).abs() > 1e-9 => anyhow::bail!(
                "--load-pct {load} does not apply to fault `{}`: the run runs it at {} % load",
                f.name,
                f.load_pct
            ),
            (_, Some(f)) => loads.iter().position(|l| (l - f.load_pct).abs() < 1e-9),
            (Some(load), None) => loads.iter().position(|l| (l - load).abs() < 1e-9),
            (None, None) => Some(0),
        }
        .with_context(|| {
            format!(
                "--load-pct {}: the run's test loads are {loads:?} %",
                request.load_pct.unwrap_or(f64::NAN)
            )
        })?;
        let seed_idx = request.seed_idx.unwrap_or(0);
        let (id, n_seeds, what) = match kind {
            RecordKind::Calibration => (
                SteadyId::calibration(scn, load_idx, seed_idx),
                scn.calibration.seeds,
                "records.calibration.seeds",
            ),
            RecordKind::FalseAlarm => (
                SteadyId::false_alarm(load_idx, seed_idx),
                scn.test.false_alarm_seeds,
                "records.test.false_alarm_seeds",
            ),
            _ => (
                SteadyId::test(load_idx, seed_idx),
                scn.test.seeds,
                "records.test.seeds",
            ),
        };
        if seed_idx >= n_seeds {
            anyhow::bail!(
                "--seed-idx {seed_idx}: the run's {} records have seed indices 0 to {} ({what} = {n_seeds})",
                kind.name(),
                n_seeds.saturating_sub(1)
            );
        }
        let layout = self.layout(scales)?;
        let mut named = Vec::new();
        if let Some(f) = fault {
            let sizes = faults::sizes(f);
            let size_idx = request.size_idx.unwrap_or(0);
            let size = sizes.get(size_idx).copied().with_context(|| {
                format!(
                    "--size-idx {size_idx}: fault `{}` has {} size(s), indices 0 to {}",
                    f.name,
                    sizes.len(),
                    sizes.len().saturating_sub(1)
                )
            })?;
            let (_, resolved) = records::explicit_fault(f, size, &layout, &ctx.means)?;
            named.push((f.name.clone(), resolved));
        }
        let sigmas = ctx.setup.noise(&scn.noise, scales.noise)?;
        let plant_faults: Vec<ResolvedFault> = named.iter().map(|(_, f)| *f).collect();
        match records::steady_record(
            scn,
            &ctx.setup,
            &sigmas,
            layout.n_samples,
            id.load_idx,
            (
                id.realisation,
                ProcessDraw {
                    scale: scales.process,
                    stream: id.noise.process_of(),
                    indices: &id.noise_indices(),
                },
            ),
            &plant_faults,
            id.noise_seed(scn.seed),
        )? {
            PlantRun::Simulated(record) => Ok(Exported {
                record,
                faults: named,
            }),
            PlantRun::Unphysical { t_secs, what } => anyhow::bail!(
                "the plant leaves its physical domain at {t_secs} s ({}): the run counts this record as failed",
                records::failure_name(&what)
            ),
        }
    }
}

/// The record of the run selected by `request` (see [`Simulator::record`]).
///
/// # Errors
/// As [`Simulator::record`].
pub fn simulate_record(scn: &Scenario, request: &RecordRequest) -> anyhow::Result<Exported> {
    Simulator::new(scn)?.record(request)
}

/// `gtfdd simulate`: simulates the record `request` selects and writes it as CSV.
///
/// # Errors
/// As [`simulate_record`], and when the file cannot be written.
pub fn simulate_csv(path: &Path, csv_path: &Path, request: &RecordRequest) -> anyhow::Result<()> {
    let scn = super::load(path)?;
    let exported = simulate_record(&scn, request)?;
    write_atomic(csv_path, &record_csv(&exported)?)
        .with_context(|| format!("writing {}", csv_path.display()))
}

/// The value each fault adds to its signal at every sample: the faulty minus the healthy value
/// (0 where inactive), SI units of the signal. The healthy value is the noise-free one: the true
/// output for a sensor fault on an output, the command for an actuator fault or a fault on an
/// input measurement.
#[must_use]
pub fn fault_values(record: &Record, fault: &ResolvedFault) -> Vec<f64> {
    let signal: Signal = match fault.fault.target {
        FaultTarget::Sensor(sig) => sig,
        FaultTarget::Actuator(actuator) => actuator.signal(),
    };
    let healthy = record.noise_free(signal);
    let onset_idx = record
        .time_secs
        .iter()
        .position(|t| *t >= fault.fault.onset_secs);
    let onset_value = onset_idx
        .and_then(|k| healthy.get(k))
        .copied()
        .unwrap_or(f64::NAN);
    record
        .time_secs
        .iter()
        .zip(healthy)
        .map(|(&t, &value)| {
            if fault.is_active(t) {
                fault.apply(t, value, onset_value) - value
            } else {
                0.0
            }
        })
        .collect()
}

/// The CSV of a record: `time_secs`, `load_pct`, the commanded inputs `<name>_cmd`, the measured
/// inputs `<name>_meas`, the true outputs `<name>_true`, the measured outputs `<name>_meas`, the
/// true stochastic unknown inputs of turbine-model.md §4.1 `unknown_<name>` (`t_amb` K, `p_amb`
/// Pa, `lhv` J/kg, `f_grid` Hz, `eta_b`; constant at their nominal values when
/// `[plant.process_noise]` is off), and per fault `fault_<name>`, the value it adds to its signal
/// at each sample.
///
/// # Errors
/// On a formatting failure.
pub fn record_csv(exported: &Exported) -> anyhow::Result<Vec<u8>> {
    let record = &exported.record;
    let mut writer = csv::Writer::from_writer(Vec::new());
    let mut header = vec![SIMULATE_TIME_COLUMN.to_owned(), "load_pct".to_owned()];
    for name in turbine::INPUT_NAMES {
        header.push(format!("{name}_cmd"));
    }
    for name in turbine::INPUT_NAMES {
        header.push(format!("{name}_meas"));
    }
    for name in turbine::OUTPUT_NAMES {
        header.push(format!("{name}_true"));
    }
    for name in turbine::OUTPUT_NAMES {
        header.push(format!("{name}_meas"));
    }
    for name in turbine::UNKNOWN_INPUT_NAMES {
        header.push(format!("unknown_{name}"));
    }
    for (name, _) in &exported.faults {
        header.push(format!("fault_{name}"));
    }
    writer.write_record(&header)?;
    let values: Vec<Vec<f64>> = exported
        .faults
        .iter()
        .map(|(_, fault)| fault_values(record, fault))
        .collect();
    for k in 0..record.time_secs.len() {
        let mut row = vec![
            record.time_secs[k].to_string(),
            (100.0 * record.load_pu[k]).to_string(),
        ];
        row.extend(record.commanded_inputs.iter().map(|col| col[k].to_string()));
        row.extend(record.measured_inputs.iter().map(|col| col[k].to_string()));
        row.extend(record.true_outputs.iter().map(|col| col[k].to_string()));
        row.extend(record.measured_outputs.iter().map(|col| col[k].to_string()));
        row.extend(record.unknown_inputs.iter().map(|col| col[k].to_string()));
        row.extend(values.iter().map(|col| col[k].to_string()));
        writer.write_record(&row)?;
    }
    writer
        .into_inner()
        .map_err(|err| anyhow::anyhow!("formatting the CSV: {err}"))
}
