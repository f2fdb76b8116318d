//! Exponential time differencing (ETD) with a diagonal linear part: the fourth-order scheme of
//! Cox & Matthews, "Exponential time differencing for stiff systems", J. Comput. Phys. 176
//! (2002) 430-455, eq. (26)-(29), applied component-wise. Each state is split as
//! `dx_i/dt = L_i x_i + N_i(x, t)` with a scalar `L_i` held over the step, the linear part is
//! integrated exactly and `N` by the four stages:
//! ```text
//! a  = e^{z/2} x + (h/2) phi_1(z/2) N_1                 N_1 = N(x, t)
//! b  = e^{z/2} x + (h/2) phi_1(z/2) N_2                 N_2 = N(a, t + h/2)
//! c  = e^{z/2} a + (h/2) phi_1(z/2) (2 N_3 - N_1)       N_3 = N(b, t + h/2)
//! x+ = e^z x + h [f_1 N_1 + 2 f_2 (N_2 + N_3) + f_3 N_4]   N_4 = N(c, t + h)
//! f_1 = phi_1 - 3 phi_2 + 4 phi_3,  f_2 = phi_2 - 2 phi_3,  f_3 = 4 phi_3 - phi_2
//! ```
//! with `z = h L`, `phi_1(z) = (e^z - 1)/z`, `phi_2(z) = (e^z - 1 - z)/z^2`,
//! `phi_3(z) = (e^z - 1 - z - z^2/2)/z^3`. At `L = 0` the weights are those of the classical RK4
//! (`f_1 = f_2 = f_3 = 1/6`), so states without a linear part are integrated by RK4. Any `L`
//! gives a fourth-order method; the closer `L` is to the true diagonal of the Jacobian, the less
//! the step is bound by the stiffness of that state.
//!
//! [`exponential_sample`] applies it to the plant ([`crate::Method::Exponential`]): the sensor
//! lags of eq. 1.7 with their exact `L = -1/tau`, the plenum pressures and the combustor mass and
//! temperature with the diagonal Jacobian of `linearise.rs`, every other state with `L = 0`; the
//! actuator positions come from their exact path, as with [`crate::Method::Rk4ExactActuators`].

use crate::actuators::{ActuatorTargets, SamplerGrid};
use crate::compressor::SpeedPowers;
use crate::integrate::SAMPLE_TIME_SECS;
use crate::linearise::DiagonalRates;
use crate::plant::{Algebraic, Context, Model, N_STATES, PowerCache, idx};

/// The step weights of every state for one step `h`, structure of arrays (state order).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct EtdWeights {
    /// `L_i` (1/s).
    pub(crate) rate: [f64; N_STATES],
    /// `e^{z/2}`.
    pub(crate) half_decay: [f64; N_STATES],
    /// `(h/2) phi_1(z/2)`.
    pub(crate) half_gain: [f64; N_STATES],
    /// `e^z`.
    pub(crate) decay: [f64; N_STATES],
    /// `h f_1`.
    pub(crate) w1: [f64; N_STATES],
    /// `2 h f_2`, the weight of `N_2 + N_3`.
    pub(crate) w23: [f64; N_STATES],
    /// `h f_3`.
    pub(crate) w4: [f64; N_STATES],
}

/// Below this `|z|` the phi functions are summed as a Taylor series (free of cancellation).
const SERIES_BELOW: f64 = 1.0;

/// `1 / (j + 4)` for the Horner form of `phi_3(z) = sum_j z^j / (j + 3)!`, `j = 0..18`: the
/// remainder `|z|^18 / 21!` is below 2e-20 for `|z| < 1`.
const PHI3_DIVISORS: [f64; 18] = {
    let mut d = [0.0; 18];
    let mut j = 0;
    while j < 18 {
        d[j] = 1.0 / (j as f64 + 4.0);
        j += 1;
    }
    d
};

impl EtdWeights {
    /// The weights for the linear coefficients `rates` (1/s) and step `h_secs`.
    pub(crate) fn new(rates: &[f64; N_STATES], h_secs: f64) -> Self {
        let mut weights = Self {
            rate: [0.0; N_STATES],
            half_decay: [1.0; N_STATES],
            half_gain: [0.5 * h_secs; N_STATES],
            decay: [1.0; N_STATES],
            w1: [h_secs / 6.0; N_STATES],
            w23: [h_secs / 3.0; N_STATES],
            w4: [h_secs / 6.0; N_STATES],
        };
        for (i, &l) in rates.iter().enumerate() {
            weights.set(i, l, h_secs);
        }
        weights
    }

    /// Sets the weights of state `i` for the linear coefficient `l_per_secs` (1/s); a
    /// non-finite `L` is taken as 0 (RK4 for that state).
    #[inline]
    pub(crate) fn set(&mut self, i: usize, l_per_secs: f64, h_secs: f64) {
        let l = if l_per_secs.is_finite() {
            l_per_secs
        } else {
            0.0
        };
        let z = l * h_secs;
        let [half_exp, half_phi1, _, _] = phis(0.5 * z, None);
        let [exp, phi1, phi2, phi3] = phis(z, Some(half_exp * half_exp));
        self.rate[i] = l;
        self.half_decay[i] = half_exp;
        self.half_gain[i] = 0.5 * h_secs * half_phi1;
        self.decay[i] = exp;
        self.w1[i] = h_secs * (phi1 - 3.0 * phi2 + 4.0 * phi3);
        self.w23[i] = 2.0 * h_secs * (phi2 - 2.0 * phi3);
        self.w4[i] = h_secs * (4.0 * phi3 - phi2);
    }
}

/// One step size of the exponential method: sub-steps per sample, the sub-step, its weights
/// and the half-step grid of the exact actuator path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct EtdStep {
    pub(crate) sub_steps: usize,
    pub(crate) h_secs: f64,
    pub(crate) weights: EtdWeights,
    pub(crate) grid: SamplerGrid,
}

impl EtdStep {
    /// `sub_steps` per sample, the weights of `rates` (the sensor lags; 0 elsewhere).
    pub(crate) fn new(model: &Model, sub_steps: usize, rates: &[f64; N_STATES]) -> Self {
        let h_secs = SAMPLE_TIME_SECS / sub_steps as f64;
        Self {
            sub_steps,
            h_secs,
            weights: EtdWeights::new(rates, h_secs),
            grid: model.actuators.grid(0.5 * h_secs),
        }
    }

    /// Renews the process entries whose linear coefficient moved by more than
    /// [`RATE_TOLERANCE`].
    fn follow(&mut self, diagonal: &DiagonalRates) {
        let w = &mut self.weights;
        for (i, l) in [
            (idx::P_IC, diagonal.p_ic),
            (idx::M_B, diagonal.m_b),
            (idx::T_3, diagonal.t_3),
            (idx::P_OT, diagonal.p_ot),
        ] {
            if !((l - w.rate[i]).abs() <= RATE_TOLERANCE * w.rate[i].abs()) {
                w.set(i, l, self.h_secs);
            }
        }
    }
}

/// What [`exponential_sample`] carries from one sample to the next: the references of the
/// power-law series and the step weights, whose process entries are recomputed only when their
/// linear coefficient has moved by more than [`RATE_TOLERANCE`] (any `L` gives a fourth-order
/// step; a 1 % mismatch leaves `|(lambda - L) h| < 0.03` to the stages).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct StepCache {
    pub(crate) powers: PowerCache,
    /// The step of the settings.
    pub(crate) fine: EtdStep,
    /// [`crate::Method::ExponentialSettled`]: one sub-step, for samples whose actuators have
    /// settled.
    pub(crate) settled: Option<EtdStep>,
    /// Samples since the diagonal Jacobian was last evaluated (0: evaluate at this sample).
    pub(crate) rates_age: u32,
    /// The last sample's exogenous conditions (validated) and their context.
    pub(crate) context: Option<Context>,
    /// The corrected-speed powers of the contexts.
    pub(crate) speed_powers: SpeedPowers,
}

/// Relative change of a linear coefficient that triggers new weights.
pub(crate) const RATE_TOLERANCE: f64 = 0.01;

/// The diagonal Jacobian is evaluated every this many samples (1 s): it moves with the
/// operating point, by much less than [`RATE_TOLERANCE`] over a second in the load programmes
/// of the benchmark, and any `L` keeps the method fourth-order.
pub(crate) const RATES_EVERY: u32 = 10;

/// [`crate::Method::ExponentialSettled`] takes one sub-step over a sample whose IGV is within
/// this of its target (deg)...
pub(crate) const SETTLED_IGV_DEG: f64 = 0.3;
/// ... and whose valve and fuel flow are within this fraction of the fuel target. (With 0.3 deg
/// and 0.5 %, 69 % of the samples of the benchmark programme take one sub-step and its largest
/// deviation from the h = 0.002 s reference grows from 1.4e-6 to 1.6e-6; one sub-step
/// everywhere would give 2.3e-5.)
pub(crate) const SETTLED_FUEL_FRACTION: f64 = 0.005;

/// Integrates one sample from `x` (left at the sample end) and returns the algebraic point at
/// the sample start: `cache.fine.sub_steps` ETD steps, or one if `cache.settled` is given and
/// the actuators have settled ([`crate::actuators::ActuatorPath::is_settled`]). The weights hold
/// the sensor lags (and RK4 elsewhere); their process entries follow the diagonal Jacobian at
/// the sample start, evaluated every [`RATES_EVERY`] samples.
pub(crate) fn exponential_sample(
    model: &Model,
    ctx: &Context,
    x: &mut [f64; N_STATES],
    targets: &ActuatorTargets,
    cache: &mut StepCache,
) -> Algebraic {
    let path = model
        .actuators
        .path(x[idx::IGV], x[idx::Z_V], x[idx::W_F], targets);
    let use_settled =
        cache.settled.is_some() && path.is_settled(SETTLED_IGV_DEG, SETTLED_FUEL_FRACTION);
    let grid = match (&cache.settled, use_settled) {
        (Some(settled), true) => settled.grid,
        _ => cache.fine.grid,
    };
    let mut sampler = model.actuators.sampler_on(&path, &grid);
    let mut start = sampler.next_point();
    let (mut k1, first) = model.rhs_near(ctx, &mut cache.powers, x, [start[0], start[2]], targets);
    if cache.rates_age == 0 {
        let diagonal = model.diagonal_rates(ctx, &first, x[idx::M_B]);
        cache.fine.follow(&diagonal);
        if let Some(settled) = cache.settled.as_mut() {
            settled.follow(&diagonal);
        }
    }
    cache.rates_age = (cache.rates_age + 1) % RATES_EVERY;
    let step = match (&cache.settled, use_settled) {
        (Some(settled), true) => settled,
        _ => &cache.fine,
    };
    let w = &step.weights;
    let powers = &mut cache.powers;
    for sub_step in 0..step.sub_steps {
        if sub_step > 0 {
            k1 = model.rates(ctx, powers, x, [start[0], start[2]], None);
        }
        let mid = sampler.next_point();
        let end = sampler.next_point();
        // The stages, each fused with the non-linear part N = f - L x of its input.
        let (mut n1, mut a) = ([0.0; N_STATES], [0.0; N_STATES]);
        for i in 0..N_STATES {
            n1[i] = k1[i] - w.rate[i] * x[i];
            a[i] = w.half_decay[i] * x[i] + w.half_gain[i] * n1[i];
        }
        let k2 = model.rates(ctx, powers, &a, [mid[0], mid[2]], None);
        let (mut n2, mut b) = ([0.0; N_STATES], [0.0; N_STATES]);
        for i in 0..N_STATES {
            n2[i] = k2[i] - w.rate[i] * a[i];
            b[i] = w.half_decay[i] * x[i] + w.half_gain[i] * n2[i];
        }
        let k3 = model.rates(ctx, powers, &b, [mid[0], mid[2]], None);
        let (mut n23, mut c) = ([0.0; N_STATES], [0.0; N_STATES]);
        for i in 0..N_STATES {
            let n3 = k3[i] - w.rate[i] * b[i];
            n23[i] = n2[i] + n3;
            c[i] = w.half_decay[i] * a[i] + w.half_gain[i] * (2.0 * n3 - n1[i]);
        }
        let k4 = model.rates(ctx, powers, &c, [end[0], end[2]], None);
        for i in 0..N_STATES {
            let n4 = k4[i] - w.rate[i] * c[i];
            x[i] = w.decay[i] * x[i] + w.w1[i] * n1[i] + w.w23[i] * n23[i] + w.w4[i] * n4;
        }
        x[idx::IGV] = end[0];
        x[idx::Z_V] = end[1];
        x[idx::W_F] = end[2];
        start = end;
    }
    first
}

/// `[e^z, phi_1(z), phi_2(z), phi_3(z)]`; `exp_z`, if given, is `e^z` (e.g. the square of
/// `e^{z/2}`), used instead of calling `exp` when `|z|` is large.
#[inline]
fn phis(z: f64, exp_z: Option<f64>) -> [f64; 4] {
    if z.abs() < SERIES_BELOW {
        let mut acc = 1.0;
        for d in PHI3_DIVISORS.iter().rev() {
            acc = 1.0 + z * d * acc;
        }
        let phi3 = acc / 6.0;
        let phi2 = 0.5 + z * phi3;
        let phi1 = 1.0 + z * phi2;
        [1.0 + z * phi1, phi1, phi2, phi3]
    } else {
        let exp = exp_z.unwrap_or_else(|| z.exp());
        let phi1 = (exp - 1.0) / z;
        let phi2 = (phi1 - 1.0) / z;
        let phi3 = (phi2 - 0.5) / z;
        [exp, phi1, phi2, phi3]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn phi_functions_match_their_closed_forms_on_both_branches() {
        for z in [-7.0, -2.5, -1.0, -0.999_999, -0.3, -1e-3, 0.0, 1e-3, 0.5] {
            let [e, p1, p2, p3] = phis(z, None);
            assert!((e / f64::exp(z) - 1.0).abs() < 1e-15, "{z}");
            // Closed forms with expm1, accurate for |z| > 0.1.
            if z.abs() > 0.1 {
                let em1 = f64::exp_m1(z);
                assert!((p1 - em1 / z).abs() < 1e-15, "{z}");
                assert!((p2 - (em1 - z) / (z * z)).abs() < 1e-14, "{z}");
                assert!(
                    (p3 - (em1 - z - 0.5 * z * z) / (z * z * z)).abs() < 1e-13,
                    "{z}"
                );
            }
        }
        assert_eq!(phis(0.0, None), [1.0, 1.0, 0.5, 1.0 / 6.0]);
    }

    #[test]
    fn zero_rate_gives_the_rk4_weights() {
        let mut rates = [0.0; N_STATES];
        rates[3] = f64::NAN;
        let w = EtdWeights::new(&rates, 0.1);
        for i in 0..N_STATES {
            assert_eq!((w.half_decay[i], w.decay[i]), (1.0, 1.0));
            assert!((w.half_gain[i] - 0.05).abs() < 1e-17);
            assert!((w.w1[i] - 0.1 / 6.0).abs() < 1e-17 && (w.w4[i] - 0.1 / 6.0).abs() < 1e-17);
            assert!((w.w23[i] - 0.1 / 3.0).abs() < 1e-17);
        }
    }

    /// One ETD step of `dx/dt = L x + g(t)` (here `N = g` does not depend on `x`).
    fn step(w: &EtdWeights, x0: f64, g: impl Fn(f64) -> f64, h: f64) -> f64 {
        let (n1, n2, n4) = (g(0.0), g(0.5 * h), g(h));
        w.decay[0] * x0 + w.w1[0] * n1 + w.w23[0] * (n2 + n2) + w.w4[0] * n4
    }

    #[test]
    fn a_stiff_lag_decays_exactly_and_its_forced_response_is_fourth_order() {
        // |L h| = 5: far outside the RK4 stability interval.
        let l = -50.0;
        let mut rates = [0.0; N_STATES];
        rates[0] = l;
        let h = 0.1;
        let w = EtdWeights::new(&rates, h);
        assert!((step(&w, 2.0, |_| 0.0, h) - 2.0 * (l * h).exp()).abs() < 1e-16);
        // Polynomial forcing up to degree 2 is integrated exactly (the stage nodes 0, h/2, h
        // interpolate it): x(h) = e^{Lh} x0 + int_0^h e^{L(h-s)} g(s) ds.
        let g = |t: f64| 3.0 - 4.0 * t + 7.0 * t * t;
        let z = l * h;
        let [e, p1, p2, p3] = phis(z, None);
        let exact = e * 2.0 + h * (3.0 * p1 - 4.0 * h * p2 + 7.0 * 2.0 * h * h * p3);
        assert!(
            (step(&w, 2.0, g, h) - exact).abs() < 1e-14 * exact.abs(),
            "{exact}"
        );
    }
}
