//! Exhaust plenum, diffuser and stack (turbine-model.md §2.6 and eq. 1.3): the stack passes
//! `W_ex = C_ex sqrt(rho_ot) phi(p_ot - p_amb)` with `rho_ot = p_ot / (R_g T_ot)`, and the plenum
//! pressure obeys `dp_ot/dt = gamma_g R_g T_ot (W_t - W_ex) / V_ex`.

use crate::calibration::PlantCalibration;
use crate::params::PlantSpec;
use crate::thermo::phi_slope;

/// The exhaust plenum and stack.
#[derive(Debug, Clone, PartialEq)]
pub struct Exhaust {
    /// Stack coefficient `C_ex` (SI, with `phi`).
    pub c_ex: f64,
    /// Smoothing pressure squared `d^2` (Pa²).
    pub d2_pa2: f64,
    /// `1 / R_g` (kg K/J).
    pub inv_r_gas: f64,
    /// `gamma_g R_g / V_ex`; times `T_ot` it is the plenum filling gain.
    pub fill_per_k: f64,
}

impl Exhaust {
    /// Builds the exhaust from the spec and the calibrated `C_ex`.
    #[must_use]
    pub fn new(spec: &PlantSpec, calibration: &PlantCalibration) -> Self {
        Self {
            c_ex: calibration.c_ex,
            d2_pa2: spec.phi_smoothing_pa * spec.phi_smoothing_pa,
            inv_r_gas: 1.0 / spec.r_gas_j_kgk,
            fill_per_k: spec.gamma_gas * spec.r_gas_j_kgk / spec.v_ex_m3,
        }
    }

    /// Stack flow `W_ex` (kg/s) (§2.6): the [`Exhaust::pressure_term`] over `sqrt(T_ot)`.
    #[inline]
    #[must_use]
    pub fn flow(&self, p_ot_pa: f64, t_ot_k: f64, p_amb_pa: f64) -> f64 {
        self.pressure_term(p_ot_pa, p_amb_pa) / t_ot_k.sqrt()
    }

    /// `W_ex sqrt(T_ot) = C_ex dp sqrt(p_ot / (R_g sqrt(dp^2 + d^2)))`, `dp = p_ot - p_amb`
    /// (kg K^0.5/s): the part of the stack law in the pressures alone
    /// (`sqrt(rho) phi(dp) = dp sqrt(rho / sqrt(dp^2 + d^2))`).
    #[inline]
    #[must_use]
    pub fn pressure_term(&self, p_ot_pa: f64, p_amb_pa: f64) -> f64 {
        let dp = p_ot_pa - p_amb_pa;
        let root = (dp * dp + self.d2_pa2).sqrt();
        self.c_ex * dp * (p_ot_pa * self.inv_r_gas / root).sqrt()
    }

    /// Slope of the stack flow `d W_ex / d p_ot` at fixed `T_ot` (kg/(s Pa)):
    /// `C_ex sqrt(rho_ot) [phi'(dp) + phi(dp) / (2 p_ot)]`, `dp = p_ot - p_amb`.
    #[must_use]
    pub fn flow_slope(&self, p_ot_pa: f64, t_ot_k: f64, p_amb_pa: f64) -> f64 {
        let dp = p_ot_pa - p_amb_pa;
        let sqrt_rho = (p_ot_pa * self.inv_r_gas / t_ot_k).sqrt();
        let phi = dp / (dp * dp + self.d2_pa2).sqrt().sqrt();
        self.c_ex * sqrt_rho * (phi_slope(dp, self.d2_pa2) + 0.5 * phi / p_ot_pa)
    }

    /// Filling gain `gamma_g R_g T_ot / V_ex` of eq. 1.3 (Pa s/kg).
    #[must_use]
    pub fn filling_gain(&self, t_ot_k: f64) -> f64 {
        self.fill_per_k * t_ot_k
    }

    /// Plenum pressure derivative `dp_ot/dt` (Pa/s) (eq. 1.3).
    #[inline]
    #[must_use]
    pub fn dp_ot_dt(&self, t_ot_k: f64, w_t_kg_s: f64, w_ex_kg_s: f64) -> f64 {
        self.fill_per_k * t_ot_k * (w_t_kg_s - w_ex_kg_s)
    }

    /// `dp_ot/dt` of eq. 1.3 with the stack flow through its [`Exhaust::pressure_term`]:
    /// `g (T_ot W_t - W_ex sqrt(T_ot) sqrt(T_ot))`, one square root and no division in `T_ot`.
    #[inline]
    #[must_use]
    pub fn dp_ot_dt_with(&self, t_ot_k: f64, w_t_kg_s: f64, pressure_term: f64) -> f64 {
        self.fill_per_k * (t_ot_k * w_t_kg_s - pressure_term * t_ot_k.sqrt())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base_flow_gives_25_mbar_loss() {
        let spec = PlantSpec::nominal();
        let calibration = PlantCalibration::from_spec(&spec).unwrap();
        let exhaust = Exhaust::new(&spec, &calibration);
        let w = exhaust.flow(spec.p_amb_pa + 2500.0, spec.base_t_ot_k, spec.p_amb_pa);
        let rho = (spec.p_amb_pa + 2500.0) / (spec.r_gas_j_kgk * spec.base_t_ot_k);
        let direct = calibration.c_ex * rho.sqrt() * crate::thermo::phi(2500.0, 2500.0);
        assert!((w - direct).abs() < 1e-9);
        assert!((w - spec.base_w_ex_kg_s).abs() < 1e-9);
        assert!(exhaust.flow(spec.p_amb_pa, 800.0, spec.p_amb_pa).abs() < 1e-12);
    }
}
