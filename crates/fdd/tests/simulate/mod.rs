//! Reference simulators shared by the realisation and residual-generator tests: the polynomial
//! recursion `Q(z) y = P(z) u + D_i(z) d` and the state-space recursion
//! `x(t+1) = A x + B u + E_i d (+ R1 f)`, `y = C x + F d (+ R2 f)`, both from zero prehistory.

use fdd::model::MimoArmax;
use fdd::observer::FaultDirections;
use fdd::realise::StateSpace;
use nalgebra::{DMatrix, DVector};

/// Row `t` of a record as a column vector.
pub(crate) fn row(mat: &DMatrix<f64>, t: usize) -> DVector<f64> {
    mat.row(t).transpose()
}

/// `Q(z) y = P(z) u + D_i(z) d` from zero prehistory.
pub(crate) fn simulate_polynomial(
    model: &MimoArmax,
    region: usize,
    u: &DMatrix<f64>,
    d: &DMatrix<f64>,
) -> DMatrix<f64> {
    let n_samples = u.nrows();
    let d_i = model.d(region).unwrap();
    let mut y = DMatrix::zeros(n_samples, model.n_outputs());
    for t in 0..n_samples {
        let mut y_t = row(d, t);
        for j in 1..=model.order() {
            if t >= j {
                y_t += &model.p()[j - 1] * row(u, t - j) + &d_i[j - 1] * row(d, t - j)
                    - &model.q()[j - 1] * row(&y, t - j);
            }
        }
        y.set_row(t, &y_t.transpose());
    }
    y
}

/// `x(t+1) = A x + B u + E_i d + R1 f`, `y = C x + F d + R2 f` from `x(0) = x0`.
pub(crate) fn simulate_state_space(
    sys: &StateSpace,
    region: usize,
    u: &DMatrix<f64>,
    d: &DMatrix<f64>,
    x0: &DVector<f64>,
    fault: Option<(&FaultDirections, &DMatrix<f64>)>,
) -> DMatrix<f64> {
    let mut x = x0.clone();
    let mut y = DMatrix::zeros(u.nrows(), sys.n_outputs());
    let e = sys.e(region).unwrap();
    for t in 0..u.nrows() {
        let mut y_t = sys.c() * &x + sys.f() * row(d, t);
        let mut x_next = sys.a() * &x + sys.b() * row(u, t) + e * row(d, t);
        if let Some((dirs, f)) = fault {
            y_t += dirs.r2() * row(f, t);
            x_next += dirs.r1() * row(f, t);
        }
        y.set_row(t, &y_t.transpose());
        x = x_next;
    }
    y
}
