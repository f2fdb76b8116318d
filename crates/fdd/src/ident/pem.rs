//! The prediction-error minimiser (method.md §1.2): Gauss-Newton with Levenberg-Marquardt damping,
//! each step solved by QR of the stacked rows `sqrt(w) ψ(t)^T`, a halving line search that keeps the
//! noise polynomials strictly stable, the four stopping rules, `λ̂` and `Cov(θ̂) = λ̂ (Σ w ψ ψ^T)^{-1}`.
//!
//! The minimiser is generic over a [`PemProblem`], which evaluates the cost and writes the gradient
//! rows; the MISO ARMAX fit, the regional MA fits of stage B and the joint stage C are all problems.

use std::fmt;

use nalgebra::DMatrix;

use super::error::{IdentError, RankCause, Scope};
use super::qr::QrAccumulator;

/// Settings of the prediction-error method. [`PemConfig::standard`] gives the values of method.md §1.2-1.3.
#[derive(Debug, Clone, PartialEq)]
pub struct PemConfig {
    /// Iteration limit (50).
    pub max_iterations: usize,
    /// Stop when `(V_old - V_new) / V_old` falls below this (1e-8).
    pub rel_decrease_tol: f64,
    /// Stop when `||μ Δ|| < step_tol (1 + ||θ||)` (1e-7).
    pub step_tol: f64,
    /// Give up the line search below this step length and flag the result (2^-20).
    pub min_step: f64,
    /// Initial Levenberg-Marquardt damping `μ_LM` (1e-3).
    pub lm_initial: f64,
    /// Factor by which `μ_LM` shrinks after a full step and grows otherwise (10).
    pub lm_factor: f64,
    /// Margin of the strict-stability test of the noise polynomial (1e-6).
    pub stability_margin: f64,
    /// Lags `L` of the high-order ARX model of the Hannan-Rissanen initialisation (§1.3).
    pub init_lags: usize,
    /// At most this many samples (spread evenly over the record) enter the high-order ARX fit of
    /// the initialisation; the innovation estimates are then computed on every sample.
    pub init_max_rows: usize,
    /// If `true`, stopping at the iteration limit or at the step-length floor is an error
    /// ([`IdentError::NotConverged`]) instead of a flagged result.
    pub strict: bool,
}

impl PemConfig {
    /// The settings of method.md §1.2. The Hannan-Rissanen initialisation uses `L = 10` lags
    /// (method.md suggests 20-30) fitted on at most 2000 samples spread over the record: the initial
    /// estimate only has to start Gauss-Newton close enough for fast convergence (2-3 iterations on
    /// the test systems), and `L = 20-30` on all of `N = 30,000` samples costs more than the whole
    /// refinement.
    #[must_use]
    pub fn standard() -> Self {
        Self {
            max_iterations: 50,
            rel_decrease_tol: 1e-8,
            step_tol: 1e-7,
            min_step: 2f64.powi(-20),
            lm_initial: 1e-3,
            lm_factor: 10.0,
            stability_margin: 1e-6,
            init_lags: 10,
            init_max_rows: 2000,
            strict: false,
        }
    }

    pub(crate) fn validate(&self) -> Result<(), IdentError> {
        let checks: [(&'static str, f64, bool); 8] = [
            (
                "max_iterations",
                self.max_iterations as f64,
                self.max_iterations >= 1,
            ),
            (
                "init_max_rows",
                self.init_max_rows as f64,
                self.init_max_rows >= 1,
            ),
            (
                "rel_decrease_tol",
                self.rel_decrease_tol,
                self.rel_decrease_tol >= 0.0,
            ),
            ("step_tol", self.step_tol, self.step_tol >= 0.0),
            (
                "min_step",
                self.min_step,
                self.min_step > 0.0 && self.min_step < 1.0,
            ),
            (
                "lm_initial",
                self.lm_initial,
                self.lm_initial >= 0.0 && self.lm_initial.is_finite(),
            ),
            (
                "lm_factor",
                self.lm_factor,
                self.lm_factor >= 1.0 && self.lm_factor.is_finite(),
            ),
            (
                "stability_margin",
                self.stability_margin,
                (0.0..0.5).contains(&self.stability_margin),
            ),
        ];
        for (name, value, ok) in checks {
            if !ok {
                return Err(IdentError::InvalidConfig { name, value });
            }
        }
        Ok(())
    }
}

/// The stopping rule that ended a prediction-error minimisation (method.md §1.2).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopReason {
    /// The relative cost decrease fell below the tolerance.
    RelativeDecrease,
    /// The accepted step was shorter than the tolerance.
    SmallStep,
    /// The iteration limit was reached.
    MaxIterations,
    /// No step length down to the floor decreased the cost: the estimate is kept and flagged.
    StepTooSmall,
}

impl StopReason {
    /// `true` for the flagged outcome (line search below its floor, `μ < 2^-20`).
    #[must_use]
    pub fn is_flagged(self) -> bool {
        self == Self::StepTooSmall
    }
}

impl fmt::Display for StopReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::RelativeDecrease => "relative decrease",
            Self::SmallStep => "small step",
            Self::MaxIterations => "iteration limit",
            Self::StepTooSmall => "step length floor",
        })
    }
}

/// Diagnostics of one prediction-error minimisation.
#[derive(Debug, Clone, PartialEq)]
pub struct PemSummary {
    /// Gauss-Newton iterations (accepted steps).
    pub iterations: usize,
    /// The rule that stopped the iteration.
    pub stop_reason: StopReason,
    /// Cost `V = Σ w ε^2 / (2 Σ w)` at the initial estimate.
    pub initial_cost: f64,
    /// Cost `V` at the estimate.
    pub cost: f64,
    /// Innovation variance `λ̂ = Σ w ε^2 / Σ w = 2 V`.
    pub lambda: f64,
    /// `Cov(θ̂) = λ̂ (Σ w ψ ψ^T)^{-1}`, in the parameter order of the fit; after a tolerance stop
    /// `ψ` is that of the previous iterate (one step below the tolerances away).
    pub covariance: DMatrix<f64>,
    /// `Σ w` over the cost samples (the number of samples for unit weights).
    pub weight_sum: f64,
}

impl PemSummary {
    /// Standard deviations `sqrt(diag(Cov θ̂))`.
    #[must_use]
    pub fn std_errors(&self) -> Vec<f64> {
        self.covariance
            .diagonal()
            .iter()
            .map(|v| v.max(0.0).sqrt())
            .collect()
    }
}

/// A weighted least-squares prediction-error problem `min V(θ)`.
pub(crate) trait PemProblem {
    /// Number of parameters.
    fn n_params(&self) -> usize;
    /// `V(θ) = Σ w ε^2 / (2 Σ w)`.
    fn cost(&mut self, theta: &[f64]) -> f64;
    /// Writes the rows `sqrt(w) [ψ(t)^T, ε(t)]` into a reset `acc` and returns `V(θ)`.
    fn linearise(&mut self, theta: &[f64], acc: &mut QrAccumulator) -> f64;
    /// Strict stability of every noise polynomial in `θ`.
    fn is_admissible(&self, theta: &[f64], margin: f64) -> bool;
    /// `Σ w` over the cost samples.
    fn weight_sum(&self) -> f64;
    /// A readable name of parameter `idx` and the likely cause when its column is dependent.
    fn describe_column(&self, idx: usize) -> (String, RankCause);
}

/// Minimises `problem` from the admissible `theta0`; returns the estimate and its diagnostics.
pub(crate) fn minimise(
    problem: &mut impl PemProblem,
    theta0: Vec<f64>,
    config: &PemConfig,
    scope: Scope,
) -> Result<(Vec<f64>, PemSummary), IdentError> {
    let n_params = problem.n_params();
    let mut acc = QrAccumulator::new(n_params);
    let mut theta = theta0;
    let mut v = problem.linearise(&theta, &mut acc);
    if !v.is_finite() {
        return Err(IdentError::NonFiniteCost {
            output_idx: scope.output_idx,
            region_idx: scope.region_idx,
        });
    }
    if let Some(j) = acc.dependent_column() {
        return Err(rank_error(problem, j, scope));
    }
    let initial_cost = v;
    let mut mu_lm = config.lm_initial;
    let mut iterations = 0;
    let mut trial = vec![0.0; n_params];
    let stop_reason = loop {
        if iterations >= config.max_iterations {
            break StopReason::MaxIterations;
        }
        if v <= f64::MIN_POSITIVE {
            break StopReason::RelativeDecrease;
        }
        let delta = acc
            .solve_damped(mu_lm)
            .map_err(|j| rank_error(problem, j, scope))?;
        let Some((v_new, step)) = line_search(problem, &theta, &delta, v, config, &mut trial)
        else {
            break StopReason::StepTooSmall;
        };
        iterations += 1;
        mu_lm = if step == 1.0 {
            mu_lm / config.lm_factor
        } else {
            mu_lm * config.lm_factor
        };
        let step_norm = step * norm(&delta);
        let rel_decrease = (v - v_new) / v;
        theta.copy_from_slice(&trial);
        v = v_new;
        // A tolerance stop keeps the factor of the previous iterate for the covariance: the step
        // was below the tolerances, so ψ differs by O(step) and one pass over the data is saved.
        if rel_decrease < config.rel_decrease_tol {
            break StopReason::RelativeDecrease;
        }
        if step_norm < config.step_tol * (1.0 + norm(&theta)) {
            break StopReason::SmallStep;
        }
        v = problem.linearise(&theta, &mut acc);
    };
    if config.strict
        && matches!(
            stop_reason,
            StopReason::MaxIterations | StopReason::StepTooSmall
        )
    {
        return Err(IdentError::NotConverged {
            output_idx: scope.output_idx,
            region_idx: scope.region_idx,
            iterations,
            stop_reason,
        });
    }
    let lambda = 2.0 * v;
    let covariance = acc
        .inverse_gram()
        .map(|g| g * lambda)
        .unwrap_or_else(|| DMatrix::from_element(n_params, n_params, f64::INFINITY));
    let summary = PemSummary {
        iterations,
        stop_reason,
        initial_cost,
        cost: v,
        lambda,
        covariance,
        weight_sum: problem.weight_sum(),
    };
    Ok((theta, summary))
}

/// Backtracking from the full step: the first `step = 1, 1/2, 1/4, ..` (down to
/// `config.min_step`) whose `θ + step δ` keeps the noise polynomials stable and lowers the cost
/// below `v`; writes that point into `trial` and returns its cost and the step.
fn line_search(
    problem: &mut impl PemProblem,
    theta: &[f64],
    delta: &[f64],
    v: f64,
    config: &PemConfig,
    trial: &mut [f64],
) -> Option<(f64, f64)> {
    let mut step = 1.0;
    loop {
        for ((t, th), d) in trial.iter_mut().zip(theta).zip(delta) {
            *t = th + step * d;
        }
        if problem.is_admissible(trial, config.stability_margin) {
            let v_trial = problem.cost(trial);
            if v_trial < v {
                return Some((v_trial, step));
            }
        }
        step *= 0.5;
        if step < config.min_step {
            return None;
        }
    }
}

fn rank_error(problem: &impl PemProblem, column_idx: usize, scope: Scope) -> IdentError {
    let (column, cause) = problem.describe_column(column_idx);
    IdentError::RankDeficient {
        output_idx: scope.output_idx,
        region_idx: scope.region_idx,
        column_idx,
        column,
        n_columns: problem.n_params(),
        cause,
    }
}

pub(crate) fn norm(x: &[f64]) -> f64 {
    x.iter().map(|v| v * v).sum::<f64>().sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `ε(t) = y(t) - x(t)^T θ` with a fixed regressor: Gauss-Newton is exact in one step.
    struct Linear {
        x: Vec<[f64; 2]>,
        y: Vec<f64>,
        admissible: bool,
    }

    impl PemProblem for Linear {
        fn n_params(&self) -> usize {
            2
        }
        fn cost(&mut self, theta: &[f64]) -> f64 {
            let sum: f64 = self
                .x
                .iter()
                .zip(&self.y)
                .map(|(x, y)| (y - x[0] * theta[0] - x[1] * theta[1]).powi(2))
                .sum();
            sum / (2.0 * self.y.len() as f64)
        }
        fn linearise(&mut self, theta: &[f64], acc: &mut QrAccumulator) -> f64 {
            acc.reset();
            let n = self.y.len();
            for j in 0..2 {
                let col = acc.column_mut(j);
                for (c, x) in col.iter_mut().zip(&self.x) {
                    *c = x[j];
                }
            }
            let e: Vec<f64> = self
                .x
                .iter()
                .zip(&self.y)
                .map(|(x, y)| y - x[0] * theta[0] - x[1] * theta[1])
                .collect();
            acc.column_mut(2)[..n].copy_from_slice(&e);
            acc.fold(n);
            self.cost(theta)
        }
        fn is_admissible(&self, _theta: &[f64], _margin: f64) -> bool {
            self.admissible
        }
        fn weight_sum(&self) -> f64 {
            self.y.len() as f64
        }
        fn describe_column(&self, idx: usize) -> (String, RankCause) {
            (format!("x{idx}"), RankCause::Collinear)
        }
    }

    fn problem(admissible: bool) -> Linear {
        let x: Vec<[f64; 2]> = (0..50)
            .map(|t| [(t as f64 * 0.3).sin(), (t as f64 * 0.7).cos()])
            .collect();
        let y = x
            .iter()
            .enumerate()
            .map(|(t, x)| 2.0 * x[0] - x[1] + 0.01 * ((t * 37) % 11) as f64)
            .collect();
        Linear { x, y, admissible }
    }

    #[test]
    fn linear_problem_converges_and_reports_the_stop_rule() {
        let scope = Scope {
            output_idx: 0,
            region_idx: None,
        };
        let (theta, summary) = minimise(
            &mut problem(true),
            vec![0.0, 0.0],
            &PemConfig::standard(),
            scope,
        )
        .unwrap();
        assert!(
            (theta[0] - 2.0).abs() < 0.05 && (theta[1] + 1.0).abs() < 0.05,
            "{theta:?}"
        );
        assert!(summary.iterations <= 3, "{}", summary.iterations);
        assert!(matches!(
            summary.stop_reason,
            StopReason::RelativeDecrease | StopReason::SmallStep
        ));
        assert!(!summary.stop_reason.is_flagged());
        assert!((summary.lambda - 2.0 * summary.cost).abs() < 1e-15);
        assert!(summary.cost < summary.initial_cost);
        assert!(
            summary
                .std_errors()
                .iter()
                .all(|s| s.is_finite() && *s > 0.0)
        );
    }

    #[test]
    fn inadmissible_steps_keep_the_estimate_and_flag_it() {
        let scope = Scope {
            output_idx: 2,
            region_idx: Some(1),
        };
        let (theta, summary) = minimise(
            &mut problem(false),
            vec![0.5, 0.5],
            &PemConfig::standard(),
            scope,
        )
        .unwrap();
        assert_eq!(theta, vec![0.5, 0.5]);
        assert_eq!(summary.stop_reason, StopReason::StepTooSmall);
        assert!(summary.stop_reason.is_flagged());
        assert_eq!(summary.iterations, 0);
        let strict = PemConfig {
            strict: true,
            ..PemConfig::standard()
        };
        let err = minimise(&mut problem(false), vec![0.5, 0.5], &strict, scope).unwrap_err();
        assert_eq!(
            err,
            IdentError::NotConverged {
                output_idx: 2,
                region_idx: Some(1),
                iterations: 0,
                stop_reason: StopReason::StepTooSmall
            }
        );
        assert_eq!(
            err.to_string(),
            "output 2, region 1: no convergence after 0 iterations (stopped by step length floor)"
        );
        let bad = PemConfig {
            min_step: 0.0,
            ..PemConfig::standard()
        };
        assert!(matches!(
            bad.validate(),
            Err(IdentError::InvalidConfig {
                name: "min_step",
                ..
            })
        ));
    }
}
