//! Fixed-step integration (turbine-model.md §5): classical RK4 with `n` sub-steps per 0.1 s
//! sample (h = 0.01 s by default), actuator targets and exogenous conditions held over the
//! sample, and the [`Stepper`] that advances a [`SimState`] by one sample and reports the
//! sample at its start. Noise and faults are applied at the sample instants by the callers, never
//! inside RK4 stages. Physical failures (surge, flame-out, NaN, `m_b <= 0`) come back as
//! [`TurbineError::Unphysical`].

use crate::actuators::{ActuatorTargets, PathSampler};
use crate::error::{Result, TurbineError, Unphysical, check_finite_input};
use crate::expander::PR_T_MIN;
use crate::plant::{Algebraic, Exogenous, N_STATES, Plant, PlantState, idx};
use crate::shaft::Connection;

/// Sample time of every record (s).
pub const SAMPLE_TIME_SECS: f64 = 0.1;

/// Largest number of sub-steps per sample.
pub const MAX_SUB_STEPS: usize = 100;

/// How the states are advanced inside a sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Classical RK4 on all states, actuators included (the reference of §5).
    Rk4,
    /// RK4 on the process, sensor and speed states, with the actuator positions (IGV lag with
    /// rate limit, valve and manifold lags) taken from their exact closed-form solution for the
    /// held targets ([`crate::actuators::ActuatorPath`]).
    Rk4ExactActuators,
}

/// Integrator settings.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct IntegratorSettings {
    /// Stepping method.
    pub method: Method,
    /// Sub-steps per 0.1 s sample (`h = 0.1 / sub_steps`).
    pub sub_steps: usize,
}

impl IntegratorSettings {
    /// Plain RK4 with `sub_steps` sub-steps per sample.
    #[must_use]
    pub fn rk4(sub_steps: usize) -> Self {
        Self {
            method: Method::Rk4,
            sub_steps,
        }
    }

    /// The specification's default: plain RK4, h = 0.01 s.
    #[must_use]
    pub fn spec_default() -> Self {
        Self::rk4(10)
    }

    /// The fast setting for the default (§3.1) plenum volumes, used by the benchmark: exact
    /// actuators, RK4 on the rest with h = 1/30 s (3 sub-steps, `|lambda h| = 1.9` for the inlet
    /// plenum mode, inside RK4's stability interval of 2.785). (Every setting evaluates the power
    /// laws exactly on the first RK4 stage and by a binomial series on the other three, see
    /// [`crate::thermo::PowerNear`].) It agrees with RK4 at h = 0.002 s to
    /// better than 1e-5 relative on every recorded signal (integration test
    /// `integrate::fast_setting_matches_fine_reference`). For other volumes use
    /// [`IntegratorSettings::fast_for`].
    #[must_use]
    pub fn fast() -> Self {
        Self {
            method: Method::Rk4ExactActuators,
            sub_steps: 3,
        }
    }

    /// The fast setting scaled to `plant`: exact actuators and the fewest sub-steps (at least
    /// 3) that keep `|lambda h| <= 1.9` for the fastest plenum/sensor rate of the plant at base load
    /// (smaller volumes give faster plenum modes, §5).
    #[must_use]
    pub fn fast_for(plant: &Plant) -> Self {
        let rate = plant.fastest_rate_per_secs();
        let needed = (SAMPLE_TIME_SECS * rate / 1.9).ceil();
        let sub_steps = if needed.is_finite() {
            (needed as usize).clamp(3, MAX_SUB_STEPS)
        } else {
            MAX_SUB_STEPS
        };
        Self {
            method: Method::Rk4ExactActuators,
            sub_steps,
        }
    }

    /// Plain RK4 with the sub-step `step_secs` (the §5 reference scheme at a chosen `h`), checked
    /// by the same rule as [`IntegratorSettings::validate`]: `h` must divide the 0.1 s sample
    /// into a whole number `n` of steps (to 1e-9 relative), `1 <= n <= MAX_SUB_STEPS`, so
    /// `0.001 s <= h <= 0.1 s`. For a scenario loader that has only the step size.
    ///
    /// # Errors
    /// [`TurbineError::InvalidConfig`] (`step_secs`) for a non-finite step, one outside that
    /// range, or one that does not divide the sample.
    pub fn for_step_secs(step_secs: f64) -> Result<Self> {
        let bad = |reason| TurbineError::InvalidConfig {
            name: "step_secs",
            value: step_secs,
            reason,
        };
        if !(step_secs.is_finite() && step_secs > 0.0) {
            return Err(bad("must be finite and > 0"));
        }
        let ratio = SAMPLE_TIME_SECS / step_secs;
        let sub_steps = ratio.round();
        if (ratio - sub_steps).abs() > 1e-9 * ratio {
            return Err(bad(
                "must divide the 0.1 s sample into a whole number of steps",
            ));
        }
        let settings = Self::rk4(sub_steps as usize);
        settings
            .validate()
            .map_err(|_| bad("must lie in [0.001, 0.1] s (1 to 100 sub-steps per sample)"))?;
        Ok(settings)
    }

    /// Sub-step `h` (s).
    #[must_use]
    pub fn step_secs(&self) -> f64 {
        SAMPLE_TIME_SECS / self.sub_steps as f64
    }

    /// Checks the sub-step count.
    ///
    /// # Errors
    /// [`TurbineError::InvalidConfig`] unless `1 <= sub_steps <= MAX_SUB_STEPS`.
    pub fn validate(&self) -> Result<()> {
        if !(1..=MAX_SUB_STEPS).contains(&self.sub_steps) {
            return Err(TurbineError::InvalidConfig {
                name: "sub_steps",
                value: self.sub_steps as f64,
                reason: "must lie in [1, 100] (MAX_SUB_STEPS)",
            });
        }
        Ok(())
    }
}

/// Simulation state: the plant state at the sample instant `t_k = k Ts`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimState {
    /// Sample index `k`.
    pub sample_idx: u64,
    /// Plant state at `t_k`.
    pub plant: PlantState,
}

impl SimState {
    /// A state at sample 0.
    #[must_use]
    pub fn new(plant: PlantState) -> Self {
        Self {
            sample_idx: 0,
            plant,
        }
    }

    /// Time `t_k = k Ts` (s).
    #[must_use]
    pub fn time_secs(&self) -> f64 {
        self.sample_idx as f64 * SAMPLE_TIME_SECS
    }
}

/// What the plant shows at the sample instant `t_k` (before the step to `t_{k+1}`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Time `t_k` (s).
    pub time_secs: f64,
    /// Noise-free, fault-free sensor readings `[y_pic, y_poc, y_pot, y_Toc, y_Tot, y_Pe]`
    /// (Pa, Pa, Pa, K, K, W).
    pub readings: [f64; 6],
    /// Every algebraic quantity at `t_k` (true process values, flows, powers, surge margin...).
    pub point: Algebraic,
}

/// Advances the plant one sample at a time.
#[derive(Debug, Clone, Copy)]
pub struct Stepper<'a> {
    plant: &'a Plant,
    settings: IntegratorSettings,
    connection: Connection,
}

impl<'a> Stepper<'a> {
    /// A stepper for `plant` with the given settings and grid connection.
    ///
    /// # Errors
    /// [`TurbineError::InvalidConfig`] for an invalid sub-step count.
    pub fn new(
        plant: &'a Plant,
        settings: IntegratorSettings,
        connection: Connection,
    ) -> Result<Self> {
        settings.validate()?;
        Ok(Self {
            plant,
            settings,
            connection,
        })
    }

    /// The plant.
    #[must_use]
    pub fn plant(&self) -> &'a Plant {
        self.plant
    }

    /// The grid connection.
    #[must_use]
    pub fn connection(&self) -> Connection {
        self.connection
    }

    /// Integrates one sample: returns the [`Sample`] at `t_k` and leaves `state` at `t_{k+1}`.
    /// The actuator `targets` and the exogenous conditions `exo` are held over the sample.
    ///
    /// # Errors
    /// [`TurbineError::InvalidInput`] for a non-finite or out-of-range target (IGV outside its
    /// mechanical range, negative fuel) or exogenous value; [`TurbineError::Unphysical`] for surge,
    /// flame-out, no turbine flow, non-finite states or a non-positive combustor mass. On error
    /// `state` is left unchanged.
    pub fn step(
        &self,
        state: &mut SimState,
        targets: &ActuatorTargets,
        exo: &Exogenous,
    ) -> Result<Sample> {
        self.check_targets(targets)?;
        exo.validate()?;
        let t_secs = state.time_secs();
        let plant = self.plant.model();
        let ctx = plant.context(exo, self.connection);
        let mut x = state.plant.to_array();
        if self.connection == Connection::Grid {
            x[idx::SPEED] = exo.grid_speed_pu;
        }
        check_state(&x, t_secs)?;
        let n = self.settings.sub_steps;
        let h = self.settings.step_secs();
        let exact = self.settings.method == Method::Rk4ExactActuators;
        // Exact actuator positions at the half-step grid (only with `Rk4ExactActuators`).
        let mut sampler = exact.then(|| {
            let path = plant
                .actuators
                .path(x[idx::IGV], x[idx::Z_V], x[idx::W_F], targets);
            plant.actuators.sampler(&path, 0.5 * h)
        });
        let mut at_start = sampler.as_mut().map(PathSampler::next_point);
        // Power laws: exact at the first stage of each sub-step, series on the other three.
        let mut powers = plant.power_cache();
        let mut first_point = None;
        for _ in 0..n {
            let (mid, end) = match sampler.as_mut() {
                Some(s) => (Some(s.next_point()), Some(s.next_point())),
                None => (None, None),
            };
            // Actuator positions seen by the process: exact values, or the RK4 stage states.
            let drive = |xs: &[f64; N_STATES], exact_point: Option<[f64; 3]>| {
                exact_point.map_or((xs[idx::IGV], xs[idx::W_F]), |p| (p[0], p[2]))
            };
            let (a1, w1) = drive(&x, at_start);
            let (k1, alg) = plant.rhs(&ctx, &mut powers, true, &x, a1, w1, targets);
            if first_point.is_none() {
                first_point = Some(alg);
            }
            let x2 = axpy(&x, 0.5 * h, &k1);
            let (a2, w2) = drive(&x2, mid);
            let (k2, _) = plant.rhs(&ctx, &mut powers, false, &x2, a2, w2, targets);
            let x3 = axpy(&x, 0.5 * h, &k2);
            let (a3, w3) = drive(&x3, mid);
            let (k3, _) = plant.rhs(&ctx, &mut powers, false, &x3, a3, w3, targets);
            let x4 = axpy(&x, h, &k3);
            let (a4, w4) = drive(&x4, end);
            let (k4, _) = plant.rhs(&ctx, &mut powers, false, &x4, a4, w4, targets);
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
        let Some(point) = first_point else {
            return Err(TurbineError::InvalidConfig {
                name: "sub_steps",
                value: 0.0,
                reason: "must be at least 1",
            });
        };
        check_point(&point, plant.spec.lean_limit_far, self.connection, t_secs)?;
        check_state(&x, t_secs + SAMPLE_TIME_SECS)?;
        let readings = state.plant.readings();
        state.plant = PlantState::from_array(&x);
        state.sample_idx += 1;
        Ok(Sample {
            time_secs: t_secs,
            readings,
            point,
        })
    }

    fn check_targets(&self, targets: &ActuatorTargets) -> Result<()> {
        let spec = self.plant.spec();
        check_finite_input("igv_target_deg", targets.igv_deg)?;
        check_finite_input("fuel_target_kg_s", targets.fuel_kg_s)?;
        if !(spec.igv_min_deg..=spec.igv_max_deg).contains(&targets.igv_deg) {
            return Err(TurbineError::InvalidInput {
                name: "igv_target_deg",
                value: targets.igv_deg,
                reason: "outside the IGV mechanical range",
            });
        }
        if targets.fuel_kg_s < 0.0 {
            return Err(TurbineError::InvalidInput {
                name: "fuel_target_kg_s",
                value: targets.fuel_kg_s,
                reason: "must be >= 0",
            });
        }
        Ok(())
    }
}

#[inline]
fn axpy(x: &[f64; N_STATES], a: f64, k: &[f64; N_STATES]) -> [f64; N_STATES] {
    let mut out = [0.0; N_STATES];
    for i in 0..N_STATES {
        out[i] = x[i] + a * k[i];
    }
    out
}

fn check_state(x: &[f64; N_STATES], t_secs: f64) -> Result<()> {
    if let Some(state_idx) = x.iter().position(|v| !v.is_finite()) {
        return Err(TurbineError::Unphysical {
            t_secs,
            what: Unphysical::NonFinite { state_idx },
        });
    }
    if !(x[idx::M_B] > 0.0) {
        return Err(TurbineError::Unphysical {
            t_secs,
            what: Unphysical::NonPositiveMass {
                m_b_kg: x[idx::M_B],
            },
        });
    }
    Ok(())
}

fn check_point(
    point: &Algebraic,
    lean_limit: f64,
    connection: Connection,
    t_secs: f64,
) -> Result<()> {
    let unphysical = |what| Err(TurbineError::Unphysical { t_secs, what });
    let margin = point.compressor.surge_margin();
    if !(margin > 0.0) {
        return unphysical(Unphysical::Surge { margin });
    }
    let fuel_air_ratio = point.fuel_air_ratio();
    if !(fuel_air_ratio >= lean_limit) || !(point.w_f_kg_s > 0.0) {
        return unphysical(Unphysical::FlameOut { fuel_air_ratio });
    }
    if !(point.expander.pr_t > PR_T_MIN) {
        return unphysical(Unphysical::NoTurbineFlow {
            pr_t: point.expander.pr_t,
        });
    }
    if connection == Connection::Islanded && !(0.5..=1.5).contains(&point.speed_pu) {
        return unphysical(Unphysical::Overspeed {
            speed_pu: point.speed_pu,
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_step_size_maps_to_the_sub_steps_that_validate_accepts() {
        for n in 1..=MAX_SUB_STEPS {
            let step = SAMPLE_TIME_SECS / n as f64;
            assert_eq!(
                IntegratorSettings::for_step_secs(step),
                Ok(IntegratorSettings::rk4(n))
            );
        }
        assert!(
            IntegratorSettings::rk4(MAX_SUB_STEPS + 1)
                .validate()
                .is_err()
        );
        let too_fine = SAMPLE_TIME_SECS / (MAX_SUB_STEPS + 1) as f64;
        for step in [
            too_fine,
            0.0005,
            0.03,
            0.2,
            0.0,
            -0.01,
            f64::NAN,
            f64::INFINITY,
        ] {
            assert!(
                matches!(
                    IntegratorSettings::for_step_secs(step),
                    Err(TurbineError::InvalidConfig {
                        name: "step_secs",
                        ..
                    })
                ),
                "{step}"
            );
        }
        assert_eq!(
            IntegratorSettings::for_step_secs(0.01),
            Ok(IntegratorSettings::spec_default())
        );
    }
}
