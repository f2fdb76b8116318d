//! Stochastic process disturbances (turbine-model.md §4.1, method.md decision 11): five
//! stationary Ornstein-Uhlenbeck unknown inputs that act on the state equations (ambient
//! temperature and pressure, fuel heating value, grid frequency, combustion efficiency), unlike
//! the measurement noise of §3.4 which lies outside the plant.
//!
//! Each process is sampled exactly at the sample instants, `x(k+1) = a x(k) + sigma
//! sqrt(1 - a^2) w(k)` with `a = exp(-Ts/tau)` and `w(k)` white `N(0, 1)`, held over a sample,
//! and started from its stationary law `x(0) ~ N(0, sigma^2)`; so `E x(k) = 0`,
//! `Var x(k) = sigma^2` and `corr(x(k), x(k+1)) = a` at every `k`. The scale `s_p` multiplies every
//! `sigma`; at `s_p = 0` (the default) the processes are off and no random number is drawn.
//! Input `i` draws from stream `i + 1` of the ChaCha8 generator keyed by the caller's seed (stream
//! 0 is what [`crate::NoiseStream`] draws for the same seed), so the five are independent of each
//! other and of the measurement noise.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use crate::error::{Result, TurbineError};
use crate::integrate::SAMPLE_TIME_SECS;
use crate::plant::{Exogenous, Plant};

/// Number of stochastic unknown inputs.
pub const N_UNKNOWN_INPUTS: usize = 5;
/// Column names of the true unknown inputs in a record, in [`UnknownInput`] order.
pub const UNKNOWN_INPUT_NAMES: [&str; N_UNKNOWN_INPUTS] =
    ["t_amb", "p_amb", "lhv", "f_grid", "eta_b"];
/// Units of those columns (SI; the combustion efficiency is a fraction).
pub const UNKNOWN_INPUT_UNITS: [&str; N_UNKNOWN_INPUTS] = ["K", "Pa", "J/kg", "Hz", "-"];
/// Nominal grid frequency (Hz) of the 50 Hz unit (§0): `f_grid = 50 N` grid-connected.
pub const NOMINAL_GRID_FREQUENCY_HZ: f64 = 50.0;

/// The stochastic unknown inputs of §4.1, in record order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum UnknownInput {
    /// Ambient temperature: `T_amb + x`, `x` in K.
    AmbientTemperature,
    /// Ambient pressure: `p_amb + x`, `x` in Pa.
    AmbientPressure,
    /// Fuel lower heating value (gas composition): `LHV (1 + x)`.
    FuelLhv,
    /// Grid frequency, i.e. the shaft speed grid-connected: `N (1 + x)`.
    GridFrequency,
    /// Combustion efficiency: `eta_b (1 + x)`, capped at 1.
    CombustionEfficiency,
}

impl UnknownInput {
    /// All inputs in record order.
    pub const ALL: [UnknownInput; N_UNKNOWN_INPUTS] = [
        UnknownInput::AmbientTemperature,
        UnknownInput::AmbientPressure,
        UnknownInput::FuelLhv,
        UnknownInput::GridFrequency,
        UnknownInput::CombustionEfficiency,
    ];

    /// Index in record order.
    #[must_use]
    pub fn index(self) -> usize {
        self as usize
    }

    /// Column name of the true input in a record (see [`UNKNOWN_INPUT_NAMES`]).
    #[must_use]
    pub fn name(self) -> &'static str {
        UNKNOWN_INPUT_NAMES[self.index()]
    }

    /// Unit of that column.
    #[must_use]
    pub fn unit(self) -> &'static str {
        UNKNOWN_INPUT_UNITS[self.index()]
    }
}

/// One Ornstein-Uhlenbeck process.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OuProcess {
    /// Correlation time `tau` (s), > 0.
    pub tau_secs: f64,
    /// Stationary standard deviation at `s_p = 1`, in the unit of `x`: K, Pa, or a fraction
    /// (`0.003` = 0.3 %) for the relative inputs. Must be finite and `>= 0`.
    pub sigma: f64,
}

/// The five processes of §4.1 with the scale `s_p` and the seed of their streams.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProcessNoise {
    /// One process per input, in [`UnknownInput`] order.
    pub processes: [OuProcess; N_UNKNOWN_INPUTS],
    /// Scale `s_p` multiplying every `sigma` (`0`: off).
    pub scale: f64,
    /// Seed of the five streams (independent of the measurement-noise and excitation seeds).
    pub seed: u64,
}

impl ProcessNoise {
    /// The table of §4.1 (tau 600 s / 0.5 K, 900 s / 30 Pa, 120 s / 0.3 %, 20 s / 0.02 %,
    /// 10 s / 0.1 %) at scale `s_p = 1`, streams from `seed`.
    #[must_use]
    pub fn section_4_1(seed: u64) -> Self {
        let p = |tau_secs, sigma| OuProcess { tau_secs, sigma };
        Self {
            processes: [
                p(600.0, 0.5),
                p(900.0, 30.0),
                p(120.0, 0.003),
                p(20.0, 0.0002),
                p(10.0, 0.001),
            ],
            scale: 1.0,
            seed,
        }
    }

    /// Off: the §4.1 table at scale 0 (the default of [`crate::Disturbances::none`]).
    #[must_use]
    pub fn off() -> Self {
        Self::section_4_1(0).scaled(0.0)
    }

    /// The same processes at scale `scale`.
    #[must_use]
    pub fn scaled(mut self, scale: f64) -> Self {
        self.scale = scale;
        self
    }

    /// The same processes drawn from `seed`.
    #[must_use]
    pub fn with_seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }

    /// The process of `input`.
    #[must_use]
    pub fn process(&self, input: UnknownInput) -> OuProcess {
        self.processes[input.index()]
    }

    /// A copy with the process of `input` replaced (a per-input override of tau and sigma).
    #[must_use]
    pub fn with_process(mut self, input: UnknownInput, process: OuProcess) -> Self {
        self.processes[input.index()] = process;
        self
    }

    /// Whether every process is identically zero (scale 0 or every sigma 0).
    #[must_use]
    pub fn is_off(&self) -> bool {
        self.scale == 0.0 || self.processes.iter().all(|p| p.sigma == 0.0)
    }

    /// Checks the scale and every tau and sigma.
    ///
    /// # Errors
    /// [`TurbineError::InvalidConfig`] for a negative or non-finite scale or sigma, or a
    /// non-positive or non-finite tau.
    pub fn validate(&self) -> Result<()> {
        let bad = |name, value, reason| {
            Err(TurbineError::InvalidConfig {
                name,
                value,
                reason,
            })
        };
        if !(self.scale.is_finite() && self.scale >= 0.0) {
            return bad("process_noise_scale", self.scale, "must be finite and >= 0");
        }
        for p in &self.processes {
            if !(p.tau_secs.is_finite() && p.tau_secs > 0.0) {
                return bad(
                    "process_noise_tau_secs",
                    p.tau_secs,
                    "must be finite and > 0",
                );
            }
            if !(p.sigma.is_finite() && p.sigma >= 0.0) {
                return bad("process_noise_sigma", p.sigma, "must be finite and >= 0");
            }
        }
        Ok(())
    }
}

/// The running processes: the values `x(k)` of the current sample and one stream per input.
#[derive(Debug, Clone)]
pub struct ProcessNoiseStream {
    streams: [ChaCha8Rng; N_UNKNOWN_INPUTS],
    /// `a = exp(-Ts/tau)`.
    decay: [f64; N_UNKNOWN_INPUTS],
    /// `s_p sigma sqrt(1 - a^2)`.
    innovation: [f64; N_UNKNOWN_INPUTS],
    values: [f64; N_UNKNOWN_INPUTS],
}

impl ProcessNoiseStream {
    /// The processes of `noise` at sample 0, drawn from their stationary law; `None` when they
    /// are off ([`ProcessNoise::is_off`]).
    ///
    /// # Errors
    /// As [`ProcessNoise::validate`].
    pub fn new(noise: &ProcessNoise) -> Result<Option<Self>> {
        noise.validate()?;
        if noise.is_off() {
            return Ok(None);
        }
        let mut streams: [ChaCha8Rng; N_UNKNOWN_INPUTS] = std::array::from_fn(|i| {
            let mut rng = ChaCha8Rng::seed_from_u64(noise.seed);
            rng.set_stream(i as u64 + 1);
            rng
        });
        let sigma = noise.processes.map(|p| noise.scale * p.sigma);
        let decay = noise
            .processes
            .map(|p| (-SAMPLE_TIME_SECS / p.tau_secs).exp());
        let mut innovation = [0.0; N_UNKNOWN_INPUTS];
        let mut values = [0.0; N_UNKNOWN_INPUTS];
        for i in 0..N_UNKNOWN_INPUTS {
            // sqrt(1 - a^2) = sqrt(-expm1(-2 Ts / tau)), accurate for a close to 1.
            innovation[i] = sigma[i]
                * (-(-2.0 * SAMPLE_TIME_SECS / noise.processes[i].tau_secs).exp_m1()).sqrt();
            let w: f64 = StandardNormal.sample(&mut streams[i]);
            values[i] = sigma[i] * w;
        }
        Ok(Some(Self {
            streams,
            decay,
            innovation,
            values,
        }))
    }

    /// The values `x(k)` of the current sample, in [`UnknownInput`] order (K, Pa, fraction,
    /// fraction, fraction).
    #[must_use]
    pub fn values(&self) -> [f64; N_UNKNOWN_INPUTS] {
        self.values
    }

    /// Moves to the next sample: `x(k+1) = a x(k) + sigma sqrt(1 - a^2) w(k)`.
    pub fn advance(&mut self) {
        for i in 0..N_UNKNOWN_INPUTS {
            let w: f64 = StandardNormal.sample(&mut self.streams[i]);
            self.values[i] = self.decay[i] * self.values[i] + self.innovation[i] * w;
        }
    }

    /// The exogenous conditions `exo` with the current values applied as §4.1 says:
    /// `T_amb + x`, `p_amb + x`, `LHV (1 + x)`, `N (1 + x)`, `eta_b (1 + x)` (the cap at 1 is
    /// applied where the efficiency is used, [`crate::combustor::Combustor::efficiency`]).
    #[must_use]
    pub fn apply(&self, exo: &Exogenous) -> Exogenous {
        let [t_amb, p_amb, lhv, grid, eta_b] = self.values;
        Exogenous {
            t_amb_k: exo.t_amb_k + t_amb,
            p_amb_pa: exo.p_amb_pa + p_amb,
            lhv_mult: exo.lhv_mult * (1.0 + lhv),
            grid_speed_pu: exo.grid_speed_pu * (1.0 + grid),
            eta_b_mult: exo.eta_b_mult * (1.0 + eta_b),
            ..*exo
        }
    }
}

/// The true values of the five unknown inputs of `plant` under `exo`, in [`UnknownInput`] order
/// and SI units: `T_amb` (K), `p_amb` (Pa), `LHV` (J/kg), `f_grid = 50 N` (Hz; the grid, which
/// drives the shaft when grid-connected), `eta_b` (capped at 1).
#[must_use]
pub fn unknown_inputs(plant: &Plant, exo: &Exogenous) -> [f64; N_UNKNOWN_INPUTS] {
    let combustor = &plant.model().combustor;
    [
        exo.t_amb_k,
        exo.p_amb_pa,
        combustor.lhv_j_kg * exo.lhv_mult,
        NOMINAL_GRID_FREQUENCY_HZ * exo.grid_speed_pu,
        combustor.efficiency(exo.eta_b_mult),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn off_draws_nothing_and_bad_parameters_are_rejected() {
        assert!(
            ProcessNoiseStream::new(&ProcessNoise::off())
                .unwrap()
                .is_none()
        );
        let zero_sigma = ProcessNoise::section_4_1(3).with_process(
            UnknownInput::FuelLhv,
            OuProcess {
                tau_secs: 1.0,
                sigma: 0.0,
            },
        );
        assert!(!zero_sigma.is_off());
        let mut all_zero = ProcessNoise::section_4_1(3);
        for p in &mut all_zero.processes {
            p.sigma = 0.0;
        }
        assert!(ProcessNoiseStream::new(&all_zero).unwrap().is_none());
        let bad = [
            ProcessNoise::section_4_1(1).scaled(-1.0),
            ProcessNoise::section_4_1(1).scaled(f64::NAN),
            ProcessNoise::section_4_1(1).with_process(
                UnknownInput::AmbientPressure,
                OuProcess {
                    tau_secs: 0.0,
                    sigma: 1.0,
                },
            ),
            ProcessNoise::section_4_1(1).with_process(
                UnknownInput::GridFrequency,
                OuProcess {
                    tau_secs: 5.0,
                    sigma: -1e-4,
                },
            ),
        ];
        for noise in bad {
            assert!(matches!(
                ProcessNoiseStream::new(&noise),
                Err(TurbineError::InvalidConfig { .. })
            ));
        }
    }

    #[test]
    fn values_enter_the_exogenous_conditions_as_the_table_says() {
        let plant = Plant::new(crate::PlantSpec::nominal()).unwrap();
        let spec = plant.spec();
        let mut stream = ProcessNoiseStream::new(&ProcessNoise::section_4_1(5).scaled(3.0))
            .unwrap()
            .unwrap();
        stream.values = [0.4, -20.0, 0.002, -0.0003, 0.02];
        let nominal = Exogenous::nominal(spec);
        let exo = stream.apply(&nominal);
        let truth = unknown_inputs(&plant, &exo);
        assert!((truth[0] - 288.55).abs() < 1e-12);
        assert!((truth[1] - 101_305.0).abs() < 1e-9);
        assert!((truth[2] - 47.0e6 * 1.002).abs() < 1e-6);
        assert!((truth[3] - 50.0 * 0.9997).abs() < 1e-12);
        // 0.99 x 1.02 > 1: capped.
        assert_eq!(truth[4], 1.0);
        assert_eq!(
            unknown_inputs(&plant, &nominal),
            [288.15, 101_325.0, 47.0e6, 50.0, 0.99]
        );
    }
}
