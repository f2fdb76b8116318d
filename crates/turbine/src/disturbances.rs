//! Unknown-input disturbances for robustness tests (turbine-model.md §4): slow ambient
//! temperature and pressure drifts, grid frequency (shaft speed) deviations and compressor fouling
//! (multipliers on choke flow and efficiency; turbine health multipliers are available too), each
//! a deterministic [`Profile`] of time; and the stochastic process disturbances of §4.1
//! ([`ProcessNoise`], off by default). All are evaluated at the sample instants and held over a
//! sample.

use crate::error::{Result, TurbineError};
use crate::plant::Exogenous;
use crate::process_noise::ProcessNoise;

/// A scalar function of time (offset from the nominal value).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Profile {
    /// Always zero.
    Zero,
    /// Constant offset.
    Constant(f64),
    /// `0` before `at_secs`, `value` from then on.
    Step {
        /// Step time (s).
        at_secs: f64,
        /// Offset after the step.
        value: f64,
    },
    /// `0` before `start_secs`, linear to `value` at `end_secs`, `value` after.
    Ramp {
        /// Ramp start (s).
        start_secs: f64,
        /// Ramp end (s).
        end_secs: f64,
        /// Offset reached at the end.
        value: f64,
    },
    /// `amplitude sin(2 pi t / period + phase)`: a slow periodic drift.
    Sine {
        /// Amplitude.
        amplitude: f64,
        /// Period (s).
        period_secs: f64,
        /// Phase (rad).
        phase_rad: f64,
    },
}

impl Profile {
    /// Value at `t_secs`.
    #[must_use]
    pub fn at(&self, t_secs: f64) -> f64 {
        match *self {
            Profile::Zero => 0.0,
            Profile::Constant(v) => v,
            Profile::Step { at_secs, value } => {
                if t_secs >= at_secs {
                    value
                } else {
                    0.0
                }
            }
            Profile::Ramp {
                start_secs,
                end_secs,
                value,
            } => value * ((t_secs - start_secs) / (end_secs - start_secs)).clamp(0.0, 1.0),
            Profile::Sine {
                amplitude,
                period_secs,
                phase_rad,
            } => amplitude * (std::f64::consts::TAU * t_secs / period_secs + phase_rad).sin(),
        }
    }

    fn validate(&self, name: &'static str) -> Result<()> {
        let bad = |value, reason| {
            Err(TurbineError::InvalidConfig {
                name,
                value,
                reason,
            })
        };
        let finite = |vals: &[f64]| vals.iter().copied().find(|v| !v.is_finite());
        match *self {
            Profile::Zero => Ok(()),
            Profile::Constant(v) => finite(&[v]).map_or(Ok(()), |v| bad(v, "must be finite")),
            Profile::Step { at_secs, value } => {
                finite(&[at_secs, value]).map_or(Ok(()), |v| bad(v, "must be finite"))
            }
            Profile::Ramp {
                start_secs,
                end_secs,
                value,
            } => {
                if let Some(v) = finite(&[start_secs, end_secs, value]) {
                    return bad(v, "must be finite");
                }
                if !(end_secs > start_secs) {
                    return bad(end_secs, "ramp end must be after its start");
                }
                Ok(())
            }
            Profile::Sine {
                amplitude,
                period_secs,
                phase_rad,
            } => {
                if let Some(v) = finite(&[amplitude, period_secs, phase_rad]) {
                    return bad(v, "must be finite");
                }
                if !(period_secs > 0.0) {
                    return bad(period_secs, "period must be > 0");
                }
                Ok(())
            }
        }
    }
}

/// The disturbance set: offsets from the nominal exogenous conditions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Disturbances {
    /// Ambient temperature offset (K), e.g. a ±2 K drift.
    pub t_amb_offset_k: Profile,
    /// Ambient pressure offset (Pa), e.g. ±50 Pa (0.5 mbar).
    pub p_amb_offset_pa: Profile,
    /// Grid speed offset (p.u.), e.g. ±0.001 (0.1 % frequency).
    pub grid_speed_offset_pu: Profile,
    /// Compressor choke-flow multiplier offset (fouling: -0.01 = -1 %).
    pub fouling_flow_offset: Profile,
    /// Compressor efficiency multiplier offset (fouling: -0.01 = -1 %).
    pub fouling_eta_offset: Profile,
    /// Turbine efficiency multiplier offset.
    pub turbine_eta_offset: Profile,
    /// Turbine flow-capacity multiplier offset.
    pub turbine_flow_offset: Profile,
    /// The stochastic unknown inputs of §4.1 (applied on top of the profiles; off by default).
    pub process: ProcessNoise,
}

impl Disturbances {
    /// No disturbance (every profile zero, the process disturbances off).
    #[must_use]
    pub fn none() -> Self {
        Self {
            t_amb_offset_k: Profile::Zero,
            p_amb_offset_pa: Profile::Zero,
            grid_speed_offset_pu: Profile::Zero,
            fouling_flow_offset: Profile::Zero,
            fouling_eta_offset: Profile::Zero,
            turbine_eta_offset: Profile::Zero,
            turbine_flow_offset: Profile::Zero,
            process: ProcessNoise::off(),
        }
    }

    /// Checks every profile and the process disturbances.
    ///
    /// # Errors
    /// [`TurbineError::InvalidConfig`] for non-finite values, a ramp ending before it starts, a
    /// non-positive sine period, or invalid process parameters ([`ProcessNoise::validate`]).
    pub fn validate(&self) -> Result<()> {
        self.t_amb_offset_k.validate("t_amb_offset_k")?;
        self.p_amb_offset_pa.validate("p_amb_offset_pa")?;
        self.grid_speed_offset_pu.validate("grid_speed_offset_pu")?;
        self.fouling_flow_offset.validate("fouling_flow_offset")?;
        self.fouling_eta_offset.validate("fouling_eta_offset")?;
        self.turbine_eta_offset.validate("turbine_eta_offset")?;
        self.turbine_flow_offset.validate("turbine_flow_offset")?;
        self.process.validate()
    }

    /// Whether every profile is [`Profile::Zero`] (then [`Disturbances::exogenous`] is
    /// `nominal` at every time).
    #[must_use]
    pub fn profiles_are_zero(&self) -> bool {
        [
            self.t_amb_offset_k,
            self.p_amb_offset_pa,
            self.grid_speed_offset_pu,
            self.fouling_flow_offset,
            self.fouling_eta_offset,
            self.turbine_eta_offset,
            self.turbine_flow_offset,
        ]
        .iter()
        .all(|p| *p == Profile::Zero)
    }

    /// The exogenous conditions at `t_secs`: `nominal` plus the profile offsets (the process
    /// disturbances are stateful: [`crate::ProcessNoiseStream::apply`] adds them).
    #[must_use]
    pub fn exogenous(&self, nominal: &Exogenous, t_secs: f64) -> Exogenous {
        Exogenous {
            t_amb_k: nominal.t_amb_k + self.t_amb_offset_k.at(t_secs),
            p_amb_pa: nominal.p_amb_pa + self.p_amb_offset_pa.at(t_secs),
            grid_speed_pu: nominal.grid_speed_pu + self.grid_speed_offset_pu.at(t_secs),
            flow_mult: nominal.flow_mult + self.fouling_flow_offset.at(t_secs),
            eta_c_mult: nominal.eta_c_mult + self.fouling_eta_offset.at(t_secs),
            eta_t_mult: nominal.eta_t_mult + self.turbine_eta_offset.at(t_secs),
            k_t_mult: nominal.k_t_mult + self.turbine_flow_offset.at(t_secs),
            ..*nominal
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn profiles_evaluate_as_documented() {
        assert_eq!(Profile::Zero.at(5.0), 0.0);
        let step = Profile::Step {
            at_secs: 2.0,
            value: 3.0,
        };
        assert_eq!((step.at(1.9), step.at(2.0)), (0.0, 3.0));
        let ramp = Profile::Ramp {
            start_secs: 10.0,
            end_secs: 20.0,
            value: 2.0,
        };
        assert_eq!(
            (ramp.at(0.0), ramp.at(15.0), ramp.at(30.0)),
            (0.0, 1.0, 2.0)
        );
        let sine = Profile::Sine {
            amplitude: 2.0,
            period_secs: 40.0,
            phase_rad: 0.0,
        };
        assert!((sine.at(10.0) - 2.0).abs() < 1e-12);
        let bad = Profile::Ramp {
            start_secs: 5.0,
            end_secs: 5.0,
            value: 1.0,
        };
        assert!(bad.validate("x").is_err());
    }
}
