//! Fault-direction matrices of method.md §3.1: `x(t+1) = A x + B u + E d + R1 f`,
//! `y = C x + F d + R2 f`. A sensor fault on output `k` has `R2 = e_k`, `R1 = 0`; an actuator fault
//! on input `l` (the plant receives `u_l + f`, the observer sees the command) has `R1 = B e_l`,
//! `R2 = 0`; an input-measurement fault (the observer sees `u_l + f`) has `R1 = -B e_l`, `R2 = 0`.

use nalgebra::DMatrix;

use crate::observer::DesignError;
use crate::realise::StateSpace;

/// One fault signal, a column of `R1` and `R2`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum FaultSignal {
    /// Additive fault on output sensor `k` (0-based).
    Sensor(usize),
    /// Additive fault on actuator `l` (0-based): the plant receives `u_l + f`.
    Actuator(usize),
    /// Additive fault on the measurement of input `l` (0-based): the observer sees `u_l + f`.
    InputMeasurement(usize),
}

/// How faults on the inputs enter, for [`FaultDirections::all`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum InputFaultKind {
    /// The plant receives `u + f` ([`FaultSignal::Actuator`]).
    Actuator,
    /// The observer sees `u + f` ([`FaultSignal::InputMeasurement`]).
    Measurement,
}

/// The fault directions `R1` (`n_x x s`) and `R2` (`m x s`) of `s` fault signals.
#[derive(Debug, Clone, PartialEq)]
pub struct FaultDirections {
    signals: Vec<FaultSignal>,
    r1: DMatrix<f64>,
    r2: DMatrix<f64>,
}

impl FaultDirections {
    /// The directions of the given signals, one column each, in order.
    ///
    /// # Errors
    /// [`DesignError::Length`] for an empty list, [`DesignError::Parameter`] for an output or
    /// input index out of range.
    pub fn new(sys: &StateSpace, signals: &[FaultSignal]) -> Result<Self, DesignError> {
        if signals.is_empty() {
            return Err(DesignError::Length {
                name: "fault signals".to_owned(),
                len: 0,
                expected: 1,
            });
        }
        for signal in signals {
            match *signal {
                FaultSignal::Sensor(k) if k >= sys.n_outputs() => {
                    return Err(DesignError::Parameter {
                        name: "sensor fault output index",
                        value: k as f64,
                    });
                }
                FaultSignal::Actuator(l) | FaultSignal::InputMeasurement(l)
                    if l >= sys.n_inputs() =>
                {
                    return Err(DesignError::Parameter {
                        name: "input fault index",
                        value: l as f64,
                    });
                }
                _ => {}
            }
        }
        Ok(Self::build(sys, signals.to_vec()))
    }

    /// All `m + r` signals stacked: sensors `0..m`, then inputs `0..r` of the given kind, so that
    /// `R1 = [0, ±B]` and `R2 = [I_m, 0]`.
    #[must_use]
    pub fn all(sys: &StateSpace, input_kind: InputFaultKind) -> Self {
        let signals = (0..sys.n_outputs())
            .map(FaultSignal::Sensor)
            .chain((0..sys.n_inputs()).map(|l| match input_kind {
                InputFaultKind::Actuator => FaultSignal::Actuator(l),
                InputFaultKind::Measurement => FaultSignal::InputMeasurement(l),
            }))
            .collect();
        Self::build(sys, signals)
    }

    /// Builds the columns; indices out of range give zero columns (callers validate first).
    fn build(sys: &StateSpace, signals: Vec<FaultSignal>) -> Self {
        let mut r1 = DMatrix::zeros(sys.n_states(), signals.len());
        let mut r2 = DMatrix::zeros(sys.n_outputs(), signals.len());
        for (col, signal) in signals.iter().enumerate() {
            match *signal {
                FaultSignal::Sensor(k) if k < sys.n_outputs() => r2[(k, col)] = 1.0,
                FaultSignal::Actuator(l) if l < sys.n_inputs() => {
                    r1.set_column(col, &sys.b().column(l))
                }
                FaultSignal::InputMeasurement(l) if l < sys.n_inputs() => {
                    r1.set_column(col, &(-sys.b().column(l)));
                }
                _ => {}
            }
        }
        Self { signals, r1, r2 }
    }

    /// The signals, one per column.
    #[must_use]
    pub fn signals(&self) -> &[FaultSignal] {
        &self.signals
    }

    /// `R1` (`n_x x s`).
    #[must_use]
    pub fn r1(&self) -> &DMatrix<f64> {
        &self.r1
    }

    /// `R2` (`m x s`).
    #[must_use]
    pub fn r2(&self) -> &DMatrix<f64> {
        &self.r2
    }

    /// Number of fault signals `s`.
    #[must_use]
    pub fn n_faults(&self) -> usize {
        self.signals.len()
    }
}
