//! The superposition fast path for additive sensor faults (decision 8).
//!
//! A residual generator that is linear in its inputs (every observer of this crate, started from
//! the same initial state) maps a record with an additive fault of size `f` to
//! `r(f) = r(0) + f · g`, where `g` is its response to the same fault signature with unit size and
//! all other inputs zero (equivalently, `g = r(1) - r(0)` on any record). So one fault-free
//! residual per seed and one unit response per fault signature give the residual at every size
//! without simulating again. [`Detector::verdict_superposed`] judges `r(0) + f g` without forming
//! it.

use nalgebra::DMatrix;

use super::{Detector, EvalError, Outcome, RunWindow, Window, check_finite, check_shape};

/// Unit response `g = r(1) - r(0)` from the residual of a run with a unit-size fault and the
/// residual of the same run without it. Errors on empty or mismatched records or non-finite values.
pub fn unit_response(
    with_unit_fault: &DMatrix<f64>,
    fault_free: &DMatrix<f64>,
) -> Result<DMatrix<f64>, EvalError> {
    check_pair(fault_free, with_unit_fault)?;
    Ok(with_unit_fault - fault_free)
}

/// `r(size) = fault_free + size · unit_response`. Errors on empty or mismatched records, a
/// non-finite size or non-finite values.
pub fn superpose(
    fault_free: &DMatrix<f64>,
    unit_response: &DMatrix<f64>,
    size: f64,
) -> Result<DMatrix<f64>, EvalError> {
    check_pair(fault_free, unit_response)?;
    check_size(size)?;
    Ok(fault_free + unit_response * size)
}

fn check_pair(a: &DMatrix<f64>, b: &DMatrix<f64>) -> Result<(), EvalError> {
    check_shape(a, None)?;
    check_shape(b, Some(a.ncols()))?;
    if b.nrows() != a.nrows() {
        return Err(EvalError::LengthMismatch {
            expected: a.nrows(),
            found: b.nrows(),
        });
    }
    check_finite(a, Window::whole(a.nrows()))?;
    check_finite(b, Window::whole(b.nrows()))
}

pub(crate) fn check_size(size: f64) -> Result<(), EvalError> {
    if size.is_finite() {
        Ok(())
    } else {
        Err(EvalError::Parameter {
            name: "size",
            value: size,
            valid: "finite",
        })
    }
}

impl Detector {
    /// The verdict of `fault_free + size · unit_response` (both `N x m`), computed sample by sample
    /// without allocating the faulty residual: the fast path of the minimal detectable fault search
    /// for additive sensor faults.
    pub fn verdict_superposed(
        &self,
        fault_free: &DMatrix<f64>,
        unit_response: &DMatrix<f64>,
        size: f64,
        run: &RunWindow,
    ) -> Result<Outcome, EvalError> {
        check_size(size)?;
        let span = run.span(fault_free.nrows())?;
        self.check(fault_free, span)?;
        self.check(unit_response, span)?;
        if unit_response.nrows() != fault_free.nrows() {
            return Err(EvalError::LengthMismatch {
                expected: fault_free.nrows(),
                found: unit_response.nrows(),
            });
        }
        let first = self.first_alarm_of(span, |t, i| {
            fault_free[(t, i)] + size * unit_response[(t, i)]
        })?;
        Ok(run.outcome(first, span.end_idx()))
    }
}
