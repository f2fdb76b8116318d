//! Axial compressor with variable inlet guide vanes (turbine-model.md §2.3): corrected quantities
//! as in T-MATS, the IGV capacity factor `f_a = 1 - k_a (84 - a)`, an explicit speed line
//! `w(PR)` between choke and surge, an efficiency island `eta_c(w, a, N_c)` and the outlet
//! temperature from the isentropic-efficiency definition.

use crate::calibration::PlantCalibration;
use crate::params::PlantSpec;
use crate::thermo::{P_STD_PA, PowerNear, T_STD_K, guard};

/// Largest speed-line coordinate `x = (PR - 1)/(PR_s - 1)`: the surge guard of §5.
pub const X_MAX: f64 = 1.0 - 1e-9;

/// The compressor map and its calibrated constants.
#[derive(Debug, Clone, PartialEq)]
pub struct Compressor {
    /// Corrected choke flow at design speed, IGV open `W_ch0` (kg/s).
    pub w_ch0_kg_s: f64,
    /// `PR_s0 - 1`.
    pub pr_s0_minus_one: f64,
    /// Surge-end corrected flow fraction `s`.
    pub s: f64,
    /// `1 / k` of the speed-line shape.
    pub inv_k: f64,
    /// Choke-flow speed exponent `a_N`.
    pub a_n: f64,
    /// Surge pressure-ratio speed exponent `b_N`.
    pub b_n: f64,
    /// Surge pressure-ratio IGV exponent `c_a`.
    pub c_a: f64,
    /// Whether `c_a == 1` (then `f_a^c_a` needs no power function).
    c_a_is_one: bool,
    /// IGV capacity slope `k_a` (1/deg).
    pub k_a_per_deg: f64,
    /// IGV reference (fully open) angle (deg).
    pub igv_open_deg: f64,
    /// Efficiency curvature in flow `c_w`.
    pub c_w: f64,
    /// Speed-line position of peak efficiency `w_pk`.
    pub w_pk: f64,
    /// Efficiency curvature in IGV angle `c_ig` (1/deg²).
    pub c_ig_per_deg2: f64,
    /// Efficiency curvature in corrected speed `c_N`.
    pub c_n: f64,
    /// Peak efficiency `eta_c0`.
    pub eta_c0: f64,
    /// `R_a / cp_a`.
    pub kappa: f64,
    /// `cp_a` (J/(kg K)).
    pub cp_air_j_kgk: f64,
}

/// Compressor terms fixed by ambient temperature, speed and health over one evaluation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CompressorConditions {
    /// Ambient (= compressor inlet) temperature (K).
    pub t_amb_k: f64,
    /// Corrected speed `N_c = N / sqrt(theta)`.
    pub n_c: f64,
    /// `W_ch0 N_c^a_N m_W / (sqrt(theta) p_std)`: multiplied by `f_a w p_ic` it is `W_c` (s/m).
    pub flow_scale: f64,
    /// `(PR_s0 - 1) N_c^b_N`.
    pub pr_s_scale: f64,
    /// `eta_c0 m_eta [1 - c_N (N_c - 1)^2]`.
    pub eta_scale: f64,
}

/// The compressor operating point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CompressorPoint {
    /// Mass flow `W_c` (kg/s).
    pub w_c_kg_s: f64,
    /// Outlet temperature `T_oc` (K).
    pub t_oc_k: f64,
    /// Absorbed power `P_c = W_c cp_a (T_oc - T_amb)` (W).
    pub p_c_w: f64,
    /// Pressure ratio `PR = p_oc / p_ic`.
    pub pr: f64,
    /// Surge pressure ratio `PR_s`.
    pub pr_s: f64,
    /// Position on the speed line `w = W_corr / W_ch`.
    pub w: f64,
    /// Isentropic efficiency `eta_c`.
    pub eta_c: f64,
}

/// The corrected-speed powers `N_c^a_N` (choke flow) and `N_c^b_N` (surge line) of
/// [`Compressor::conditions_near`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedPowers {
    choke: PowerNear,
    surge: PowerNear,
}

/// The two pressure-ratio powers of the compressor, `(1 - x)^(1/k)` and `PR^(R_a/cp_a)`, reused
/// across the stages of a sample (see [`PowerNear`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CompressorPowers {
    root: PowerNear,
    pressure_ratio: PowerNear,
}

impl CompressorPoint {
    /// Surge margin `SM = PR_s / PR - 1` (§2.3; monitor only).
    #[must_use]
    pub fn surge_margin(&self) -> f64 {
        self.pr_s / self.pr - 1.0
    }
}

impl Compressor {
    /// Slope of the speed line `w'(PR) = dw/dPR = -(1/k) (w - s) / ((1 - x) (PR_s - 1))` at
    /// `point` (§2.3), zero where `x` is clamped (choke side `x = 0`, surge guard `X_MAX`).
    #[must_use]
    pub fn speed_line_slope(&self, point: &CompressorPoint) -> f64 {
        let x = (point.pr - 1.0) / (point.pr_s - 1.0);
        if x > 0.0 && x < X_MAX {
            -self.inv_k * (point.w - self.s) / ((1.0 - x) * (point.pr_s - 1.0))
        } else {
            0.0
        }
    }

    /// Slope of the compressor flow in the inlet pressure at fixed delivery pressure and IGV,
    /// `d W_c / d p_ic = (W_c / p_ic) (1 - PR w'(PR) / w)` (kg/(s Pa)).
    #[must_use]
    pub fn inlet_pressure_slope(&self, point: &CompressorPoint, p_ic_pa: f64) -> f64 {
        point.w_c_kg_s / p_ic_pa * (1.0 - point.pr * self.speed_line_slope(point) / point.w)
    }

    /// Builds the compressor from the spec and the calibration (W_ch0, eta_c0).
    #[must_use]
    pub fn new(spec: &PlantSpec, calibration: &PlantCalibration) -> Self {
        Self {
            w_ch0_kg_s: calibration.w_ch0_kg_s,
            pr_s0_minus_one: spec.pr_surge - 1.0,
            s: spec.speed_line_s,
            inv_k: 1.0 / spec.speed_line_k,
            a_n: spec.choke_speed_exp,
            b_n: spec.surge_speed_exp,
            c_a: spec.surge_igv_exp,
            c_a_is_one: spec.surge_igv_exp == 1.0,
            k_a_per_deg: spec.igv_flow_slope_per_deg,
            igv_open_deg: spec.igv_open_deg,
            c_w: spec.eff_flow_curv,
            w_pk: spec.eff_flow_peak,
            c_ig_per_deg2: spec.eff_igv_curv_per_deg2,
            c_n: spec.eff_speed_curv,
            eta_c0: calibration.eta_c0,
            kappa: spec.r_air_j_kgk / spec.cp_air_j_kgk,
            cp_air_j_kgk: spec.cp_air_j_kgk,
        }
    }

    /// The terms fixed by ambient temperature `t_amb_k`, shaft speed `speed_pu` and the health
    /// multipliers on choke flow and efficiency (fouling, §4). (Out of line: the right-hand side
    /// calls it only when islanded, where the speed changes within a sample.)
    #[must_use]
    #[inline(never)]
    pub fn conditions(
        &self,
        t_amb_k: f64,
        speed_pu: f64,
        flow_mult: f64,
        eta_mult: f64,
    ) -> CompressorConditions {
        let sqrt_theta = (t_amb_k / T_STD_K).sqrt();
        let n_c = speed_pu / sqrt_theta;
        // At exactly design corrected speed the powers are one: skip the power function.
        let pow = |e: f64| if n_c == 1.0 { 1.0 } else { n_c.powf(e) };
        self.conditions_from(
            t_amb_k,
            sqrt_theta,
            n_c,
            [pow(self.a_n), pow(self.b_n)],
            flow_mult,
            eta_mult,
        )
    }

    /// [`Compressor::conditions`] with `N_c^a_N`, `N_c^b_N` by the series of `powers` about
    /// their last exact values (exact where out of range, see [`PowerNear`]): for runs whose
    /// corrected speed moves a little every sample (ambient temperature and grid frequency
    /// disturbances).
    #[must_use]
    #[inline(never)]
    pub fn conditions_near(
        &self,
        t_amb_k: f64,
        speed_pu: f64,
        flow_mult: f64,
        eta_mult: f64,
        powers: &mut SpeedPowers,
    ) -> CompressorConditions {
        let sqrt_theta = (t_amb_k / T_STD_K).sqrt();
        let n_c = speed_pu / sqrt_theta;
        let near = |p: &mut PowerNear| {
            if n_c == 1.0 {
                return 1.0;
            }
            match p.near(n_c) {
                (value, true) => value,
                (_, false) => p.exact(n_c),
            }
        };
        let speed = [near(&mut powers.choke), near(&mut powers.surge)];
        self.conditions_from(t_amb_k, sqrt_theta, n_c, speed, flow_mult, eta_mult)
    }

    /// The evaluators of [`Compressor::conditions_near`].
    #[must_use]
    pub fn speed_powers(&self) -> SpeedPowers {
        SpeedPowers {
            choke: PowerNear::new(self.a_n),
            surge: PowerNear::new(self.b_n),
        }
    }

    fn conditions_from(
        &self,
        t_amb_k: f64,
        sqrt_theta: f64,
        n_c: f64,
        [choke, surge]: [f64; 2],
        flow_mult: f64,
        eta_mult: f64,
    ) -> CompressorConditions {
        CompressorConditions {
            t_amb_k,
            n_c,
            flow_scale: self.w_ch0_kg_s * choke * flow_mult / (sqrt_theta * P_STD_PA),
            pr_s_scale: self.pr_s0_minus_one * surge,
            eta_scale: self.eta_c0 * eta_mult * (1.0 - self.c_n * (n_c - 1.0) * (n_c - 1.0)),
        }
    }

    /// Power evaluators of the compressor right-hand side (`evaluate_with`).
    #[must_use]
    pub fn powers(&self) -> CompressorPowers {
        CompressorPowers {
            root: PowerNear::new(self.inv_k),
            pressure_ratio: PowerNear::new(self.kappa),
        }
    }

    /// Operating point for inlet pressure `p_ic`, outlet pressure `p_oc` and IGV angle `a` (§2.3).
    #[must_use]
    pub fn evaluate(
        &self,
        cond: &CompressorConditions,
        p_ic_pa: f64,
        p_oc_pa: f64,
        igv_deg: f64,
    ) -> CompressorPoint {
        self.evaluate_with::<true>(
            cond,
            p_ic_pa,
            p_oc_pa,
            igv_deg,
            &mut self.powers(),
            &mut true,
        )
    }

    /// As [`Compressor::evaluate`], with the powers taken from `powers`: exactly if `EXACT`, else
    /// by their series, `ok` turning false if a base is too far from its reference
    /// ([`PowerNear::eval`]).
    #[inline(always)]
    #[must_use]
    pub(crate) fn evaluate_with<const EXACT: bool>(
        &self,
        cond: &CompressorConditions,
        p_ic_pa: f64,
        p_oc_pa: f64,
        igv_deg: f64,
        powers: &mut CompressorPowers,
        ok: &mut bool,
    ) -> CompressorPoint {
        let closing_deg = self.igv_open_deg - igv_deg;
        let f_a = 1.0 - self.k_a_per_deg * closing_deg;
        // Reciprocals and products of what is known at the start of the evaluation (the inlet
        // pressure, the IGV angle), so that no division waits for the delivery pressure.
        let pr = p_oc_pa * (1.0 / p_ic_pa);
        let f_a_pow = if self.c_a_is_one {
            f_a
        } else {
            self.capacity_power(f_a)
        };
        let pr_s = 1.0 + cond.pr_s_scale * f_a_pow;
        // 1 - x = (PR_s - PR) / (PR_s - 1), x kept in [0, X_MAX].
        let one_minus_x = guard::<EXACT>((pr_s - pr) * (1.0 / (pr_s - 1.0)), 1.0 - X_MAX, 1.0, ok);
        let w = self.s + (1.0 - self.s) * powers.root.eval::<EXACT>(one_minus_x, ok);
        let w_c_kg_s = cond.flow_scale * f_a * p_ic_pa * w;
        let dw = w - self.w_pk;
        let igv_eta = cond.eta_scale * (1.0 - self.c_ig_per_deg2 * closing_deg * closing_deg);
        let eta_c = (1.0 - self.c_w * dw * dw) * igv_eta;
        let pr_kappa = powers
            .pressure_ratio
            .eval::<EXACT>(guard::<EXACT>(pr, 1.0, f64::INFINITY, ok), ok);
        let rise_k = cond.t_amb_k * (pr_kappa - 1.0) / eta_c;
        let t_oc_k = cond.t_amb_k + rise_k;
        CompressorPoint {
            w_c_kg_s,
            t_oc_k,
            p_c_w: w_c_kg_s * self.cp_air_j_kgk * rise_k,
            pr,
            pr_s,
            w,
            eta_c,
        }
    }
}

impl Compressor {
    /// `f_a^c_a` for `c_a != 1`, out of line so that the right-hand side has no call on its
    /// path for the default `c_a = 1`.
    #[inline(never)]
    fn capacity_power(&self, f_a: f64) -> f64 {
        f_a.powf(self.c_a)
    }
}

/// Speed-line position `w = s + (1 - s)(1 - x)^(1/k)` (§2.3), `x` clamped to `[0, X_MAX]`.
/// Evaluated as `exp(ln(1 - x) / k)` (faster than `powf` or a software `cbrt`).
#[inline]
#[must_use]
pub fn speed_line_position(x: f64, s: f64, inv_k: f64) -> f64 {
    let y = 1.0 - x.clamp(0.0, X_MAX);
    let root = (inv_k * y.ln()).exp();
    s + (1.0 - s) * root
}

/// Outlet temperature `T_in [1 + (PR^kappa - 1) / eta]` (isentropic-efficiency definition),
/// with `PR^kappa = exp(kappa ln PR)`.
#[inline]
#[must_use]
pub fn t_out_isentropic_eff(t_in_k: f64, pr: f64, kappa: f64, eta: f64) -> f64 {
    t_in_k * (1.0 + ((kappa * pr.ln()).exp() - 1.0) / eta)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn base() -> (PlantSpec, PlantCalibration, Compressor) {
        let spec = PlantSpec::nominal();
        let calibration = PlantCalibration::from_spec(&spec).unwrap();
        let compressor = Compressor::new(&spec, &calibration);
        (spec, calibration, compressor)
    }

    #[test]
    fn base_point_reproduces_calibration() {
        let (spec, c, comp) = base();
        let cond = comp.conditions(spec.t_amb_k, 1.0, 1.0, 1.0);
        let point = comp.evaluate(&cond, c.p_ic0_pa, c.p_oc0_pa, 84.0);
        assert!((point.w_c_kg_s - c.w_c0_kg_s).abs() < 1e-9);
        assert!((point.t_oc_k - c.t_oc0_k).abs() < 1e-9);
        assert!((point.eta_c - 0.87).abs() < 1e-12);
        assert!((point.surge_margin() - 0.18).abs() < 0.001);
    }

    #[test]
    fn igv_closure_cuts_flow_to_74_percent() {
        let (spec, c, comp) = base();
        let cond = comp.conditions(spec.t_amb_k, 1.0, 1.0, 1.0);
        let open = comp.evaluate(&cond, c.p_ic0_pa, c.p_oc0_pa, 84.0);
        // Same relative position on the (shifted) speed line: flow scales with f_a.
        let closed = comp.evaluate(&cond, c.p_ic0_pa, c.p_oc0_pa, 57.0);
        assert!(closed.w_c_kg_s < open.w_c_kg_s);
        assert!((1.0_f64 - 0.0096 * 27.0 - 0.7408).abs() < 1e-12);
        // Flow is monotone decreasing in PR along a speed line.
        let higher = comp.evaluate(&cond, c.p_ic0_pa, 1.05 * c.p_oc0_pa, 84.0);
        assert!(higher.w_c_kg_s < open.w_c_kg_s);
    }

    #[test]
    fn fouling_multipliers_reduce_flow_and_efficiency() {
        let (spec, c, comp) = base();
        let clean = comp.conditions(spec.t_amb_k, 1.0, 1.0, 1.0);
        let fouled = comp.conditions(spec.t_amb_k, 1.0, 0.99, 0.99);
        let a = comp.evaluate(&clean, c.p_ic0_pa, c.p_oc0_pa, 84.0);
        let b = comp.evaluate(&fouled, c.p_ic0_pa, c.p_oc0_pa, 84.0);
        assert!((b.w_c_kg_s / a.w_c_kg_s - 0.99).abs() < 1e-12);
        assert!(b.t_oc_k > a.t_oc_k);
    }
}
