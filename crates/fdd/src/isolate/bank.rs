//! The structured residual bank of the `signature` scheme: the design's own residuals plus one
//! parity residual per input that is insensitive to a fault on that input (the generalised
//! observer scheme of Frank 1990 and the structured parity residuals of Gertler 1998, ch. 6,
//! built from the identified model).
//!
//! **What is exact here.** For the block companion realisation of method.md §2 and any gain `K`,
//! the residual of a generator with an invertible square weighting `W` is
//! `r = W D_K(z)^{-1} ε` with the equation error `ε = Q(z) y - P(z) u` and
//! `D_K(z) = I + Σ_j (Q_j + K_j) z^-j` (§3.1 polynomial identity), so
//!
//! `ε(t) = Σ_{j=0}^{n} D_{K,j} W^{-1} r(t - j)`   (`D_{K,0} = I`)
//!
//! is recovered from the residuals by a finite filter, exactly (from `x̂(0) = 0`; from another
//! `x̂(0)` the initial-error term of `r` becomes a transient of `n` samples). A fault enters
//! `ε` as `Q(z) f_s` (sensor faults `f_s`, additive on `y`) and `± P(z) e_l f_a` (a fault on
//! input `l`, actuator or input measurement). Hence:
//! - **Sensor faults.** If `Q` and `D_K` are diagonal (the paper's model class with the
//!   `classical`, `decoupled` and `dead_beat` designs, all `W = I`), `r_k = D_{K,kk}^{-1} Q_kk f_{s,k}`:
//!   residual `k` responds to sensor `k` only, and the design's own residuals are already a
//!   dedicated observer scheme for the sensors. Nothing is assumed: the incidence matrix shows it.
//! - **Input faults.** `w^T P(z) e_l ≡ 0` iff `w ⟂ P_j e_l` for `j = 1..n`, so the parity residual
//!   `ρ_l = φ(z)^{-1} w_l^T ε` is exactly insensitive to any fault on input `l`, for any `Q`,
//!   `P`, `K`. Such a `w_l` exists iff `rank [P_1 e_l .. P_n e_l] < m` (generically iff `n < m`;
//!   `m - n` dimensions remain). Among them `w_l` maximises the static sensitivity to the other
//!   inputs: `w_l = N_l v`, `N_l` an orthonormal basis of the complement and `v` the leading left
//!   singular vector of `N_l^T [P(1) e_{l'}]_{l' ≠ l}` (of `N_l^T` itself for a single input,
//!   spreading the sensitivity over the sensors); `||w_l|| = 1`, largest entry positive.
//! - **Why not `w^T r`.** Combining the design residuals directly, `w^T r = w^T D_K^{-1} P(z) e_l f`,
//!   is not zero unless every channel has the same filter (`D_K = d(z) I`, e.g. `dead_beat`):
//!   the equation error is recovered first, and one common filter `1/φ(z)` applied after the
//!   combination. By default `φ` is the coefficient-wise mean of the diagonal of `D_K`
//!   (stable for `n <= 2`: the stability triangle is convex; `φ = 1` for `dead_beat`), so `ρ_l`
//!   attenuates noise like the design does; explicit poles may be given instead.
//! - **Limits.** The insensitivity is to the *model's* input directions: a plant whose input
//!   effect differs from the identified `P` (identification error, non-linearity) leaks into
//!   `ρ_l` at the mismatch level. Disturbances are not decoupled by the bank (that is the
//!   design's job). An alternative with the same exact zeros is an observer bank in which
//!   observer `l` is driven by all inputs but `u_l` and treats `u_l` as an unknown input; for
//!   this model class it reduces to the same parity relation.
//!
//! The bank's output is `s = [r; ρ_1 .. ρ_r]` (`m + r` components), online ([`Self::step`],
//! nothing allocated) or over a record ([`Self::run`]), identically.

use nalgebra::DMatrix;

use crate::isolate::error::{check_sample, check_width};
use crate::isolate::{FaultResponse, IsolateError};
use crate::linalg;
use crate::observer::ResidualGenerator;
use crate::realise::StateSpace;

/// The common filter `1 / φ(z)` of the parity residuals.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum BankFilter {
    /// `φ` = the coefficient-wise mean of the diagonal polynomials of `D_K(z)` (default).
    DesignMean,
    /// `φ(z) = Π_i (1 - π_i z^-1)` with the given real poles, `|π_i| < 1`.
    Poles(Vec<f64>),
}

/// Settings of the structured residual bank.
#[derive(Debug, Clone, PartialEq)]
pub struct BankConfig {
    /// The filter of the parity residuals.
    pub filter: BankFilter,
}

impl BankConfig {
    /// [`BankFilter::DesignMean`].
    #[must_use]
    pub fn standard() -> Self {
        Self {
            filter: BankFilter::DesignMean,
        }
    }
}

/// The bank `s = [r; ρ]` built from a design on a block companion realisation.
#[derive(Debug, Clone, PartialEq)]
pub struct StructuredBank {
    /// Design residuals `m`.
    m: usize,
    /// Parity residuals `r` (one per plant input).
    r: usize,
    weights: DMatrix<f64>,
    /// `F_j = w^T D_{K,j} W^{-1} S^{-1}` (`r x m`), `j = 0..n`.
    numerator: Vec<DMatrix<f64>>,
    /// `φ_1 .. φ_{n_φ}`.
    denominator: Vec<f64>,
    input_scale: Vec<f64>,
}

/// The filter state of a running bank: past inputs and past parity outputs.
#[derive(Debug, Clone, PartialEq)]
pub struct BankState {
    /// `r(t-1) .. r(t-n)`, `m` values each.
    past_r: Vec<f64>,
    /// `ρ(t-1) .. ρ(t-n_φ)`, `r` values each.
    past_rho: Vec<f64>,
}

impl StructuredBank {
    /// The bank of `generator` (a design on `sys`).
    ///
    /// # Errors
    /// [`IsolateError::Unsupported`] for a general realisation or a non-square or singular `W`;
    /// [`IsolateError::Shape`] if `generator` does not belong to `sys`;
    /// [`IsolateError::NoParityResidual`] if some input has no insensitive combination;
    /// [`IsolateError::UnstableFilter`] or [`IsolateError::Design`] for a bad filter;
    /// [`IsolateError::Numerical`] if an SVD fails.
    pub fn new(
        sys: &StateSpace,
        generator: &ResidualGenerator,
        config: &BankConfig,
    ) -> Result<Self, IsolateError> {
        let Some(order) = sys.companion_order() else {
            return Err(IsolateError::Unsupported {
                what: "the block companion realisation of method.md section 2",
            });
        };
        let (m, r, n_x) = (sys.n_outputs(), sys.n_inputs(), sys.n_states());
        if generator.n_states() != n_x || generator.n_outputs() != m || generator.n_inputs() != r {
            return Err(IsolateError::Shape {
                name: "generator K",
                rows: generator.n_states(),
                cols: generator.n_outputs(),
                expected_rows: n_x,
                expected_cols: m,
            });
        }
        let w = generator.w();
        let w_inv = (w.nrows() == m)
            .then(|| w.clone().try_inverse())
            .flatten()
            .ok_or(IsolateError::Unsupported {
                what: "a square invertible residual weighting W",
            })?;
        // D_{K,j} = Q_j + K_j, j = 1..n (read from A = [-Q_j | shift] and K).
        let mut d_k = vec![DMatrix::identity(m, m)];
        for j in 1..=order {
            let q_j = sys.q_coefficient(j).ok_or(IsolateError::Unsupported {
                what: "the block companion realisation of method.md section 2",
            })?;
            d_k.push(q_j + generator.k().rows((j - 1) * m, m));
        }
        let p_blocks: Vec<DMatrix<f64>> = (0..order)
            .map(|j| sys.b().rows(j * m, m).into_owned())
            .collect();
        let weights = parity_weights(&p_blocks, m, r)?;
        let numerator = d_k.iter().map(|d_j| &weights * d_j * &w_inv).collect();
        let denominator = match &config.filter {
            BankFilter::DesignMean => (1..=order)
                .map(|j| d_k.get(j).map_or(0.0, |d_j| d_j.diagonal().mean()))
                .collect(),
            BankFilter::Poles(poles) => {
                crate::observer::check_poles(poles)?;
                monic_from_poles(poles)
            }
        };
        check_filter(&denominator)?;
        Ok(Self {
            m,
            r,
            weights,
            numerator,
            denominator,
            input_scale: vec![1.0; m],
        })
    }

    /// The same bank for residuals given in other units, `r_in = S r` (`S = diag(scale)`, e.g.
    /// % of the signal mean per normalised unit): the parity part undoes the scale, so `ρ` is
    /// unchanged and the first `m` outputs are `r_in`.
    ///
    /// # Errors
    /// [`IsolateError::Length`] or [`IsolateError::Parameter`] for a bad scale.
    pub fn with_input_scale(mut self, scale: &[f64]) -> Result<Self, IsolateError> {
        if scale.len() != self.m {
            return Err(IsolateError::Length {
                name: "input scale",
                len: scale.len(),
                expected: self.m,
            });
        }
        if let Some(&value) = scale.iter().find(|c| !c.is_finite() || **c == 0.0) {
            return Err(IsolateError::Parameter {
                name: "input scale",
                value,
                valid: "finite and non-zero",
            });
        }
        for f_j in &mut self.numerator {
            for ((mut col, &new), &old) in f_j.column_iter_mut().zip(scale).zip(&self.input_scale) {
                col *= old / new;
            }
        }
        self.input_scale = scale.to_vec();
        Ok(self)
    }

    /// The parity weights: row `l` is `w_l^T` (`r x m`), orthogonal to `P_j e_l`.
    #[must_use]
    pub fn weights(&self) -> &DMatrix<f64> {
        &self.weights
    }

    /// `[1, φ_1, .., φ_{n_φ}]`, the denominator of the parity filter.
    #[must_use]
    pub fn filter_coefficients(&self) -> Vec<f64> {
        std::iter::once(1.0)
            .chain(self.denominator.iter().copied())
            .collect()
    }

    /// Number of design residuals `m` (the bank's inputs).
    #[must_use]
    pub fn n_inputs(&self) -> usize {
        self.m
    }

    /// Number of parity residuals `r` (one per plant input).
    #[must_use]
    pub fn n_parity(&self) -> usize {
        self.r
    }

    /// Number of bank outputs `m + r`.
    #[must_use]
    pub fn n_outputs(&self) -> usize {
        self.m + self.r
    }

    /// A state with zero past.
    #[must_use]
    pub fn initial_state(&self) -> BankState {
        BankState {
            past_r: vec![0.0; self.numerator.len().saturating_sub(1) * self.m],
            past_rho: vec![0.0; self.denominator.len() * self.r],
        }
    }

    /// One step: writes `s(t) = [r(t); ρ(t)]` (`m + r` values) and advances the state.
    ///
    /// # Errors
    /// [`IsolateError::Length`] or [`IsolateError::NonFinite`] for a bad sample or output slice.
    pub fn step(
        &self,
        state: &mut BankState,
        r_t: &[f64],
        out: &mut [f64],
    ) -> Result<(), IsolateError> {
        let (m, r) = (self.m, self.r);
        check_sample("bank input", r_t, m, 0)?;
        if out.len() != m + r || state.past_r.len() != self.numerator.len().saturating_sub(1) * m {
            return Err(IsolateError::Length {
                name: "bank output",
                len: out.len(),
                expected: m + r,
            });
        }
        let (head, rho) = out.split_at_mut(m);
        head.copy_from_slice(r_t);
        for (l, rho_l) in rho.iter_mut().enumerate() {
            let mut acc = 0.0;
            for (j, f_j) in self.numerator.iter().enumerate() {
                let past = if j == 0 {
                    r_t
                } else {
                    state.past_r.get((j - 1) * m..j * m).unwrap_or(&[])
                };
                for (k, &v) in past.iter().enumerate() {
                    acc += f_j[(l, k)] * v;
                }
            }
            for (j, &phi_j) in self.denominator.iter().enumerate() {
                acc -= phi_j * state.past_rho.get(j * r + l).copied().unwrap_or(0.0);
            }
            *rho_l = acc;
        }
        if !state.past_r.is_empty() {
            let len = state.past_r.len();
            state.past_r.copy_within(0..len - m, m);
            state.past_r[..m].copy_from_slice(r_t);
        }
        if !state.past_rho.is_empty() {
            let len = state.past_rho.len();
            state.past_rho.copy_within(0..len - r, r);
            state.past_rho[..r].copy_from_slice(rho);
        }
        Ok(())
    }

    /// The bank over a record of residuals (`N x m`) from a zero state: `N x (m + r)`.
    ///
    /// # Errors
    /// [`IsolateError::Shape`] for another width, [`IsolateError::NonFinite`] for a bad sample.
    pub fn run(&self, residuals: &DMatrix<f64>) -> Result<DMatrix<f64>, IsolateError> {
        let m = self.m;
        check_width("bank input residuals", residuals, m)?;
        let mut state = self.initial_state();
        let mut out = DMatrix::zeros(residuals.nrows(), self.n_outputs());
        let (mut r_t, mut s_t) = (vec![0.0; m], vec![0.0; self.n_outputs()]);
        for t in 0..residuals.nrows() {
            crate::isolate::estimate::copy_row(residuals, t, &mut r_t);
            self.step(&mut state, &r_t, &mut s_t)
                .map_err(|err| match err {
                    IsolateError::NonFinite { name, col, .. } => {
                        IsolateError::NonFinite { name, row: t, col }
                    }
                    other => other,
                })?;
            out.row_mut(t).copy_from_slice(&s_t);
        }
        Ok(out)
    }

    /// The static gain of the bank, `[I_m; Σ_j F_j / φ(1)]` (`(m + r) x m`).
    #[must_use]
    pub fn dc_gain(&self) -> DMatrix<f64> {
        let (m, r) = (self.m, self.r);
        let phi_1 = 1.0 + self.denominator.iter().sum::<f64>();
        let mut sum = DMatrix::zeros(r, m);
        for f_j in &self.numerator {
            sum += f_j;
        }
        let mut res = DMatrix::zeros(m + r, m);
        res.view_mut((0, 0), (m, m)).fill_with_identity();
        res.view_mut((m, 0), (r, m)).copy_from(&(sum / phi_1));
        res
    }

    /// The signatures of the bank outputs: the bank applied to each step response of `response`
    /// (the signatures of the input residuals `r`, in the same units), from a zero state.
    ///
    /// # Errors
    /// [`IsolateError::Shape`] if `response` has another number of components.
    pub fn response(&self, response: &FaultResponse) -> Result<FaultResponse, IsolateError> {
        let mut step = Vec::with_capacity(response.n_hypotheses());
        for j in 0..response.n_hypotheses() {
            let g_j = response
                .step_response(j)
                .ok_or(IsolateError::NoHypothesis)?;
            step.push(self.run(g_j)?);
        }
        let dc = self.dc_gain() * response.dc_gain();
        Ok(response.with_parts(step, dc))
    }
}

/// The parity weights `w_l^T` (rows), one per input.
fn parity_weights(
    p_blocks: &[DMatrix<f64>],
    m: usize,
    r: usize,
) -> Result<DMatrix<f64>, IsolateError> {
    let n = p_blocks.len();
    let mut p_dc = DMatrix::zeros(m, r);
    for p_j in p_blocks {
        p_dc += p_j;
    }
    let mut weights = DMatrix::zeros(r, m);
    for l in 0..r {
        let mut directions = DMatrix::zeros(m, n);
        for (j, p_j) in p_blocks.iter().enumerate() {
            directions.set_column(j, &p_j.column(l));
        }
        let (u, sigma) =
            linalg::full_left_singular(&directions).ok_or(IsolateError::Numerical {
                what: "SVD of the input directions",
            })?;
        let sigma_max = sigma.first().copied().unwrap_or(0.0);
        let tol = 1e-10 * (m.max(n) as f64) * sigma_max;
        let rank = sigma.iter().filter(|&&v| v > tol).count();
        if rank >= m {
            return Err(IsolateError::NoParityResidual {
                input_idx: l,
                rank,
                n_outputs: m,
            });
        }
        let basis = u.columns(rank, m - rank).into_owned();
        let target = if r > 1 {
            let others: Vec<usize> = (0..r).filter(|&o| o != l).collect();
            basis.transpose() * p_dc.select_columns(&others)
        } else {
            basis.transpose()
        };
        let (v_basis, v_sigma) =
            linalg::full_left_singular(&target).ok_or(IsolateError::Numerical {
                what: "SVD of the parity sensitivity",
            })?;
        let v = if v_sigma.first().copied().unwrap_or(0.0) > 0.0 {
            v_basis.column(0).into_owned()
        } else {
            let mut e_0 = nalgebra::DVector::zeros(m - rank);
            e_0[0] = 1.0;
            e_0
        };
        let mut w = &basis * v;
        let norm = w.norm();
        if norm > 0.0 {
            w /= norm;
        }
        let largest = w
            .iter()
            .copied()
            .fold(0.0_f64, |acc, x| if x.abs() > acc.abs() { x } else { acc });
        if largest < 0.0 {
            w = -w;
        }
        weights.set_row(l, &w.transpose());
    }
    Ok(weights)
}

/// `[c_1 .. c_n]` of `Π_i (1 - π_i z^-1) = 1 + c_1 z^-1 + .. + c_n z^-n`.
fn monic_from_poles(poles: &[f64]) -> Vec<f64> {
    let full = poles.iter().fold(vec![1.0], |coeffs, &pole| {
        (0..=coeffs.len())
            .map(|i| {
                coeffs.get(i).copied().unwrap_or(0.0)
                    - pole
                        * i.checked_sub(1)
                            .and_then(|k| coeffs.get(k))
                            .copied()
                            .unwrap_or(0.0)
            })
            .collect()
    });
    full.into_iter().skip(1).collect()
}

/// Errors unless `1 + Σ φ_j z^-j` has all its roots strictly inside the unit circle.
fn check_filter(denominator: &[f64]) -> Result<(), IsolateError> {
    let n = denominator.len();
    if n == 0 {
        return Ok(());
    }
    let mut companion = DMatrix::zeros(n, n);
    for (j, &phi_j) in denominator.iter().enumerate() {
        companion[(0, j)] = -phi_j;
    }
    for i in 1..n {
        companion[(i, i - 1)] = 1.0;
    }
    let spectral_radius = linalg::spectral_radius(&companion).ok_or(IsolateError::Numerical {
        what: "roots of the parity filter",
    })?;
    if spectral_radius < 1.0 {
        Ok(())
    } else {
        Err(IsolateError::UnstableFilter { spectral_radius })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn monic_from_poles_expands_the_product() {
        let c = monic_from_poles(&[0.5, 0.8]);
        assert!((c[0] + 1.3).abs() < 1e-15 && (c[1] - 0.4).abs() < 1e-15);
        assert!(monic_from_poles(&[]).is_empty());
    }

    #[test]
    fn filter_stability_is_checked() {
        assert!(check_filter(&[-1.3, 0.4]).is_ok());
        assert!(matches!(
            check_filter(&[-2.5, 1.0]),
            Err(IsolateError::UnstableFilter { .. })
        ));
    }
}
