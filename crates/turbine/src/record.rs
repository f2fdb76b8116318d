//! Records (structure of arrays, one contiguous column per signal) and channel metadata: the
//! noise-free [`Trajectory`] of stage 1 (commands, actuator positions, true sensor outputs) and the
//! [`Record`] of stage 2 (plus measured inputs and outputs and fault flags), and the
//! [`SignalMeans`] against which "% of the signal's mean" sizes are resolved.

use crate::faults::ResolvedFault;
use crate::plant::Plant;

/// Number of measured inputs (`alpha`, `m_f`).
pub const N_INPUTS: usize = 2;
/// Number of measured outputs (`p_ic`, `p_oc`, `p_ot`, `t_oc`, `t_ot`, `p_e`).
pub const N_OUTPUTS: usize = 6;
/// Number of measured signals (inputs then outputs).
pub const N_SIGNALS: usize = N_INPUTS + N_OUTPUTS;
/// Input channel names.
pub const INPUT_NAMES: [&str; N_INPUTS] = ["alpha", "m_f"];
/// Input channel units (IGV angle in degrees, fuel in kg/s).
pub const INPUT_UNITS: [&str; N_INPUTS] = ["deg", "kg/s"];
/// Output channel names.
pub const OUTPUT_NAMES: [&str; N_OUTPUTS] = ["p_ic", "p_oc", "p_ot", "t_oc", "t_ot", "p_e"];
/// Output channel units (SI: pressures in Pa, temperatures in K, power in W).
pub const OUTPUT_UNITS: [&str; N_OUTPUTS] = ["Pa", "Pa", "Pa", "K", "K", "W"];

/// One of the eight measured signals, in record order (inputs first).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Signal {
    /// IGV angle `alpha` (u1, deg).
    Alpha,
    /// Fuel flow `M_f` (u2, kg/s).
    MFuel,
    /// Compressor-inlet pressure `p_ic` (y1, Pa).
    PIc,
    /// Compressor-discharge pressure `p_oc` (y2, Pa).
    POc,
    /// Exhaust pressure `p_ot` (y3, Pa).
    POt,
    /// Compressor-discharge temperature `T_oc` (y4, K).
    TOc,
    /// Exhaust temperature `T_ot` (y5, K).
    TOt,
    /// Electrical power `P_e` (y6, W).
    PE,
}

impl Signal {
    /// All signals in record order.
    pub const ALL: [Signal; N_SIGNALS] = [
        Signal::Alpha,
        Signal::MFuel,
        Signal::PIc,
        Signal::POc,
        Signal::POt,
        Signal::TOc,
        Signal::TOt,
        Signal::PE,
    ];

    /// Index in `[alpha, m_f, p_ic, p_oc, p_ot, t_oc, t_ot, p_e]`.
    #[must_use]
    pub fn index(self) -> usize {
        self as usize
    }

    /// Channel name (`"alpha"`, ..., `"p_e"`).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self.index() {
            i if i < N_INPUTS => INPUT_NAMES[i],
            i => OUTPUT_NAMES[i - N_INPUTS],
        }
    }

    /// Channel unit.
    #[must_use]
    pub fn unit(self) -> &'static str {
        match self.index() {
            i if i < N_INPUTS => INPUT_UNITS[i],
            i => OUTPUT_UNITS[i - N_INPUTS],
        }
    }

    /// The signal with channel name `name`.
    #[must_use]
    pub fn from_name(name: &str) -> Option<Signal> {
        Signal::ALL.into_iter().find(|s| s.name() == name)
    }

    /// Index among the outputs, if an output.
    #[must_use]
    pub fn output_idx(self) -> Option<usize> {
        self.index().checked_sub(N_INPUTS)
    }
}

/// Stage 1: the noise-free trajectory of a programme (sample `k` at `t_k = k Ts`; the inputs of
/// row `k` are held over `[t_k, t_{k+1})`, the outputs of row `k` are the readings at `t_k`).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Trajectory {
    /// Sample times (s).
    pub time_secs: Vec<f64>,
    /// Load set-point (p.u. of base power).
    pub load_pu: Vec<f64>,
    /// Commanded inputs `[a_cmd (deg), M_f,cmd (kg/s)]` (what is logged as u).
    pub commanded_inputs: [Vec<f64>; N_INPUTS],
    /// Actual actuator positions at `t_k`: IGV angle (deg) and fuel flow to the burners (kg/s).
    pub actuator_positions: [Vec<f64>; N_INPUTS],
    /// True outputs: noise-free, fault-free sensor readings (SI, [`OUTPUT_UNITS`]).
    pub true_outputs: [Vec<f64>; N_OUTPUTS],
    /// Actuator faults simulated in this trajectory.
    pub actuator_faults: Vec<ResolvedFault>,
}

/// Stage 2: a trajectory with measurement noise and sensor faults (see [`crate::measure`]).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Record {
    /// Sample times (s).
    pub time_secs: Vec<f64>,
    /// Load set-point (p.u.).
    pub load_pu: Vec<f64>,
    /// Commanded inputs `[a_cmd (deg), M_f,cmd (kg/s)]`.
    pub commanded_inputs: [Vec<f64>; N_INPUTS],
    /// Actual actuator positions (deg, kg/s).
    pub actuator_positions: [Vec<f64>; N_INPUTS],
    /// Measured inputs: commands plus noise (and input-measurement faults).
    pub measured_inputs: [Vec<f64>; N_INPUTS],
    /// True outputs: noise-free, fault-free sensor readings.
    pub true_outputs: [Vec<f64>; N_OUTPUTS],
    /// Measured outputs: true outputs with sensor faults and noise.
    pub measured_outputs: [Vec<f64>; N_OUTPUTS],
    /// The faults of this record, in the order of [`Record::fault_active`].
    pub faults: Vec<ResolvedFault>,
    /// One flag column per fault: active at `t_k` (`onset <= t_k < end`).
    pub fault_active: Vec<Vec<bool>>,
}

impl Trajectory {
    /// Number of samples.
    #[must_use]
    pub fn len(&self) -> usize {
        self.time_secs.len()
    }

    /// Whether the trajectory has no samples.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.time_secs.is_empty()
    }

    /// The noise-free signals of sample `k` in [`Signal`] order (commands, then true outputs);
    /// `None` past the end.
    #[must_use]
    pub fn signals_at(&self, k: usize) -> Option<[f64; N_SIGNALS]> {
        let mut values = [0.0; N_SIGNALS];
        let columns = self.commanded_inputs.iter().chain(&self.true_outputs);
        for (v, col) in values.iter_mut().zip(columns) {
            *v = *col.get(k)?;
        }
        Some(values)
    }

    pub(crate) fn with_capacity(n: usize) -> Self {
        let col = || Vec::with_capacity(n);
        Self {
            time_secs: col(),
            load_pu: col(),
            commanded_inputs: [col(), col()],
            actuator_positions: [col(), col()],
            true_outputs: [col(), col(), col(), col(), col(), col()],
            actuator_faults: Vec::new(),
        }
    }

    pub(crate) fn push(
        &mut self,
        t: f64,
        load: f64,
        command: [f64; 2],
        actuators: [f64; 2],
        outputs: [f64; 6],
    ) {
        self.time_secs.push(t);
        self.load_pu.push(load);
        for i in 0..N_INPUTS {
            self.commanded_inputs[i].push(command[i]);
            self.actuator_positions[i].push(actuators[i]);
        }
        for (col, v) in self.true_outputs.iter_mut().zip(outputs) {
            col.push(v);
        }
    }
}

impl Record {
    /// Number of samples.
    #[must_use]
    pub fn len(&self) -> usize {
        self.time_secs.len()
    }

    /// Whether the record has no samples.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.time_secs.is_empty()
    }

    /// Whether some fault is active at sample `k`.
    #[must_use]
    pub fn any_fault_active(&self, k: usize) -> bool {
        self.fault_active
            .iter()
            .any(|col| col.get(k).copied().unwrap_or(false))
    }

    /// Measured column of `signal`.
    #[must_use]
    pub fn measured(&self, signal: Signal) -> &[f64] {
        match signal.output_idx() {
            Some(i) => &self.measured_outputs[i],
            None => &self.measured_inputs[signal.index()],
        }
    }

    /// Noise-free column of `signal` (command for inputs, true output for outputs).
    #[must_use]
    pub fn noise_free(&self, signal: Signal) -> &[f64] {
        match signal.output_idx() {
            Some(i) => &self.true_outputs[i],
            None => &self.commanded_inputs[signal.index()],
        }
    }
}

/// Reference values of the eight signals, in [`Signal`] order, used to resolve fault sizes and
/// noise levels given in percent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SignalMeans {
    /// Values `[alpha, m_f, p_ic, p_oc, p_ot, t_oc, t_ot, p_e]` (deg, kg/s, Pa, Pa, Pa, K, K, W).
    pub values: [f64; N_SIGNALS],
}

impl SignalMeans {
    /// Means over a trajectory: of the commanded inputs and of the true outputs (typically of
    /// the fault-free run, as the paper's "% of the signal mean").
    #[must_use]
    pub fn from_trajectory(trajectory: &Trajectory) -> Self {
        let mean = |col: &[f64]| {
            if col.is_empty() {
                f64::NAN
            } else {
                col.iter().sum::<f64>() / col.len() as f64
            }
        };
        let columns = trajectory
            .commanded_inputs
            .iter()
            .chain(&trajectory.true_outputs);
        let mut values = [0.0; N_SIGNALS];
        for (v, col) in values.iter_mut().zip(columns) {
            *v = mean(col);
        }
        Self { values }
    }

    /// The base-load values of the plant (the "% of base mean" of turbine-model.md §3.4).
    #[must_use]
    pub fn base_load(plant: &Plant) -> Self {
        let c = plant.calibration();
        let spec = plant.spec();
        Self {
            values: [
                spec.igv_open_deg,
                c.m_f0_kg_s,
                c.p_ic0_pa,
                c.p_oc0_pa,
                c.p_ot0_pa,
                c.t_oc0_k,
                spec.base_t_ot_k,
                spec.base_p_e_w,
            ],
        }
    }

    /// Reference value of `signal`.
    #[must_use]
    pub fn get(&self, signal: Signal) -> f64 {
        self.values[signal.index()]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn signal_names_units_and_indices_are_consistent() {
        for (i, s) in Signal::ALL.into_iter().enumerate() {
            assert_eq!(s.index(), i);
            assert_eq!(Signal::from_name(s.name()), Some(s));
            assert!(!s.unit().is_empty());
        }
        assert_eq!(Signal::PE.output_idx(), Some(5));
        assert_eq!(Signal::MFuel.output_idx(), None);
        assert_eq!(Signal::from_name("nope"), None);
    }
}
