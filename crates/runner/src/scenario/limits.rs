//! Upper bounds on the work a scenario may request, checked before anything is allocated, and the
//! work estimate [`Work::of`]: the plant samples a run simulates and the residual samples it
//! computes, per stage of the protocol, each total held against its own limit
//! ([`MAX_PLANT_SAMPLES`], [`MAX_RESIDUAL_SAMPLES`]).
//!
//! # The estimate
//!
//! A *plant sample* is one 0.1 s sample of a plant simulation (`turbine::simulate` or
//! `simulate_trajectory`, integrated in sub-steps); a *residual sample* is one sample run through
//! one residual generator. With `D = 3` designs, `L` test loads, `W` samples per test window,
//! `C` calibration seeds, `R` excitation realisations, `F` false-alarm seeds, `S` test seeds,
//! `N_id` and `N_val` the samples of the identification and validation records, `Z` the sizes of
//! all `[[faults]]` entries, and for `[mdf]` `K` scan points, `B` bisection steps, `Σ` signals of
//! which `A` are actuators, one protocol (one noise scale) costs:
//!
//! | stage | plant samples, open loop | plant samples, closed loop | residual samples |
//! |---|---|---|---|
//! | records | `N_id + N_val` | `N_id + N_val` | `D N_val` (Table 1) |
//! | trajectories | `L (1 + R) W` | 0 | `D L W` open loop, 0 closed |
//! | calibration | 0 | `C L W` | `2 D C L W` open loop (noise and trajectory), `D C L W` closed |
//! | false alarms | 0 | `F L W` | `D F L W` |
//! | Table 2 | `A L (2K + D B) W` | `D A L K W + D Σ L (K + B) S W` | open: `D L S W + D (Σ - A) L W + D A L (K + B) W`; closed: `D Σ L (K + B) S W` |
//!
//! Open loop, the measurement noise lies outside the plant: one trajectory per test load, per
//! excitation realisation and per actuator-fault size serves every noise seed (superposition).
//! Closed loop, every seed of every size is its own plant simulation. The run repeats the
//! protocol once per noise scale: `G = 1 +` the `[regimes]` scales other than 1. Once per run, the
//! signal means simulate `N_id` plant samples, and the explicit fault runs (main scale only)
//! simulate `Z S W` plant samples and compute `D Z S W` residual samples.
//!
//! The `[detection]` study (main scale only) adds its calibration pass, its searches, size
//! sweeps and false-alarm-rate runs (see `Counts::detection`).
//!
//! Table 2 counts its bound: the downward scan stops at the first undetected size and a size
//! stops its seeds once it cannot be detected, so a search evaluates at most `K + B` sizes; `B`
//! is the number of halvings of the log-spaced scan interval `ln(max/min) / (K - 1)` until the
//! bracket is within `bisection_rel_tol` (at most fdd's `max_bisections`). Open loop, the cap of an
//! actuator search may be lowered to the largest size the plant survives, which can take `K` more
//! trajectories. `W` is the window of the file, `max(transient, 50) + pre-onset + horizon`
//! samples: the run lengthens the transient of a slow observer (method.md §5), which the file
//! cannot know, so a run may use longer windows than estimated here.

use super::detection::DetectionStudy;
use super::plan::Cell;
use super::types::{Control, FaultRun, IsolationConfig, MdfSearch, Scenario, TestConfig};
use crate::signal;

/// Largest scenario file, bytes.
pub const MAX_FILE_BYTES: usize = 1 << 20;
/// Longest single record, samples (about 11.6 days at 0.1 s).
pub const MAX_RECORD_SAMPLES: usize = 10_000_000;
/// Most noise seeds in any one set.
pub const MAX_SEEDS: u64 = 100_000;
/// Most excitation realisations per calibration load.
pub const MAX_REALISATIONS: u64 = 1_000;
/// Most load points in any staircase or test list.
pub const MAX_LOADS: usize = 100;
/// Most MDF scan points.
pub const MAX_SCAN_POINTS: u64 = 1_000;
/// Most explicit fault runs, and most sizes in one sweep.
pub const MAX_FAULTS: usize = 1_000;
/// Longest moving window of a detector (chi-square, GLR), samples (fdd's bound is 2^20).
pub const MAX_DETECTOR_WINDOW: u64 = 1 << 20;
/// Most thresholds of one ROC curve.
pub const MAX_ROC_POINTS: u64 = 10_000;
/// Most regime-study scales.
pub const MAX_REGIMES: usize = 20;
/// Most clustering restarts and iterations, and identification iterations.
pub const MAX_ITERATIONS: u64 = 100_000;
/// Largest model order.
pub const MAX_ORDER: u64 = 10;
/// Most lags of the high-order ARX initialiser.
pub const MAX_ARX_LAGS: u64 = 200;
/// Most operating regions.
pub const MAX_REGIONS: u64 = 20;
/// Most plant samples a whole run may simulate (every stage, seed and noise scale): at about
/// 2.5 µs per sample on the plant's fast integrator setting (the noise-free identification
/// record of `paper.toml`, 29,400 samples, simulates in 0.07 s), about 1.4 hours of one core; a
/// finer `plant.step_secs` costs proportionally more per sample.
pub const MAX_PLANT_SAMPLES: u128 = 2_000_000_000;
/// Most residual samples a whole run may compute (every stage, seed, design and noise scale).
pub const MAX_RESIDUAL_SAMPLES: u128 = 20_000_000_000;
/// The floor of the observer transient of method.md §5, `max(50, ⌈5 / -ln ρ⌉)` samples: the
/// shortest transient a run uses, whatever the file says.
pub const TRANSIENT_FLOOR_SAMPLES: usize = 50;

/// Residual generator designs of every run (classical, decoupled, dead-beat).
const N_DESIGNS: u128 = 3;

/// A stage of the protocol, as counted by [`Work::of`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    /// The noise-free identification record of the signal means (once per run).
    SignalMeans,
    /// The identification and validation records, and Table 1.
    Records,
    /// The fault-free test and calibration trajectories (open loop).
    Trajectories,
    /// The threshold calibration runs.
    Calibration,
    /// The false-alarm runs.
    FalseAlarms,
    /// The minimal detectable fault search (bound).
    Table2,
    /// The explicit `[[faults]]` runs (main noise scale only).
    FaultRuns,
    /// The fault isolation study (main noise scale only).
    Isolation,
    /// The `[detection]` study (main noise scale only; bound, see `detection_work`).
    Detection,
}

impl Stage {
    /// What the stage is, for messages.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Stage::SignalMeans => "the signal means",
            Stage::Records => "the identification and validation records",
            Stage::Trajectories => "the test and calibration trajectories",
            Stage::Calibration => "the calibration runs",
            Stage::FalseAlarms => "the false-alarm runs",
            Stage::Table2 => "the Table 2 search",
            Stage::FaultRuns => "the explicit fault runs",
            Stage::Isolation => "the isolation study",
            Stage::Detection => "the detection study",
        }
    }

    /// Whether the stage's count is an upper bound rather than the samples the pipeline
    /// simulates: the minimal detectable fault searches (every scan size, bisection and seed;
    /// where the answer lies decides how many run) and the isolation study (its sizes are
    /// multiples of those answers; a signal without one is not run, and the plant runs are
    /// shared with Table 2's where the sizes coincide).
    #[must_use]
    pub fn is_bound(self) -> bool {
        matches!(self, Stage::Table2 | Stage::Detection | Stage::Isolation)
    }

    /// Whether the stage runs once per noise scale (rather than once per run).
    #[must_use]
    pub fn per_noise_scale(self) -> bool {
        !matches!(
            self,
            Stage::SignalMeans | Stage::FaultRuns | Stage::Isolation | Stage::Detection
        )
    }
}

/// Samples of one stage, or of a whole run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Samples {
    /// Plant samples simulated.
    pub plant: u128,
    /// Residual samples computed (one design each).
    pub residual: u128,
}

/// The work of a run, stage by stage (see the module docs for the formulas).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Work {
    /// Protocols run (cells of the plan): the main protocol and every other (noise scale,
    /// process scale) pair of `[regimes]`.
    pub n_noise_scales: u128,
    /// Samples of each stage over the whole run (the per-cell stages summed over the cells).
    pub stages: Vec<(Stage, Samples)>,
}

/// The stages of every cell, in the order of [`cell_stages`].
const CELL_STAGES: [Stage; 5] = [
    Stage::Records,
    Stage::Trajectories,
    Stage::Calibration,
    Stage::FalseAlarms,
    Stage::Table2,
];

/// The per-cell stages of one cell: records, trajectories, calibration, false alarms, Table 2.
fn cell_stages(scenario: &Scenario, counts: &Counts, cell: &Cell) -> [Samples; 5] {
    // With process disturbances every seed is its own plant simulation, as in closed loop.
    let closed = scenario.programme.control == Control::ClosedLoop;
    let per_seed = closed || cell.process_scale > 0.0;
    let path = if closed {
        PlantPath::Closed
    } else if per_seed {
        PlantPath::PerSeed
    } else {
        PlantPath::Shared
    };
    [
        counts.records(),
        counts.trajectories(per_seed),
        counts.calibration(per_seed),
        counts.false_alarms(per_seed),
        scenario
            .mdf
            .as_ref()
            .map_or_else(Samples::default, |mdf| counts.table2(mdf, path)),
    ]
}

/// The stages of the main cell only: the explicit fault runs, isolation and the detection study.
fn main_only_stages(scenario: &Scenario, counts: &Counts) -> Vec<(Stage, Samples)> {
    let closed = scenario.programme.control == Control::ClosedLoop;
    let mut stages = vec![
        (Stage::FaultRuns, counts.fault_runs(&scenario.faults)),
        (
            Stage::Isolation,
            scenario
                .isolation
                .as_ref()
                .map_or_else(Samples::default, |iso| counts.isolation(iso, closed)),
        ),
    ];
    if let (Some(study), Some(mdf)) = (&scenario.detection, &scenario.mdf) {
        let per_seed = closed || scenario.plant.process_noise.scale > 0.0;
        stages.push((Stage::Detection, counts.detection(study, mdf, per_seed)));
    }
    stages
}

/// The work of one cell of `scenario` whose test and calibration records have `window` samples
/// each, as the pipeline lays them out once the cell's observers are designed (the file's
/// transient lengthened to the slowest observer's, method.md §5; [`Work::of`] uses the file's):
/// the per-cell stages and, for the main cell, the explicit fault runs and the studies. The
/// stages without a search are what the pipeline simulates; the searches
/// ([`Stage::is_bound`]) are their upper bound.
#[must_use]
pub fn cell_work(scenario: &Scenario, cell: &Cell, window: usize) -> Vec<(Stage, Samples)> {
    let counts = Counts::with_window(scenario, window as u128);
    let mut stages: Vec<(Stage, Samples)> = CELL_STAGES
        .into_iter()
        .zip(cell_stages(scenario, &counts, cell))
        .collect();
    if cell.main {
        stages.extend(main_only_stages(scenario, &counts));
    }
    stages
}

/// Residual samples per plant sample of equal cost (measured on one core: the plant's fast
/// setting at about 1.3e6 samples/s, a residual generator at about 1.6e7 samples/s).
const RESIDUALS_PER_PLANT_SAMPLE: u128 = 12;

/// The estimated cost of each cell of `plan`, in plant-sample equivalents (a residual sample
/// counts `1 / RESIDUALS_PER_PLANT_SAMPLE`): what sharded runs balance.
#[must_use]
pub fn cell_costs(scenario: &Scenario, plan: &[Cell]) -> Vec<u128> {
    let counts = Counts::of(scenario);
    let cost = |samples: &Samples| {
        samples
            .plant
            .saturating_add(samples.residual / RESIDUALS_PER_PLANT_SAMPLE)
    };
    plan.iter()
        .map(|cell| {
            let own = cell_stages(scenario, &counts, cell)
                .iter()
                .fold(0u128, |sum, s| sum.saturating_add(cost(s)));
            if cell.main {
                main_only_stages(scenario, &counts)
                    .iter()
                    .fold(own, |sum, (_, s)| sum.saturating_add(cost(s)))
            } else {
                own
            }
        })
        .collect()
}

impl Work {
    /// The work of `scenario`, a pure function of the validated scenario.
    #[must_use]
    pub fn of(scenario: &Scenario) -> Self {
        let cells = super::plan::plan(scenario);
        let counts = Counts::of(scenario);
        let mut per_cell: Vec<(Stage, Samples)> = CELL_STAGES
            .into_iter()
            .map(|stage| (stage, Samples::default()))
            .collect();
        for cell in &cells {
            let samples = cell_stages(scenario, &counts, cell);
            for ((_, total), add) in per_cell.iter_mut().zip(samples) {
                total.plant = total.plant.saturating_add(add.plant);
                total.residual = total.residual.saturating_add(add.residual);
            }
        }
        let mut stages = vec![(
            Stage::SignalMeans,
            Samples {
                plant: counts.n_id,
                residual: 0,
            },
        )];
        stages.extend(per_cell);
        stages.extend(main_only_stages(scenario, &counts));
        Self {
            n_noise_scales: cells.len() as u128,
            stages,
        }
    }

    /// Plant samples of the whole run.
    #[must_use]
    pub fn plant_samples(&self) -> u128 {
        self.stages
            .iter()
            .fold(0, |sum: u128, (_, s)| sum.saturating_add(s.plant))
    }

    /// Residual samples of the whole run.
    #[must_use]
    pub fn residual_samples(&self) -> u128 {
        self.stages
            .iter()
            .fold(0, |sum: u128, (_, s)| sum.saturating_add(s.residual))
    }
}

/// Samples of one test window, `max(transient, 50) + pre-onset + horizon`, as the pipeline lays
/// out its test and calibration records (with the file's transient, at least the floor).
#[must_use]
pub fn window_samples(test: &TestConfig) -> usize {
    test.transient_samples().max(TRANSIENT_FLOOR_SAMPLES)
        + test.pre_onset_samples()
        + test.horizon_samples()
}

/// Bisection steps of one minimal detectable fault search, at most (see the module docs).
#[must_use]
pub(crate) fn bisection_steps(mdf: &MdfSearch, max_bisections: usize) -> usize {
    let n_intervals = mdf.scan_points.saturating_sub(1).max(1) as f64;
    let mut log_width = (mdf.max_pct / mdf.min_pct).ln() / n_intervals;
    let mut steps = 0;
    while steps < max_bisections && 1.0 - (-log_width).exp() > mdf.bisection_rel_tol {
        log_width /= 2.0;
        steps += 1;
    }
    steps
}

/// The quantities of the formulas, as `u128` (products saturate, never wrap).
struct Counts {
    n_id: u128,
    n_val: u128,
    loads: u128,
    window: u128,
    calibration_seeds: u128,
    realisations: u128,
    false_alarm_seeds: u128,
    test_seeds: u128,
}

/// How the runs of a cell reach the plant (what a fault run costs in plant samples).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum PlantPath {
    /// Open loop without process disturbances: one trajectory per load, realisation and
    /// actuator-fault size serves every noise seed.
    Shared,
    /// Open loop with process disturbances: each seed is its own plant realisation (sensor
    /// faults still superpose on it).
    PerSeed,
    /// Closed loop: every run is its own simulation.
    Closed,
}

/// The saturating product of `factors`.
fn product(factors: &[u128]) -> u128 {
    factors
        .iter()
        .fold(1, |acc: u128, &f| acc.saturating_mul(f))
}

impl Counts {
    fn of(scenario: &Scenario) -> Self {
        Self::with_window(scenario, window_samples(&scenario.test) as u128)
    }

    fn with_window(scenario: &Scenario, window: u128) -> Self {
        let test = &scenario.test;
        Self {
            n_id: scenario.identification_record.n_samples() as u128,
            n_val: scenario.validation_record.n_samples() as u128,
            loads: test.loads_pct.len() as u128,
            window,
            calibration_seeds: scenario.calibration.seeds as u128,
            realisations: scenario.calibration.excitation_realisations as u128,
            false_alarm_seeds: test.false_alarm_seeds as u128,
            test_seeds: test.seeds as u128,
        }
    }

    fn records(&self) -> Samples {
        Samples {
            plant: self.n_id.saturating_add(self.n_val),
            residual: product(&[N_DESIGNS, self.n_val]),
        }
    }

    fn trajectories(&self, closed: bool) -> Samples {
        if closed {
            return Samples::default();
        }
        Samples {
            plant: product(&[self.loads, 1 + self.realisations, self.window]),
            residual: product(&[N_DESIGNS, self.loads, self.window]),
        }
    }

    fn calibration(&self, closed: bool) -> Samples {
        let runs = product(&[self.calibration_seeds, self.loads, self.window]);
        if closed {
            Samples {
                plant: runs,
                residual: product(&[N_DESIGNS, runs]),
            }
        } else {
            Samples {
                plant: 0,
                residual: product(&[2 * N_DESIGNS, runs]),
            }
        }
    }

    fn false_alarms(&self, closed: bool) -> Samples {
        let runs = product(&[self.false_alarm_seeds, self.loads, self.window]);
        Samples {
            plant: if closed { runs } else { 0 },
            residual: product(&[N_DESIGNS, runs]),
        }
    }

    fn table2(&self, mdf: &MdfSearch, path: PlantPath) -> Samples {
        let max_bisections = mdf.search_config(self.test_seeds as usize).max_bisections;
        let scan = mdf.scan_points as u128;
        let bisections = bisection_steps(mdf, max_bisections) as u128;
        let sizes = scan + bisections;
        let n_signals = mdf.signals.len() as u128;
        // Actuator biases are searched in both signs.
        let n_actuators = mdf.signals.iter().filter(|&&s| signal::is_input(s)).count() as u128;
        let n_sensors = n_signals - n_actuators;
        let n_actuator_searches = 2 * n_actuators;
        let (d, l, w, s) = (N_DESIGNS, self.loads, self.window, self.test_seeds);
        // The cap of each actuator search: at most K scan sizes and B bisections of the physical
        // boundary (on one plant realisation); the searches: the scan sizes shared by the designs
        // (memoised trajectories), and each design's bisections.
        let caps = product(&[n_actuator_searches, l, sizes, w]);
        let searched = scan.saturating_add(d * bisections);
        match path {
            PlantPath::Closed => {
                let searches = product(&[d, n_sensors + n_actuator_searches, l, sizes, s, w]);
                Samples {
                    plant: caps.saturating_add(searches),
                    residual: searches,
                }
            }
            // Sensor faults superpose on each seed's fault-free record; every actuator
            // trajectory is one seed's plant realisation.
            PlantPath::PerSeed => Samples {
                plant: product(&[l, s, w])
                    .saturating_add(caps)
                    .saturating_add(product(&[n_actuator_searches, l, searched, s, w])),
                residual: product(&[d, l, s, w])
                    .saturating_add(product(&[d, n_sensors, l, w]))
                    .saturating_add(product(&[d, n_actuator_searches, l, sizes, s, w])),
            },
            PlantPath::Shared => Samples {
                plant: product(&[n_actuator_searches, l, sizes.saturating_add(searched), w]),
                residual: product(&[d, l, s, w])
                    .saturating_add(product(&[d, n_sensors, l, w]))
                    .saturating_add(product(&[d, n_actuator_searches, l, sizes, w])),
            },
        }
    }

    fn isolation(&self, iso: &IsolationConfig, closed: bool) -> Samples {
        let (d, l, w, s) = (N_DESIGNS, self.loads, self.window, self.test_seeds);
        let classes = turbine::N_SIGNALS as u128;
        let actuators = turbine::N_INPUTS as u128;
        let m = iso.size_multiples.len() as u128;
        let k = iso.schemes.len() as u128;
        let c = iso.calibration_seeds as u128;
        let runs = product(&[1 + k, d, l, s, classes * m + 1, w]);
        if closed {
            Samples {
                plant: product(&[c, l, w])
                    .saturating_add(product(&[l, s, w]))
                    .saturating_add(product(&[d, classes, m, l, s, w]))
                    .saturating_add(product(&[classes + 1, l, w])),
                residual: product(&[1 + k, d, c, l, w])
                    .saturating_add(runs)
                    .saturating_add(product(&[d, classes + 1, l, w])),
            }
        } else {
            Samples {
                plant: product(&[actuators, l, d * m + 1, w]),
                residual: product(&[2 + k, d, c, l, w])
                    .saturating_add(product(&[d, l, s, w]))
                    .saturating_add(product(&[d, actuators, l, m + 1, w]))
                    .saturating_add(runs),
            }
        }
    }

    /// The `[detection]` study on the main protocol, a bound: with `Q` detectors, `H` shapes,
    /// `M` size multiples, `T` the samples of a false-alarm-rate run: the calibration pass
    /// (as [`Counts::calibration`]); the searches, per shape, signal (actuators in both signs),
    /// load: open loop the `K` scan sizes shared by all searches and `Q D B` bisections, one
    /// trajectory each, closed loop `Q D (K + B) S` simulations; the size sweeps, `D M L S` runs
    /// per signal (open loop: `D M L` trajectories per actuator); the false-alarm-rate runs,
    /// `L T` plant samples and `D L T` residual samples.
    fn detection(&self, study: &DetectionStudy, mdf: &MdfSearch, closed: bool) -> Samples {
        let max_bisections = mdf.search_config(self.test_seeds as usize).max_bisections;
        let scan = mdf.scan_points as u128;
        let bisections = bisection_steps(mdf, max_bisections) as u128;
        let n_actuators = mdf.signals.iter().filter(|&&s| signal::is_input(s)).count() as u128;
        let n_sensors = mdf.signals.len() as u128 - n_actuators;
        let searched = n_sensors + 2 * n_actuators;
        let q = study.detectors.len() as u128;
        let shapes = study.shapes.len() as u128;
        let multiples = crate::pipeline::detection::SIZE_MULTIPLES.len() as u128;
        let (d, l, w, s) = (N_DESIGNS, self.loads, self.window, self.test_seeds);
        let far = product(&[l, study.far_samples() as u128]);
        let calibration = self.calibration(closed);
        let (searches, sweeps) = if closed {
            let runs = product(&[q, d, shapes, searched, l, scan + bisections, s, w]);
            let sweep = product(&[d, multiples, mdf.signals.len() as u128, l, s, w]);
            (
                Samples {
                    plant: runs,
                    residual: runs,
                },
                Samples {
                    plant: sweep,
                    residual: sweep,
                },
            )
        } else {
            let sizes = scan.saturating_add(product(&[q, d, bisections]));
            let trajectories = product(&[shapes, 2 * n_actuators, l, sizes, w]);
            let sweep = product(&[d, multiples, n_actuators, l, w]);
            (
                Samples {
                    plant: trajectories,
                    residual: product(&[d, trajectories])
                        .saturating_add(product(&[d, shapes, n_sensors, l, w]))
                        .saturating_add(product(&[d, l, s, w])),
                },
                Samples {
                    plant: sweep,
                    residual: product(&[d, sweep]),
                },
            )
        };
        Samples {
            plant: calibration
                .plant
                .saturating_add(searches.plant)
                .saturating_add(sweeps.plant)
                .saturating_add(far),
            residual: calibration
                .residual
                .saturating_add(searches.residual)
                .saturating_add(sweeps.residual)
                .saturating_add(product(&[d, far])),
        }
    }

    fn fault_runs(&self, faults: &[FaultRun]) -> Samples {
        let sizes: u128 = faults.iter().map(|fault| fault.size.len() as u128).sum();
        let runs = product(&[sizes, self.test_seeds, self.window]);
        Samples {
            plant: runs,
            residual: product(&[N_DESIGNS, runs]),
        }
    }
}

#[cfg(test)]
mod tests {
    use fdd::evaluate::{EvalError, Outcome, minimal_detectable_fault};

    use super::*;
    use crate::scenario::parse;
    use crate::signal::Signal;

    /// A small scenario for the formulas: `N_id = N_val = 2 x 1000 + 100 = 2100`, `L = 1`,
    /// `W = 100 + 200 + 200 = 500`, `C = 60`, `R = 2`, `F = S = 20`, `[mdf]` over `p_ot` and
    /// `alpha` (`Σ = 2`, `A = 1`) with `K = 7`, one fault size, two noise scales (`G = 2`).
    fn small(control: &str) -> Scenario {
        let text = format!(
            "schema_version = 1\nname = \"small\"\nseed = 1\n\
             [programme]\ncontrol = \"{control}\"\n\
             [records.identification]\nloads_pct = [100.0, 50.0]\ndwell_secs = 100.0\nramp_secs = 10.0\n\
             [records.calibration]\nseeds = 60\nexcitation_realisations = 2\n\
             [records.test]\nloads_pct = [75.0]\ntransient_secs = 10.0\npre_onset_secs = 20.0\nhorizon_secs = 20.0\n\
             seeds = 20\nfalse_alarm_seeds = 20\n\
             [thresholds]\nfalse_alarm_probability = 0.05\n\
             [mdf]\nsignals = [\"p_ot\", \"alpha\"]\nscan_points = 7\n\
             [regimes]\nnoise_scales = [0.5, 1.0]\n\
             [[faults]]\nname = \"f\"\nkind = \"sensor_bias\"\nsignal = \"p_ot\"\nsize_pct = 1.0\n"
        );
        match parse("small.toml", &text) {
            Ok(scenario) => scenario,
            Err(err) => panic!("{err}"),
        }
    }

    fn stage(work: &Work, stage: Stage) -> Samples {
        work.stages
            .iter()
            .find(|(s, _)| *s == stage)
            .map(|(_, samples)| *samples)
            .unwrap_or_default()
    }

    fn samples(plant: u128, residual: u128) -> Samples {
        Samples { plant, residual }
    }

    #[test]
    fn shards_balance_the_estimated_cell_costs() {
        let base = small("open_loop");
        let mut scn = base.clone();
        scn.regimes = Some(crate::scenario::Regimes {
            noise_scales: vec![0.5, 1.0, 2.0],
            process_scales: vec![0.0, 1.0],
        });
        let plan = super::super::plan::plan(&scn);
        assert_eq!(plan.len(), 6);
        let costs = cell_costs(&scn, &plan);
        // The main cell also runs the fault runs; a cell with process disturbances simulates
        // every seed.
        assert!(plan[0].main);
        for (cell, cost) in plan.iter().zip(&costs).skip(1) {
            assert!(costs[0] > *cost || cell.process_scale > 0.0);
            if cell.process_scale > 0.0 {
                let twin = plan
                    .iter()
                    .position(|c| c.noise_scale == cell.noise_scale && c.process_scale == 0.0)
                    .unwrap();
                assert!(*cost > costs[twin], "{cell:?}");
            }
        }
        let largest = costs.iter().copied().max().unwrap();
        for count in 1..=7 {
            let shards = super::super::plan::shard_of_cells(&scn, &plan, count);
            assert_eq!(shards.len(), plan.len());
            assert!(shards.iter().all(|&k| (1..=count).contains(&k)));
            let mut load = vec![0u128; count];
            for (k, cost) in shards.iter().zip(&costs) {
                load[k - 1] += cost;
            }
            // Greedy on decreasing costs: no shard exceeds another by more than one cell.
            let (lo, hi) = (load.iter().min().unwrap(), load.iter().max().unwrap());
            assert!(hi - lo <= largest, "{count} shards: {load:?}");
            assert_eq!(
                shards,
                super::super::plan::shard_of_cells(&scn, &plan, count)
            );
        }
    }

    #[test]
    fn the_scan_of_the_small_scenario_takes_eight_halvings() {
        // ln(1e5) / 6 = 1.919 halved until 1 - exp(-w) <= 0.01: 1.919 / 2^8 = 0.0075.
        let scenario = small("open_loop");
        let mdf = scenario.mdf.as_ref().unwrap();
        assert_eq!(bisection_steps(mdf, 40), 8);
        assert_eq!(bisection_steps(mdf, 5), 5);
        assert_eq!(window_samples(&scenario.test), 500);
    }

    #[test]
    fn open_loop_work_follows_the_formulas() {
        let work = Work::of(&small("open_loop"));
        assert_eq!(work.n_noise_scales, 2);
        assert_eq!(stage(&work, Stage::SignalMeans), samples(2_100, 0));
        assert_eq!(stage(&work, Stage::Records), samples(8_400, 12_600));
        assert_eq!(stage(&work, Stage::Trajectories), samples(3_000, 3_000));
        assert_eq!(stage(&work, Stage::Calibration), samples(0, 360_000));
        assert_eq!(stage(&work, Stage::FalseAlarms), samples(0, 60_000));
        // alpha is searched in both signs (2 actuator searches), each with a cap trajectory per
        // scan size and bisection step and each design's bisections:
        // plant 2 x 1 x (2 x 7 + 8 + 3 x 8) x 500 x 2 = 92,000; residual (3 x 1 x 20 x 500 +
        // 3 x 1 x 1 x 500 + 3 x 2 x 1 x 15 x 500) x 2 = 153,000.
        assert_eq!(stage(&work, Stage::Table2), samples(92_000, 153_000));
        assert_eq!(stage(&work, Stage::FaultRuns), samples(10_000, 30_000));
        assert_eq!(work.plant_samples(), 115_500);
        assert_eq!(work.residual_samples(), 618_600);
    }

    #[test]
    fn closed_loop_work_simulates_every_seed() {
        let work = Work::of(&small("closed_loop"));
        assert_eq!(stage(&work, Stage::Trajectories), samples(0, 0));
        assert_eq!(stage(&work, Stage::Calibration), samples(60_000, 180_000));
        assert_eq!(stage(&work, Stage::FalseAlarms), samples(20_000, 60_000));
        // Every seed of every size is a plant run: searches 3 designs x (1 sensor + 2 signs of
        // alpha) x 1 load x 15 sizes x 20 seeds x 500 = 1,350,000 per cell, plus alpha's cap
        // trajectories 2 x 1 x 15 x 500 = 15,000; x 2 cells. Residual: the searches.
        assert_eq!(stage(&work, Stage::Table2), samples(2_730_000, 2_700_000));
        assert_eq!(stage(&work, Stage::FaultRuns), samples(10_000, 30_000));
        assert_eq!(work.plant_samples(), 2_830_500);
        assert_eq!(work.residual_samples(), 2_982_600);
    }

    #[test]
    fn open_loop_isolation_work_follows_the_formula() {
        let text = "[isolation]\nschemes = [\"glr\"]\nsize_multiples = [1.0, 2.0]\ncalibration_seeds = 20\n";
        let plain = small("open_loop");
        assert_eq!(stage(&Work::of(&plain), Stage::Isolation), samples(0, 0));
        let mut scenario = plain;
        let with = crate::scenario::parse(
            "small.toml",
            &format!(
                "schema_version = 1\nname = \"small\"\nseed = 1\n\
                 [records.identification]\nloads_pct = [100.0, 50.0]\ndwell_secs = 100.0\nramp_secs = 10.0\n\
                 [records.calibration]\nseeds = 60\nexcitation_realisations = 2\n\
                 [records.test]\nloads_pct = [75.0]\ntransient_secs = 10.0\npre_onset_secs = 20.0\nhorizon_secs = 20.0\n\
                 seeds = 20\nfalse_alarm_seeds = 20\n\
                 [thresholds]\nfalse_alarm_probability = 0.05\n[mdf]\n{text}"
            ),
        );
        scenario.isolation = match with {
            Ok(s) => s.isolation,
            Err(err) => panic!("{err}"),
        };
        // k = 1 scheme, m = 2 multiples, C = 20, D = 3 designs, L = 1 load, W = 500, S = 20,
        // 8 classes, 2 actuators. Plant: 2 x 1 x (3 x 2 + 1) x 500; residual: calibration
        // (2 + 1) x 3 x 20 x 1 x 500, fault-free bases 3 x 1 x 20 x 500, actuator responses
        // 3 x 2 x 1 x 3 x 500, runs (1 + 1) x 3 x 1 x 20 x (8 x 2 + 1) x 500.
        let work = Work::of(&scenario);
        assert_eq!(
            stage(&work, Stage::Isolation),
            samples(7_000, 90_000 + 30_000 + 9_000 + 1_020_000)
        );
    }

    #[test]
    fn the_table2_bound_holds_for_fdds_search() {
        // fdd's search on a detector that detects every size from `threshold` on: it evaluates at
        // most K + B sizes, and exactly B halvings when the threshold lies inside a scan interval.
        let base = small("open_loop").mdf.unwrap();
        for (scan_points, rel_tol) in [(7, 0.01), (26, 0.01), (11, 0.05), (2, 0.001), (1000, 0.5)] {
            let mdf = MdfSearch {
                signals: vec![Signal::POt],
                scan_points,
                bisection_rel_tol: rel_tol,
                ..base.clone()
            };
            let config = mdf.search_config(20);
            let steps = bisection_steps(&mdf, config.max_bisections);
            let sizes = fdd::evaluate::scan_sizes(&config).unwrap();
            for pair in sizes.windows(2) {
                let threshold = (pair[0] * pair[1]).sqrt() * 1.0001;
                let report = minimal_detectable_fault(&config, |size, _| {
                    Ok::<_, EvalError>(if size >= threshold {
                        Outcome::Detected { delay_samples: 0 }
                    } else {
                        Outcome::Missed {
                            inspected_samples: 1,
                        }
                    })
                })
                .unwrap();
                let what = format!("K = {scan_points}, tol = {rel_tol}, threshold {threshold}");
                assert_eq!(report.bisection.len(), steps, "{what}");
                assert!(report.scan.len() + report.bisection.len() <= scan_points + steps);
            }
        }
    }
}
