//! Operating programmes (turbine-model.md §4): a load set-point programme `L(t)` (steps and
//! ramps), excitation signals on both inputs (maximal-length PRBS or random multilevel, seeded),
//! and the two modes of operation: (a) open-loop scheduled, `u = u*(L) + excitation`;
//! (b) closed-loop supervisory control, fuel PI on measured `P_e` and IGV PI on measured `T_ot`
//! (isotherm) with saturation and anti-windup, plus excitation.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::error::{Result, TurbineError};
use crate::integrate::SAMPLE_TIME_SECS;
use crate::plant::Plant;
use crate::schedule::ScheduledInputs;
use crate::shaft::Connection;

/// Largest number of samples of one programme (about 3 years at 0.1 s).
pub const MAX_SAMPLES: usize = 1_000_000_000;

/// A breakpoint of the load programme.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoadPoint {
    /// Time (s).
    pub time_secs: f64,
    /// Load set-point (p.u. of base power, in `[0, 1]`).
    pub load_pu: f64,
}

/// Piecewise-linear load set-point programme; two breakpoints at the same time make a step.
/// Before the first breakpoint and after the last one the load is held.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadProgramme {
    points: Vec<LoadPoint>,
}

impl LoadProgramme {
    /// A programme through `points` (times non-decreasing, loads in `[0, 1]`).
    ///
    /// # Errors
    /// [`TurbineError::InvalidConfig`] for no points, non-finite values, decreasing times or a
    /// load outside `[0, 1]`.
    pub fn new(points: Vec<LoadPoint>) -> Result<Self> {
        let bad = |name, value, reason| {
            Err(TurbineError::InvalidConfig {
                name,
                value,
                reason,
            })
        };
        if points.is_empty() {
            return bad("load_points", 0.0, "need at least one point");
        }
        for (i, p) in points.iter().enumerate() {
            if !p.time_secs.is_finite() {
                return bad("load_time_secs", p.time_secs, "must be finite");
            }
            if !(0.0..=1.0).contains(&p.load_pu) {
                return bad("load_pu", p.load_pu, "must lie in [0, 1]");
            }
            if i > 0 && p.time_secs < points[i - 1].time_secs {
                return bad(
                    "load_time_secs",
                    p.time_secs,
                    "times must be non-decreasing",
                );
            }
        }
        Ok(Self { points })
    }

    /// A constant load.
    ///
    /// # Errors
    /// As [`LoadProgramme::new`].
    pub fn constant(load_pu: f64) -> Result<Self> {
        Self::new(vec![LoadPoint {
            time_secs: 0.0,
            load_pu,
        }])
    }

    /// Dwell at each of `loads` for `dwell_secs`, moving between them by ramps of `ramp_secs`
    /// (0 for steps); e.g. 100 -> 80 -> 60 -> 40 % with 10 min dwell (§4a).
    ///
    /// # Errors
    /// As [`LoadProgramme::new`], and for a negative dwell or ramp.
    pub fn staircase(loads: &[f64], dwell_secs: f64, ramp_secs: f64) -> Result<Self> {
        if !(dwell_secs >= 0.0 && ramp_secs >= 0.0) {
            return Err(TurbineError::InvalidConfig {
                name: "dwell_or_ramp_secs",
                value: dwell_secs.min(ramp_secs),
                reason: "must be finite and >= 0",
            });
        }
        let mut points = Vec::with_capacity(2 * loads.len());
        let mut t = 0.0;
        for (i, load) in loads.iter().enumerate() {
            if i > 0 {
                t += ramp_secs;
            }
            points.push(LoadPoint {
                time_secs: t,
                load_pu: *load,
            });
            t += dwell_secs;
            points.push(LoadPoint {
                time_secs: t,
                load_pu: *load,
            });
        }
        Self::new(points)
    }

    /// Load at `t_secs`.
    #[must_use]
    pub fn load_at(&self, t_secs: f64) -> f64 {
        let p = &self.points;
        let i = p.partition_point(|q| q.time_secs <= t_secs);
        match i {
            0 => p.first().map_or(0.0, |q| q.load_pu),
            i if i >= p.len() => p.last().map_or(0.0, |q| q.load_pu),
            i => {
                let (a, b) = (p[i - 1], p[i]);
                let span = b.time_secs - a.time_secs;
                if span > 0.0 {
                    a.load_pu + (b.load_pu - a.load_pu) * (t_secs - a.time_secs) / span
                } else {
                    b.load_pu
                }
            }
        }
    }

    /// Time of the last breakpoint (s).
    #[must_use]
    pub fn end_secs(&self) -> f64 {
        self.points.last().map_or(0.0, |p| p.time_secs)
    }
}

/// Shape of an excitation signal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ExcitationKind {
    /// Maximal-length PRBS from a linear feedback shift register of `register_bits` bits (5-16),
    /// values `±amplitude`, one bit per clock period.
    Prbs {
        /// Register length (period `2^bits - 1` clocks).
        register_bits: u32,
    },
    /// Random levels, uniform over `levels` equally spaced values in `[-amplitude, amplitude]`,
    /// one per clock period.
    Multilevel {
        /// Number of levels (at least 2).
        levels: u32,
    },
}

/// Amplitude of an excitation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Amplitude {
    /// In the input's unit (deg or kg/s).
    Absolute(f64),
    /// Fraction of the scheduled input `u*(L(t))` (e.g. 0.02 for ±2 % of the fuel flow).
    RelativeToSchedule(f64),
}

/// An excitation signal on one input.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Excitation {
    /// Shape.
    pub kind: ExcitationKind,
    /// Amplitude.
    pub amplitude: Amplitude,
    /// Clock period (s), a multiple of the sample time is advisable.
    pub clock_secs: f64,
}

impl Excitation {
    /// The §3.4 suggestion for the IGV: PRBS ±1 deg, clock 3 s.
    #[must_use]
    pub fn igv_prbs() -> Self {
        Self {
            kind: ExcitationKind::Prbs { register_bits: 10 },
            amplitude: Amplitude::Absolute(1.0),
            clock_secs: 3.0,
        }
    }

    /// The §3.4 suggestion for the fuel: PRBS ±2 %, clock 2 s.
    #[must_use]
    pub fn fuel_prbs() -> Self {
        Self {
            kind: ExcitationKind::Prbs { register_bits: 11 },
            amplitude: Amplitude::RelativeToSchedule(0.02),
            clock_secs: 2.0,
        }
    }

    fn validate(&self) -> Result<()> {
        let bad = |name, value, reason| {
            Err(TurbineError::InvalidConfig {
                name,
                value,
                reason,
            })
        };
        if !(self.clock_secs.is_finite() && self.clock_secs > 0.0) {
            return bad(
                "excitation_clock_secs",
                self.clock_secs,
                "must be finite and > 0",
            );
        }
        let a = match self.amplitude {
            Amplitude::Absolute(a) | Amplitude::RelativeToSchedule(a) => a,
        };
        if !(a.is_finite() && a >= 0.0) {
            return bad("excitation_amplitude", a, "must be finite and >= 0");
        }
        match self.kind {
            ExcitationKind::Prbs { register_bits } if !(5..=16).contains(&register_bits) => bad(
                "prbs_register_bits",
                f64::from(register_bits),
                "must lie in [5, 16]",
            ),
            ExcitationKind::Multilevel { levels } if levels < 2 => {
                bad("multilevel_levels", f64::from(levels), "must be at least 2")
            }
            _ => Ok(()),
        }
    }
}

/// Gains of a PI controller.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PiGains {
    /// Proportional gain.
    pub kp: f64,
    /// Integral gain (per second).
    pub ki: f64,
}

/// Supervisory control of §4b.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Supervisor {
    /// Fuel PI on `P_set - P_e,meas`: kp in kg/s per W, ki in kg/s per (W s).
    pub fuel: PiGains,
    /// IGV PI on `T_ot,meas - T_iso`: kp in deg per K, ki in deg per (K s).
    pub igv: PiGains,
    /// Isotherm `T_iso` (K).
    pub t_iso_k: f64,
    /// IGV saturation, lower (deg).
    pub igv_min_deg: f64,
    /// IGV saturation, upper (deg).
    pub igv_max_deg: f64,
    /// Fuel saturation, lower (kg/s).
    pub fuel_min_kg_s: f64,
    /// Fuel saturation, upper (kg/s).
    pub fuel_max_kg_s: f64,
}

impl Supervisor {
    /// §4b: fuel Kp = 0.01 kg/s/MW, Ki = 0.02 kg/s/MW/s; IGV Kp = 0.1 deg/K, Ki = 0.02 deg/(K s)
    /// (assumed); IGV saturated to `[57, 84]` deg; fuel to `[0.2, 1.2]` of base; `T_iso` = the isotherm.
    #[must_use]
    pub fn section_4b(plant: &Plant) -> Self {
        let spec = plant.spec();
        let m_f0 = plant.calibration().m_f0_kg_s;
        Self {
            fuel: PiGains {
                kp: 0.01e-6,
                ki: 0.02e-6,
            },
            igv: PiGains { kp: 0.1, ki: 0.02 },
            t_iso_k: plant.isotherm_k(),
            igv_min_deg: spec.igv_min_load_deg,
            igv_max_deg: spec.igv_open_deg,
            fuel_min_kg_s: 0.2 * m_f0,
            fuel_max_kg_s: 1.2 * m_f0,
        }
    }

    fn validate(&self) -> Result<()> {
        let values = [
            ("fuel_kp", self.fuel.kp),
            ("fuel_ki", self.fuel.ki),
            ("igv_kp", self.igv.kp),
            ("igv_ki", self.igv.ki),
            ("t_iso_k", self.t_iso_k),
            ("fuel_min_kg_s", self.fuel_min_kg_s),
        ];
        for (name, value) in values {
            if !(value.is_finite() && value >= 0.0) {
                return Err(TurbineError::InvalidConfig {
                    name,
                    value,
                    reason: "must be finite and >= 0",
                });
            }
        }
        if !(self.igv_min_deg < self.igv_max_deg) {
            return Err(TurbineError::InvalidConfig {
                name: "igv_max_deg",
                value: self.igv_max_deg,
                reason: "must exceed igv_min_deg",
            });
        }
        if !(self.fuel_min_kg_s < self.fuel_max_kg_s) {
            return Err(TurbineError::InvalidConfig {
                name: "fuel_max_kg_s",
                value: self.fuel_max_kg_s,
                reason: "must exceed fuel_min_kg_s",
            });
        }
        Ok(())
    }
}

/// Mode of operation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Operation {
    /// Open-loop scheduled inputs (§4a); measurement noise lies outside the plant.
    OpenLoop,
    /// Closed-loop supervisory control (§4b); the controllers see the measured (noisy) outputs.
    ClosedLoop(Supervisor),
}

/// A complete operating programme.
#[derive(Debug, Clone, PartialEq)]
pub struct Programme {
    /// Load set-point programme.
    pub load: LoadProgramme,
    /// Excitation on the IGV command.
    pub igv_excitation: Option<Excitation>,
    /// Excitation on the fuel command.
    pub fuel_excitation: Option<Excitation>,
    /// Seed of the excitation generators (independent of the noise seed).
    pub excitation_seed: u64,
    /// Open or closed loop.
    pub operation: Operation,
    /// Grid-connected or islanded (islanded: electrical load `L(t) P_e0`).
    pub connection: Connection,
    /// Duration (s); the record has `round(duration / 0.1)` samples.
    pub duration_secs: f64,
}

impl Programme {
    /// Open-loop, grid-connected programme without excitation.
    #[must_use]
    pub fn open_loop(load: LoadProgramme, duration_secs: f64) -> Self {
        Self {
            load,
            igv_excitation: None,
            fuel_excitation: None,
            excitation_seed: 0,
            operation: Operation::OpenLoop,
            connection: Connection::Grid,
            duration_secs,
        }
    }

    /// The identification experiment of §4a: `load`, PRBS ±1 deg / 3 s and ±2 % / 2 s.
    #[must_use]
    pub fn identification(load: LoadProgramme, duration_secs: f64, excitation_seed: u64) -> Self {
        Self {
            igv_excitation: Some(Excitation::igv_prbs()),
            fuel_excitation: Some(Excitation::fuel_prbs()),
            excitation_seed,
            ..Self::open_loop(load, duration_secs)
        }
    }

    /// Number of samples `round(duration / Ts)`.
    #[must_use]
    pub fn n_samples(&self) -> usize {
        (self.duration_secs / SAMPLE_TIME_SECS).round() as usize
    }

    /// Checks duration, excitations and controller.
    ///
    /// # Errors
    /// [`TurbineError::InvalidConfig`].
    pub fn validate(&self) -> Result<()> {
        if !(self.duration_secs.is_finite()
            && self.duration_secs > 0.0
            && self.duration_secs / SAMPLE_TIME_SECS <= MAX_SAMPLES as f64)
        {
            return Err(TurbineError::InvalidConfig {
                name: "duration_secs",
                value: self.duration_secs,
                reason: "must be finite, > 0 and at most 1e8 s",
            });
        }
        for exc in [&self.igv_excitation, &self.fuel_excitation]
            .into_iter()
            .flatten()
        {
            exc.validate()?;
        }
        if let Operation::ClosedLoop(sup) = &self.operation {
            sup.validate()?;
        }
        Ok(())
    }
}

/// Generator of one excitation signal, sampled at increasing times.
#[derive(Debug, Clone)]
pub(crate) struct ExcitationGenerator {
    excitation: Option<Excitation>,
    rng: ChaCha8Rng,
    register: u32,
    clock_idx: Option<u64>,
    level: f64,
}

impl ExcitationGenerator {
    pub(crate) fn new(excitation: Option<Excitation>, seed: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let register = match excitation.map(|e| e.kind) {
            Some(ExcitationKind::Prbs { register_bits }) => {
                let mask = (1u32 << register_bits) - 1;
                ((rng.next_u64() as u32) & mask).max(1)
            }
            _ => 0,
        };
        Self {
            excitation,
            rng,
            register,
            clock_idx: None,
            level: 0.0,
        }
    }

    /// Excitation at `t_secs` in units of the amplitude (`[-1, 1]`) times the amplitude, scaled by
    /// `scheduled` for relative amplitudes.
    pub(crate) fn value(&mut self, t_secs: f64, scheduled: f64) -> f64 {
        let Some(exc) = self.excitation else {
            return 0.0;
        };
        let clock_idx = (t_secs / exc.clock_secs + 1e-9).floor().max(0.0) as u64;
        while self.clock_idx.is_none_or(|c| c < clock_idx) {
            self.level = self.next_level(exc.kind);
            self.clock_idx = Some(self.clock_idx.map_or(0, |c| c + 1));
        }
        match exc.amplitude {
            Amplitude::Absolute(a) => a * self.level,
            Amplitude::RelativeToSchedule(a) => a * scheduled * self.level,
        }
    }

    fn next_level(&mut self, kind: ExcitationKind) -> f64 {
        match kind {
            ExcitationKind::Prbs { register_bits } => {
                let taps = prbs_taps(register_bits);
                let feedback = taps
                    .iter()
                    .fold(0u32, |acc, t| acc ^ (self.register >> (t - 1)) & 1);
                let mask = (1u32 << register_bits) - 1;
                let out = (self.register >> (register_bits - 1)) & 1;
                self.register = ((self.register << 1) | feedback) & mask;
                if out == 1 { 1.0 } else { -1.0 }
            }
            ExcitationKind::Multilevel { levels } => {
                let idx = self.rng.next_u64() % u64::from(levels);
                -1.0 + 2.0 * idx as f64 / f64::from(levels - 1)
            }
        }
    }
}

/// Feedback taps of maximal-length Fibonacci LFSRs (1-based bit positions).
fn prbs_taps(bits: u32) -> &'static [u32] {
    match bits {
        5 => &[5, 3],
        6 => &[6, 5],
        7 => &[7, 6],
        8 => &[8, 6, 5, 4],
        9 => &[9, 5],
        10 => &[10, 7],
        11 => &[11, 9],
        12 => &[12, 11, 10, 4],
        13 => &[13, 12, 11, 8],
        14 => &[14, 13, 12, 2],
        15 => &[15, 14],
        _ => &[16, 15, 13, 4],
    }
}

/// State of the supervisory PI controllers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct SupervisorState {
    fuel_integral: f64,
    igv_integral: f64,
}

impl SupervisorState {
    /// Integrators preset so that the first command equals `initial` (bumpless start).
    pub(crate) fn bumpless(
        sup: &Supervisor,
        scheduled: &ScheduledInputs,
        initial: [f64; 2],
    ) -> Self {
        let preset = |gain: f64, offset: f64| if gain > 0.0 { offset / gain } else { 0.0 };
        Self {
            igv_integral: preset(sup.igv.ki, initial[0] - scheduled.igv_deg),
            fuel_integral: preset(sup.fuel.ki, initial[1] - scheduled.m_f_kg_s),
        }
    }

    /// Commands `[a_cmd, M_f,cmd]` from the measured power and exhaust temperature; integrates
    /// over `dt_secs` with conditional integration (no integration while saturated in the
    /// direction of the error).
    pub(crate) fn command(
        &mut self,
        sup: &Supervisor,
        scheduled: &ScheduledInputs,
        p_set_w: f64,
        p_meas_w: f64,
        t_ot_meas_k: f64,
        dt_secs: f64,
    ) -> [f64; 2] {
        let e_p = p_set_w - p_meas_w;
        let raw_fuel = scheduled.m_f_kg_s + sup.fuel.kp * e_p + sup.fuel.ki * self.fuel_integral;
        let fuel = raw_fuel.clamp(sup.fuel_min_kg_s, sup.fuel_max_kg_s);
        if !((raw_fuel >= sup.fuel_max_kg_s && e_p > 0.0)
            || (raw_fuel <= sup.fuel_min_kg_s && e_p < 0.0))
        {
            self.fuel_integral += e_p * dt_secs;
        }
        let e_t = t_ot_meas_k - sup.t_iso_k;
        let raw_igv = scheduled.igv_deg + sup.igv.kp * e_t + sup.igv.ki * self.igv_integral;
        let igv = raw_igv.clamp(sup.igv_min_deg, sup.igv_max_deg);
        if !((raw_igv >= sup.igv_max_deg && e_t > 0.0) || (raw_igv <= sup.igv_min_deg && e_t < 0.0))
        {
            self.igv_integral += e_t * dt_secs;
        }
        [igv, fuel]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn load_programme_interpolates_steps_and_ramps() {
        let prog = LoadProgramme::staircase(&[1.0, 0.8, 0.6], 100.0, 10.0).unwrap();
        assert_eq!(prog.load_at(-5.0), 1.0);
        assert_eq!(prog.load_at(50.0), 1.0);
        assert!((prog.load_at(105.0) - 0.9).abs() < 1e-12);
        assert_eq!(prog.load_at(150.0), 0.8);
        assert_eq!(prog.load_at(1e6), 0.6);
        let steps = LoadProgramme::staircase(&[1.0, 0.5], 10.0, 0.0).unwrap();
        assert_eq!((steps.load_at(9.99), steps.load_at(10.0)), (1.0, 0.5));
        assert!(LoadProgramme::constant(1.5).is_err());
    }

    #[test]
    fn prbs_is_maximal_length_and_balanced() {
        let exc = Excitation {
            kind: ExcitationKind::Prbs { register_bits: 7 },
            amplitude: Amplitude::Absolute(1.0),
            clock_secs: 1.0,
        };
        let mut generator = ExcitationGenerator::new(Some(exc), 3);
        let seq: Vec<f64> = (0..254).map(|k| generator.value(k as f64, 0.0)).collect();
        assert_eq!(&seq[..127], &seq[127..]);
        let ones = seq[..127].iter().filter(|v| **v > 0.0).count();
        assert_eq!(ones, 64);
        // Held over the clock period.
        let mut generator = ExcitationGenerator::new(Some(exc), 3);
        let a = generator.value(0.0, 0.0);
        assert_eq!(generator.value(0.9, 0.0), a);
    }

    #[test]
    fn multilevel_uses_the_levels() {
        let exc = Excitation {
            kind: ExcitationKind::Multilevel { levels: 3 },
            amplitude: Amplitude::RelativeToSchedule(0.1),
            clock_secs: 1.0,
        };
        let mut generator = ExcitationGenerator::new(Some(exc), 5);
        for k in 0..50 {
            let v = generator.value(k as f64, 2.0);
            assert!(
                [-0.2, 0.0, 0.2].iter().any(|l| (v - l).abs() < 1e-12),
                "{v}"
            );
        }
    }
}
