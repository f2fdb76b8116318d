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

/// Derivative of [`phi`]: `phi'(dp) = (dp^2/2 + d^2) / (dp^2 + d^2)^(5/4)` (1/sqrt(Pa)).
#[inline]
#[must_use]
pub fn phi_slope(dp_pa: f64, d2_pa2: f64) -> f64 {
    let q = dp_pa * dp_pa + d2_pa2;
    (0.5 * dp_pa * dp_pa + d2_pa2) / (q * q.sqrt().sqrt())
}

/// `value` kept in `[lo, hi]`: clamped if `EXACT`; otherwise returned as is, `ok` turning false
/// when it is outside (or NaN), so that the caller re-evaluates exactly. The series path thus
/// has no clamp on its dependency chain; the guards bind only in unphysical states.
#[inline(always)]
pub(crate) fn guard<const EXACT: bool>(value: f64, lo: f64, hi: f64, ok: &mut bool) -> f64 {
    if EXACT {
        // Not `f64::clamp`, which panics on a NaN bound: a bound is NaN when the state is (a
        // diverging step), and the NaN must reach the state check (`Unphysical::NonFinite`).
        if value < lo {
            lo
        } else if value > hi {
            hi
        } else {
            value
        }
    } else {
        *ok &= value >= lo && value <= hi;
        value
    }
}

/// Largest relative base change `|b / b_ref - 1|` served by the series of [`PowerNear`].
pub const MAX_SERIES_STEP: f64 = 0.01;

/// `b^e` for a base that changes little between calls (the stages of a sample, and successive
/// samples): [`PowerNear::exact`] evaluates `exp(e ln b)` and makes `b` the reference `b_ref`;
/// [`PowerNear::near`] evaluates the binomial series of `(1 + d)^e`, `d = b / b_ref - 1`, to `d^5`
/// (relative truncation error about `|C(e, 6)| d^6`, `C(e, 6) = e (e-1)...(e-5) / 6!`: at
/// `|d| <= 0.01` at most 1e-12 for `-1 <= e <= 2`, and below 3e-13 for the exponents of this
/// model, -0.26 to 2) and reports whether `|d| <=`
/// [`MAX_SERIES_STEP`]; if
/// not (or before any reference), the caller evaluates exactly. The series replaces two
/// transcendental calls by a short polynomial, and keeps calls out of the right-hand side.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PowerNear {
    exponent: f64,
    /// `e == -1/2`: the exact value is `1 / sqrt(b)` rather than `exp(-ln(b) / 2)`.
    inverse_sqrt: bool,
    coefs: [f64; 5],
    inv_base: f64,
    value: f64,
}

impl PowerNear {
    /// A power with exponent `exponent` and no reference yet (the series reports "far").
    #[must_use]
    pub fn new(exponent: f64) -> Self {
        let e = exponent;
        let c2 = e * (e - 1.0) / 2.0;
        let c3 = c2 * (e - 2.0) / 3.0;
        let c4 = c3 * (e - 3.0) / 4.0;
        let c5 = c4 * (e - 4.0) / 5.0;
        Self {
            exponent,
            inverse_sqrt: exponent == -0.5,
            coefs: [e, c2, c3, c4, c5],
            inv_base: f64::NAN,
            value: f64::NAN,
        }
    }

    /// `base^e = exp(e ln base)` (`1 / sqrt(base)` for `e = -1/2`), which becomes the
    /// reference.
    pub fn exact(&mut self, base: f64) -> f64 {
        let value = if self.inverse_sqrt {
            1.0 / base.sqrt()
        } else {
            (self.exponent * base.ln()).exp()
        };
        self.inv_base = 1.0 / base;
        self.value = value;
        value
    }

    /// `base^e` by the series about the reference, and whether `base` is within
    /// [`MAX_SERIES_STEP`] of it (false for a NaN base or before any reference).
    #[inline]
    #[must_use]
    pub fn near(&self, base: f64) -> (f64, bool) {
        let d = base * self.inv_base - 1.0;
        let [c1, c2, c3, c4, c5] = self.coefs;
        // Estrin's scheme: a shorter dependency chain than Horner's.
        let d2 = d * d;
        let series = (1.0 + c1 * d) + d2 * ((c2 + c3 * d) + d2 * (c4 + c5 * d));
        (self.value * series, d.abs() <= MAX_SERIES_STEP)
    }

    /// [`PowerNear::exact`] if `EXACT`, else [`PowerNear::near`] with `ok &= ` its verdict.
    #[inline(always)]
    pub(crate) fn eval<const EXACT: bool>(&mut self, base: f64, ok: &mut bool) -> f64 {
        if EXACT {
            self.exact(base)
        } else {
            let (value, near) = self.near(base);
            *ok &= near;
            value
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn the_exact_guard_clamps_and_passes_nan_through_instead_of_panicking() {
        let mut ok = true;
        assert_eq!(guard::<true>(2.0, 0.0, 1.0, &mut ok), 1.0);
        assert_eq!(guard::<true>(-2.0, 0.0, 1.0, &mut ok), 0.0);
        assert_eq!(guard::<true>(0.5, 0.0, 1.0, &mut ok), 0.5);
        // A NaN bound (the state diverged): no panic, the value goes on to the state check.
        assert_eq!(guard::<true>(0.5, f64::NAN, f64::INFINITY, &mut ok), 0.5);
        assert!(guard::<true>(f64::NAN, 0.0, 1.0, &mut ok).is_nan());
        let mut ok = true;
        guard::<false>(2.0, 0.0, 1.0, &mut ok);
        assert!(!ok);
    }

    /// `|C(e, 6)|`, the first neglected binomial coefficient of the series.
    fn first_neglected(e: f64) -> f64 {
        ((0..6).map(|k| e - f64::from(k)).product::<f64>() / 720.0).abs()
    }

    proptest! {
        /// Within its range the series agrees with `powf` to its truncation bound
        /// `|C(e,6)| |d|^6 / (1 - |d|)` (the coefficients after the sixth shrink by at most
        /// `|d|` each, for `e > -1`), plus rounding.
        #[test]
        fn power_series_is_within_its_truncation_bound(
            e in -0.99_f64..2.0,
            reference in 0.05_f64..20.0,
            step in -0.0099_f64..0.0099,
        ) {
            let mut p = PowerNear::new(e);
            p.exact(reference);
            let base = reference * (1.0 + step);
            let (value, near) = p.near(base);
            let d = base / reference - 1.0;
            prop_assert!(near);
            let bound = first_neglected(e) * d.abs().powi(6) / (1.0 - d.abs()) + 1e-14;
            let err = (value / base.powf(e) - 1.0).abs();
            prop_assert!(err <= bound, "e {} d {}: {:e} > {:e}", e, d, err, bound);
        }
    }

    #[test]
    fn power_series_matches_exact_power_near_the_reference() {
        for e in [0.8, 1.0 / 3.0, 0.2856, 0.2572, -0.5, 0.5, 2.0] {
            let mut p = PowerNear::new(e);
            assert!(!p.near(0.83).1, "no reference yet");
            let reference = 0.83;
            assert_eq!(p.exact(reference), (e * f64::ln(reference)).exp());
            for d in [-0.0099, -0.005, -1e-3, 1e-6, 1e-3, 0.005, 0.0099] {
                let b = reference * (1.0 + d);
                let (got, near) = p.near(b);
                let exact = b.powf(e);
                assert!(near);
                assert!(
                    (got / exact - 1.0).abs() < 2e-12,
                    "e {e} d {d}: {got} vs {exact}"
                );
            }
            // Far from the reference, or NaN: the series says so.
            assert!(!p.near(reference * 1.011).1 && !p.near(0.5).1 && !p.near(f64::NAN).1);
            let mut ok = true;
            assert_eq!(p.eval::<false>(0.83, &mut ok), p.near(0.83).0);
            assert!(ok);
            p.eval::<false>(0.9, &mut ok);
            assert!(!ok);
        }
    }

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
    fn phi_slope_is_the_derivative_of_phi() {
        let d2 = 50.0_f64 * 50.0;
        for dp in [-3000.0, -10.0, 0.0, 25.0, 1000.0, 2500.0] {
            let e = 1e-3;
            let numeric = (phi(dp + e, d2) - phi(dp - e, d2)) / (2.0 * e);
            assert!((phi_slope(dp, d2) / numeric - 1.0).abs() < 1e-8, "{dp}");
        }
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
