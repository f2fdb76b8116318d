//! The crate's error type: every fallible operation (parameter validation, input validation,
//! calibration, trim, integration) returns a [`TurbineError`] with the offending numbers, never a
//! panic or a silent NaN.

use std::fmt;

/// Everything that can go wrong in the plant simulator.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum TurbineError {
    /// A parameter name that [`crate::PlantSpec::names`] does not list.
    #[error("unknown parameter `{name}`")]
    UnknownParameter {
        /// The name that was asked for.
        name: String,
    },
    /// A parameter value outside its valid range (or NaN / infinite).
    #[error("invalid parameter `{name}` = {value}: {reason}")]
    InvalidParameter {
        /// Parameter name (as in [`crate::PlantSpec::names`]).
        name: String,
        /// The rejected value.
        value: f64,
        /// What the value must satisfy.
        reason: &'static str,
    },
    /// A plant input (IGV command, fuel command, ambient condition...) that is not valid.
    #[error("invalid input `{name}` = {value}: {reason}")]
    InvalidInput {
        /// Input name.
        name: &'static str,
        /// The rejected value.
        value: f64,
        /// What the value must satisfy.
        reason: &'static str,
    },
    /// A configuration value (noise, fault, programme, integrator, controller) that is not valid.
    #[error("invalid configuration `{name}` = {value}: {reason}")]
    InvalidConfig {
        /// Configuration item.
        name: &'static str,
        /// The rejected value.
        value: f64,
        /// What the value must satisfy.
        reason: &'static str,
    },
    /// The base-load calibration of §3.2 produced a non-physical constant.
    #[error("calibration gives `{what}` = {value}, which is not physical")]
    Calibration {
        /// Derived constant.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// The Newton trim of the steady state did not converge.
    #[error(
        "steady-state trim did not converge after {iterations} iterations (residual {residual:e})"
    )]
    TrimNotConverged {
        /// Newton iterations performed.
        iterations: usize,
        /// Infinity norm of the scaled residual at the last iterate.
        residual: f64,
    },
    /// A load set-point outside what the schedule covers.
    #[error("load set-point {load_pu} p.u. outside [{min_pu}, {max_pu}]")]
    LoadOutOfRange {
        /// Requested load (p.u. of base load).
        load_pu: f64,
        /// Lowest schedulable load.
        min_pu: f64,
        /// Highest schedulable load.
        max_pu: f64,
    },
    /// The simulated plant left its physical domain (surge, flame-out, NaN...).
    #[error("unphysical plant state at t = {t_secs} s: {what}")]
    Unphysical {
        /// Simulation time of the failure.
        t_secs: f64,
        /// What failed.
        what: Unphysical,
    },
}

/// The physical failure behind [`TurbineError::Unphysical`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Unphysical {
    /// Compressor pressure ratio at or above the surge line (`SM = PR_s/PR - 1 <= 0`).
    Surge {
        /// Surge margin (negative or zero).
        margin: f64,
    },
    /// Fuel-air ratio below the lean blow-out limit, or no fuel at all.
    FlameOut {
        /// Fuel-air ratio `W_f / W_c`.
        fuel_air_ratio: f64,
    },
    /// A state became NaN or infinite.
    NonFinite {
        /// Index of the state (see [`crate::PlantState`] field order).
        state_idx: usize,
    },
    /// The combustor gas mass became zero or negative.
    NonPositiveMass {
        /// Gas mass `m_b` in kg.
        m_b_kg: f64,
    },
    /// The turbine pressure ratio fell to one (no expansion, no flow).
    NoTurbineFlow {
        /// Turbine pressure ratio.
        pr_t: f64,
    },
    /// Shaft speed outside the 0.5-1.5 p.u. band (islanded operation only).
    Overspeed {
        /// Shaft speed in p.u.
        speed_pu: f64,
    },
}

impl fmt::Display for Unphysical {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Unphysical::Surge { margin } => write!(f, "compressor surge (margin {margin})"),
            Unphysical::FlameOut { fuel_air_ratio } => {
                write!(f, "flame-out (fuel-air ratio {fuel_air_ratio})")
            }
            Unphysical::NonFinite { state_idx } => write!(f, "state {state_idx} is not finite"),
            Unphysical::NonPositiveMass { m_b_kg } => {
                write!(f, "combustor gas mass {m_b_kg} kg is not positive")
            }
            Unphysical::NoTurbineFlow { pr_t } => write!(f, "turbine pressure ratio {pr_t} <= 1"),
            Unphysical::Overspeed { speed_pu } => {
                write!(f, "shaft speed {speed_pu} p.u. outside [0.5, 1.5]")
            }
        }
    }
}

/// Result alias of the crate.
pub type Result<T> = std::result::Result<T, TurbineError>;

/// Checks that `value` is finite, else returns [`TurbineError::InvalidInput`].
pub(crate) fn check_finite_input(name: &'static str, value: f64) -> Result<()> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(TurbineError::InvalidInput {
            name,
            value,
            reason: "must be finite",
        })
    }
}
