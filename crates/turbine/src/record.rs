//! Records (structure of arrays, one contiguous column per signal): the noise-free
//! [`Trajectory`] of stage 1 (commands, actuator positions, true sensor outputs) and the
//! [`Record`] of stage 2 (plus measured inputs and outputs and fault flags).

use crate::faults::ResolvedFault;
use crate::process_noise::N_UNKNOWN_INPUTS;
use crate::signal::{N_INPUTS, N_OUTPUTS, N_SIGNALS, Signal};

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
    /// True outputs: noise-free, fault-free sensor readings (SI, [`crate::OUTPUT_UNITS`]).
    pub true_outputs: [Vec<f64>; N_OUTPUTS],
    /// True unknown inputs held over each sample: `T_amb` (K), `p_amb` (Pa), `LHV` (J/kg),
    /// `f_grid` (Hz), `eta_b` (see [`crate::unknown_inputs`], [`crate::UNKNOWN_INPUT_NAMES`]);
    /// the nominal values when there are no disturbances.
    pub unknown_inputs: [Vec<f64>; N_UNKNOWN_INPUTS],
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
    /// True unknown inputs (as in [`Trajectory::unknown_inputs`]).
    pub unknown_inputs: [Vec<f64>; N_UNKNOWN_INPUTS],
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
            unknown_inputs: std::array::from_fn(|_| col()),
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
        unknown: [f64; N_UNKNOWN_INPUTS],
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
        for (col, v) in self.unknown_inputs.iter_mut().zip(unknown) {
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
