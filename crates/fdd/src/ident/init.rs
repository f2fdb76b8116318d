//! Initial estimates for the prediction-error method (method.md §1.3, §1.4).
//!
//! - Hannan-Rissanen two-stage (the `plr`/`armax` approach of ControlSystemIdentification.jl): a
//!   high-order ARX fit with `L` lags of `y_k` and `u` gives innovation estimates `ê`; then
//!   `y_k(t)` is regressed on `[-y_k(t-1..n), u(t-1..n), ê(t-1..n)]` from sample `L + n` on.
//! - Durbin for an MA(n) signal `v`: a long AR fit gives `ê`, then `v - ê` is regressed on
//!   `ê(t-1..n)`.
//!
//! Both end with Ljung's root reflection when the initial noise polynomial is unstable.

use super::error::{IdentError, RankCause, Scope};
use super::pem::PemConfig;
use super::poly;
use super::predictor::is_constant;
use super::qr::QrAccumulator;
use super::regression::{LagColumn, RowSet, accumulate, push_lags, residual, residual_at};

/// Hannan-Rissanen estimate `θ = [a (n), b (r n), c (n)]` of the MISO ARMAX model of `y` on
/// `inputs`, from the rows `rows` (which start at `n` or later), with `config.init_lags` ARX lags;
/// both regressions use at most `config.init_max_rows` of the rows, spread over the record.
pub(crate) fn hannan_rissanen(
    y: &[f64],
    inputs: &[&[f64]],
    order: usize,
    rows: &RowSet,
    config: &PemConfig,
    scope: Scope,
) -> Result<Vec<f64>, IdentError> {
    let (n_lags, max_rows, margin) = (
        config.init_lags,
        config.init_max_rows,
        config.stability_margin,
    );
    let n_inputs = inputs.len();
    // Stage 1: high-order ARX.
    let mut columns = Vec::new();
    push_lags(&mut columns, y, n_lags, -1.0);
    for u in inputs {
        push_lags(&mut columns, u, n_lags, 1.0);
    }
    let stage1_rows = rows.starting_at(n_lags).thinned(max_rows);
    let alpha = least_squares(y, &columns, &stage1_rows, scope, |j| {
        describe_lag_column(y, inputs, n_lags, j, scope.output_idx)
    })?;
    // Stage 2: regression on the lagged innovation estimates, needed only at the lags of its rows.
    let stage2_rows = rows.starting_at(n_lags + order).thinned(max_rows);
    let needed = stage2_rows
        .indices()
        .iter()
        .flat_map(|&t| (1..=order).map(move |j| t - j));
    let e_hat = residual_at(y, &columns, &alpha, needed);
    let mut columns = Vec::new();
    push_lags(&mut columns, y, order, -1.0);
    for u in inputs {
        push_lags(&mut columns, u, order, 1.0);
    }
    push_lags(&mut columns, &e_hat, order, 1.0);
    let mut theta = least_squares(y, &columns, &stage2_rows, scope, |j| {
        if j < order * (1 + n_inputs) {
            describe_lag_column(y, inputs, order, j, scope.output_idx)
        } else {
            (
                format!(
                    "e[{}](t-{})",
                    scope.output_idx,
                    j - order * (1 + n_inputs) + 1
                ),
                RankCause::Collinear,
            )
        }
    })?;
    let c_start = order * (1 + n_inputs);
    let c = stabilised(&theta[c_start..], margin, scope)?;
    theta[c_start..].copy_from_slice(&c);
    Ok(theta)
}

/// Durbin estimate of the MA(n) polynomial of `v` from the rows `rows`, with an AR(`n_lags`) fit.
pub(crate) fn durbin(
    v: &[f64],
    order: usize,
    n_lags: usize,
    rows: &RowSet,
    margin: f64,
    scope: Scope,
) -> Result<Vec<f64>, IdentError> {
    let mut columns = Vec::new();
    push_lags(&mut columns, v, n_lags, -1.0);
    let describe = |j: usize| {
        let cause = if is_constant(v) {
            RankCause::ConstantSignal
        } else {
            RankCause::Collinear
        };
        (format!("v[{}](t-{})", scope.output_idx, j + 1), cause)
    };
    let alpha = least_squares(v, &columns, &rows.starting_at(n_lags), scope, describe)?;
    let e_hat = residual(v, &columns, &alpha);
    let target: Vec<f64> = v.iter().zip(&e_hat).map(|(a, b)| a - b).collect();
    let mut columns = Vec::new();
    push_lags(&mut columns, &e_hat, order, 1.0);
    let c = least_squares(
        &target,
        &columns,
        &rows.starting_at(n_lags + order),
        scope,
        describe,
    )?;
    stabilised(&c, margin, scope)
}

/// Solves a lagged least-squares problem, turning too few rows and dependent columns into errors.
pub(crate) fn least_squares(
    target: &[f64],
    columns: &[LagColumn<'_>],
    rows: &RowSet,
    scope: Scope,
    describe: impl Fn(usize) -> (String, RankCause),
) -> Result<Vec<f64>, IdentError> {
    Ok(least_squares_with_factor(target, columns, rows, scope, describe)?.0)
}

/// [`least_squares`], also returning the QR factor (for the residual sum of squares and covariance).
pub(crate) fn least_squares_with_factor(
    target: &[f64],
    columns: &[LagColumn<'_>],
    rows: &RowSet,
    scope: Scope,
    describe: impl Fn(usize) -> (String, RankCause),
) -> Result<(Vec<f64>, QrAccumulator), IdentError> {
    let n_columns = columns.len();
    if rows.len() <= n_columns {
        return Err(IdentError::TooFewSamples {
            output_idx: scope.output_idx,
            region_idx: scope.region_idx,
            n_rows: rows.len(),
            required: n_columns + 1,
        });
    }
    let mut acc = QrAccumulator::new(n_columns);
    accumulate(target, columns, rows, &mut acc);
    match acc.solve() {
        Ok(theta) => Ok((theta, acc)),
        Err(column_idx) => {
            let (column, cause) = describe(column_idx);
            Err(IdentError::RankDeficient {
                output_idx: scope.output_idx,
                region_idx: scope.region_idx,
                column_idx,
                column,
                n_columns,
                cause,
            })
        }
    }
}

/// Name and likely cause of column `j` of the layout `[-y(t-1..n), u_1(t-1..n), .., u_r(t-1..n)]`.
pub(crate) fn describe_lag_column(
    y: &[f64],
    inputs: &[&[f64]],
    n_lags: usize,
    j: usize,
    output_idx: usize,
) -> (String, RankCause) {
    if j < n_lags {
        let cause = if is_constant(y) {
            RankCause::ConstantSignal
        } else {
            RankCause::Collinear
        };
        return (format!("-y[{output_idx}](t-{})", j + 1), cause);
    }
    let l = (j - n_lags) / n_lags;
    let cause = match inputs.get(l) {
        Some(u) if is_constant(u) => RankCause::ConstantInput { input_idx: l },
        _ => RankCause::Collinear,
    };
    (format!("u[{l}](t-{})", (j - n_lags) % n_lags + 1), cause)
}

/// Root reflection of an initial noise polynomial, as an [`IdentError::UnstableInit`] on failure.
pub(crate) fn stabilised(c: &[f64], margin: f64, scope: Scope) -> Result<Vec<f64>, IdentError> {
    poly::stabilise(c, margin).map_err(|max_root_modulus| IdentError::UnstableInit {
        output_idx: scope.output_idx,
        region_idx: scope.region_idx,
        max_root_modulus,
    })
}
