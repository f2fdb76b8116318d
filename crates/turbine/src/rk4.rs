//! The classical RK4 sample of turbine-model.md §5 ([`crate::Method::Rk4`] and
//! [`crate::Method::Rk4ExactActuators`]): `n` sub-steps of
//! `x+ = x + h/6 (k_1 + 2 k_2 + 2 k_3 + k_4)`, the actuator positions seen by the process being
//! either the RK4 stage states or their exact solution on the half-step grid.

use crate::actuators::{ActuatorTargets, SamplerGrid};
use crate::plant::{Algebraic, Context, Model, N_STATES, idx};

/// Integrates one sample of `sub_steps` RK4 steps of `h_secs` from `x` (left at the sample end)
/// and returns the algebraic point at the sample start. With `exact = Some(grid)` the actuator
/// positions come from their exact path on `grid` (the half-step grid).
pub(crate) fn rk4_sample(
    model: &Model,
    ctx: &Context,
    x: &mut [f64; N_STATES],
    targets: &ActuatorTargets,
    sub_steps: usize,
    h_secs: f64,
    exact: Option<&SamplerGrid>,
) -> Algebraic {
    let h = h_secs;
    let mut sampler = exact.map(|grid| {
        let path = model
            .actuators
            .path(x[idx::IGV], x[idx::Z_V], x[idx::W_F], targets);
        model.actuators.sampler_on(&path, grid)
    });
    let mut at_start = sampler.as_mut().map(|s| s.next_point());
    // Actuator positions seen by the process: exact values, or the RK4 stage states.
    let drive = |xs: &[f64; N_STATES], exact_point: Option<[f64; 3]>| {
        exact_point.map_or((xs[idx::IGV], xs[idx::W_F]), |p| (p[0], p[2]))
    };
    // Exact actuators need no actuator rates.
    let rate_targets = if exact.is_some() { None } else { Some(targets) };
    // Power laws: exact at the sample start, then series (exact again where out of range).
    let mut powers = model.power_cache();
    let (a1, w1) = drive(x, at_start);
    let (mut k1, first) = model.rhs(ctx, &mut powers, x, [a1, w1], targets);
    for sub_step in 0..sub_steps {
        if sub_step > 0 {
            let (a1, w1) = drive(x, at_start);
            k1 = model.rates(ctx, &mut powers, x, [a1, w1], rate_targets);
        }
        let (mid, end) = match sampler.as_mut() {
            Some(s) => (Some(s.next_point()), Some(s.next_point())),
            None => (None, None),
        };
        let x2 = axpy(x, 0.5 * h, &k1);
        let (a2, w2) = drive(&x2, mid);
        let k2 = model.rates(ctx, &mut powers, &x2, [a2, w2], rate_targets);
        let x3 = axpy(x, 0.5 * h, &k2);
        let (a3, w3) = drive(&x3, mid);
        let k3 = model.rates(ctx, &mut powers, &x3, [a3, w3], rate_targets);
        let x4 = axpy(x, h, &k3);
        let (a4, w4) = drive(&x4, end);
        let k4 = model.rates(ctx, &mut powers, &x4, [a4, w4], rate_targets);
        for i in 0..N_STATES {
            x[i] += h / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
        }
        if let Some(p) = end {
            x[idx::IGV] = p[0];
            x[idx::Z_V] = p[1];
            x[idx::W_F] = p[2];
        }
        at_start = end;
    }
    first
}

#[inline]
fn axpy(x: &[f64; N_STATES], a: f64, k: &[f64; N_STATES]) -> [f64; N_STATES] {
    let mut out = [0.0; N_STATES];
    for i in 0..N_STATES {
        out[i] = x[i] + a * k[i];
    }
    out
}
