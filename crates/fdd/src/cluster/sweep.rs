//! One pass of the fuzzy-clustering alternating optimisation over all samples (method.md §6),
//! shared by FCM and GK.
//!
//! For each sample `t` the pass computes the squared distances `d²_it` to the current centres
//! `v_i` (Euclidean for FCM, `(z_t - v_i)^T A_i (z_t - v_i) = ||L_i^T (z_t - v_i)||²` for GK, with
//! `A_i = L_i L_i^T` its Cholesky factorisation), the new memberships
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
//! sum of those ratios.
//!
//! Layout and speed: features are feature-major (`z[k * N + t]`), memberships cluster-major
//! (`u[i * N + t]`), and the pass walks blocks of [`BLOCK`] consecutive samples, so every inner
//! loop runs over contiguous samples of one feature and compiles to SIMD code. A pass is a single
//! sweep over the data: per block, the differences `D_i = Z - 1 v_i^T` of all clusters are formed
//! once and kept; the GK distances are one small matrix product `D_i L_i` per cluster; the
//! memberships, objective and change follow; and the weighted sums of the next centres and (GK)
//! covariances are taken from the same differences, the covariances as `G_i^T G_i` with
//! `G_i = diag(μ^{m_f/2}) D_i` written sample-major (so that the product reads it contiguously).
//! The products are nalgebra's `gemm`, i.e. `matrixmultiply` with the SIMD kernel the processor
//! offers (AVX-512 or AVX2/FMA where present): the order of its sums is fixed for a given
//! machine. Reductions over samples use a fixed grouping of partial sums (the result depends on
//! nothing but the data, the block size and the machine's `gemm` kernel). All scratch is
//! allocated once per run, never inside the loops.

use nalgebra::{DMatrixView, DMatrixViewMut};

use super::features::FeatureColumns;

/// Samples per block of a pass.
pub(crate) const BLOCK: usize = 128;

/// The number of features `p` seen by the kernels: a compile-time constant for the common sizes
/// (so that the loops over features unroll), or a runtime value.
pub(crate) trait Width: Copy {
    /// `p`.
    fn p(self) -> usize;
}

/// `p` known at compile time.
#[derive(Clone, Copy)]
pub(crate) struct Fixed<const P: usize>;

impl<const P: usize> Width for Fixed<P> {
    #[inline(always)]
    fn p(self) -> usize {
        P
    }
}

/// `p` known at run time.
#[derive(Clone, Copy)]
pub(crate) struct Dynamic(pub(crate) usize);

impl Width for Dynamic {
    #[inline(always)]
    fn p(self) -> usize {
        self.0
    }
}

/// Calls `$body` with `$w` bound to a [`Width`] for `$p`: constant for 1-12 features.
macro_rules! with_width {
    ($p:expr, $w:ident => $body:expr) => {
        match $p {
            1 => {
                let $w = Fixed::<1>;
                $body
            }
            2 => {
                let $w = Fixed::<2>;
                $body
            }
            3 => {
                let $w = Fixed::<3>;
                $body
            }
            4 => {
                let $w = Fixed::<4>;
                $body
            }
            5 => {
                let $w = Fixed::<5>;
                $body
            }
            6 => {
                let $w = Fixed::<6>;
                $body
            }
            7 => {
                let $w = Fixed::<7>;
                $body
            }
            8 => {
                let $w = Fixed::<8>;
                $body
            }
            9 => {
                let $w = Fixed::<9>;
                $body
            }
            10 => {
                let $w = Fixed::<10>;
                $body
            }
            11 => {
                let $w = Fixed::<11>;
                $body
            }
            12 => {
                let $w = Fixed::<12>;
                $body
            }
            other => {
                let $w = Dynamic(other);
                $body
            }
        }
    };
}

/// The fuzzifier seen by the kernels: `m_f = 2` gets its own code (products instead of powers:
/// a branch between the two inside a loop lets the compiler evaluate `powf` speculatively).
pub(crate) trait Fuzzifier: Copy {
    /// `μ^{m_f}`.
    fn weight(self, mu: f64) -> f64;
    /// `μ^{m_f / 2}`.
    fn root_weight(self, mu: f64) -> f64;
    /// `r^{1/(m_f - 1)}`.
    fn ratio_power(self, ratio: f64) -> f64;
    /// `d²_min · S^{1 - m_f}`, the objective term of a sample (`inv_total = 1 / S`).
    fn objective_term(self, d2_min: f64, total: f64, inv_total: f64) -> f64;
}

/// `m_f = 2`.
#[derive(Clone, Copy)]
pub(crate) struct SquareFuzzifier;

impl Fuzzifier for SquareFuzzifier {
    #[inline(always)]
    fn weight(self, mu: f64) -> f64 {
        mu * mu
    }
    #[inline(always)]
    fn root_weight(self, mu: f64) -> f64 {
        mu
    }
    #[inline(always)]
    fn ratio_power(self, ratio: f64) -> f64 {
        ratio
    }
    #[inline(always)]
    fn objective_term(self, d2_min: f64, _total: f64, inv_total: f64) -> f64 {
        d2_min * inv_total
    }
}

/// Any `m_f > 1`.
#[derive(Clone, Copy)]
pub(crate) struct GeneralFuzzifier {
    pub(crate) fuzzifier: f64,
}

impl Fuzzifier for GeneralFuzzifier {
    #[inline(always)]
    fn weight(self, mu: f64) -> f64 {
        mu.powf(self.fuzzifier)
    }
    #[inline(always)]
    fn root_weight(self, mu: f64) -> f64 {
        mu.powf(0.5 * self.fuzzifier)
    }
    #[inline(always)]
    fn ratio_power(self, ratio: f64) -> f64 {
        ratio.powf(1.0 / (self.fuzzifier - 1.0))
    }
    #[inline(always)]
    fn objective_term(self, d2_min: f64, total: f64, _inv_total: f64) -> f64 {
        d2_min * total.powf(1.0 - self.fuzzifier)
    }
}

/// Distance of the samples of a block to one cluster centre.
pub(crate) trait Metric {
    /// Writes `d²` of the block's differences `diffs[k * BLOCK + t] = z_tk - v_ik` (`t < len`)
    /// into `out[..len]`; `y` is scratch of `p` [`BLOCK`]-long columns.
    fn block_dist2<W: Width>(
        &self,
        width: W,
        cluster_idx: usize,
        diffs: &[f64],
        out: &mut [f64],
        y: &mut [f64],
    );
}

/// Euclidean distance (FCM).
pub(crate) struct Euclidean;

impl Metric for Euclidean {
    #[inline(always)]
    fn block_dist2<W: Width>(
        &self,
        width: W,
        _: usize,
        diffs: &[f64],
        out: &mut [f64],
        _: &mut [f64],
    ) {
        column_squares(width, diffs, out);
    }
}

/// `out[t] = Σ_k c_kt²` (in increasing `k`) for the block columns `c_k = columns[k * BLOCK..]`,
/// two samples at a time with the running sums in registers.
#[inline(always)]
fn column_squares<W: Width>(width: W, columns: &[f64], out: &mut [f64]) {
    let p = width.p();
    let columns = &columns[..p * BLOCK];
    let len = out.len();
    let (pairs, rest) = out.as_chunks_mut::<2>();
    for (q, o) in pairs.iter_mut().enumerate() {
        let t = 2 * q;
        let mut acc = [0.0; 2];
        for column in columns.chunks_exact(BLOCK) {
            let c = &column[t..t + 2];
            for (a, x) in acc.iter_mut().zip(c) {
                *a += x * x;
            }
        }
        *o = acc;
    }
    if let [o] = rest {
        let t = len - 1;
        *o = columns
            .chunks_exact(BLOCK)
            .fold(0.0, |a, column| a + column[t] * column[t]);
    }
}

/// GK distance `||L_i^T (z - v_i)||²` from the lower Cholesky factors `L_i` of the norm matrices,
/// stored row-major `p x p` one after the other.
///
/// For a block, `Y = D L_i` (`D` the `len x p` differences) is one matrix product (nalgebra's
/// `gemm`, i.e. `matrixmultiply` with the SIMD kernel the processor offers: the order of its sums
/// is fixed for a given machine), then `d²_t = Σ_j Y_tj²` in increasing `j`.
pub(crate) struct CholeskyFactors<'a> {
    pub(crate) l: &'a [f64],
}

impl Metric for CholeskyFactors<'_> {
    #[inline(always)]
    fn block_dist2<W: Width>(
        &self,
        width: W,
        cluster_idx: usize,
        diffs: &[f64],
        out: &mut [f64],
        y: &mut [f64],
    ) {
        let p = width.p();
        let len = out.len();
        let l = &self.l[cluster_idx * p * p..(cluster_idx + 1) * p * p];
        let l = DMatrixView::from_slice_with_strides(l, p, p, p, 1);
        let d = DMatrixView::from_slice_with_strides(&diffs[..p * BLOCK], len, p, 1, BLOCK);
        let mut y_view =
            DMatrixViewMut::from_slice_with_strides_mut(&mut y[..p * BLOCK], len, p, 1, BLOCK);
        y_view.gemm(1.0, &d, &l, 0.0);
        column_squares(width, y, out);
    }
}

/// `Σ_t a_t b_t` with sixteen interleaved partial sums (a fixed grouping, so deterministic).
#[inline(always)]
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    reduce(a, b, |x, y| x * y)
}

/// `Σ_t a_t` with sixteen interleaved partial sums.
#[inline(always)]
fn sum(a: &[f64]) -> f64 {
    reduce(a, a, |x, _| x)
}

/// `Σ_t f(a_t, b_t)` in sixteen interleaved partial sums, eight lane pairs (enough independent
/// chains to hide the latency of the additions, in the shape of SIMD registers), combined
/// pairwise, then the leftover pairs and the last odd sample.
#[inline(always)]
fn reduce(a: &[f64], b: &[f64], f: impl Fn(f64, f64) -> f64) -> f64 {
    let mut acc = [[0.0; 2]; LANES / 2];
    let (chunks_a, tail_a) = a.as_chunks::<LANES>();
    let (chunks_b, tail_b) = b.as_chunks::<LANES>();
    for (x, y) in chunks_a.iter().zip(chunks_b) {
        for (r, pair) in acc.iter_mut().enumerate() {
            for (lane, s) in pair.iter_mut().enumerate() {
                *s += f(x[2 * r + lane], y[2 * r + lane]);
            }
        }
    }
    let mut tail = [0.0; 2];
    let (pairs_a, rest_a) = tail_a.as_chunks::<2>();
    let (pairs_b, rest_b) = tail_b.as_chunks::<2>();
    for (x, y) in pairs_a.iter().zip(pairs_b) {
        for (lane, s) in tail.iter_mut().enumerate() {
            *s += f(x[lane], y[lane]);
        }
    }
    let mut halves = [0.0; 2];
    for (lane, h) in halves.iter_mut().enumerate() {
        *h = (((acc[0][lane] + acc[1][lane]) + (acc[2][lane] + acc[3][lane]))
            + ((acc[4][lane] + acc[5][lane]) + (acc[6][lane] + acc[7][lane])))
            + tail[lane];
    }
    let rest: f64 = rest_a.iter().zip(rest_b).map(|(x, y)| f(*x, *y)).sum();
    (halves[0] + halves[1]) + rest
}

/// Partial sums of [`reduce`].
const LANES: usize = 16;

/// Weighted sums about the centres of the pass: `s0_i = Σ w`, `s1_i = Σ w (z - v_i)`, and
/// optionally `s2_i = Σ (γ (z - v_i)) (γ (z - v_i))^T` (`p x p` blocks, symmetric up to
/// rounding), with `w = μ^{m_f}` and `γ = μ^{m_f / 2}`.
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

    /// Adds the block's samples of cluster `i` with memberships `mu` (`len` samples) and
    /// differences `diffs`; `work` is scratch of two [`BLOCK`]s, `rows` of `p` (it is left
    /// holding the sample-major scaled differences).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn add_block<W: Width, F: Fuzzifier>(
        &mut self,
        width: W,
        fuzz: F,
        cluster_idx: usize,
        mu: &[f64],
        diffs: &[f64],
        work: &mut [f64],
        rows: &mut [f64],
    ) {
        let len = mu.len();
        let (w, gamma) = work.split_at_mut(BLOCK);
        let (w, gamma) = (&mut w[..len], &mut gamma[..len]);
        for ((wt, gt), m) in w.iter_mut().zip(gamma.iter_mut()).zip(mu) {
            *wt = fuzz.weight(*m);
            *gt = fuzz.root_weight(*m);
        }
        let p = width.p();
        self.s0[cluster_idx] += sum(w);
        for k in 0..p {
            self.s1[cluster_idx * p + k] += dot(w, &diffs[k * BLOCK..k * BLOCK + len]);
        }
        if let Some(s2) = &mut self.s2 {
            // G = diag(γ) D sample-major, s2 += G^T G.
            scaled_rows(width, gamma, diffs, rows);
            let g_t = DMatrixView::from_slice_with_strides(&rows[..len * p], p, len, 1, p);
            let g = DMatrixView::from_slice_with_strides(&rows[..len * p], len, p, p, 1);
            let mut block = DMatrixViewMut::from_slice(
                &mut s2[cluster_idx * p * p..(cluster_idx + 1) * p * p],
                p,
                p,
            );
            block.gemm(1.0, &g_t, &g, 1.0);
        }
    }
}

/// `out[t * p + k] = γ_t d_kt`: the scaled differences, sample-major, two samples at a time.
#[inline(always)]
fn scaled_rows<W: Width>(width: W, gamma: &[f64], diffs: &[f64], out: &mut [f64]) {
    let p = width.p();
    let len = gamma.len();
    let diffs = &diffs[..p * BLOCK];
    let (gamma_pairs, gamma_rest) = gamma.as_chunks::<2>();
    let (out_pairs, out_rest) = out[..len * p].split_at_mut(gamma_pairs.len() * 2 * p);
    for (q, (g, rows)) in gamma_pairs
        .iter()
        .zip(out_pairs.chunks_exact_mut(2 * p))
        .enumerate()
    {
        let t = 2 * q;
        let (row0, row1) = rows.split_at_mut(p);
        for (k, (o0, o1)) in row0.iter_mut().zip(row1.iter_mut()).enumerate() {
            let d = &diffs[k * BLOCK + t..k * BLOCK + t + 2];
            *o0 = g[0] * d[0];
            *o1 = g[1] * d[1];
        }
    }
    if let [g] = gamma_rest {
        let t = len - 1;
        for (o, column) in out_rest.iter_mut().zip(diffs.chunks_exact(BLOCK)) {
            *o = g * column[t];
        }
    }
}

/// Scratch of a pass, allocated once per run.
#[derive(Debug, Clone)]
pub(crate) struct Scratch {
    /// Differences of all clusters, `diffs[(i * p + k) * BLOCK + t]`.
    diffs: Vec<f64>,
    d2: Vec<f64>,
    d2_min: Vec<f64>,
    total: Vec<f64>,
    inv_total: Vec<f64>,
    work: Vec<f64>,
    /// `p` columns of [`BLOCK`] values.
    columns: Vec<f64>,
}

impl Scratch {
    /// Scratch for `n_clusters` clusters of `n_features` features.
    pub(crate) fn new(n_clusters: usize, n_features: usize) -> Self {
        Self {
            diffs: vec![0.0; n_clusters * n_features * BLOCK],
            d2: vec![0.0; n_clusters * BLOCK],
            d2_min: vec![0.0; BLOCK],
            total: vec![0.0; BLOCK],
            inv_total: vec![0.0; BLOCK],
            work: vec![0.0; 2 * BLOCK],
            columns: vec![0.0; n_features * BLOCK],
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
    /// Standardised features.
    pub(crate) z: &'a FeatureColumns,
    /// Centres, row-major `M x p`.
    pub(crate) centres: &'a [f64],
    /// The distance.
    pub(crate) metric: &'a M,
    /// Fuzzifier `m_f > 1`.
    pub(crate) fuzzifier: f64,
}

impl<M: Metric> Pass<'_, M> {
    /// Runs the pass: overwrites `u` (cluster-major `u[i * N + t]`) with the new memberships,
    /// comparing with its old content when `compare` is set, and refills `sums` (if given) about
    /// the centres.
    pub(crate) fn run(
        &self,
        u: &mut [f64],
        compare: bool,
        sums: Option<&mut Sums>,
        scratch: &mut Scratch,
    ) -> PassStats {
        if self.fuzzifier == 2.0 {
            with_width!(self.z.n_features, width => self.kernel(width, SquareFuzzifier, u, compare, sums, scratch))
        } else {
            let fuzz = GeneralFuzzifier {
                fuzzifier: self.fuzzifier,
            };
            with_width!(self.z.n_features, width => self.kernel(width, fuzz, u, compare, sums, scratch))
        }
    }

    fn kernel<W: Width, F: Fuzzifier>(
        &self,
        width: W,
        fuzz: F,
        u: &mut [f64],
        compare: bool,
        mut sums: Option<&mut Sums>,
        scratch: &mut Scratch,
    ) -> PassStats {
        let (z, n, p) = (&self.z.values, self.z.n_samples, width.p());
        let n_clusters = self.centres.len() / p;
        if let Some(s) = sums.as_deref_mut() {
            s.clear();
        }
        let mut objective = 0.0;
        let mut max_change = [0.0_f64; 2];
        let mut t0 = 0;
        while t0 < n {
            let len = BLOCK.min(n - t0);
            let Scratch {
                diffs,
                d2,
                d2_min,
                total,
                inv_total,
                work,
                columns,
            } = &mut *scratch;
            for (i, diffs_i) in diffs.chunks_exact_mut(p * BLOCK).enumerate() {
                block_diffs(width, z, n, self.centres, i, t0, len, diffs_i);
                self.metric.block_dist2(
                    width,
                    i,
                    diffs_i,
                    &mut d2[i * BLOCK..i * BLOCK + len],
                    columns,
                );
            }
            let (d2_min, total, inv_total) =
                (&mut d2_min[..len], &mut total[..len], &mut inv_total[..len]);
            d2_min.copy_from_slice(&d2[..len]);
            for i in 1..n_clusters {
                for (m, d) in d2_min.iter_mut().zip(&d2[i * BLOCK..i * BLOCK + len]) {
                    *m = if *d < *m { *d } else { *m };
                }
            }
            total.fill(0.0);
            for i in 0..n_clusters {
                for ((d, m), s) in d2[i * BLOCK..i * BLOCK + len]
                    .iter_mut()
                    .zip(d2_min.iter())
                    .zip(total.iter_mut())
                {
                    *d = fuzz.ratio_power(m / *d);
                    *s += *d;
                }
            }
            for (v, s) in inv_total.iter_mut().zip(total.iter()) {
                *v = 1.0 / s;
            }
            if d2_min.iter().any(|m| *m <= 0.0) {
                zero_distance_rule(d2, d2_min, total, inv_total, n_clusters);
            }
            let terms = &mut work[..len];
            for (((j, m), s), v) in terms
                .iter_mut()
                .zip(d2_min.iter())
                .zip(total.iter())
                .zip(inv_total.iter())
            {
                *j = fuzz.objective_term(*m, *s, *v);
            }
            objective += sum(terms);
            for i in 0..n_clusters {
                let ratios = &d2[i * BLOCK..i * BLOCK + len];
                let u_i = &mut u[i * n + t0..i * n + t0 + len];
                if compare {
                    update_and_compare(u_i, ratios, inv_total, &mut max_change);
                } else {
                    for ((mu, r), v) in u_i.iter_mut().zip(ratios).zip(inv_total.iter()) {
                        *mu = r * v;
                    }
                }
            }
            if let Some(s) = sums.as_deref_mut() {
                for (i, diffs_i) in diffs.chunks_exact(p * BLOCK).enumerate() {
                    let mu = &u[i * n + t0..i * n + t0 + len];
                    s.add_block(width, fuzz, i, mu, diffs_i, work, columns);
                }
            }
            t0 += len;
        }
        PassStats {
            objective,
            max_change: max_change[0].max(max_change[1]),
        }
    }
}

/// `μ = r · (1 / S)` over a block, raising the two lane maxima of `|μ_new - μ_old|`.
#[inline(always)]
fn update_and_compare(u: &mut [f64], ratios: &[f64], inv_total: &[f64], max_change: &mut [f64; 2]) {
    let mut step = |mu: &mut f64, r: f64, v: f64, lane: usize| {
        let new = r * v;
        let change = (new - *mu).abs();
        if change > max_change[lane] {
            max_change[lane] = change;
        }
        *mu = new;
    };
    let mut u_pairs = u.chunks_exact_mut(2);
    let mut r_pairs = ratios.chunks_exact(2);
    let mut v_pairs = inv_total.chunks_exact(2);
    for ((mu, r), v) in (&mut u_pairs).zip(&mut r_pairs).zip(&mut v_pairs) {
        for lane in 0..2 {
            step(&mut mu[lane], r[lane], v[lane], lane);
        }
    }
    for ((mu, r), v) in u_pairs
        .into_remainder()
        .iter_mut()
        .zip(r_pairs.remainder())
        .zip(v_pairs.remainder())
    {
        step(mu, *r, *v, 0);
    }
}

/// `diffs[k * BLOCK + t] = z[k * N + t0 + t] - v_ik` for `t < len`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn block_diffs<W: Width>(
    width: W,
    z: &[f64],
    n: usize,
    centres: &[f64],
    cluster_idx: usize,
    t0: usize,
    len: usize,
    diffs: &mut [f64],
) {
    let p = width.p();
    for k in 0..p {
        let v = centres[cluster_idx * p + k];
        for (d, x) in diffs[k * BLOCK..k * BLOCK + len]
            .iter_mut()
            .zip(&z[k * n + t0..k * n + t0 + len])
        {
            *d = x - v;
        }
    }
}

/// The d = 0 rule for the samples of a block whose smallest distance is 0: their ratios
/// `0 / 0` are NaN exactly for the clusters at zero distance, which share `μ = 1`; the others
/// get 0, and the sample's objective term is 0.
#[cold]
fn zero_distance_rule(
    d2: &mut [f64],
    d2_min: &[f64],
    total: &mut [f64],
    inv_total: &mut [f64],
    n_clusters: usize,
) {
    for (t, m) in d2_min.iter().enumerate() {
        if *m > 0.0 {
            continue;
        }
        let n_zero = (0..n_clusters)
            .filter(|i| d2[i * BLOCK + t].is_nan())
            .count()
            .max(1) as f64;
        for i in 0..n_clusters {
            let r = &mut d2[i * BLOCK + t];
            *r = if r.is_nan() { 1.0 / n_zero } else { 0.0 };
        }
        total[t] = 1.0;
        inv_total[t] = 1.0;
    }
}

/// Fills `sums` from given memberships `u` (cluster-major) about `centres`, without changing `u`:
/// the start of a run, whose first centres (and covariances) come from an initial `U`.
pub(crate) fn accumulate(
    features: &FeatureColumns,
    u: &[f64],
    centres: &[f64],
    fuzzifier: f64,
    sums: &mut Sums,
    scratch: &mut Scratch,
) {
    if fuzzifier == 2.0 {
        accumulate_with(features, u, centres, SquareFuzzifier, sums, scratch);
    } else {
        let fuzz = GeneralFuzzifier { fuzzifier };
        accumulate_with(features, u, centres, fuzz, sums, scratch);
    }
}

fn accumulate_with<F: Fuzzifier>(
    features: &FeatureColumns,
    u: &[f64],
    centres: &[f64],
    fuzz: F,
    sums: &mut Sums,
    scratch: &mut Scratch,
) {
    let (z, n, p) = (&features.values, features.n_samples, features.n_features);
    let width = Dynamic(p);
    let n_clusters = centres.len() / p;
    sums.clear();
    let mut t0 = 0;
    while t0 < n {
        let len = BLOCK.min(n - t0);
        let Scratch {
            diffs,
            work,
            columns,
            ..
        } = &mut *scratch;
        let diffs = &mut diffs[..p * BLOCK];
        for i in 0..n_clusters {
            block_diffs(width, z, n, centres, i, t0, len, diffs);
            let mu = &u[i * n + t0..i * n + t0 + len];
            sums.add_block(width, fuzz, i, mu, diffs, work, columns);
        }
        t0 += len;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Runs one pass on explicit samples (rows) and returns the memberships of each sample.
    fn pass_on(
        samples: &[[f64; 2]],
        centres: &[f64],
        fuzzifier: f64,
    ) -> (Vec<[f64; 2]>, PassStats) {
        let n = samples.len();
        let z: Vec<f64> = (0..2)
            .flat_map(|k| samples.iter().map(move |s| s[k]))
            .collect();
        let mut u = vec![0.5; 2 * n];
        let mut scratch = Scratch::new(2, 2);
        let z = FeatureColumns {
            values: z,
            n_samples: n,
            n_features: 2,
        };
        let pass = Pass {
            z: &z,
            centres,
            metric: &Euclidean,
            fuzzifier,
        };
        let stats = pass.run(&mut u, true, None, &mut scratch);
        ((0..n).map(|t| [u[t], u[n + t]]).collect(), stats)
    }

    #[test]
    fn memberships_match_the_textbook_formula_and_objective() {
        let samples = [[1.0, 0.0], [0.3, -0.2], [2.0, 2.0]];
        let centres = [0.0, 0.0, 1.5, 0.5];
        for fuzzifier in [2.0, 1.5, 3.0] {
            let (u, stats) = pass_on(&samples, &centres, fuzzifier);
            let e = 1.0 / (fuzzifier - 1.0);
            let mut j_ref = 0.0;
            for (s, u_t) in samples.iter().zip(&u) {
                let d2: Vec<f64> = centres
                    .chunks(2)
                    .map(|v| (s[0] - v[0]).powi(2) + (s[1] - v[1]).powi(2))
                    .collect();
                for i in 0..2 {
                    let total: f64 = d2.iter().map(|dj| (d2[i] / dj).powf(e)).sum();
                    assert!((u_t[i] - 1.0 / total).abs() < 1e-15);
                    j_ref += u_t[i].powf(fuzzifier) * d2[i];
                }
                assert!((u_t[0] + u_t[1] - 1.0).abs() < 1e-15);
            }
            assert!((stats.objective - j_ref).abs() < 1e-14 * j_ref);
        }
    }

    #[test]
    fn zero_distance_shares_membership() {
        // The sample sits on both (identical) centres: they share it; a third sample is normal.
        let (u, stats) = pass_on(&[[1.0, 1.0], [0.0, 0.0]], &[1.0, 1.0, 1.0, 1.0], 2.0);
        assert_eq!(u[0], [0.5, 0.5]);
        assert_eq!(u[1], [0.5, 0.5]);
        assert!((stats.objective - 2.0 * 0.5).abs() < 1e-15);
        let (u, stats) = pass_on(&[[1.0, 1.0]], &[1.0, 1.0, 0.0, 0.0], 2.0);
        assert_eq!(u[0], [1.0, 0.0]);
        assert_eq!(stats.objective, 0.0);
        assert!((stats.max_change - 0.5).abs() < 1e-15);
    }

    #[test]
    fn cholesky_distance_equals_the_quadratic_form() {
        // A = L L^T with L lower.
        let l = [1.5, 0.0, 0.0, 0.4, 0.9, 0.0, -0.2, 0.3, 1.1];
        let d = [0.7, -1.1, 0.4];
        let mut full = 0.0;
        for j in 0..3 {
            for k in 0..3 {
                let a_jk: f64 = (0..3).map(|m| l[j * 3 + m] * l[k * 3 + m]).sum();
                full += d[j] * a_jk * d[k];
            }
        }
        let mut diffs = vec![0.0; 3 * BLOCK];
        for k in 0..3 {
            diffs[k * BLOCK] = d[k];
        }
        let mut out = [0.0];
        let mut y = vec![0.0; 3 * BLOCK];
        CholeskyFactors { l: &l }.block_dist2(Fixed::<3>, 0, &diffs, &mut out, &mut y);
        assert!((out[0] - full).abs() < 1e-14);
        CholeskyFactors { l: &l }.block_dist2(Dynamic(3), 0, &diffs, &mut out, &mut y);
        assert!((out[0] - full).abs() < 1e-14);
    }

    /// A reproducible value in [-1, 1) for test data.
    fn pseudo(i: usize) -> f64 {
        let x = (i as u64 + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15);
        ((x >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }

    #[test]
    fn gk_pass_matches_direct_distances_and_sums() {
        // Eight features (the common width, m_f = 2 and another), a few features (nalgebra's own
        // small products), one, and thirteen (a run-time width); two clusters and two full
        // blocks plus a partial one of odd length.
        for (p, fuzzifier) in [(8, 2.0), (8, 1.7), (3, 2.0), (1, 2.0), (13, 2.0)] {
            check_gk_pass(p, fuzzifier);
        }
    }

    /// One GK pass on `p` features against memberships, objective and sums computed directly.
    fn check_gk_pass(p: usize, fuzzifier: f64) {
        let (n, n_clusters) = (2 * BLOCK + 45, 2);
        let values: Vec<f64> = (0..n * p).map(|i| 3.0 * pseudo(i)).collect();
        let z = FeatureColumns {
            values,
            n_samples: n,
            n_features: p,
        };
        let centres: Vec<f64> = (0..n_clusters * p).map(|i| pseudo(i + 7_000)).collect();
        // Lower factors with a positive diagonal, row-major.
        let mut l = vec![0.0; n_clusters * p * p];
        for i in 0..n_clusters {
            for r in 0..p {
                for c in 0..=r {
                    l[(i * p + r) * p + c] = if r == c {
                        1.0 + 0.5 * pseudo(9_000 + r).abs()
                    } else {
                        0.3 * pseudo(9_100 + (i * p + r) * p + c)
                    };
                }
            }
        }
        let mut u = vec![0.5; n * n_clusters];
        let mut sums = Sums::new(n_clusters, p, true);
        let mut scratch = Scratch::new(n_clusters, p);
        let metric = CholeskyFactors { l: &l };
        let pass = Pass {
            z: &z,
            centres: &centres,
            metric: &metric,
            fuzzifier,
        };
        let stats = pass.run(&mut u, true, Some(&mut sums), &mut scratch);
        let e = 1.0 / (fuzzifier - 1.0);
        let mut j_ref = 0.0;
        let mut s0 = vec![0.0; n_clusters];
        let mut s1 = vec![0.0; n_clusters * p];
        let mut s2 = vec![0.0; n_clusters * p * p];
        for t in 0..n {
            let diff = |i: usize| -> Vec<f64> {
                (0..p)
                    .map(|k| z.values[k * n + t] - centres[i * p + k])
                    .collect()
            };
            let d2: Vec<f64> = (0..n_clusters)
                .map(|i| {
                    let d = diff(i);
                    (0..p)
                        .map(|j| {
                            let y: f64 = (j..p).map(|k| l[(i * p + k) * p + j] * d[k]).sum();
                            y * y
                        })
                        .sum()
                })
                .collect();
            for i in 0..n_clusters {
                let total: f64 = d2.iter().map(|dj| (d2[i] / dj).powf(e)).sum();
                let mu = 1.0 / total;
                assert!(
                    (u[i * n + t] - mu).abs() < 1e-13,
                    "p {p} sample {t} cluster {i}"
                );
                let w = mu.powf(fuzzifier);
                j_ref += w * d2[i];
                let d = diff(i);
                s0[i] += w;
                for j in 0..p {
                    s1[i * p + j] += w * d[j];
                    for k in 0..p {
                        s2[(i * p + j) * p + k] += w * d[j] * d[k];
                    }
                }
            }
        }
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-11 * (1.0 + b.abs());
        assert!(close(stats.objective, j_ref), "p {p}");
        assert!(s0.iter().zip(&sums.s0).all(|(a, b)| close(*b, *a)), "p {p}");
        assert!(s1.iter().zip(&sums.s1).all(|(a, b)| close(*b, *a)), "p {p}");
        let s2_pass = sums.s2.as_ref().unwrap();
        assert!(s2.iter().zip(s2_pass).all(|(a, b)| close(*b, *a)), "p {p}");
    }

    #[test]
    fn lane_sums_equal_plain_sums() {
        // Every length from empty through two full lane groups, leftover pairs and an odd sample.
        for len in 0..40 {
            let a: Vec<f64> = (0..len).map(|k| k as f64 * 0.5).collect();
            let b: Vec<f64> = (0..len).map(|k| 1.0 - k as f64).collect();
            let plain: f64 = a.iter().zip(&b).map(|(x, y)| x * y).sum();
            assert!((dot(&a, &b) - plain).abs() < 1e-12, "length {len}");
            assert!(
                (sum(&a) - a.iter().sum::<f64>()).abs() < 1e-12,
                "length {len}"
            );
        }
    }
}
