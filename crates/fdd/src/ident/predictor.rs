//! The MISO ARMAX predictor and its gradient filter (method.md §1.2), shared by the global PEM
//! (stage A), the regional MA fits of the equation error (stage B) and the joint refinement (stage C).
//!
//! For output `k`, `D(z) ε(t) = Q_kk(z) y(t) - P_k(z) u(t)` with zero initial conditions, and
//! `ψ = -∂ε/∂θ = φ / D(z)`, `φ(t) = [-y(t-1..n), u_1(t-1..n), .., u_r(t-1..n), ε(t-1..n)]`. Because
//! every column of `φ` is a lagged copy of one of `y, u_1..u_r, ε`, only those `r + 2` signals are
//! filtered by `1/D(z)` and `ψ` is read off at the lags: `r + 2` recursions per sample instead of
//! `n_θ`, all in one loop so the recursions run side by side.
//!
//! One problem may carry several noise polynomials `D_1..D_M` over one common `Q, P` (stage C):
//! each polynomial has its own weighted rows, `ψ` with respect to `D_i` is nonzero only in the rows
//! of region `i`, and the rows of all regions are stacked into one least-squares problem (§1.4).

use super::error::RankCause;
use super::pem::PemProblem;
use super::poly;
use super::qr::QrAccumulator;
use super::regression::RowSet;

/// `θ = [a_1..a_na, b_{1,1..nb}, .., b_{r,1..nb}, c^(1)_{1..nc}, .., c^(M)_{1..nc}]` for the model
/// `y + Σ a_j y(t-j) = Σ_l Σ_j b_lj u_l(t-j) + D_i(z) ε` with `D_i = 1 + Σ c^(i)_j z^-j`.
pub(crate) struct PredictionProblem<'a> {
    y: &'a [f64],
    inputs: Vec<&'a [f64]>,
    n_a: usize,
    n_b: usize,
    n_c: usize,
    regions: Vec<RowSet>,
    weight_sum: f64,
    output_idx: usize,
    fir: Vec<f64>,
    eps: Vec<f64>,
    /// Filtered signals `[y, u_1..u_r, ε] / D(z)`, slot by slot: sample `t` of slot `s` at `s * N + t`.
    filt: Vec<f64>,
    n_slots: usize,
}

impl<'a> PredictionProblem<'a> {
    /// A problem on `y` with `inputs`, orders `n_a` (0 for an MA fit of `y`), `n_b` (0: no input
    /// terms) and `n_c`, one noise polynomial per entry of `regions`. Every row index must be at
    /// least `max(n_a, n_b, n_c)`.
    pub(crate) fn new(
        y: &'a [f64],
        inputs: Vec<&'a [f64]>,
        orders: [usize; 3],
        regions: Vec<RowSet>,
        output_idx: usize,
    ) -> Self {
        let [n_a, n_b, n_c] = orders;
        let inputs = if n_b == 0 { Vec::new() } else { inputs };
        let n_slots = usize::from(n_a > 0) + inputs.len() + 1;
        let n = y.len();
        let weight_sum = regions.iter().map(RowSet::weight_sum).sum();
        Self {
            y,
            inputs,
            n_a,
            n_b,
            n_c,
            regions,
            weight_sum,
            output_idx,
            fir: vec![0.0; n],
            eps: vec![0.0; n],
            filt: vec![0.0; n * n_slots],
            n_slots,
        }
    }

    fn n_common(&self) -> usize {
        self.n_a + self.inputs.len() * self.n_b
    }

    /// The noise-polynomial coefficients of region `region_idx` inside `θ`.
    fn c_of<'t>(&self, theta: &'t [f64], region_idx: usize) -> &'t [f64] {
        let start = self.n_common() + region_idx * self.n_c;
        &theta[start..start + self.n_c]
    }

    /// The equation error `Q_kk(z) y - P_k(z) u` into `self.fir`.
    fn equation_error(&mut self, theta: &[f64]) {
        equation_error(
            self.y,
            &self.inputs,
            &theta[..self.n_a],
            &theta[self.n_a..self.n_common()],
            self.n_b,
            &mut self.fir,
        );
    }

    /// `ε = fir / D(z)`, and with `gradient` also the filtered signals.
    fn filter(&mut self, c: &[f64], gradient: bool) {
        if !gradient {
            inverse_filter(c, &self.fir, &mut self.eps);
            return;
        }
        let n = self.y.len();
        let mut sources: Vec<&[f64]> = Vec::with_capacity(self.n_slots);
        if self.n_a > 0 {
            sources.push(self.y);
        }
        sources.extend(self.inputs.iter().copied());
        let mut outputs: Vec<&mut [f64]> = self.filt.chunks_exact_mut(n.max(1)).collect();
        let (fir, eps) = (&self.fir, &mut self.eps);
        match (c, outputs.len()) {
            (&[c1, c2], 1) => filter_order2::<1>([c1, c2], fir, &sources, eps, &mut outputs),
            (&[c1, c2], 2) => filter_order2::<2>([c1, c2], fir, &sources, eps, &mut outputs),
            (&[c1, c2], 3) => filter_order2::<3>([c1, c2], fir, &sources, eps, &mut outputs),
            (&[c1, c2], 4) => filter_order2::<4>([c1, c2], fir, &sources, eps, &mut outputs),
            (&[c1, c2], 5) => filter_order2::<5>([c1, c2], fir, &sources, eps, &mut outputs),
            _ => {
                inverse_filter(c, fir, eps);
                sources.push(eps);
                for (out, x) in outputs.iter_mut().zip(&sources) {
                    inverse_filter(c, x, out);
                }
            }
        }
    }

    /// Prediction errors `ε` of region `region_idx` at `θ` over the whole record.
    pub(crate) fn residuals(&mut self, theta: &[f64], region_idx: usize) -> &[f64] {
        self.equation_error(theta);
        let c = self.c_of(theta, region_idx).to_vec();
        self.filter(&c, false);
        &self.eps
    }

    fn constant_cause(signal: &[f64], otherwise: RankCause) -> RankCause {
        if is_constant(signal) {
            RankCause::ConstantSignal
        } else {
            otherwise
        }
    }
}

impl PemProblem for PredictionProblem<'_> {
    fn n_params(&self) -> usize {
        self.n_common() + self.regions.len() * self.n_c
    }

    fn cost(&mut self, theta: &[f64]) -> f64 {
        self.equation_error(theta);
        let mut sum = 0.0;
        for i in 0..self.regions.len() {
            let c = self.c_of(theta, i).to_vec();
            self.filter(&c, false);
            sum += self.regions[i].weighted_sum_sq(&self.eps);
        }
        sum / (2.0 * self.weight_sum)
    }

    fn linearise(&mut self, theta: &[f64], acc: &mut QrAccumulator) -> f64 {
        acc.reset();
        self.equation_error(theta);
        let n_common = self.n_common();
        let n_params = self.n_params();
        let n_slots = self.n_slots;
        let y_slot = usize::from(self.n_a > 0);
        let cap = acc.capacity();
        let mut sum = 0.0;
        for i in 0..self.regions.len() {
            let c = self.c_of(theta, i).to_vec();
            self.filter(&c, true);
            let rows = &self.regions[i];
            sum += rows.weighted_sum_sq(&self.eps);
            for (idx, sw) in rows
                .indices()
                .chunks(cap)
                .zip(rows.sqrt_weights().chunks(cap))
            {
                // Column order of θ: y lags, input lags, then the c blocks of every region.
                let mut col_idx = 0;
                for lag in 1..=self.n_a {
                    fill_column(
                        acc.column_mut(col_idx),
                        idx,
                        sw,
                        &self.filt,
                        n_slots,
                        0,
                        lag,
                        -1.0,
                    );
                    col_idx += 1;
                }
                for l in 0..self.inputs.len() {
                    for lag in 1..=self.n_b {
                        fill_column(
                            acc.column_mut(col_idx),
                            idx,
                            sw,
                            &self.filt,
                            n_slots,
                            y_slot + l,
                            lag,
                            1.0,
                        );
                        col_idx += 1;
                    }
                }
                for region in 0..self.regions.len() {
                    for lag in 1..=self.n_c {
                        let out = acc.column_mut(n_common + region * self.n_c + lag - 1);
                        if region == i {
                            fill_column(out, idx, sw, &self.filt, n_slots, n_slots - 1, lag, 1.0);
                        } else {
                            out[..idx.len()].iter_mut().for_each(|v| *v = 0.0);
                        }
                    }
                }
                let out = acc.column_mut(n_params);
                for ((o, &t), &s) in out.iter_mut().zip(idx).zip(sw) {
                    *o = s * self.eps[t];
                }
                acc.fold(idx.len());
            }
        }
        sum / (2.0 * self.weight_sum)
    }

    fn is_admissible(&self, theta: &[f64], margin: f64) -> bool {
        (0..self.regions.len()).all(|i| poly::is_stable(self.c_of(theta, i), margin))
    }

    fn weight_sum(&self) -> f64 {
        self.weight_sum
    }

    fn describe_column(&self, idx: usize) -> (String, RankCause) {
        let k = self.output_idx;
        if idx < self.n_a {
            return (
                format!("-y[{k}](t-{})", idx + 1),
                Self::constant_cause(self.y, RankCause::Collinear),
            );
        }
        let idx_b = idx - self.n_a;
        if idx_b < self.inputs.len() * self.n_b {
            let l = idx_b / self.n_b;
            let cause = if is_constant(self.inputs[l]) {
                RankCause::ConstantInput { input_idx: l }
            } else {
                RankCause::Collinear
            };
            return (format!("u[{l}](t-{})", idx_b % self.n_b + 1), cause);
        }
        let idx_c = idx_b - self.inputs.len() * self.n_b;
        let (region, lag) = (idx_c / self.n_c.max(1), idx_c % self.n_c.max(1) + 1);
        let name = if self.regions.len() > 1 {
            format!("e[{k}](t-{lag}) of region {region}")
        } else {
            format!("e[{k}](t-{lag})")
        };
        (name, Self::constant_cause(self.y, RankCause::Collinear))
    }
}

/// `out[i] = sign * sw[i] * filt[slot * N + idx[i] - lag]`.
#[allow(clippy::too_many_arguments)]
fn fill_column(
    out: &mut [f64],
    idx: &[usize],
    sw: &[f64],
    filt: &[f64],
    n_slots: usize,
    slot: usize,
    lag: usize,
    sign: f64,
) {
    let n = filt.len() / n_slots;
    let signal = &filt[slot * n..(slot + 1) * n];
    match idx {
        // Consecutive samples (unit-weight global fits): a scaled copy of a contiguous run.
        [first, .., last] if last - first + 1 == idx.len() => {
            let run = &signal[first - lag..=last - lag];
            for ((o, x), &s) in out.iter_mut().zip(run).zip(sw) {
                *o = sign * s * x;
            }
        }
        _ => {
            for ((o, &t), &s) in out.iter_mut().zip(idx).zip(sw) {
                *o = sign * s * signal[t - lag];
            }
        }
    }
}

/// `out(t) = y(t) + Σ_j a_j y(t-j) - Σ_l Σ_j b_{l,j} u_l(t-j)` with zero initial conditions;
/// `b` holds the `n_b` coefficients of each input in turn.
pub(crate) fn equation_error(
    y: &[f64],
    inputs: &[&[f64]],
    a: &[f64],
    b: &[f64],
    n_b: usize,
    out: &mut [f64],
) {
    out.copy_from_slice(y);
    let n = out.len();
    for (j, aj) in a.iter().enumerate() {
        let lag = j + 1;
        if lag < n {
            out[lag..]
                .iter_mut()
                .zip(&y[..n - lag])
                .for_each(|(o, v)| *o += aj * v);
        }
    }
    for (u, b_l) in inputs.iter().zip(b.chunks(n_b.max(1))) {
        for (j, bj) in b_l.iter().enumerate() {
            let lag = j + 1;
            if lag < n {
                out[lag..]
                    .iter_mut()
                    .zip(&u[..n - lag])
                    .for_each(|(o, v)| *o -= bj * v);
            }
        }
    }
}

/// Order-2 gradient filter: `ε = fir / C(z)` and the `S` slots `[sources.., ε] / C(z)` advance
/// together with their recursion states in registers (the same operations, in the same order, as
/// [`inverse_filter`], so the result is bitwise identical to the general path).
fn filter_order2<const S: usize>(
    c: [f64; 2],
    fir: &[f64],
    sources: &[&[f64]],
    eps: &mut [f64],
    outputs: &mut [&mut [f64]],
) {
    let [c1, c2] = c;
    let (mut e1, mut e2) = (0.0, 0.0);
    let mut f1 = [0.0; S];
    let mut f2 = [0.0; S];
    for (t, (&v, e_out)) in fir.iter().zip(eps.iter_mut()).enumerate() {
        let e = (v - c2 * e2) - c1 * e1;
        *e_out = e;
        (e2, e1) = (e1, e);
        for s in 0..S {
            let x = if s + 1 == S { e } else { sources[s][t] };
            let f = (x - c2 * f2[s]) - c1 * f1[s];
            outputs[s][t] = f;
            (f2[s], f1[s]) = (f1[s], f);
        }
    }
}

/// `out = x / C(z)`: `out(t) = x(t) - Σ_j c_j out(t-j)` with zero initial conditions.
pub(crate) fn inverse_filter(c: &[f64], x: &[f64], out: &mut [f64]) {
    if let &[c1, c2] = c {
        // Order 2 with the state in registers (the same operations as the general loop below).
        let (mut f1, mut f2) = (0.0, 0.0);
        for (o, &v) in out.iter_mut().zip(x) {
            let f = (v - c2 * f2) - c1 * f1;
            *o = f;
            (f2, f1) = (f1, f);
        }
        return;
    }
    let n = x.len().min(out.len());
    let n_warm = c.len().min(n);
    for t in 0..n_warm {
        let mut f = x[t];
        for (j, cj) in c.iter().enumerate().take(t).rev() {
            f -= cj * out[t - 1 - j];
        }
        out[t] = f;
    }
    for t in n_warm..n {
        // The most recent term last: the recursion's critical path is one multiply-subtract.
        let mut f = x[t];
        for (j, cj) in c.iter().enumerate().rev() {
            f -= cj * out[t - 1 - j];
        }
        out[t] = f;
    }
}

/// `true` if every sample equals the others up to `1e-12` of the magnitude.
pub(crate) fn is_constant(signal: &[f64]) -> bool {
    let (lo, hi) = signal
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        });
    hi - lo <= 1e-12 * hi.abs().max(lo.abs())
}

#[cfg(test)]
mod tests {
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    use super::*;

    fn signals(n: usize, seed: u64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut draw = |_| rng.random::<f64>() - 0.5;
        (
            (0..n).map(&mut draw).collect(),
            (0..n).map(&mut draw).collect(),
            (0..n).map(&mut draw).collect(),
        )
    }

    /// ψ from the filter equals the central finite difference of -ε to 1e-6 relative (§7 T2).
    #[test]
    fn psi_filter_equals_finite_differences() {
        let n = 400;
        let (y, u1, u2) = signals(n, 3);
        let theta = [-1.2, 0.5, 0.8, 0.3, -0.5, 0.4, 0.6, 0.2];
        let rows = RowSet::new(n, 2, None);
        let mut problem =
            PredictionProblem::new(&y, vec![&u1, &u2], [2, 2, 2], vec![rows.clone()], 0);
        let mut acc = QrAccumulator::new(8);
        // Recover the ψ rows directly from the filter buffers.
        problem.linearise(&theta, &mut acc);
        let psi = |p: &PredictionProblem<'_>, t: usize, j: usize| {
            let n = p.y.len();
            match j {
                0 | 1 => -p.filt[t - 1 - j],
                2 | 3 => p.filt[n + t - 1 - (j - 2)],
                4 | 5 => p.filt[2 * n + t - 1 - (j - 4)],
                _ => p.filt[3 * n + t - 1 - (j - 6)],
            }
        };
        let h = 1e-6;
        for j in 0..8 {
            let mut plus = theta;
            plus[j] += h;
            let mut minus = theta;
            minus[j] -= h;
            let e_plus = problem.residuals(&plus, 0).to_vec();
            let e_minus = problem.residuals(&minus, 0).to_vec();
            problem.linearise(&theta, &mut acc);
            let mut max_err: f64 = 0.0;
            let mut max_psi: f64 = 0.0;
            for t in 2..n {
                let fd = -(e_plus[t] - e_minus[t]) / (2.0 * h);
                let p = psi(&problem, t, j);
                max_err = max_err.max((fd - p).abs());
                max_psi = max_psi.max(p.abs());
            }
            assert!(
                max_err <= 1e-6 * max_psi,
                "parameter {j}: error {max_err} vs scale {max_psi}"
            );
        }
    }

    /// The general-order path of the filters: ψ against finite differences at order 3 (MA only,
    /// as in stage B, and with one input).
    #[test]
    fn psi_filter_equals_finite_differences_at_order_three() {
        let n = 300;
        let (y, u1, _) = signals(n, 9);
        let theta = [-0.6, -0.01, 0.03, 1.0, 0.5, -0.3, 0.3, -0.06, -0.008];
        let rows = RowSet::new(n, 3, None);
        let mut problem = PredictionProblem::new(&y, vec![&u1], [3, 3, 3], vec![rows], 0);
        let mut acc = QrAccumulator::new(9);
        let h = 1e-6;
        for j in 0..9 {
            let mut plus = theta;
            plus[j] += h;
            let mut minus = theta;
            minus[j] -= h;
            let e_plus = problem.residuals(&plus, 0).to_vec();
            let e_minus = problem.residuals(&minus, 0).to_vec();
            problem.linearise(&theta, &mut acc);
            let (slot, lag, sign) = match j {
                0..=2 => (0, j + 1, -1.0),
                3..=5 => (1, j - 2, 1.0),
                _ => (2, j - 5, 1.0),
            };
            let mut max_err: f64 = 0.0;
            let mut max_psi: f64 = 0.0;
            for t in 3..n {
                let fd = -(e_plus[t] - e_minus[t]) / (2.0 * h);
                let p = sign * problem.filt[slot * n + t - lag];
                max_err = max_err.max((fd - p).abs());
                max_psi = max_psi.max(p.abs());
            }
            assert!(
                max_err <= 1e-6 * max_psi,
                "parameter {j}: error {max_err} vs scale {max_psi}"
            );
        }
    }

    #[test]
    fn cost_matches_linearised_cost_and_residuals() {
        let n = 300;
        let (y, u1, _) = signals(n, 5);
        let theta = [0.3, -0.1, 0.5, 0.2, -0.4, 0.1];
        let w: Vec<f64> = (0..n).map(|t| if t % 3 == 0 { 0.0 } else { 0.5 }).collect();
        let rows = RowSet::new(n, 2, Some(&w));
        let mut problem = PredictionProblem::new(&y, vec![&u1], [2, 2, 2], vec![rows.clone()], 0);
        let mut acc = QrAccumulator::new(6);
        let v_lin = problem.linearise(&theta, &mut acc);
        let v = problem.cost(&theta);
        assert!((v - v_lin).abs() < 1e-14);
        let e = problem.residuals(&theta, 0).to_vec();
        let expected = rows.weighted_sum_sq(&e) / (2.0 * rows.weight_sum());
        assert!((v - expected).abs() < 1e-14);
        // ε(t) by the direct difference equation.
        let mut eps = vec![0.0; n];
        for t in 0..n {
            let at = |s: &[f64], lag: usize| if t >= lag { s[t - lag] } else { 0.0 };
            eps[t] = y[t] + theta[0] * at(&y, 1) + theta[1] * at(&y, 2)
                - theta[2] * at(&u1, 1)
                - theta[3] * at(&u1, 2)
                - theta[4] * at(&eps, 1)
                - theta[5] * at(&eps, 2);
        }
        assert!(e.iter().zip(&eps).all(|(a, b)| (a - b).abs() < 1e-12));
    }
}
