//! Lumped compressor-discharge/combustor/transition volume (turbine-model.md eq. 1.2 and §2.2,
//! §2.4): mass and energy balances of the hot gas (`dm_b/dt`, `dT_3/dt`), the plenum pressure
//! `p_oc = m_b R_g T_3 / V_b` and the "cold loss" pressure drop `eps = eps0 (G/G0)^2`.

use crate::calibration::PlantCalibration;
use crate::params::PlantSpec;
use crate::thermo::Gas;

/// The combustor volume.
#[derive(Debug, Clone, PartialEq)]
pub struct Combustor {
    /// `R_g / V_b` (J/(kg K m³)).
    pub r_over_v: f64,
    /// Air properties (compressor delivery).
    pub air: Gas,
    /// Combustion-gas properties.
    pub gas: Gas,
    /// Lower heating value of the fuel `LHV` (J/kg).
    pub lhv_j_kg: f64,
    /// Combustion efficiency `eta_b`.
    pub eta_burner: f64,
    /// Base pressure-loss fraction `eps0`.
    pub eps0: f64,
    /// `1 / G0^2`.
    pub inv_g0_sq: f64,
    /// `eps0 / G0^2`.
    pub loss_coef: f64,
    /// `1 / cv_g` (kg K/J).
    pub inv_cv_gas: f64,
}

/// Mass and temperature derivatives of the combustor volume.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CombustorRates {
    /// `dm_b/dt` (kg/s).
    pub dm_b_dt: f64,
    /// `dT_3/dt` (K/s).
    pub dt_3_dt: f64,
}

impl Combustor {
    /// Builds the combustor from the spec and the calibration (cp_g, G0).
    #[must_use]
    pub fn new(spec: &PlantSpec, calibration: &PlantCalibration) -> Self {
        Self {
            r_over_v: spec.r_gas_j_kgk / spec.v_b_m3,
            air: Gas {
                cp_j_kgk: spec.cp_air_j_kgk,
                r_j_kgk: spec.r_air_j_kgk,
            },
            gas: Gas {
                cp_j_kgk: calibration.cp_gas_j_kgk,
                r_j_kgk: spec.r_gas_j_kgk,
            },
            lhv_j_kg: spec.lhv_j_kg,
            eta_burner: spec.eta_burner,
            eps0: spec.combustor_dp_frac,
            inv_g0_sq: 1.0 / (calibration.g0 * calibration.g0),
            loss_coef: spec.combustor_dp_frac / (calibration.g0 * calibration.g0),
            inv_cv_gas: 1.0 / (calibration.cp_gas_j_kgk - spec.r_gas_j_kgk),
        }
    }

    /// Plenum pressure `p_oc = m_b R_g T_3 / V_b` (Pa) (§2.2).
    #[inline]
    #[must_use]
    pub fn pressure(&self, m_b_kg: f64, t_3_k: f64) -> f64 {
        m_b_kg * self.r_over_v * t_3_k
    }

    /// Gas mass for a given pressure and temperature (inverse of [`Combustor::pressure`]).
    #[inline]
    #[must_use]
    pub fn mass(&self, p_oc_pa: f64, t_3_k: f64) -> f64 {
        p_oc_pa / (self.r_over_v * t_3_k)
    }

    /// Turbine inlet pressure `p_3 = p_oc (1 - eps0 (G/G0)^2)`, `G = W_c sqrt(T_oc)/p_oc` (§2.4).
    #[inline]
    #[must_use]
    pub fn exit_pressure(&self, w_c_kg_s: f64, t_oc_k: f64, p_oc_pa: f64) -> f64 {
        // p_oc eps0 G^2 / G0^2 = (eps0 / (G0^2 p_oc)) W_c^2 T_oc: no square root, and the factor in
        // p_oc does not wait for the compressor.
        let loss_per_flow = self.loss_coef / p_oc_pa;
        p_oc_pa - loss_per_flow * (w_c_kg_s * w_c_kg_s) * t_oc_k
    }

    /// Combustion efficiency `min(eta_b m, 1)` with the unknown-input multiplier `m = 1 + x`
    /// of §4.1.
    #[inline]
    #[must_use]
    pub fn efficiency(&self, eta_b_mult: f64) -> f64 {
        (self.eta_burner * eta_b_mult).min(1.0)
    }

    /// Heat released per kg of fuel `min(eta_b m_eta, 1) LHV m_LHV` (J/kg), with the
    /// unknown-input multipliers of §4.1 (both 1 nominally).
    #[inline]
    #[must_use]
    pub fn heat_per_kg_fuel(&self, lhv_mult: f64, eta_b_mult: f64) -> f64 {
        self.efficiency(eta_b_mult) * (self.lhv_j_kg * lhv_mult)
    }

    /// Mass and energy balances (eq. 1.2) with `heat_per_kg_fuel = eta_b LHV` (J/kg, see
    /// [`Combustor::heat_per_kg_fuel`]); fuel enters at `T_ref`.
    #[inline]
    #[must_use]
    #[allow(clippy::too_many_arguments)]
    pub fn rates(
        &self,
        w_c_kg_s: f64,
        t_oc_k: f64,
        w_f_kg_s: f64,
        w_t_kg_s: f64,
        m_b_kg: f64,
        t_3_k: f64,
        heat_per_kg_fuel: f64,
    ) -> CombustorRates {
        let dm_b_dt = w_c_kg_s + w_f_kg_s - w_t_kg_s;
        let energy = w_c_kg_s * self.air.enthalpy(t_oc_k) + heat_per_kg_fuel * w_f_kg_s
            - w_t_kg_s * self.gas.enthalpy(t_3_k)
            - self.gas.internal_energy(t_3_k) * dm_b_dt;
        CombustorRates {
            dm_b_dt,
            dt_3_dt: energy * (self.inv_cv_gas / m_b_kg),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base_point_is_an_equilibrium() {
        let spec = PlantSpec::nominal();
        let c = PlantCalibration::from_spec(&spec).unwrap();
        let comb = Combustor::new(&spec, &c);
        let m_b = comb.mass(c.p_oc0_pa, c.t_30_k);
        assert!((comb.pressure(m_b, c.t_30_k) - c.p_oc0_pa).abs() < 1e-6);
        assert!((comb.exit_pressure(c.w_c0_kg_s, c.t_oc0_k, c.p_oc0_pa) - c.p_30_pa).abs() < 1e-6);
        let rates = comb.rates(
            c.w_c0_kg_s,
            c.t_oc0_k,
            c.m_f0_kg_s,
            c.w_t0_kg_s,
            m_b,
            c.t_30_k,
            comb.heat_per_kg_fuel(1.0, 1.0),
        );
        assert!(rates.dm_b_dt.abs() < 1e-12);
        assert!(rates.dt_3_dt.abs() < 1e-6, "{}", rates.dt_3_dt);
    }

    #[test]
    fn more_fuel_heats_the_gas() {
        let spec = PlantSpec::nominal();
        let c = PlantCalibration::from_spec(&spec).unwrap();
        let comb = Combustor::new(&spec, &c);
        let m_b = comb.mass(c.p_oc0_pa, c.t_30_k);
        let rates = comb.rates(
            c.w_c0_kg_s,
            c.t_oc0_k,
            1.05 * c.m_f0_kg_s,
            c.w_t0_kg_s,
            m_b,
            c.t_30_k,
            comb.heat_per_kg_fuel(1.0, 1.0),
        );
        assert!(rates.dt_3_dt > 0.0 && rates.dm_b_dt > 0.0);
    }
}
