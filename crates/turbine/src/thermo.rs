//! Gas properties and the smooth duct-flow law shared by the components: ideal-gas enthalpy and
//! internal energy with constant specific heats (turbine-model.md §1, eq. 1.2) and the smooth
//! square root `phi` of §2.1/§2.6.

/// Enthalpy reference temperature `T_ref` (K); fuel enters the combustor at `T_ref`.
pub const T_REF_K: f64 = 288.15;
/// Standard-day temperature of the corrected quantities `theta = T/288.15` (K).
pub const T_STD_K: f64 = 288.15;
/// Standard-day pressure of the corrected quantities `delta = p/101325` (Pa).
pub const P_STD_PA: f64 = 101_325.0;

/// A calorically perfect gas: `h(T) = cp (T - T_ref)`, `u(T) = h(T) - R T` (eq. 1.2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gas {
    /// Specific heat at constant pressure (J/(kg K)).
    pub cp_j_kgk: f64,
    /// Gas constant (J/(kg K)).
    pub r_j_kgk: f64,
}

impl Gas {
    /// Specific enthalpy `h(T) = cp (T - T_ref)` (J/kg).
    #[inline]
    #[must_use]
    pub fn enthalpy(&self, t_k: f64) -> f64 {
        self.cp_j_kgk * (t_k - T_REF_K)
    }

    /// Specific internal energy `u(T) = h(T) - R T` (J/kg).
    #[inline]
    #[must_use]
    pub fn internal_energy(&self, t_k: f64) -> f64 {
        self.enthalpy(t_k) - self.r_j_kgk * t_k
    }

    /// Specific heat at constant volume `cv = cp - R` (J/(kg K)).
    #[inline]
    #[must_use]
    pub fn cv(&self) -> f64 {
        self.cp_j_kgk - self.r_j_kgk
    }

    /// Isentropic exponent `R / cp` of the pressure-ratio power laws.
    #[inline]
    #[must_use]
    pub fn kappa(&self) -> f64 {
        self.r_j_kgk / self.cp_j_kgk
    }
}

/// Smooth signed square root `phi(dp) = dp / (dp^2 + d^2)^(1/4)` (§2.1), with `d2 = d^2` in Pa².
///
/// Equals `sign(dp) sqrt(|dp|)` for `|dp| >> d` and is linear through zero, so reverse flow and
/// zero pressure drop stay smooth.
#[inline]
#[must_use]
pub fn phi(dp_pa: f64, d2_pa2: f64) -> f64 {
    dp_pa / (dp_pa * dp_pa + d2_pa2).sqrt().sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn phi_is_a_smooth_signed_sqrt() {
        let d2 = 50.0_f64 * 50.0;
        assert!((phi(1.0e4, d2) - 100.0).abs() / 100.0 < 1e-4);
        assert!((phi(-1.0e4, d2) + 100.0).abs() / 100.0 < 1e-4);
        assert_eq!(phi(0.0, d2), 0.0);
        // Slope at zero is 1/sqrt(d).
        assert!((phi(1e-6, d2) / 1e-6 - 1.0 / 50.0_f64.sqrt()).abs() < 1e-9);
    }

    #[test]
    fn internal_energy_is_enthalpy_minus_rt() {
        let gas = Gas {
            cp_j_kgk: 1116.0,
            r_j_kgk: 287.0,
        };
        assert_eq!(gas.enthalpy(T_REF_K), 0.0);
        assert!(
            (gas.internal_energy(1000.0) - (1116.0 * (1000.0 - T_REF_K) - 287_000.0)).abs() < 1e-9
        );
        assert!((gas.cv() - 829.0).abs() < 1e-12);
    }
}
