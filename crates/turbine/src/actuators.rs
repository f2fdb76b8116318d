//! Actuators (turbine-model.md eq. 1.6): the IGV positioner (first-order lag with rate limit,
//! angle clamped to the mechanical range) and the fuel system (valve positioner `z_v` and
//! fuel-control/manifold lag `W_f`). With the targets held over a sample these ODEs have closed-form
//! solutions, which [`ActuatorPath`] evaluates exactly at any time in the sample.

use crate::params::PlantSpec;

/// Actuator parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct Actuators {
    /// IGV time constant `tau_a` (s).
    pub tau_a_secs: f64,
    /// IGV rate limit `r_a` (deg/s).
    pub rate_deg_s: f64,
    /// IGV mechanical minimum (deg).
    pub igv_min_deg: f64,
    /// IGV mechanical maximum (deg).
    pub igv_max_deg: f64,
    /// Valve positioner time constant `tau_v` (s).
    pub tau_v_secs: f64,
    /// Fuel control/manifold time constant `tau_fs` (s).
    pub tau_fs_secs: f64,
}

/// Targets the actuators are driven to over one sample: the commands, or what a faulty actuator
/// makes of them (see [`crate::faults`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActuatorTargets {
    /// IGV positioner target (deg), before clamping to the mechanical range.
    pub igv_deg: f64,
    /// Fuel valve target (kg/s equivalent).
    pub fuel_kg_s: f64,
}

/// Exact actuator trajectory over one sample from given initial positions and held targets.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActuatorPath {
    igv_start_deg: f64,
    igv_target_deg: f64,
    /// Direction of the rate-limited ramp (-1, 0 or 1).
    ramp_sign: f64,
    /// End of the rate-limited ramp (s from the sample start).
    ramp_end_secs: f64,
    fuel_target: f64,
    /// Coefficient of `exp(-t/tau_v)` in `z_v` and `W_f`.
    valve_coef: f64,
    /// Coefficient of `exp(-t/tau_v)` in `W_f`.
    flow_valve_coef: f64,
    /// Coefficient of `exp(-t/tau_fs)` in `W_f` (or of `t exp(-t/tau)` for equal lags).
    flow_own_coef: f64,
    equal_lags: bool,
    /// `W_f - u` at the start of the sample (kg/s).
    flow_offset: f64,
}

impl ActuatorPath {
    /// Whether the actuators are close to their targets over the whole sample, so that the
    /// forcing they give the process is smooth: no rate-limited IGV ramp, the IGV within
    /// `igv_tol_deg` of its target, and the valve position and the fuel flow within
    /// `fuel_tol` (relative) of the fuel target. (Every deviation then decays exponentially from
    /// these bounds.)
    #[must_use]
    pub fn is_settled(&self, igv_tol_deg: f64, fuel_tol: f64) -> bool {
        let fuel_band = fuel_tol * self.fuel_target.abs();
        self.ramp_sign == 0.0
            && (self.igv_target_deg - self.igv_start_deg).abs() <= igv_tol_deg
            && self.valve_coef.abs() <= fuel_band
            && self.flow_offset.abs() <= fuel_band
    }
}

impl Actuators {
    /// Builds the actuators from the spec.
    #[must_use]
    pub fn new(spec: &PlantSpec) -> Self {
        Self {
            tau_a_secs: spec.tau_a_secs,
            rate_deg_s: spec.r_a_deg_s,
            igv_min_deg: spec.igv_min_deg,
            igv_max_deg: spec.igv_max_deg,
            tau_v_secs: spec.tau_v_secs,
            tau_fs_secs: spec.tau_fs_secs,
        }
    }

    /// The IGV target clamped to the mechanical range (so that `a` stays in it, eq. 1.6).
    #[inline]
    #[must_use]
    pub fn clamp_igv(&self, target_deg: f64) -> f64 {
        target_deg.clamp(self.igv_min_deg, self.igv_max_deg)
    }

    /// `da/dt = sat_{±r_a}[(a_target - a) / tau_a]` (deg/s), target clamped (eq. 1.6).
    #[inline]
    #[must_use]
    pub fn igv_rate(&self, target_deg: f64, igv_deg: f64) -> f64 {
        ((self.clamp_igv(target_deg) - igv_deg) / self.tau_a_secs)
            .clamp(-self.rate_deg_s, self.rate_deg_s)
    }

    /// `(dz_v/dt, dW_f/dt)` of the fuel system (eq. 1.6).
    #[inline]
    #[must_use]
    pub fn fuel_rates(&self, target_kg_s: f64, z_v_kg_s: f64, w_f_kg_s: f64) -> (f64, f64) {
        (
            (target_kg_s - z_v_kg_s) / self.tau_v_secs,
            (z_v_kg_s - w_f_kg_s) / self.tau_fs_secs,
        )
    }

    /// Exact solution of eq. 1.6 from positions `(a, z_v, W_f)` with `targets` held.
    #[must_use]
    pub fn path(
        &self,
        igv_deg: f64,
        z_v_kg_s: f64,
        w_f_kg_s: f64,
        targets: &ActuatorTargets,
    ) -> ActuatorPath {
        let igv_target_deg = self.clamp_igv(targets.igv_deg);
        let error = igv_target_deg - igv_deg;
        let band = self.rate_deg_s * self.tau_a_secs;
        let (ramp_sign, ramp_end_secs) = if error.abs() > band {
            (error.signum(), (error.abs() - band) / self.rate_deg_s)
        } else {
            (0.0, 0.0)
        };
        let u = targets.fuel_kg_s;
        let valve_coef = z_v_kg_s - u;
        let equal_lags = (self.tau_v_secs - self.tau_fs_secs).abs() < 1e-9 * self.tau_v_secs;
        let (flow_valve_coef, flow_own_coef) = if equal_lags {
            (w_f_kg_s - u, valve_coef)
        } else {
            let a = valve_coef * self.tau_v_secs / (self.tau_v_secs - self.tau_fs_secs);
            (a, w_f_kg_s - u - a)
        };
        ActuatorPath {
            igv_start_deg: igv_deg,
            igv_target_deg,
            ramp_sign,
            ramp_end_secs,
            fuel_target: u,
            valve_coef,
            flow_valve_coef,
            flow_own_coef,
            equal_lags,
            flow_offset: w_f_kg_s - u,
        }
    }

    /// Evaluates `path` at the equally spaced times `t_j = j dt`, `j = 0..out.len()`, writing
    /// `(a, z_v, W_f)` into `out`.
    pub fn sample_path(&self, path: &ActuatorPath, dt_secs: f64, out: &mut [[f64; 3]]) {
        let mut sampler = self.sampler(path, dt_secs);
        for slot in out.iter_mut() {
            *slot = sampler.next_point();
        }
    }

    /// A sampler of `path` at `t_j = j dt`, `j = 0, 1, ...`: four exponentials in all, then
    /// products only.
    #[must_use]
    pub fn sampler(&self, path: &ActuatorPath, dt_secs: f64) -> PathSampler {
        self.sampler_on(path, &self.grid(dt_secs))
    }

    /// The per-grid decay factors `exp(-dt/tau)` of the three lags, for
    /// [`Actuators::sampler_on`] (computed once for a fixed sub-step).
    #[must_use]
    pub fn grid(&self, dt_secs: f64) -> SamplerGrid {
        SamplerGrid {
            dt_secs,
            q_a: (-dt_secs / self.tau_a_secs).exp(),
            q_v: (-dt_secs / self.tau_v_secs).exp(),
            q_f: (-dt_secs / self.tau_fs_secs).exp(),
        }
    }

    /// A sampler of `path` on `grid` (no exponential unless the IGV is rate limited).
    #[must_use]
    pub fn sampler_on(&self, path: &ActuatorPath, grid: &SamplerGrid) -> PathSampler {
        PathSampler {
            path: *path,
            dt_secs: grid.dt_secs,
            rate_deg_s: self.rate_deg_s,
            band_deg: self.rate_deg_s * self.tau_a_secs,
            inv_tau_v: 1.0 / self.tau_v_secs,
            q_a: grid.q_a,
            q_v: grid.q_v,
            q_f: grid.q_f,
            // exp(-(t - t1)/tau_a) = exp(t1/tau_a) q_a^j; exp(t1/tau_a) <= exp(Ts/tau_a) is harmless.
            ramp_shift: if path.ramp_sign == 0.0 {
                1.0
            } else {
                (path.ramp_end_secs / self.tau_a_secs).exp()
            },
            j: 0,
            pow_a: 1.0,
            pow_v: 1.0,
            pow_f: 1.0,
        }
    }
}

/// The uniform time grid of a [`PathSampler`] and its decay factors `exp(-dt/tau)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SamplerGrid {
    dt_secs: f64,
    q_a: f64,
    q_v: f64,
    q_f: f64,
}

/// Sequential evaluation of an [`ActuatorPath`] on a uniform time grid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathSampler {
    path: ActuatorPath,
    dt_secs: f64,
    rate_deg_s: f64,
    band_deg: f64,
    inv_tau_v: f64,
    q_a: f64,
    q_v: f64,
    q_f: f64,
    ramp_shift: f64,
    j: usize,
    pow_a: f64,
    pow_v: f64,
    pow_f: f64,
}

impl PathSampler {
    /// `(a, z_v, W_f)` at the next grid time (the first call gives `t = 0`).
    #[inline]
    pub fn next_point(&mut self) -> [f64; 3] {
        let p = &self.path;
        let t = self.j as f64 * self.dt_secs;
        let igv = if p.ramp_sign == 0.0 {
            p.igv_target_deg - (p.igv_target_deg - p.igv_start_deg) * self.pow_a
        } else if t <= p.ramp_end_secs {
            p.igv_start_deg + p.ramp_sign * self.rate_deg_s * t
        } else {
            p.igv_target_deg - p.ramp_sign * self.band_deg * self.ramp_shift * self.pow_a
        };
        let z_v = p.fuel_target + p.valve_coef * self.pow_v;
        let w_f = if p.equal_lags {
            p.fuel_target + (p.flow_valve_coef + p.flow_own_coef * t * self.inv_tau_v) * self.pow_v
        } else {
            p.fuel_target + p.flow_valve_coef * self.pow_v + p.flow_own_coef * self.pow_f
        };
        self.j += 1;
        self.pow_a *= self.q_a;
        self.pow_v *= self.q_v;
        self.pow_f *= self.q_f;
        [igv, z_v, w_f]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rk4_reference(
        act: &Actuators,
        x0: [f64; 3],
        targets: &ActuatorTargets,
        t_end: f64,
    ) -> [f64; 3] {
        let n = 100_000;
        let h = t_end / n as f64;
        let f = |x: [f64; 3]| {
            let (dz, dw) = act.fuel_rates(targets.fuel_kg_s, x[1], x[2]);
            [act.igv_rate(targets.igv_deg, x[0]), dz, dw]
        };
        let mut x = x0;
        for _ in 0..n {
            let k1 = f(x);
            let k2 = f([0, 1, 2].map(|i| x[i] + 0.5 * h * k1[i]));
            let k3 = f([0, 1, 2].map(|i| x[i] + 0.5 * h * k2[i]));
            let k4 = f([0, 1, 2].map(|i| x[i] + h * k3[i]));
            x = [0, 1, 2].map(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
        }
        x
    }

    #[test]
    fn exact_path_matches_fine_rk4_with_and_without_rate_limit() {
        let spec = PlantSpec::nominal();
        let act = Actuators::new(&spec);
        for (a0, target) in [(84.0, 83.5), (84.0, 60.0), (57.0, 90.0), (70.0, 70.0)] {
            let targets = ActuatorTargets {
                igv_deg: target,
                fuel_kg_s: 2.9,
            };
            let x0 = [a0, 2.7, 2.6];
            let path = act.path(x0[0], x0[1], x0[2], &targets);
            let mut out = [[0.0; 3]; 41];
            act.sample_path(&path, 0.05, &mut out);
            assert_eq!(out[0], [a0, 2.7, 2.6]);
            for (j, t_end) in [(2usize, 0.1), (20, 1.0), (40, 2.0)] {
                let reference = rk4_reference(&act, x0, &targets, t_end);
                for i in 0..3 {
                    assert!(
                        (out[j][i] - reference[i]).abs() < 1e-9,
                        "a0 {a0} target {target} t {t_end} i {i}: {} vs {}",
                        out[j][i],
                        reference[i]
                    );
                }
            }
        }
    }

    #[test]
    fn settled_paths_are_those_near_their_targets() {
        let act = Actuators::new(&PlantSpec::nominal());
        let targets = ActuatorTargets {
            igv_deg: 80.0,
            fuel_kg_s: 2.0,
        };
        let settled = |igv, z_v, w_f| act.path(igv, z_v, w_f, &targets).is_settled(0.3, 0.005);
        assert!(settled(80.0, 2.0, 2.0));
        assert!(settled(80.29, 2.009, 1.991));
        assert!(!settled(80.31, 2.0, 2.0), "IGV too far");
        assert!(!settled(70.0, 2.0, 2.0), "rate-limited ramp");
        assert!(!settled(80.0, 2.011, 2.0), "valve too far");
        assert!(!settled(80.0, 2.0, 1.989), "fuel flow too far");
    }

    #[test]
    fn equal_lags_are_handled() {
        let mut spec = PlantSpec::nominal();
        spec.tau_fs_secs = spec.tau_v_secs;
        let act = Actuators::new(&spec);
        let targets = ActuatorTargets {
            igv_deg: 84.0,
            fuel_kg_s: 3.0,
        };
        let path = act.path(84.0, 2.0, 1.5, &targets);
        let mut out = [[0.0; 3]; 11];
        act.sample_path(&path, 0.1, &mut out);
        let reference = rk4_reference(&act, [84.0, 2.0, 1.5], &targets, 1.0);
        assert!((out[10][2] - reference[2]).abs() < 1e-9);
    }

    #[test]
    fn igv_target_is_clamped_to_mechanical_range() {
        let spec = PlantSpec::nominal();
        let act = Actuators::new(&spec);
        assert_eq!(act.clamp_igv(100.0), 86.0);
        assert_eq!(act.igv_rate(100.0, 86.0), 0.0);
    }
}
