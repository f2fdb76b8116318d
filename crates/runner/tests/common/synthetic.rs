//! A synthetic 1-input, 2-output first-order ARMAX plant for the measured-data tests, written as
//! CSV with custom column names, and the COLUMNS.toml that maps it.

use std::path::Path;

use rand::{RngExt as _, SeedableRng as _};
use rand_chacha::ChaCha8Rng;

/// The synthetic plant: per output `k`, `y_k(t) + a_k y_k(t-1) = b_k u(t-1) + e_k(t) + c_k e_k(t-1)`
/// around the offsets `Y0`, `u` a random telegraph signal of amplitude 1 around `U0`.
pub(crate) const A: [f64; 2] = [-0.8, -0.6];
pub(crate) const B: [f64; 2] = [0.5, -1.0];
pub(crate) const C: [f64; 2] = [0.3, -0.4];
pub(crate) const SIGMA: [f64; 2] = [0.2, 0.3];
pub(crate) const U0: f64 = 10.0;
pub(crate) const Y0: [f64; 2] = [50.0, 20.0];
pub(crate) const SAMPLE_SECS: f64 = 0.5;

/// An actuator bias: `(onset sample, value added to the input)`.
pub(crate) type Actuator = Option<(usize, f64)>;

/// A sensor bias: `(output, onset sample, value added to its measurement)`.
pub(crate) type Sensor = Option<(usize, usize, f64)>;

/// `n` samples of the synthetic plant: the measured input and outputs. `actuator` adds its value
/// to the input the plant sees from its onset sample, `sensor` to the measurement of an output.
pub(crate) fn synthetic(
    n: usize,
    seed: u64,
    actuator: Actuator,
    sensor: Sensor,
) -> (Vec<f64>, [Vec<f64>; 2]) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut normal = move || {
        let (u1, u2): (f64, f64) = (1.0 - rng.random::<f64>(), rng.random::<f64>());
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    };
    let mut level = 1.0;
    let mut u = Vec::with_capacity(n);
    let mut plant_u = Vec::with_capacity(n);
    for t in 0..n {
        if normal() > 0.84 {
            level = -level;
        }
        u.push(U0 + level);
        let bias = actuator
            .filter(|(onset, _)| t >= *onset)
            .map_or(0.0, |f| f.1);
        plant_u.push(level + bias);
    }
    let ys = std::array::from_fn(|k| {
        let mut y = vec![0.0; n];
        let mut e_prev = 0.0;
        for t in 1..n {
            let e = SIGMA[k] * normal();
            y[t] = -A[k] * y[t - 1] + B[k] * plant_u[t - 1] + e + C[k] * e_prev;
            e_prev = e;
        }
        y.iter()
            .enumerate()
            .map(|(t, v)| {
                let bias = sensor
                    .filter(|(out, onset, _)| *out == k && t >= *onset)
                    .map_or(0.0, |f| f.2);
                Y0[k] + v + bias
            })
            .collect()
    });
    (u, ys)
}

/// Writes a synthetic record with custom column names, the columns in another order than the
/// mapping and an unmapped column.
pub(crate) fn write_synthetic(path: &Path, u: &[f64], y: &[Vec<f64>; 2]) {
    let mut writer = ::csv::Writer::from_path(path).unwrap();
    writer
        .write_record([
            "Outlet temp [K]",
            "t [s]",
            "note",
            "Valve position [%]",
            "Tank level [m]",
        ])
        .unwrap();
    for t in 0..u.len() {
        writer
            .write_record([
                y[1][t].to_string(),
                (t as f64 * SAMPLE_SECS).to_string(),
                "ok".to_owned(),
                u[t].to_string(),
                y[0][t].to_string(),
            ])
            .unwrap();
    }
    writer.flush().unwrap();
}

/// COLUMNS.toml of the synthetic records: one input, two outputs, a time column, one region,
/// order 1, `P_fa = 0.01`, a block bootstrap over windows of 300 s.
pub(crate) const SYNTHETIC_COLUMNS: &str = "schema_version = 1\nsample_secs = 0.5\ntime_column = \"t [s]\"\nseed = 3\n\
    [[inputs]]\ncolumn = \"Valve position [%]\"\nname = \"valve\"\nunit = \"%\"\n\
    [[outputs]]\ncolumn = \"Tank level [m]\"\nname = \"level\"\nunit = \"m\"\n\
    [[outputs]]\ncolumn = \"Outlet temp [K]\"\nname = \"temp\"\nunit = \"K\"\n\
    [clustering]\nregions = 1\nrestarts = 1\n\
    [identification]\norder = 1\narx_lags = 10\n\
    [observers]\ndirect = false\n\
    [thresholds]\nfalse_alarm_probability = 0.01\n\
    [calibration]\nmethod = \"block_bootstrap\"\nwindow_secs = 300.0\n";
