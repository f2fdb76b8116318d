//! Hot-section heat soak (turbine-model.md eq. 1.5 and §2.5): the metal at `T_m` exchanges
//! `Q_m = hA (T_t,exp - T_m)` with the expanded gas, `hA = hA0 (W_t / W_t0)^0.8`, so that
//! `C_m dT_m/dt = Q_m` and the exhaust leaves at `T_ot = T_t,exp - Q_m / (W_t cp_g)`.

use crate::calibration::PlantCalibration;
use crate::params::PlantSpec;
use crate::thermo::{PowerNear, guard};

/// The lumped hot-section metal.
#[derive(Debug, Clone, PartialEq)]
pub struct HeatSoak {
    /// Conductance at base flow `hA0` (W/K).
    pub ha0_w_k: f64,
    /// `1 / W_t0` (s/kg).
    pub inv_w_t0: f64,
    /// Flow exponent of the conductance (0.8).
    pub flow_exp: f64,
    /// `1 / C_m` (K/J).
    pub inv_c_m: f64,
    /// `1 / cp_g` (kg K/J).
    pub inv_cp_gas: f64,
}

/// Heat-soak quantities at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeatSoakPoint {
    /// Heat flow from gas to metal `Q_m` (W).
    pub q_m_w: f64,
    /// Exhaust temperature after heat soak `T_ot` (K).
    pub t_ot_k: f64,
}

impl HeatSoak {
    /// Builds the heat-soak model.
    #[must_use]
    pub fn new(spec: &PlantSpec, calibration: &PlantCalibration) -> Self {
        Self {
            ha0_w_k: spec.ha0_w_k,
            inv_w_t0: 1.0 / calibration.w_t0_kg_s,
            flow_exp: spec.ha_flow_exp,
            inv_c_m: 1.0 / spec.c_m_j_k,
            inv_cp_gas: 1.0 / calibration.cp_gas_j_kgk,
        }
    }

    /// Evaluator of `(W_t / W_t0)^0.8` for the heat-soak right-hand side (`evaluate_with`).
    #[must_use]
    pub fn power(&self) -> PowerNear {
        PowerNear::new(self.flow_exp)
    }

    /// `Q_m` and `T_ot` for turbine flow `w_t`, expansion temperature `t_exp` and metal `t_m`.
    #[must_use]
    pub fn evaluate(&self, w_t_kg_s: f64, t_exp_k: f64, t_m_k: f64) -> HeatSoakPoint {
        self.evaluate_with::<true>(w_t_kg_s, t_exp_k, t_m_k, &mut self.power(), &mut true)
    }

    /// As [`HeatSoak::evaluate`], with the flow power from `power` (as in
    /// [`crate::compressor::Compressor::evaluate_with`]).
    #[inline(always)]
    #[must_use]
    pub(crate) fn evaluate_with<const EXACT: bool>(
        &self,
        w_t_kg_s: f64,
        t_exp_k: f64,
        t_m_k: f64,
        power: &mut PowerNear,
        ok: &mut bool,
    ) -> HeatSoakPoint {
        let w_t = guard::<EXACT>(w_t_kg_s, 1e-6, f64::INFINITY, ok);
        let ha = self.ha0_w_k * power.eval::<EXACT>(w_t * self.inv_w_t0, ok);
        let q_m_w = ha * (t_exp_k - t_m_k);
        // T_ot = t_exp - Q_m / (W_t cp_g) = (1 - c) t_exp + c T_m, c = hA / (W_t cp_g): affine in
        // the late t_exp.
        let c = ha * (self.inv_cp_gas / w_t);
        HeatSoakPoint {
            q_m_w,
            t_ot_k: (1.0 - c) * t_exp_k + c * t_m_k,
        }
    }

    /// Metal temperature derivative `dT_m/dt = Q_m / C_m` (K/s) (eq. 1.5).
    #[inline]
    #[must_use]
    pub fn dt_m_dt(&self, q_m_w: f64) -> f64 {
        q_m_w * self.inv_c_m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn metal_time_constant_is_120_s_and_energy_is_conserved() {
        let spec = PlantSpec::nominal();
        let calibration = PlantCalibration::from_spec(&spec).unwrap();
        let soak = HeatSoak::new(&spec, &calibration);
        let w_t = calibration.w_t0_kg_s;
        let point = soak.evaluate(w_t, 820.0, 810.0);
        assert!((point.q_m_w - 20.0e3 * 10.0).abs() < 1e-6);
        // Gas loses exactly what the metal gains.
        let gas_loss = w_t * calibration.cp_gas_j_kgk * (820.0 - point.t_ot_k);
        assert!((gas_loss - point.q_m_w).abs() < 1e-6);
        let tau = 10.0 / soak.dt_m_dt(point.q_m_w);
        assert!((tau - 120.0).abs() < 1e-9);
    }
}
