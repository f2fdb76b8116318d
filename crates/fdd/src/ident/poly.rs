//! Monic polynomials `C(z) = 1 + c_1 z^-1 + .. + c_n z^-n` of the noise model (method.md §1.2):
//! the strict-stability test used by the line search (Schur-Cohn step-down recursion; for `n = 2` it
//! is the stability triangle `|c_2| < 1`, `|c_1| < 1 + c_2`) and Ljung's root reflection
//! `ρ -> 1/conj(ρ)` that makes an unstable initial estimate stable with the same spectrum shape.

use nalgebra::{Complex, DMatrix, Schur};

/// `true` if every root of `z^n C(z)` lies strictly inside the unit circle, with every reflection
/// coefficient of the step-down recursion below `1 - margin` in magnitude.
pub(crate) fn is_stable(c: &[f64], margin: f64) -> bool {
    let mut a = c.to_vec();
    let mut next = vec![0.0; a.len()];
    for order in (1..=a.len()).rev() {
        let k = a[order - 1];
        if !k.is_finite() || k.abs() >= 1.0 - margin {
            return false;
        }
        let scale = 1.0 / (1.0 - k * k);
        for j in 0..order - 1 {
            next[j] = (a[j] - k * a[order - 2 - j]) * scale;
        }
        a[..order - 1].copy_from_slice(&next[..order - 1]);
    }
    true
}

/// Roots of `z^n + c_1 z^{n-1} + .. + c_n` (eigenvalues of the companion matrix), or `None` if
/// the Schur iteration does not converge or the coefficients are not finite.
pub(crate) fn roots(c: &[f64]) -> Option<Vec<Complex<f64>>> {
    let n = c.len();
    if n == 0 {
        return Some(Vec::new());
    }
    if c.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let companion = DMatrix::from_fn(n, n, |i, j| {
        if i == 0 {
            -c[j]
        } else if i == j + 1 {
            1.0
        } else {
            0.0
        }
    });
    let schur = Schur::try_new(companion, 1e-15, 10_000)?;
    Some(schur.complex_eigenvalues().iter().copied().collect())
}

/// Reflects the roots outside the unit circle into it (`ρ -> 1/conj(ρ)`) and returns the new
/// coefficients; a stable `c` is returned unchanged. `Err` carries the largest root modulus when the
/// result is still not strictly stable (roots on the unit circle) or the roots cannot be computed.
pub(crate) fn stabilise(c: &[f64], margin: f64) -> Result<Vec<f64>, f64> {
    if is_stable(c, margin) {
        return Ok(c.to_vec());
    }
    let roots = roots(c).ok_or(f64::NAN)?;
    let reflected: Vec<Complex<f64>> = roots
        .iter()
        .map(|&rho| {
            if rho.norm() > 1.0 {
                rho / rho.norm_sqr()
            } else {
                rho
            }
        })
        .collect();
    // Multiply out prod_i (1 - rho_i z^-1); the imaginary parts cancel for conjugate pairs.
    let mut poly = vec![Complex::new(1.0, 0.0)];
    for rho in &reflected {
        let mut next = poly.clone();
        next.push(Complex::new(0.0, 0.0));
        for (j, coef) in poly.iter().enumerate() {
            next[j + 1] -= rho * coef;
        }
        poly = next;
    }
    let res: Vec<f64> = poly.iter().skip(1).map(|z| z.re).collect();
    if is_stable(&res, margin) {
        Ok(res)
    } else {
        Err(reflected.iter().map(|z| z.norm()).fold(0.0, f64::max))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stability_triangle_for_order_two() {
        assert!(is_stable(&[0.6, 0.2], 1e-6));
        assert!(is_stable(&[-1.2, 0.5], 1e-6));
        assert!(!is_stable(&[0.0, 1.0], 1e-6));
        assert!(!is_stable(&[1.6, 0.5], 1e-6)); // |c1| > 1 + c2
        assert!(is_stable(&[1.4, 0.5], 1e-6));
        assert!(!is_stable(&[-2.0, 1.0], 1e-6)); // (1 - z^-1)^2
        assert!(is_stable(&[], 1e-6));
        // Order 3: (1 - 0.5 z^-1)(1 + 0.9 z^-1)(1 - 1.1 z^-1) is unstable.
        assert!(!is_stable(&[-0.7, -0.89, 0.495], 1e-6));
        assert!(is_stable(&[-0.7 * 0.5, 0.1, 0.02], 1e-6));
    }

    #[test]
    fn reflection_moves_roots_inside() {
        // Roots 2 and 0.5: reflecting 2 gives a double root at 0.5.
        let c = [-2.5, 1.0];
        let stable = stabilise(&c, 1e-6).unwrap();
        assert!(
            (stable[0] + 1.0).abs() < 1e-12 && (stable[1] - 0.25).abs() < 1e-12,
            "{stable:?}"
        );
        // Complex pair of modulus 1.25 goes to modulus 0.8.
        let c = [-2.0 * 1.25 * 0.6, 1.25 * 1.25];
        let stable = stabilise(&c, 1e-6).unwrap();
        assert!((stable[1] - 0.64).abs() < 1e-12, "{stable:?}");
        assert!((stable[0] + 2.0 * 0.8 * 0.6).abs() < 1e-12, "{stable:?}");
        // Roots on the unit circle cannot be reflected inside.
        let err = stabilise(&[-2.0, 1.0], 1e-6).unwrap_err();
        assert!((err - 1.0).abs() < 1e-6, "{err}");
        assert!(stabilise(&[f64::NAN, 0.0], 1e-6).is_err());
    }
}
