//! Fixed-step integration (turbine-model.md §5): `n` sub-steps per 0.1 s sample of classical
//! RK4 (the reference, h = 0.01 s by default) or of exponential RK4 (the fast setting: h =
//! 0.05 s, one step over the samples whose actuators have settled), actuator targets and exogenous conditions held over the sample, and the [`Stepper`]
//! that advances a [`SimState`] by one sample and reports the sample at its start. Noise and
//! faults are applied at the sample instants by the callers, never inside the stages. Physical
//! failures (surge, flame-out, NaN, `m_b <= 0`) come back as [`TurbineError::Unphysical`].

use crate::actuators::{ActuatorTargets, SamplerGrid};
use crate::error::{Result, TurbineError, Unphysical, check_finite_input};
use crate::expander::PR_T_MIN;
use crate::exponential::{EtdStep, StepCache, exponential_sample};
use crate::plant::{Algebraic, Exogenous, N_STATES, Plant, PlantState, idx};
use crate::rk4::rk4_sample;
use crate::shaft::Connection;

/// Sample time of every record (s).
pub const SAMPLE_TIME_SECS: f64 = 0.1;

/// Largest number of sub-steps per sample.
pub const MAX_SUB_STEPS: usize = 100;

/// Sub-steps of [`IntegratorSettings::fast`].
const FAST_SUB_STEPS: usize = 2;

/// Largest `|lambda h|` that [`IntegratorSettings::fast_for`] allows for the modes
/// `[p_ic, m_b, T_3, p_ot, pressure transducer, power transducer]`: the values of the nominal
/// plant at 2 sub-steps (2.8, 0.27, 0.31, 1.57, 1.0, 0.25) with a little room, except the inlet
/// plenum, whose exact linear part keeps the error below 1e-5 up to `|lambda h| = 14` (volume
/// 30 m^3, integration test `fast_for_keeps_the_accuracy_for_other_plants`).
pub const FAST_MODE_LIMITS: [f64; 6] = [15.0, 0.4, 0.4, 1.8, 1.05, 0.3];

/// Largest `|lambda Ts|` (one step over the sample) of the same modes for which
/// [`IntegratorSettings::fast_for`] keeps [`Method::ExponentialSettled`]: the single-step values
/// of the nominal plant (5.7, 0.54, 0.62, 3.1, 2.0, 0.5) with a little room.
pub const SETTLED_MODE_LIMITS: [f64; 6] = [6.0, 0.6, 0.7, 3.3, 2.1, 0.55];

/// How the states are advanced inside a sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Classical RK4 on all states, actuators included (the reference of §5).
    Rk4,
    /// RK4 on the process, sensor and speed states, with the actuator positions (IGV lag with
    /// rate limit, valve and manifold lags) taken from their exact closed-form solution for the
    /// held targets ([`crate::actuators::ActuatorPath`]).
    Rk4ExactActuators,
    /// Exponential RK4 (Cox & Matthews 2002, see `exponential.rs`) with the actuators exact as
    /// in [`Method::Rk4ExactActuators`]: the linear sensor lags of eq. 1.7 are integrated exactly,
    /// the plenum pressures and the combustor mass and temperature exactly in their linear part
    /// (the diagonal Jacobian of `linearise.rs` at the sample start; a whole-programme run
    /// re-evaluates it every second and renews the weights when a rate has moved by 1 %), the
    /// rest by RK4. The fast plenum (-57, -31 1/s) and sensor (-20 1/s) modes of §5 then no
    /// longer bound the step.
    Exponential,
    /// [`Method::Exponential`] with one sub-step over the samples whose actuators have settled
    /// ([`crate::actuators::ActuatorPath::is_settled`]: the IGV within 0.3 deg of its target
    /// without rate limit, the valve and the fuel flow within 0.5 % of the fuel target), and
    /// `sub_steps` over the others. The fast forcing of the actuator lags after a command
    /// change, which bounds the step of the exponential method, is resolved where it occurs;
    /// between command changes the forcing is smooth and one step of h = 0.1 s suffices.
    ExponentialSettled,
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

    /// The fast setting for the default (§3.1) parameters, used by the benchmark: the
    /// exponential method with h = 0.05 s (2 sub-steps) where the actuators move and one step
    /// of 0.1 s where they have settled ([`Method::ExponentialSettled`]). It agrees with RK4 at
    /// h = 0.002 s to better than 1e-5 relative on every recorded signal: 3.2e-6 on the stress
    /// transient of the integration test `integrate::fast_setting_matches_fine_reference`
    /// (against 3.9e-6 for the earlier RK4 with h = 1/30 s), 1.6e-6 on the benchmark programme.
    /// For other parameters use [`IntegratorSettings::fast_for`].
    #[must_use]
    pub fn fast() -> Self {
        Self {
            method: Method::ExponentialSettled,
            sub_steps: FAST_SUB_STEPS,
        }
    }

    /// The fast setting scaled to `plant`: the exponential method with the fewest sub-steps (at
    /// least 2) that keep every mode within the `|lambda h|` validated for the nominal plant at
    /// [`IntegratorSettings::fast`] ([`FAST_MODE_LIMITS`]): the diagonal rates of the inlet and
    /// exhaust plenums and of the combustor mass and temperature at base load, and the pressure
    /// and power transducer lags. One step over the settled samples
    /// ([`Method::ExponentialSettled`]) is kept only while every mode also stays within the
    /// single-step values of the nominal plant ([`SETTLED_MODE_LIMITS`]). Smaller volumes or
    /// faster sensors give faster modes and more sub-steps (§5); a base point that cannot be
    /// trimmed gives [`MAX_SUB_STEPS`].
    #[must_use]
    pub fn fast_for(plant: &Plant) -> Self {
        let Some(d) = plant.model().base_diagonal_rates() else {
            return Self {
                method: Method::Exponential,
                sub_steps: MAX_SUB_STEPS,
            };
        };
        let sensors = &plant.model().sensors;
        let rates = [
            d.p_ic,
            d.m_b,
            d.t_3,
            d.p_ot,
            sensors.inv_tau_p,
            sensors.inv_tau_pe,
        ]
        .map(|rate| SAMPLE_TIME_SECS * rate.abs());
        let needed = rates
            .iter()
            .zip(FAST_MODE_LIMITS)
            .map(|(z, limit)| (z / limit).ceil())
            .fold(FAST_SUB_STEPS as f64, f64::max);
        let sub_steps = if needed.is_finite() {
            (needed as usize).min(MAX_SUB_STEPS)
        } else {
            MAX_SUB_STEPS
        };
        let settled = sub_steps == FAST_SUB_STEPS
            && rates
                .iter()
                .zip(SETTLED_MODE_LIMITS)
                .all(|(z, limit)| *z <= limit);
        Self {
            method: if settled {
                Method::ExponentialSettled
            } else {
                Method::Exponential
            },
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
    /// The half-step grid of the exact actuator paths.
    grid: SamplerGrid,
    /// The exponential methods: the step of the settings, with the weights of the exact sensor
    /// lags (RK4 elsewhere; the process entries are set per sample)...
    fine: EtdStep,
    /// ... and, for [`Method::ExponentialSettled`], one sub-step per sample.
    settled: Option<EtdStep>,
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
        let model = plant.model();
        let h = settings.step_secs();
        let mut rates = [0.0; N_STATES];
        rates[idx::SENSORS..idx::SENSORS + 7].copy_from_slice(&model.sensors.decay_rates());
        Ok(Self {
            plant,
            settings,
            connection,
            grid: model.actuators.grid(0.5 * h),
            fine: EtdStep::new(model, settings.sub_steps, &rates),
            settled: (settings.method == Method::ExponentialSettled)
                .then(|| EtdStep::new(model, 1, &rates)),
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
    /// The actuator `targets` and the exogenous conditions `exo` are held over the sample. Each
    /// call starts afresh (exact power laws at the sample start, the diagonal Jacobian of the
    /// exponential method evaluated there); the whole-programme functions ([`crate::simulate()`],
    /// [`crate::simulate_trajectory`]) carry these from sample to sample instead, which changes a
    /// trajectory by far less than the method's own error.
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
        self.step_with(state, &mut self.cache(), targets, exo)
    }

    /// A fresh [`StepCache`] for this stepper (no power-law references, the sensor weights).
    pub(crate) fn cache(&self) -> StepCache {
        StepCache {
            powers: self.plant.model().power_cache(),
            fine: self.fine,
            settled: self.settled,
            rates_age: 0,
            context: None,
            speed_powers: self.plant.model().compressor.speed_powers(),
        }
    }

    /// [`Stepper::step`] carrying `cache` from sample to sample (whole-programme runs): the
    /// series references and exponential weights of the last sample are reused where still
    /// valid, which changes the result only within the tolerances of [`crate::thermo::PowerNear`]
    /// and the 1 % weight tolerance of the exponential method.
    pub(crate) fn step_with(
        &self,
        state: &mut SimState,
        cache: &mut StepCache,
        targets: &ActuatorTargets,
        exo: &Exogenous,
    ) -> Result<Sample> {
        self.check_targets(targets)?;
        let t_secs = state.time_secs();
        let model = self.plant.model();
        // The conditions of the last sample, if unchanged (validated then).
        let ctx = match cache.context {
            Some(ctx) if ctx.exo == *exo && ctx.connection == self.connection => ctx,
            _ => {
                exo.validate()?;
                let ctx = model.context_near(exo, self.connection, &mut cache.speed_powers);
                cache.context = Some(ctx);
                ctx
            }
        };
        let mut x = state.plant.to_array();
        if self.connection == Connection::Grid {
            x[idx::SPEED] = exo.grid_speed_pu;
        }
        check_state(&x, t_secs)?;
        let (n, h) = (self.settings.sub_steps, self.settings.step_secs());
        let point = match self.settings.method {
            Method::Exponential | Method::ExponentialSettled => {
                exponential_sample(model, &ctx, &mut x, targets, cache)
            }
            Method::Rk4ExactActuators => {
                rk4_sample(model, &ctx, &mut x, targets, n, h, Some(&self.grid))
            }
            Method::Rk4 => rk4_sample(model, &ctx, &mut x, targets, n, h, None),
        };
        check_point(&point, model.spec.lean_limit_far, self.connection, t_secs)?;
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
