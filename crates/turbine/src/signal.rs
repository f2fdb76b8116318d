//! The eight measured signals (turbine-model.md §1: inputs `u = [alpha, M_f]`, outputs
//! `y = [p_ic, p_oc, p_ot, T_oc, T_ot, P_e]`): their order, names and SI units ([`Signal`]), and
//! the reference values against which sizes and levels given in "% of the signal's mean" are
//! resolved ([`SignalMeans`]).

use crate::plant::Plant;
use crate::record::Trajectory;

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
