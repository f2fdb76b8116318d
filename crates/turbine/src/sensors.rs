//! Sensor dynamics (turbine-model.md eq. 1.7): first-order lags on the three pressures, `T_oc`
//! and `P_e`, and the Rowen-type radiation shield plus thermocouple on `T_ot`
//! (`dx_rs/dt = (T_ot - x_rs)/tau_rs`, `T_rs = K_rs T_ot + (1 - K_rs) x_rs`,
//! `dy_Tot/dt = (T_rs - y_Tot)/tau_tc`). Measurement noise and sensor faults are added at the
//! sample instants elsewhere ([`crate::noise`], [`crate::faults`]).

use crate::params::PlantSpec;

/// Sensor time constants (stored as inverses).
#[derive(Debug, Clone, PartialEq)]
pub struct Sensors {
    /// `1 / tau_p` (1/s).
    pub inv_tau_p: f64,
    /// `1 / tau_Toc` (1/s).
    pub inv_tau_toc: f64,
    /// Shield direct fraction `K_rs`.
    pub k_rs: f64,
    /// `1 / tau_rs` (1/s).
    pub inv_tau_rs: f64,
    /// `1 / tau_tc` (1/s).
    pub inv_tau_tc: f64,
    /// `1 / tau_P` (1/s).
    pub inv_tau_pe: f64,
}

/// The process values the sensors see: `[p_ic, p_oc, p_ot, T_oc, T_ot, P_e]` (Pa, Pa, Pa, K, K, W).
pub type ProcessOutputs = [f64; 6];

/// Sensor states `[y_pic, y_poc, y_pot, y_Toc, x_rs, y_Tot, y_Pe]`.
pub type SensorStates = [f64; 7];

impl Sensors {
    /// Builds the sensors from the spec.
    #[must_use]
    pub fn new(spec: &PlantSpec) -> Self {
        Self {
            inv_tau_p: 1.0 / spec.tau_p_secs,
            inv_tau_toc: 1.0 / spec.tau_toc_secs,
            k_rs: spec.k_rs,
            inv_tau_rs: 1.0 / spec.tau_rs_secs,
            inv_tau_tc: 1.0 / spec.tau_tc_secs,
            inv_tau_pe: 1.0 / spec.tau_pe_secs,
        }
    }

    /// Sensor state derivatives for process values `y` and states `s` (eq. 1.7).
    #[inline]
    #[must_use]
    pub fn rates(&self, y: &ProcessOutputs, s: &SensorStates) -> SensorStates {
        let t_rs = self.k_rs * y[4] + (1.0 - self.k_rs) * s[4];
        [
            (y[0] - s[0]) * self.inv_tau_p,
            (y[1] - s[1]) * self.inv_tau_p,
            (y[2] - s[2]) * self.inv_tau_p,
            (y[3] - s[3]) * self.inv_tau_toc,
            (y[4] - s[4]) * self.inv_tau_rs,
            (t_rs - s[5]) * self.inv_tau_tc,
            (y[5] - s[6]) * self.inv_tau_pe,
        ]
    }

    /// The diagonal of the sensor dynamics, `d(dy_i/dt)/dy_i = -1/tau_i` (1/s), in state order:
    /// each sensor state is a linear lag `dy_i/dt = -y_i/tau_i + (its input)/tau_i` (eq. 1.7).
    #[must_use]
    pub fn decay_rates(&self) -> SensorStates {
        [
            -self.inv_tau_p,
            -self.inv_tau_p,
            -self.inv_tau_p,
            -self.inv_tau_toc,
            -self.inv_tau_rs,
            -self.inv_tau_tc,
            -self.inv_tau_pe,
        ]
    }

    /// Steady sensor states for constant process values.
    #[must_use]
    pub fn steady(y: &ProcessOutputs) -> SensorStates {
        [y[0], y[1], y[2], y[3], y[4], y[4], y[5]]
    }

    /// The six sensor readings `[y_pic, y_poc, y_pot, y_Toc, y_Tot, y_Pe]` from the sensor states.
    #[inline]
    #[must_use]
    pub fn readings(s: &SensorStates) -> [f64; 6] {
        [s[0], s[1], s[2], s[3], s[5], s[6]]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steady_states_have_zero_rates_and_shield_splits_a_step() {
        let sensors = Sensors::new(&PlantSpec::nominal());
        let y = [1.0e5, 1.2e6, 1.03e5, 630.0, 819.0, 4.0e7];
        let s = Sensors::steady(&y);
        assert!(sensors.rates(&y, &s).iter().all(|r| *r == 0.0));
        assert_eq!(
            Sensors::readings(&s),
            [1.0e5, 1.2e6, 1.03e5, 630.0, 819.0, 4.0e7]
        );
        // A step of T_ot: the thermocouple moves towards K_rs of the step first.
        let mut y2 = y;
        y2[4] += 10.0;
        let rates = sensors.rates(&y2, &s);
        assert!((rates[5] - 0.8 * 10.0 / 2.5).abs() < 1e-12);
        assert!((rates[4] - 10.0 / 15.0).abs() < 1e-12);
    }
}
