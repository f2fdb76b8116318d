//! One pass of the fuzzy-clustering alternating optimisation over all samples (method.md §6),
//! shared by FCM and GK.
//!
//! For each sample `t` the pass computes the squared distances `d²_it` to the current centres
//! `v_i` (Euclidean for FCM, `(z_t - v_i)^T A_i (z_t - v_i)` for GK), the new memberships
//!
//! `μ_it = 1 / Σ_j (d²_it / d²_jt)^{1/(m_f - 1)}`   (FCM step 3, written with squared distances),
//!
//! with the d = 0 rule (if some `d²_it = 0`, the clusters at zero distance share `μ = 1` equally
//! and the others get 0), the objective `J = Σ_t Σ_i μ_it^{m_f} d²_it`, the change
//! `max |U - U_old|`, and, in the same pass, the weighted sums that give the next centres and
//! (for GK) the next fuzzy covariances. The sums are taken about the current centres (a shift),
//! so that `v_i⁺ = v_i + s1_i / s0_i` and `F_i⁺ = s2_i / s0_i - δ δ^T` with `δ = s1_i / s0_i` are
//! accurate to rounding even when the centres are far from the origin.
//!
//! Memberships are computed in the ratio form `(d²_min / d²_i)^{1/(m_f-1)}`, whose terms are at most
//! 1, so no distance can overflow the sum; per sample `J_t = d²_min · S^{1 - m_f}` with `S` the
//! sum of those ratios. The loops are allocation-free: all scratch is passed in.

/// Distance of a standardised sample to a cluster centre.
pub(crate) trait Metric {
    /// Squared distance `d²` of `diff = z_t - v_i` for cluster `cluster_idx`.
    fn dist2(&self, cluster_idx: usize, diff: &[f64]) -> f64;
}

/// Euclidean distance (FCM).
pub(crate) struct Euclidean;

impl Metric for Euclidean {
    #[inline]
    fn dist2(&self, _cluster_idx: usize, diff: &[f64]) -> f64 {
        diff.iter().map(|d| d * d).sum()
    }
}

/// Mahalanobis-type distance with one symmetric `p x p` norm matrix `A_i` per cluster (GK),
/// stored row-major one after the other.
pub(crate) struct NormMatrices<'a> {
    pub(crate) a: &'a [f64],
    pub(crate) n_features: usize,
}

impl Metric for NormMatrices<'_> {
    #[inline]
    fn dist2(&self, cluster_idx: usize, diff: &[f64]) -> f64 {
        let p = self.n_features;
        let a = &self.a[cluster_idx * p * p..(cluster_idx + 1) * p * p];
        // Symmetric quadratic form from the upper triangle: Σ_j d_j (A_jj d_j + 2 Σ_{k>j} A_jk d_k).
        let mut total = 0.0;
        for (j, (row, &dj)) in a.chunks_exact(p).zip(diff).enumerate() {
            let off: f64 = row[j + 1..]
                .iter()
                .zip(&diff[j + 1..])
                .map(|(x, y)| x * y)
                .sum();
            total += dj * (row[j] * dj + 2.0 * off);
        }
        total
    }
}

/// Weighted sums about the centres of the pass: `s0_i = Σ w`, `s1_i = Σ w (z - v_i)`, and
/// optionally the upper triangle of `s2_i = Σ w (z - v_i)(z - v_i)^T`, with `w = μ^{m_f}`.
#[derive(Debug, Clone)]
pub(crate) struct Sums {
    pub(crate) s0: Vec<f64>,
    pub(crate) s1: Vec<f64>,
    pub(crate) s2: Option<Vec<f64>>,
}

impl Sums {
    /// Zeroed sums for `n_clusters` clusters of `n_features` features.
    pub(crate) fn new(n_clusters: usize, n_features: usize, with_covariance: bool) -> Self {
        Self {
            s0: vec![0.0; n_clusters],
            s1: vec![0.0; n_clusters * n_features],
            s2: with_covariance.then(|| vec![0.0; n_clusters * n_features * n_features]),
        }
    }

    fn clear(&mut self) {
        self.s0.fill(0.0);
        self.s1.fill(0.0);
        if let Some(s2) = &mut self.s2 {
            s2.fill(0.0);
        }
    }

    /// Adds sample `diff = z - v_i` with weight `w` to cluster `i`.
    #[inline]
    fn add(&mut self, cluster_idx: usize, w: f64, diff: &[f64]) {
        let p = diff.len();
        self.s0[cluster_idx] += w;
        for (s, d) in self.s1[cluster_idx * p..(cluster_idx + 1) * p]
            .iter_mut()
            .zip(diff)
        {
            *s += w * d;
        }
        if let Some(s2) = &mut self.s2 {
            let block = &mut s2[cluster_idx * p * p..(cluster_idx + 1) * p * p];
            for (j, row) in block.chunks_exact_mut(p).enumerate() {
                let wd = w * diff[j];
                for (s, d) in row[j..].iter_mut().zip(&diff[j..]) {
                    *s += wd * d;
                }
            }
        }
    }
}

/// What a pass measured.
#[derive(Debug, Clone, Copy)]
pub(crate) struct PassStats {
    /// `J = Σ μ^{m_f} d²` of the new memberships and the pass's centres.
    pub(crate) objective: f64,
    /// `max |U_new - U_old|` (0 when no old memberships were compared).
    pub(crate) max_change: f64,
}

/// Inputs of a pass that do not change inside it.
pub(crate) struct Pass<'a, M: Metric> {
    /// Standardised features, row-major `N x p`.
    pub(crate) z: &'a [f64],
    /// Number of features `p`.
    pub(crate) n_features: usize,
    /// Centres, row-major `M x p`.
    pub(crate) centres: &'a [f64],
    /// The distance.
    pub(crate) metric: &'a M,
    /// Fuzzifier `m_f > 1`.
    pub(crate) fuzzifier: f64,
}

impl<M: Metric> Pass<'_, M> {
    /// Runs the pass: overwrites `u` (row-major `N x M`) with the new memberships, comparing with
    /// its old content when `compare` is set, and refills `sums` (if given) about the centres.
    /// `scratch` must hold `M * (p + 1)` values.
    pub(crate) fn run(
        &self,
        u: &mut [f64],
        compare: bool,
        mut sums: Option<&mut Sums>,
        scratch: &mut [f64],
    ) -> PassStats {
        let p = self.n_features;
        let n_clusters = self.centres.len() / p;
        let exponent = 1.0 / (self.fuzzifier - 1.0);
        let (d2, diffs) = scratch.split_at_mut(n_clusters);
        if let Some(s) = sums.as_deref_mut() {
            s.clear();
        }
        let mut objective = 0.0;
        let mut max_change: f64 = 0.0;
        for (z_t, u_t) in self.z.chunks_exact(p).zip(u.chunks_exact_mut(n_clusters)) {
            let mut d2_min = f64::INFINITY;
            for (i, (v_i, diff)) in self
                .centres
                .chunks_exact(p)
                .zip(diffs.chunks_exact_mut(p))
                .enumerate()
            {
                for ((d, z), v) in diff.iter_mut().zip(z_t).zip(v_i) {
                    *d = z - v;
                }
                let dist = self.metric.dist2(i, diff);
                d2[i] = dist;
                d2_min = d2_min.min(dist);
            }
            objective += memberships(
                &d2[..n_clusters],
                d2_min,
                exponent,
                self.fuzzifier,
                u_t,
                compare,
                &mut max_change,
            );
            if let Some(s) = sums.as_deref_mut() {
                for (i, (mu, diff)) in u_t.iter().zip(diffs.chunks_exact(p)).enumerate() {
                    s.add(i, weight(*mu, self.fuzzifier), diff);
                }
            }
        }
        PassStats {
            objective,
            max_change,
        }
    }
}

/// Fills `sums` from given memberships `u` (row-major `N x M`) about `centres`, without changing
/// `u`: the start of a run, whose first centres (and covariances) come from an initial `U`.
/// `diff` must hold `p` values.
pub(crate) fn accumulate(
    z: &[f64],
    n_features: usize,
    u: &[f64],
    centres: &[f64],
    fuzzifier: f64,
    sums: &mut Sums,
    diff: &mut [f64],
) {
    let p = n_features;
    let n_clusters = centres.len() / p;
    sums.clear();
    for (z_t, u_t) in z.chunks_exact(p).zip(u.chunks_exact(n_clusters)) {
        for (i, (v_i, mu)) in centres.chunks_exact(p).zip(u_t).enumerate() {
            for ((d, z), v) in diff.iter_mut().zip(z_t).zip(v_i) {
                *d = z - v;
            }
            sums.add(i, weight(*mu, fuzzifier), diff);
        }
    }
}

/// `μ^{m_f}`, with the common `m_f = 2` computed as a product.
#[inline]
pub(crate) fn weight(mu: f64, fuzzifier: f64) -> f64 {
    if fuzzifier == 2.0 {
        mu * mu
    } else {
        mu.powf(fuzzifier)
    }
}

/// Writes the memberships of one sample into `u_t` and returns its objective term `J_t`.
#[inline]
fn memberships(
    d2: &[f64],
    d2_min: f64,
    exponent: f64,
    fuzzifier: f64,
    u_t: &mut [f64],
    compare: bool,
    max_change: &mut f64,
) -> f64 {
    let mut set = |i: usize, value: f64, u_t: &mut [f64]| {
        if compare {
            *max_change = max_change.max((value - u_t[i]).abs());
        }
        u_t[i] = value;
    };
    if d2_min <= 0.0 {
        // The d = 0 rule: share μ = 1 among the clusters at zero distance.
        let n_zero = d2.iter().filter(|d| **d <= 0.0).count() as f64;
        for (i, d) in d2.iter().enumerate() {
            set(i, if *d <= 0.0 { 1.0 / n_zero } else { 0.0 }, u_t);
        }
        return 0.0;
    }
    let ratio = |d: f64| {
        let r = d2_min / d;
        if exponent == 1.0 { r } else { r.powf(exponent) }
    };
    let total: f64 = d2.iter().map(|d| ratio(*d)).sum();
    for (i, d) in d2.iter().enumerate() {
        set(i, ratio(*d) / total, u_t);
    }
    if fuzzifier == 2.0 {
        d2_min / total
    } else {
        d2_min * total.powf(1.0 - fuzzifier)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn memberships_match_the_textbook_formula_and_objective() {
        let d2 = [1.0, 4.0, 0.25];
        let mut u = [0.0; 3];
        let mut change = 0.0;
        for fuzzifier in [2.0, 1.5, 3.0] {
            let e = 1.0 / (fuzzifier - 1.0);
            let j = memberships(&d2, 0.25, e, fuzzifier, &mut u, false, &mut change);
            let mut j_ref = 0.0;
            for i in 0..3 {
                let s: f64 = d2.iter().map(|dj: &f64| (d2[i] / dj).powf(e)).sum();
                assert!((u[i] - 1.0 / s).abs() < 1e-15);
                j_ref += u[i].powf(fuzzifier) * d2[i];
            }
            assert!((j - j_ref).abs() < 1e-14 * j_ref);
            assert!((u.iter().sum::<f64>() - 1.0).abs() < 1e-15);
        }
    }

    #[test]
    fn zero_distance_shares_membership() {
        let mut u = [0.3, 0.3, 0.4];
        let mut change = 0.0;
        let j = memberships(&[0.0, 2.0, 0.0], 0.0, 1.0, 2.0, &mut u, true, &mut change);
        assert_eq!(u, [0.5, 0.0, 0.5]);
        assert_eq!(j, 0.0);
        assert!((change - 0.3).abs() < 1e-15);
    }

    #[test]
    fn symmetric_form_equals_full_product() {
        let a = [2.0, 0.5, -0.3, 0.5, 1.0, 0.2, -0.3, 0.2, 3.0];
        let d = [0.7, -1.1, 0.4];
        let metric = NormMatrices {
            a: &a,
            n_features: 3,
        };
        let mut full = 0.0;
        for j in 0..3 {
            for k in 0..3 {
                full += d[j] * a[j * 3 + k] * d[k];
            }
        }
        assert!((metric.dist2(0, &d) - full).abs() < 1e-14);
    }
}
