//! Certification of the H-infinity norm of a discrete-time system by the level-set
//! (Hamiltonian) method of Boyd & Balakrishnan (1990) and Bruinsma & Steinbuch (1990), reached
//! through a Cayley (bilinear) transform to continuous time.
//!
//! **Test.** For `G_c(s) = D_c + C_c (sI - A_c)^{-1} B_c` with `A_c` Hurwitz and a level
//! `γ > σ_max(D_c)`, `R = γ^2 I - D_c^T D_c > 0`, the Hamiltonian matrix
//! `H(γ) = [F, -B_c R^{-1} B_c^T; C_c^T (I + D_c R^{-1} D_c^T) C_c, -F^T]`,
//! `F = A_c + B_c R^{-1} D_c^T C_c`, has the eigenvalue `jν` if and only if `γ` is a singular value
//! of `G_c(jν)` (the zeros of `γ^2 I - G_c(-s)^T G_c(s)`). So `γ > ||G_c||_∞` exactly when
//! `H(γ)` has no eigenvalue on the imaginary axis.
//!
//! **Reduction of the discrete problem.** The discrete test is a symplectic pencil, and nalgebra
//! has no generalised eigenvalue solver (no QZ); inverting `A` to make it a matrix fails for the
//! dead-beat designs (`A_c` nilpotent). Instead the bilinear map `z = z_0 (1 + s) / (1 - s)`,
//! `z_0 = ±1`, sends the unit circle onto the imaginary axis (`z = z_0 e^{jω'}` at
//! `s = j tan(ω'/2)`), so `||G||_∞ = ||G_c||_∞`. For `z_0 = 1`, with `M = I + A`:
//! `A_c = M^{-1} (A - I)`, `B_c = √2 M^{-1} B`, `C_c = √2 C M^{-1}`, `D_c = D - C M^{-1} B = G(-1)`;
//! `z_0 = -1` applies the same map to `G(-z)`, realised by `(-A, -B, C, D)`, with `M = I - A` and
//! `D_c = G(1)`. Conditions: `M` is invertible (true for any Schur-stable `A`, since `∓1` is not
//! an eigenvalue) and `A_c` is then Hurwitz (`(λ - 1)/(λ + 1)` has a negative real part iff
//! `|λ| < 1`). The conditioning of `M` degrades as an eigenvalue of `A` approaches `∓1`, and the
//! frequency `ω = π` (`z_0 = 1`) or `ω = 0` (`z_0 = -1`) goes to `s = ∞`: the pivot is chosen
//! away from the grid peak unless its `M` is much worse conditioned than the other one. The level
//! is normalised (`G / γ`) and the state scaled to balance `||B_c||` and `||C_c||`, similarity
//! transforms of `H` that leave its eigenvalues unchanged and improve their accuracy.
//!
//! **Iteration (Bruinsma-Steinbuch).** Start from the grid lower bound `γ_lb` (which includes
//! `ω = 0` and `ω = π`, so `γ > σ_max(D_c)` below). At `γ = (1 + 2 tol) γ_lb` take the
//! eigenvalues of `H(γ)` within `1e-6 (1 + |λ|)` of the imaginary axis, map them back to
//! frequencies `ω`, and evaluate `σ_max(G(e^{jω}))` at each and at the midpoints of consecutive
//! ones. If some value reaches `γ`, it is the new `γ_lb` (the crossings were genuine) and the
//! step repeats; the bound grows at least by `1 + 2 tol` per step and converges quadratically.
//! Otherwise, no crossing (or none that any evaluation confirms) exists at `γ`: `γ` is the
//! certified upper bound and `γ_lb <= ||G||_∞ <= γ`. Eigenvalues near the axis that no
//! evaluation confirms (a slow real mode of `A_c`, a pair split by rounding at a peak already
//! found) only cost evaluations. The certificate is exact up to the backward error of the
//! eigenvalue computation (Schur form of a `2n x 2n` matrix, `O(n^3)` per step).

use nalgebra::{Complex, DMatrix, SVD};

use crate::linalg;
use crate::norms::transfer::ComplexForm;
use crate::norms::{NormError, TransferMatrix};

/// Relative gap between the certified upper and lower bounds: `upper = (1 + 2 tol) lower`.
pub const HINF_RELATIVE_TOLERANCE: f64 = 1e-10;

/// Eigenvalues with `|Re λ| <= IMAGINARY_AXIS_TOLERANCE (1 + |λ|)` count as crossings.
const IMAGINARY_AXIS_TOLERANCE: f64 = 1e-6;

/// Iteration cap of the level-set loop (it converges quadratically, in a few steps).
const MAX_LEVEL_ITERATIONS: usize = 60;

/// Reciprocal condition of `M = I ± A` below which the other pivot is preferred.
const PIVOT_MIN_RECIPROCAL_CONDITION: f64 = 1e-8;

/// Iteration cap of the complex SVD.
const SVD_MAX_ITERATIONS: usize = 100_000;

/// A value of `σ_max(G(e^{jω}))` and its frequency.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Peak {
    /// `σ_max(G(e^{jω}))`.
    pub(crate) value: f64,
    /// `ω`, rad per sample, in `[0, π]`.
    pub(crate) omega_rad: f64,
}

/// The certified result: `lower.value <= ||G||_∞ <= upper_bound`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Certified {
    /// The largest value found and where.
    pub(crate) lower: Peak,
    /// A level with no crossing.
    pub(crate) upper_bound: f64,
}

/// Certifies `||G||_∞` from a lower bound `start` (the grid maximum of `hinf.rs`); `G` must be
/// Schur-stable (checked by the caller). `σ_max(G(1))` and `σ_max(G(-1))` are evaluated first, so
/// that the level stays above `σ_max(D_c)`. A zero lower bound is returned as the certified
/// value 0: a system of fewer than 1024 states that vanishes at the 1025 grid points vanishes
/// identically.
pub(crate) fn certify(g: &TransferMatrix, start: Peak) -> Result<Certified, NormError> {
    let form = ComplexForm::new(g);
    let mut best = start;
    for omega_rad in [0.0, std::f64::consts::PI] {
        let value = sigma_max(&form.response(omega_rad)?)?;
        if value > best.value {
            best = Peak { value, omega_rad };
        }
    }
    if best.value <= 0.0 || g.n_states() == 0 {
        return Ok(Certified {
            lower: best,
            upper_bound: best.value,
        });
    }
    let cayley = Cayley::new(g, best.omega_rad)?;
    for _ in 0..MAX_LEVEL_ITERATIONS {
        let gamma = best.value * (1.0 + 2.0 * HINF_RELATIVE_TOLERANCE);
        let crossings = cayley.crossings(gamma)?;
        let mut probe_best: Option<Peak> = None;
        for omega_rad in probe_points(&crossings) {
            let value = sigma_max(&form.response(omega_rad)?)?;
            if probe_best.is_none_or(|p| value > p.value) {
                probe_best = Some(Peak { value, omega_rad });
            }
        }
        match probe_best {
            Some(peak) if peak.value >= gamma => best = peak,
            _ => {
                if let Some(peak) = probe_best.filter(|p| p.value > best.value) {
                    best = peak;
                }
                return Ok(Certified {
                    lower: best,
                    upper_bound: gamma,
                });
            }
        }
    }
    Err(NormError::NotCertified {
        lower_bound: best.value,
        iterations: MAX_LEVEL_ITERATIONS,
    })
}

/// The crossing frequencies, the ends `0` and `π`, and the midpoints of consecutive ones,
/// ascending (the ends themselves are not repeated: they are part of the lower bound).
fn probe_points(crossings: &[f64]) -> Vec<f64> {
    let mut sorted = vec![0.0, std::f64::consts::PI];
    sorted.extend_from_slice(crossings);
    sorted.sort_by(f64::total_cmp);
    sorted.dedup();
    let mut points = Vec::with_capacity(2 * sorted.len());
    for (idx, &omega) in sorted.iter().enumerate() {
        if idx > 0 && idx + 1 < sorted.len() {
            points.push(omega);
        }
        if let Some(&next) = sorted.get(idx + 1) {
            points.push(0.5 * (omega + next));
        }
    }
    points
}

/// `σ_max` of a complex matrix by the complex SVD (0 for an empty one).
pub(crate) fn sigma_max(mat: &DMatrix<Complex<f64>>) -> Result<f64, NormError> {
    if mat.is_empty() {
        return Ok(0.0);
    }
    let svd = SVD::try_new(mat.clone(), false, false, f64::EPSILON, SVD_MAX_ITERATIONS).ok_or(
        NormError::Numerical {
            what: "complex svd of G(e^jw)",
        },
    )?;
    Ok(svd.singular_values.iter().copied().fold(0.0, f64::max))
}

/// The continuous-time system `(A_c, B_c, C_c, D_c)` of the bilinear map, with its pivot.
struct Cayley {
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    c: DMatrix<f64>,
    d: DMatrix<f64>,
    /// `z_0 = -1`: the map was applied to `G(-z)`.
    flipped: bool,
}

impl Cayley {
    /// The transform with the pivot away from `peak_omega_rad` (the point `ω = π` goes to
    /// infinity for `z_0 = 1`, `ω = 0` for `z_0 = -1`), unless that `M` is ill-conditioned.
    fn new(g: &TransferMatrix, peak_omega_rad: f64) -> Result<Self, NormError> {
        let n = g.n_states();
        let eye = DMatrix::<f64>::identity(n, n);
        let m_plus = &eye + g.a();
        let m_minus = &eye - g.a();
        let rcond = |m: &DMatrix<f64>| {
            let values = linalg::singular_values(m).unwrap_or_default();
            let max = values.iter().copied().fold(0.0, f64::max);
            let min = values.iter().copied().fold(f64::INFINITY, f64::min);
            if max > 0.0 { min / max } else { 0.0 }
        };
        let (r_plus, r_minus) = (rcond(&m_plus), rcond(&m_minus));
        let prefer_flip = peak_omega_rad > 0.5 * std::f64::consts::PI;
        let flipped = if prefer_flip {
            !(r_minus < PIVOT_MIN_RECIPROCAL_CONDITION && r_plus > r_minus)
        } else {
            r_plus < PIVOT_MIN_RECIPROCAL_CONDITION && r_minus > r_plus
        };
        let (m, a, b) = if flipped {
            (m_minus, -g.a(), -g.b())
        } else {
            (m_plus, g.a().clone(), g.b().clone())
        };
        let lu = m.lu();
        let m_inv = lu.try_inverse().ok_or(NormError::Numerical {
            what: "inverse of I + A in the bilinear transform",
        })?;
        let sqrt2 = std::f64::consts::SQRT_2;
        Ok(Self {
            a: &m_inv * (a - &eye),
            b: &m_inv * &b * sqrt2,
            c: g.c() * &m_inv * sqrt2,
            d: g.d() - g.c() * &m_inv * &b,
            flipped,
        })
    }

    /// The discrete frequency in `[0, π]` of the imaginary eigenvalue `jν`.
    fn frequency(&self, nu: f64) -> f64 {
        let omega = 2.0 * nu.abs().atan();
        if self.flipped {
            std::f64::consts::PI - omega
        } else {
            omega
        }
    }

    /// Frequencies where some singular value of `G` may equal `gamma`: the eigenvalues of
    /// `H(γ)` near the imaginary axis (upper half-plane), mapped back to `[0, π]`.
    fn crossings(&self, gamma: f64) -> Result<Vec<f64>, NormError> {
        let hamiltonian = self.hamiltonian(gamma)?;
        let eigenvalues = linalg::eigenvalues(&hamiltonian).ok_or(NormError::Numerical {
            what: "eigenvalues of the Hamiltonian matrix",
        })?;
        Ok(eigenvalues
            .iter()
            .filter(|z| z.im >= 0.0 && z.re.abs() <= IMAGINARY_AXIS_TOLERANCE * (1.0 + z.norm()))
            .map(|z| self.frequency(z.im))
            .collect())
    }

    /// `H(γ)` of the normalised (`G / γ`) and balanced system.
    fn hamiltonian(&self, gamma: f64) -> Result<DMatrix<f64>, NormError> {
        let n = self.a.nrows();
        let s = self.d.ncols();
        let (b_norm, c_norm) = (self.b.norm(), self.c.norm() / gamma);
        // x -> x / α balances ||B_c / α|| and ||α C_c / γ||.
        let alpha = if b_norm > 0.0 && c_norm > 0.0 {
            (b_norm / c_norm).sqrt()
        } else {
            1.0
        };
        let b = &self.b / alpha;
        let c = &self.c * (alpha / gamma);
        let d = &self.d / gamma;
        let r = DMatrix::identity(s, s) - d.transpose() * &d;
        let chol = r.cholesky().ok_or(NormError::Numerical {
            what: "level below sigma_max(D) in the Hamiltonian test",
        })?;
        let dt_c = d.transpose() * &c;
        let r_inv_dt_c = chol.solve(&dt_c);
        let r_inv_bt = chol.solve(&b.transpose());
        let f = &self.a + &b * &r_inv_dt_c;
        let mut h = DMatrix::zeros(2 * n, 2 * n);
        h.view_mut((0, 0), (n, n)).copy_from(&f);
        h.view_mut((0, n), (n, n)).copy_from(&(-(&b * r_inv_bt)));
        h.view_mut((n, 0), (n, n))
            .copy_from(&(c.transpose() * &c + dt_c.transpose() * r_inv_dt_c));
        h.view_mut((n, n), (n, n)).copy_from(&(-f.transpose()));
        Ok(h)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn scalar(a: f64, b: f64, c: f64, d: f64) -> TransferMatrix {
        let el = |v| DMatrix::from_element(1, 1, v);
        TransferMatrix::new(el(a), el(b), el(c), el(d)).unwrap()
    }

    #[test]
    fn the_bilinear_transform_preserves_the_frequency_response() {
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let mut next = || rng.random_range(-0.5..0.5);
        let a = DMatrix::from_fn(3, 3, |_, _| 0.5 * next());
        let g = TransferMatrix::new(
            a,
            DMatrix::from_fn(3, 2, |_, _| next()),
            DMatrix::from_fn(2, 3, |_, _| next()),
            DMatrix::from_fn(2, 2, |_, _| next()),
        )
        .unwrap();
        for peak in [0.1, 3.0] {
            let cayley = Cayley::new(&g, peak).unwrap();
            assert_eq!(cayley.flipped, peak > 1.6);
            for nu in [0.0, 0.3, 1.0, 7.0] {
                let omega = cayley.frequency(nu);
                let s = Complex::new(0.0, nu);
                let n = 3;
                let to_c = |m: &DMatrix<f64>| m.map(|v| Complex::new(v, 0.0));
                let resolvent = DMatrix::from_diagonal_element(n, n, s) - to_c(&cayley.a);
                let g_c = to_c(&cayley.d)
                    + to_c(&cayley.c) * resolvent.lu().solve(&to_c(&cayley.b)).unwrap();
                let g_d = g.frequency_response(omega).unwrap();
                // The flipped map reads G(-z) = conj(G(e^{j(π - ω')})) for a real system.
                let expected = if cayley.flipped {
                    g_d.map(|z| z.conj())
                } else {
                    g_d
                };
                let err = (g_c - expected).camax();
                assert!(err < 1e-12, "peak {peak}, nu {nu}: {err:e}");
            }
        }
    }

    #[test]
    fn hamiltonian_has_imaginary_eigenvalues_exactly_below_the_peak() {
        // G = 1 / (1 - 0.5 z^-1): ||G||_∞ = 2 at ω = 0, |G(e^{jπ})| = 2/3.
        let g = scalar(0.5, 0.5, 1.0, 1.0);
        let cayley = Cayley::new(&g, 0.0).unwrap();
        // At γ = 1 the level is crossed where |G| = 1: 1.25 - cos ω = 1, ω = acos(0.25).
        let crossings = cayley.crossings(1.0).unwrap();
        assert_eq!(crossings.len(), 1);
        assert!((crossings[0] - 0.25_f64.acos()).abs() < 1e-12);
        assert!(cayley.crossings(2.0 * (1.0 + 1e-6)).unwrap().is_empty());
        // From a poor start the iteration finds the peak (ω = 0 is evaluated first, and the level
        // set of |G| = 1.5 brackets it).
        let start = Peak {
            value: 1.5,
            omega_rad: 0.7,
        };
        let certified = certify(&g, start).unwrap();
        assert!((certified.lower.value - 2.0).abs() < 1e-9);
        assert!(certified.upper_bound >= 2.0 && certified.upper_bound < 2.0 * (1.0 + 1e-9));
    }

    #[test]
    fn probe_points_add_midpoints_and_the_ends() {
        let pi = std::f64::consts::PI;
        assert_eq!(
            probe_points(&[2.0, 1.0, 2.0]),
            vec![0.5, 1.0, 1.5, 2.0, 0.5 * (2.0 + pi)]
        );
        assert_eq!(probe_points(&[]), vec![0.5 * pi]);
    }
}
