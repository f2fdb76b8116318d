//! Inlet duct and compressor-inlet plenum (turbine-model.md §2.1 and eq. 1.1): the filter house
//! and duct pass `W_in = C_in sqrt(rho_amb) phi(p_amb - p_ic)`, and the plenum pressure obeys
//! `dp_ic/dt = gamma_a R_a T_amb (W_in - W_c) / V_in`.

use crate::calibration::PlantCalibration;
use crate::params::PlantSpec;
use crate::thermo::{phi, phi_slope};

/// The inlet duct and plenum.
#[derive(Debug, Clone, PartialEq)]
pub struct Inlet {
    /// Duct coefficient `C_in` (SI, with `phi`).
    pub c_in: f64,
    /// Smoothing pressure squared `d^2` (Pa²).
    pub d2_pa2: f64,
    /// `gamma_a R_a / V_in` (J/(kg K m³)); times `T_amb` it is the plenum filling gain.
    pub fill_per_k: f64,
    /// Gas constant of air (J/(kg K)).
    pub r_air_j_kgk: f64,
}

impl Inlet {
    /// Builds the inlet from the spec and the calibrated `C_in`.
    #[must_use]
    pub fn new(spec: &PlantSpec, calibration: &PlantCalibration) -> Self {
        Self {
            c_in: calibration.c_in,
            d2_pa2: spec.phi_smoothing_pa * spec.phi_smoothing_pa,
            fill_per_k: spec.gamma_air * spec.r_air_j_kgk / spec.v_in_m3,
            r_air_j_kgk: spec.r_air_j_kgk,
        }
    }

    /// `C_in sqrt(rho_amb)`: the part of the duct law fixed by the ambient state (held over a sample).
    #[must_use]
    pub fn ambient_coefficient(&self, p_amb_pa: f64, t_amb_k: f64) -> f64 {
        self.c_in * (p_amb_pa / (self.r_air_j_kgk * t_amb_k)).sqrt()
    }

    /// Duct flow `W_in` (kg/s) (§2.1) given `C_in sqrt(rho_amb)`.
    #[inline]
    #[must_use]
    pub fn flow(&self, ambient_coefficient: f64, p_amb_pa: f64, p_ic_pa: f64) -> f64 {
        ambient_coefficient * phi(p_amb_pa - p_ic_pa, self.d2_pa2)
    }

    /// Slope of the duct flow `d W_in / d p_ic = -C_in sqrt(rho_amb) phi'(p_amb - p_ic)`
    /// (kg/(s Pa)) given `C_in sqrt(rho_amb)`.
    #[must_use]
    pub fn flow_slope(&self, ambient_coefficient: f64, p_amb_pa: f64, p_ic_pa: f64) -> f64 {
        -ambient_coefficient * phi_slope(p_amb_pa - p_ic_pa, self.d2_pa2)
    }

    /// Filling gain `gamma_a R_a T_amb / V_in` of eq. 1.1 (Pa s/kg): `dp_ic/dt` per kg/s of
    /// net inflow.
    #[must_use]
    pub fn filling_gain(&self, t_amb_k: f64) -> f64 {
        self.fill_per_k * t_amb_k
    }

    /// Plenum pressure derivative `dp_ic/dt` (Pa/s) (eq. 1.1).
    #[inline]
    #[must_use]
    pub fn dp_ic_dt(&self, t_amb_k: f64, w_in_kg_s: f64, w_c_kg_s: f64) -> f64 {
        self.fill_per_k * t_amb_k * (w_in_kg_s - w_c_kg_s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base_flow_gives_ten_mbar_loss() {
        let spec = PlantSpec::nominal();
        let calibration = PlantCalibration::from_spec(&spec).unwrap();
        let inlet = Inlet::new(&spec, &calibration);
        let coef = inlet.ambient_coefficient(spec.p_amb_pa, spec.t_amb_k);
        let w = inlet.flow(coef, spec.p_amb_pa, spec.p_amb_pa - 1000.0);
        assert!((w - calibration.w_c0_kg_s).abs() < 1e-9);
        // Time constant ~18 ms (§5): d(dp_ic/dt)/dp_ic at base.
        let dp = 1e-3;
        let w2 = inlet.flow(coef, spec.p_amb_pa, spec.p_amb_pa - 1000.0 + dp);
        let lambda = inlet.dp_ic_dt(spec.t_amb_k, w2, w) / dp;
        assert!(lambda < -30.0 && lambda > -120.0, "{lambda}");
    }
}
