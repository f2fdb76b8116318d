//! Base-load calibration (turbine-model.md §3.2): every derived constant of §3.1 tagged "D"
//! (cp_g, W_ch0, eta_c0, C_in, G0, K_t, dh_is0, eta_t0, C_ex, L0, P_sh0...) is computed here from the
//! published base-load data in [`PlantSpec`], so that the model passes exactly through the
//! base-load point: inputs (IGV open, base fuel flow) give the published P_e, T_ot and W_ex.

use crate::compressor::{speed_line_position, t_out_isentropic_eff};
use crate::error::{Result, TurbineError};
use crate::params::PlantSpec;
use crate::thermo::{Gas, P_STD_PA, T_REF_K, T_STD_K, phi};

/// Derived constants and the base-load design state (all SI).
#[derive(Debug, Clone, PartialEq)]
pub struct PlantCalibration {
    /// Base-load fuel flow `M_f0 = P_e0 / (eta_el LHV)` (kg/s).
    pub m_f0_kg_s: f64,
    /// Base-load turbine/exhaust flow `W_t0 = W_ex0` (kg/s).
    pub w_t0_kg_s: f64,
    /// Base-load compressor flow `W_c0 = W_t0 - M_f0` (kg/s).
    pub w_c0_kg_s: f64,
    /// Base-load compressor-inlet pressure `p_ic0 = p_amb - dp_in` (Pa).
    pub p_ic0_pa: f64,
    /// Base-load compressor-discharge pressure `p_oc0 = PR0 p_ic0` (Pa).
    pub p_oc0_pa: f64,
    /// Base-load compressor-discharge temperature (K).
    pub t_oc0_k: f64,
    /// Base-load position on the speed line `w0 = W_corr / W_ch`.
    pub w0: f64,
    /// Peak compressor efficiency `eta_c0` (§2.3).
    pub eta_c0: f64,
    /// Corrected choke flow at design speed, IGV open, `W_ch0` (kg/s).
    pub w_ch0_kg_s: f64,
    /// Inlet duct coefficient `C_in` (§2.1, SI with `phi`).
    pub c_in: f64,
    /// Effective gas specific heat `cp_g` closing the base-load energy balance (J/(kg K)).
    pub cp_gas_j_kgk: f64,
    /// Base-load turbine inlet temperature `T_3` (K).
    pub t_30_k: f64,
    /// Base-load combustor flow function `G0 = W_c sqrt(T_oc) / p_oc` (SI).
    pub g0: f64,
    /// Base-load turbine inlet pressure `p_3 = p_oc (1 - eps0)` (Pa).
    pub p_30_pa: f64,
    /// Base-load exhaust plenum pressure `p_ot0 = p_amb + dp_ex` (Pa).
    pub p_ot0_pa: f64,
    /// Base-load turbine pressure ratio `PR_t0`.
    pub pr_t0: f64,
    /// Stodola flow coefficient `K_t` (kg K^0.5/(s Pa)) (§2.5).
    pub k_t: f64,
    /// Base-load isentropic enthalpy drop `dh_is0` (J/kg).
    pub dh_is0_j_kg: f64,
    /// Peak turbine efficiency `eta_t0`.
    pub eta_t0: f64,
    /// Exhaust duct coefficient `C_ex` (§2.6, SI with `phi`).
    pub c_ex: f64,
    /// Base-load compressor power `P_c0` (W).
    pub p_c0_w: f64,
    /// Base-load turbine power `P_t0` (W).
    pub p_t0_w: f64,
    /// Base-load shaft power `P_sh0 = P_e0 / eta_mech` (W).
    pub p_sh0_w: f64,
    /// Constant loss `L0 = P_sh0 - P_e0 - L2` (W) (§2.7).
    pub l0_w: f64,
    /// Base-load surge margin `PR_s0 / PR0 - 1`.
    pub surge_margin0: f64,
    /// Base-load combustor gas mass `m_b0` (kg).
    pub m_b0_kg: f64,
}

impl PlantCalibration {
    /// Computes the derived constants from the base-load data of `spec` (§3.2).
    ///
    /// # Errors
    /// [`TurbineError::InvalidParameter`] if `spec` does not validate, and
    /// [`TurbineError::Calibration`] if a derived constant is not physical (e.g. an efficiency
    /// above one or a negative constant loss).
    pub fn from_spec(spec: &PlantSpec) -> Result<Self> {
        spec.validate()?;
        let air = Gas {
            cp_j_kgk: spec.cp_air_j_kgk,
            r_j_kgk: spec.r_air_j_kgk,
        };
        let m_f0 = spec.base_p_e_w / (spec.base_eta_el * spec.lhv_j_kg);
        let w_t0 = spec.base_w_ex_kg_s;
        let w_c0 = w_t0 - m_f0;
        // Inlet duct (§2.1): C_in gives dp_in at the base flow.
        let p_ic0 = spec.p_amb_pa - spec.base_dp_inlet_pa;
        let d2 = spec.phi_smoothing_pa * spec.phi_smoothing_pa;
        let rho_amb = spec.p_amb_pa / (spec.r_air_j_kgk * spec.t_amb_k);
        let c_in = w_c0 / (rho_amb.sqrt() * phi(spec.base_dp_inlet_pa, d2));
        // Compressor (§2.3) at design speed with IGV open (f_a = 1).
        let p_oc0 = spec.base_pr * p_ic0;
        let t_oc0 = t_out_isentropic_eff(spec.t_amb_k, spec.base_pr, air.kappa(), spec.base_eta_c);
        let x0 = (spec.base_pr - 1.0) / (spec.pr_surge - 1.0);
        let w0 = speed_line_position(x0, spec.speed_line_s, 1.0 / spec.speed_line_k);
        let theta = spec.t_amb_k / T_STD_K;
        let n_c = 1.0 / theta.sqrt();
        let eta_speed = 1.0 - spec.eff_speed_curv * (n_c - 1.0).powi(2);
        let eta_flow = 1.0 - spec.eff_flow_curv * (w0 - spec.eff_flow_peak).powi(2);
        let eta_c0 = spec.base_eta_c / (eta_flow * eta_speed);
        let delta0 = p_ic0 / P_STD_PA;
        let w_ch0 = w_c0 * theta.sqrt() / (w0 * delta0 * n_c.powf(spec.choke_speed_exp));
        let p_c0 = w_c0 * spec.cp_air_j_kgk * (t_oc0 - spec.t_amb_k);
        // Shaft (§2.7) and the effective gas cp closing the energy balance:
        // P_sh = eta_b M_f LHV + W_c h_a(T_amb) - W_t h_g(T_ot).
        let p_sh0 = spec.base_p_e_w / spec.base_eta_mech;
        let q_fuel = spec.eta_burner * m_f0 * spec.lhv_j_kg;
        let cp_g = (q_fuel + w_c0 * air.enthalpy(spec.t_amb_k) - p_sh0)
            / (w_t0 * (spec.base_t_ot_k - T_REF_K));
        let gas = Gas {
            cp_j_kgk: cp_g,
            r_j_kgk: spec.r_gas_j_kgk,
        };
        // Combustor energy balance (1.2) at steady state gives T_3.
        let t_30 = T_REF_K + (w_c0 * air.enthalpy(t_oc0) + q_fuel) / (w_t0 * cp_g);
        let g0 = w_c0 * t_oc0.sqrt() / p_oc0;
        let p_30 = p_oc0 * (1.0 - spec.combustor_dp_frac);
        // Turbine (§2.5): Stodola coefficient and efficiency from the published exhaust temperature.
        let p_ot0 = spec.p_amb_pa + spec.base_dp_exhaust_pa;
        let pr_t0 = p_30 / p_ot0;
        let k_t = w_t0 * t_30.sqrt() / (p_30 * (1.0 - pr_t0.powi(-2)).sqrt());
        let dh_is0 = cp_g * t_30 * (1.0 - pr_t0.powf(-gas.kappa()));
        let eta_t0 = cp_g * (t_30 - spec.base_t_ot_k) / dh_is0;
        let p_t0 = w_t0 * cp_g * (t_30 - spec.base_t_ot_k);
        // Exhaust duct (§2.6).
        let rho_ot0 = p_ot0 / (spec.r_gas_j_kgk * spec.base_t_ot_k);
        let c_ex = w_t0 / (rho_ot0.sqrt() * phi(spec.base_dp_exhaust_pa, d2));
        let l0 = p_sh0 - spec.base_p_e_w - spec.loss_l2_w;
        let calibration = Self {
            m_f0_kg_s: m_f0,
            w_t0_kg_s: w_t0,
            w_c0_kg_s: w_c0,
            p_ic0_pa: p_ic0,
            p_oc0_pa: p_oc0,
            t_oc0_k: t_oc0,
            w0,
            eta_c0,
            w_ch0_kg_s: w_ch0,
            c_in,
            cp_gas_j_kgk: cp_g,
            t_30_k: t_30,
            g0,
            p_30_pa: p_30,
            p_ot0_pa: p_ot0,
            pr_t0,
            k_t,
            dh_is0_j_kg: dh_is0,
            eta_t0,
            c_ex,
            p_c0_w: p_c0,
            p_t0_w: p_t0,
            p_sh0_w: p_sh0,
            l0_w: l0,
            surge_margin0: spec.pr_surge / spec.base_pr - 1.0,
            m_b0_kg: p_oc0 * spec.v_b_m3 / (spec.r_gas_j_kgk * t_30),
        };
        calibration.check(spec)?;
        Ok(calibration)
    }

    fn check(&self, spec: &PlantSpec) -> Result<()> {
        let positive = [
            ("w_c0_kg_s", self.w_c0_kg_s),
            ("c_in", self.c_in),
            ("w_ch0_kg_s", self.w_ch0_kg_s),
            ("k_t", self.k_t),
            ("dh_is0_j_kg", self.dh_is0_j_kg),
            ("c_ex", self.c_ex),
            ("l0_w", self.l0_w),
            ("m_b0_kg", self.m_b0_kg),
            ("p_30_pa", self.p_30_pa),
        ];
        for (what, value) in positive {
            if !(value.is_finite() && value >= 0.0) {
                return Err(TurbineError::Calibration { what, value });
            }
        }
        let unit = [("eta_c0", self.eta_c0), ("eta_t0", self.eta_t0)];
        for (what, value) in unit {
            if !(value > 0.0 && value < 1.0) {
                return Err(TurbineError::Calibration { what, value });
            }
        }
        if !(self.cp_gas_j_kgk > spec.r_gas_j_kgk) {
            return Err(TurbineError::Calibration {
                what: "cp_gas_j_kgk",
                value: self.cp_gas_j_kgk,
            });
        }
        if !(self.t_30_k > spec.base_t_ot_k) {
            return Err(TurbineError::Calibration {
                what: "t_30_k",
                value: self.t_30_k,
            });
        }
        if !(self.pr_t0 > 1.0) {
            return Err(TurbineError::Calibration {
                what: "pr_t0",
                value: self.pr_t0,
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    #[test]
    fn derived_constants_match_section_3() {
        let c = PlantCalibration::from_spec(&PlantSpec::nominal()).unwrap();
        // §3.1 / §3.2 published (rounded) values.
        assert!(rel(c.m_f0_kg_s, 2.785) < 5e-4, "{}", c.m_f0_kg_s);
        assert!(rel(c.w_c0_kg_s, 143.05) < 5e-4);
        assert!(rel(c.p_oc0_pa, 12.240e5) < 5e-4);
        assert!(rel(c.t_oc0_k, 633.6) < 5e-4);
        assert!(rel(c.eta_c0, 0.8702) < 1e-4, "{}", c.eta_c0);
        assert!(rel(c.w_ch0_kg_s, 152.77) < 5e-4, "{}", c.w_ch0_kg_s);
        assert!(rel(c.c_in, 4.0896) < 5e-4, "{}", c.c_in);
        assert!(rel(c.c_ex, 4.3894) < 5e-4, "{}", c.c_ex);
        assert!(rel(c.cp_gas_j_kgk, 1116.0) < 1e-3, "{}", c.cp_gas_j_kgk);
        assert!(rel(c.t_30_k, 1389.0) < 1e-3, "{}", c.t_30_k);
        assert!(rel(c.g0, 2.942e-3) < 5e-4, "{}", c.g0);
        assert!(rel(c.p_30_pa, 11.81e5) < 5e-4);
        assert!(rel(c.pr_t0, 11.38) < 5e-4, "{}", c.pr_t0);
        assert!(rel(c.k_t, 4.6202e-3) < 1e-3, "{}", c.k_t);
        assert!(rel(c.dh_is0_j_kg, 720.9e3) < 1e-3, "{}", c.dh_is0_j_kg);
        assert!(rel(c.eta_t0, 0.8828) < 1e-3, "{}", c.eta_t0);
        assert!(rel(c.p_t0_w, 92.8e6) < 1e-3, "{}", c.p_t0_w);
        assert!(rel(c.p_c0_w, 49.7e6) < 1e-3, "{}", c.p_c0_w);
        assert!(rel(c.p_sh0_w, 43.14e6) < 1e-4, "{}", c.p_sh0_w);
        assert!(rel(c.l0_w, 0.452e6) < 5e-3, "{}", c.l0_w);
        assert!(rel(c.m_b0_kg, 30.7) < 2e-3, "{}", c.m_b0_kg);
        assert!(rel(c.surge_margin0, 0.18) < 0.01);
    }

    /// Trims the whole model (component maps, Newton) at IGV fully open and the calibrated base
    /// fuel flow, and checks the published base-load data of `spec` (§3.2, [S11], [S14]) at the
    /// converged point: none of these quantities is read from the calibration, they come out of
    /// the duct, compressor, combustor, Stodola, heat-soak and loss equations.
    fn check_base_anchors_by_trim(spec: &PlantSpec) {
        let plant = crate::Plant::new(spec.clone()).unwrap();
        let exo = crate::Exogenous::nominal(spec);
        let m_f0 = plant.calibration().m_f0_kg_s;
        let steady = plant.trim(spec.igv_open_deg, m_f0, &exo).unwrap();
        let p = &steady.point;
        let checks = [
            ("P_e", p.shaft.p_e_w, spec.base_p_e_w),
            ("T_ot", p.heat_soak.t_ot_k, spec.base_t_ot_k),
            ("W_ex", p.w_ex_kg_s, spec.base_w_ex_kg_s),
            (
                "eta_el",
                p.shaft.p_e_w / (m_f0 * spec.lhv_j_kg),
                spec.base_eta_el,
            ),
            ("PR", p.compressor.pr, spec.base_pr),
            ("eta_c", p.compressor.eta_c, spec.base_eta_c),
            ("dp_in", spec.p_amb_pa - p.p_ic_pa, spec.base_dp_inlet_pa),
            ("dp_ex", p.p_ot_pa - spec.p_amb_pa, spec.base_dp_exhaust_pa),
            (
                "eta_mech",
                p.shaft.p_e_w / p.shaft.p_sh_w,
                spec.base_eta_mech,
            ),
            ("dp_b", 1.0 - p.p_3_pa / p.p_oc_pa, spec.combustor_dp_frac),
        ];
        for (name, got, want) in checks {
            // The trim converges to a scaled residual of 1e-12; 1e-9 leaves room for its
            // conditioning.
            assert!(rel(got, want) < 1e-9, "{name}: {got} vs {want}");
        }
        // First law over the whole engine, with the exhaust enthalpy at the trimmed T_ot:
        // eta_b M_f LHV + W_c h_a(T_amb) = P_sh + W_t h_g(T_ot) (steady: no heat soak, Q_m = 0).
        let c = plant.calibration();
        let heat_in = spec.eta_burner * m_f0 * spec.lhv_j_kg
            + p.compressor.w_c_kg_s * spec.cp_air_j_kgk * (spec.t_amb_k - T_REF_K);
        let heat_out =
            p.shaft.p_sh_w + p.expander.w_t_kg_s * c.cp_gas_j_kgk * (p.heat_soak.t_ot_k - T_REF_K);
        assert!(rel(heat_out, heat_in) < 1e-9, "{heat_out} vs {heat_in}");
    }

    #[test]
    fn trimmed_base_point_reproduces_the_published_anchors() {
        let spec = PlantSpec::nominal();
        check_base_anchors_by_trim(&spec);
        // The published heat rate of [S11], 11 247 kJ/kWh, is the efficiency of the data set.
        let heat_rate_kj_kwh = 3600.0 / spec.base_eta_el;
        assert!(rel(heat_rate_kj_kwh, 11_247.0) < 5e-4, "{heat_rate_kj_kwh}");
    }

    #[test]
    fn a_recalibrated_machine_reproduces_its_own_anchors() {
        // Another unit of the class: smaller, hotter, less efficient, with other losses.
        let mut spec = PlantSpec::nominal();
        for (name, value) in [
            ("base_p_e_w", 38.0e6),
            ("base_eta_el", 0.305),
            ("base_t_ot_k", 830.0),
            ("base_w_ex_kg_s", 140.0),
            ("base_pr", 11.8),
            ("base_eta_c", 0.865),
            ("base_dp_inlet_pa", 1200.0),
            ("base_dp_exhaust_pa", 3000.0),
            ("base_eta_mech", 0.975),
        ] {
            spec.set(name, value).unwrap();
        }
        check_base_anchors_by_trim(&spec);
    }

    #[test]
    fn unphysical_base_data_is_rejected() {
        let mut spec = PlantSpec::nominal();
        spec.loss_l2_w = 5.0e6; // Larger than the total loss.
        assert!(matches!(
            PlantCalibration::from_spec(&spec),
            Err(TurbineError::Calibration { what: "l0_w", .. })
        ));
    }
}
