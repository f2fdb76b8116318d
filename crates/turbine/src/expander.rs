//! Turbine expander, cooling lumped (turbine-model.md §2.5): Stodola-ellipse flow
//! `W_t = K_t p_3 / sqrt(T_3) sqrt(1 - PR_t^-2)`, isentropic drop
//! `dh_is = cp_g T_3 (1 - PR_t^(-R_g/cp_g))`, a parabolic velocity-ratio efficiency
//! `eta_t = eta_t0 [1 - c_t (nu - 1)^2]`, `nu = N sqrt(dh_is0 / dh_is)`, and the expansion
//! temperature `T_t,exp = T_3 - eta_t dh_is / cp_g`. (File named `expander` to avoid clashing with
//! the crate name.)

use crate::calibration::PlantCalibration;
use crate::params::PlantSpec;
use crate::thermo::{PowerNear, guard};

/// Lowest turbine pressure ratio used in the flow law (guard of §5).
pub const PR_T_MIN: f64 = 1.0001;

/// The turbine expander.
#[derive(Debug, Clone, PartialEq)]
pub struct Expander {
    /// Stodola coefficient `K_t` (kg K^0.5/(s Pa)).
    pub k_t: f64,
    /// `cp_g` (J/(kg K)).
    pub cp_gas_j_kgk: f64,
    /// `R_g / cp_g`.
    pub kappa: f64,
    /// `1 / cp_g`.
    pub inv_cp_gas: f64,
    /// Base isentropic drop `dh_is0` (J/kg).
    pub dh_is0_j_kg: f64,
    /// Peak efficiency `eta_t0`.
    pub eta_t0: f64,
    /// Efficiency curvature `c_t`.
    pub c_t: f64,
    /// `PR_T_MIN^-kappa`, the largest `PR_t^-kappa` (the guard of §5).
    pub max_pr_t_kappa: f64,
    /// `sqrt(dh_is0 / cp_g)` (K^0.5).
    pub sqrt_dh_is0_over_cp: f64,
}

/// The turbine operating point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExpanderPoint {
    /// Mass flow `W_t` (kg/s).
    pub w_t_kg_s: f64,
    /// Pressure ratio `PR_t = p_3 / p_ot` (guarded at [`PR_T_MIN`]).
    pub pr_t: f64,
    /// Isentropic enthalpy drop `dh_is` (J/kg).
    pub dh_is_j_kg: f64,
    /// Isentropic efficiency `eta_t`.
    pub eta_t: f64,
    /// Expansion outlet temperature `T_t,exp` before heat soak (K).
    pub t_exp_k: f64,
    /// Power `P_t = W_t cp_g (T_3 - T_t,exp)` (W).
    pub p_t_w: f64,
}

impl Expander {
    /// Builds the expander from the calibration (K_t, dh_is0, eta_t0, cp_g).
    #[must_use]
    pub fn new(spec: &PlantSpec, calibration: &PlantCalibration) -> Self {
        Self {
            k_t: calibration.k_t,
            cp_gas_j_kgk: calibration.cp_gas_j_kgk,
            kappa: spec.r_gas_j_kgk / calibration.cp_gas_j_kgk,
            inv_cp_gas: 1.0 / calibration.cp_gas_j_kgk,
            dh_is0_j_kg: calibration.dh_is0_j_kg,
            eta_t0: calibration.eta_t0,
            c_t: spec.eff_turbine_curv,
            max_pr_t_kappa: PR_T_MIN.powf(-spec.r_gas_j_kgk / calibration.cp_gas_j_kgk),
            sqrt_dh_is0_over_cp: (calibration.dh_is0_j_kg / calibration.cp_gas_j_kgk).sqrt(),
        }
    }

    /// The power laws of the turbine right-hand side (`evaluate_with`).
    #[must_use]
    pub fn powers(&self) -> ExpanderPowers {
        ExpanderPowers {
            inlet: PowerNear::new(-self.kappa),
            back: PowerNear::new(self.kappa),
        }
    }

    /// Operating point for inlet `p_3`, `T_3`, back pressure `p_ot`, speed `N` and the health
    /// multipliers on `K_t` and `eta_t`.
    #[must_use]
    pub fn evaluate(
        &self,
        p_3_pa: f64,
        t_3_k: f64,
        p_ot_pa: f64,
        speed_pu: f64,
        k_t_mult: f64,
        eta_t_mult: f64,
    ) -> ExpanderPoint {
        let mut powers = self.powers();
        self.evaluate_with::<true>(
            p_3_pa,
            t_3_k,
            p_ot_pa,
            speed_pu,
            k_t_mult,
            eta_t_mult,
            &mut powers,
            &mut true,
        )
    }

    /// As [`Expander::evaluate`], with the power laws from `powers` (as in
    /// [`crate::compressor::Compressor::evaluate_with`]). Arranged so that no division waits for
    /// the inlet pressure `p_3` (the end of the compressor chain):
    /// `PR_t^(-kappa) = p_ot^kappa p_3^(-kappa)`, `W_t = K_t sqrt(p_3^2 - p_ot^2) / sqrt(T_3)` and
    /// the expansion drop in terms of `sqrt(1 - PR_t^(-kappa))`, with `PR_t` guarded at
    /// [`PR_T_MIN`].
    #[inline(always)]
    #[must_use]
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn evaluate_with<const EXACT: bool>(
        &self,
        p_3_pa: f64,
        t_3_k: f64,
        p_ot_pa: f64,
        speed_pu: f64,
        k_t_mult: f64,
        eta_t_mult: f64,
        powers: &mut ExpanderPowers,
        ok: &mut bool,
    ) -> ExpanderPoint {
        // Terms of the inlet temperature and back pressure alone (known early).
        let inv_sqrt_t_3 = 1.0 / t_3_k.sqrt();
        let speed_scale = speed_pu * self.sqrt_dh_is0_over_cp * inv_sqrt_t_3;
        let back = powers.back.eval::<EXACT>(p_ot_pa, ok);
        // PR_t >= PR_T_MIN, i.e. p_ot <= p_3 / PR_T_MIN.
        let p_3_sq = p_3_pa * p_3_pa;
        let flow_sq = guard::<EXACT>(
            p_3_sq - p_ot_pa * p_ot_pa,
            MIN_FLOW_FACTOR * p_3_sq,
            f64::INFINITY,
            ok,
        );
        let w_t_kg_s = self.k_t * k_t_mult * inv_sqrt_t_3 * flow_sq.sqrt();
        let pr_t_kappa = guard::<EXACT>(
            back * powers.inlet.eval::<EXACT>(p_3_pa, ok),
            0.0,
            self.max_pr_t_kappa,
            ok,
        );
        // u = 1 - PR_t^-kappa = dh_is / (cp_g T_3); nu = S / sqrt(u) with S = N sqrt(dh_is0 /
        // (cp_g T_3)), so eta_t u = eta_t0 m [u - c_t (S - sqrt(u))^2]: one square root.
        let unexpanded = 1.0 - pr_t_kappa;
        let sqrt_u = unexpanded.sqrt();
        let eta_scale = self.eta_t0 * eta_t_mult;
        let off_design = speed_scale - sqrt_u;
        let drop_k = t_3_k * eta_scale * (unexpanded - self.c_t * off_design * off_design);
        let nu = speed_scale / sqrt_u;
        ExpanderPoint {
            w_t_kg_s,
            pr_t: (p_3_pa / p_ot_pa).max(PR_T_MIN),
            dh_is_j_kg: self.cp_gas_j_kgk * t_3_k * unexpanded,
            eta_t: eta_scale * (1.0 - self.c_t * (nu - 1.0) * (nu - 1.0)),
            t_exp_k: t_3_k - drop_k,
            p_t_w: w_t_kg_s * self.cp_gas_j_kgk * drop_k,
        }
    }
}

/// `1 - PR_T_MIN^-2`: the Stodola flow factor at the guard.
const MIN_FLOW_FACTOR: f64 = 1.0 - 1.0 / (PR_T_MIN * PR_T_MIN);

/// The two power laws of the turbine, `p_3^-kappa` and `p_ot^kappa` (see [`PowerNear`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExpanderPowers {
    inlet: PowerNear,
    back: PowerNear,
}

impl ExpanderPoint {
    /// Slope of the Stodola flow in the back pressure at fixed inlet state,
    /// `d W_t / d p_ot = -W_t r / (p_3 (1 - r^2))`, `r = 1/PR_t` (kg/(s Pa)).
    #[must_use]
    pub fn back_pressure_slope(&self, p_3_pa: f64) -> f64 {
        let r = 1.0 / self.pr_t;
        -self.w_t_kg_s * r / (p_3_pa * (1.0 - r * r))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base_point_reproduces_calibration() {
        let spec = PlantSpec::nominal();
        let c = PlantCalibration::from_spec(&spec).unwrap();
        let turbine = Expander::new(&spec, &c);
        let point = turbine.evaluate(c.p_30_pa, c.t_30_k, c.p_ot0_pa, 1.0, 1.0, 1.0);
        assert!((point.w_t_kg_s - c.w_t0_kg_s).abs() < 1e-9);
        assert!((point.t_exp_k - spec.base_t_ot_k).abs() < 1e-9);
        assert!((point.p_t_w - c.p_t0_w).abs() < 1e-3);
        assert!((point.eta_t - c.eta_t0).abs() < 1e-12);
    }

    #[test]
    fn flow_is_nearly_choked() {
        let spec = PlantSpec::nominal();
        let c = PlantCalibration::from_spec(&spec).unwrap();
        let turbine = Expander::new(&spec, &c);
        let a = turbine.evaluate(c.p_30_pa, c.t_30_k, c.p_ot0_pa, 1.0, 1.0, 1.0);
        let b = turbine.evaluate(c.p_30_pa, c.t_30_k, 1.02 * c.p_ot0_pa, 1.0, 1.0, 1.0);
        let sensitivity = (b.w_t_kg_s / a.w_t_kg_s - 1.0) / 0.02;
        assert!(sensitivity < 0.0 && sensitivity > -0.02, "{sensitivity}");
        let none = turbine.evaluate(c.p_ot0_pa, c.t_30_k, c.p_ot0_pa, 1.0, 1.0, 1.0);
        assert!(none.pr_t == PR_T_MIN && none.w_t_kg_s > 0.0);
    }
}
