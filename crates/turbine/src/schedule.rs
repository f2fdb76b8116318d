//! Open-loop load schedule of turbine-model.md §4a: the IGV angle `a*(L)` and fuel flow `M_f*(L)`
//! that hold the load set-point `L` at ISO conditions with the IGV isotherm logic (IGV at its
//! minimum loaded angle below the end of the isotherm, `T_ot = T_iso` above it, table 3.3),
//! computed by the trim at construction on a grid of loads and interpolated by monotone PCHIP
//! separately on each side of the isotherm knee (so the kink of `a*(L)` is kept).

use crate::error::Result;
use crate::plant::{Exogenous, Model, Plant};
use crate::steady_state::{TrimGuess, TrimProblem};

/// Spacing of the schedule nodes (p.u. of base load).
const NODE_SPACING_PU: f64 = 0.025;

/// Scheduled inputs for one load set-point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScheduledInputs {
    /// IGV command `a*(L)` (deg).
    pub igv_deg: f64,
    /// Fuel command `M_f*(L)` (kg/s).
    pub m_f_kg_s: f64,
}

/// The tabulated schedule with its PCHIP interpolants.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadSchedule {
    loads_pu: Vec<f64>,
    igv_deg: Vec<f64>,
    m_f_kg_s: Vec<f64>,
    igv_slopes: Vec<f64>,
    m_f_slopes: Vec<f64>,
    knee_idx: usize,
    knee_load_pu: f64,
}

impl LoadSchedule {
    /// Trims the schedule nodes of `plant` at the nominal (base-data) ambient (the schedule
    /// that [`Plant::new`] computes and [`Plant::schedule`] returns).
    ///
    /// # Errors
    /// A trim error if a node does not converge.
    pub fn new(plant: &Plant) -> Result<Self> {
        Self::from_model(plant.model())
    }

    /// Trims the schedule nodes of `plant` at the nominal (base-data) ambient. The nodes span
    /// `[0, 1]` (a 0.025 p.u. grid with the isotherm knee inserted), so there are
    /// always at least two.
    pub(crate) fn from_model(plant: &Model) -> Result<Self> {
        let spec = &plant.spec;
        let exo = Exogenous::nominal(spec);
        let t_iso = plant.isotherm_k();
        let p_base = spec.base_p_e_w;
        // End of the isotherm: minimum loaded IGV angle with T_ot = T_iso.
        let knee = plant.trim_with(
            &TrimProblem::ExhaustTemperatureAtIgv {
                igv_deg: spec.igv_min_load_deg,
                t_ot_k: t_iso,
            },
            &TrimGuess::cold_for(plant, &exo),
            &exo,
        )?;
        let knee_load = (knee.point.shaft.p_e_w / p_base).clamp(0.0, 1.0);
        let n_nodes = (1.0 / NODE_SPACING_PU).round() as usize;
        let grid: Vec<f64> = (0..=n_nodes).map(|i| i as f64 * NODE_SPACING_PU).collect();
        let mut loads: Vec<f64> = grid
            .iter()
            .copied()
            .filter(|l| *l < knee_load - 1e-6)
            .collect();
        let knee_idx = loads.len();
        loads.push(knee_load);
        loads.extend(grid.iter().copied().filter(|l| *l > knee_load + 1e-6));
        let mut igv = Vec::with_capacity(loads.len());
        let mut m_f = Vec::with_capacity(loads.len());
        // Walk down from the knee and up from the knee with warm starts.
        let mut nodes = vec![(0.0, 0.0); loads.len()];
        nodes[knee_idx] = (knee.igv_deg, knee.m_f_kg_s);
        let mut guess = TrimGuess::from_steady(&knee);
        for i in (0..knee_idx).rev() {
            let problem = TrimProblem::PowerAtIgv {
                igv_deg: spec.igv_min_load_deg,
                p_e_w: loads[i] * p_base,
            };
            let steady = plant.trim_with(&problem, &guess, &exo)?;
            nodes[i] = (steady.igv_deg, steady.m_f_kg_s);
            guess = TrimGuess::from_steady(&steady);
        }
        let mut guess = TrimGuess::from_steady(&knee);
        for i in knee_idx + 1..loads.len() {
            let problem = TrimProblem::PowerOnIsotherm {
                p_e_w: loads[i] * p_base,
                t_ot_k: t_iso,
            };
            let steady = plant.trim_with(&problem, &guess, &exo)?;
            nodes[i] = (steady.igv_deg.min(spec.igv_open_deg), steady.m_f_kg_s);
            guess = TrimGuess::from_steady(&steady);
        }
        for (a, f) in nodes {
            igv.push(a);
            m_f.push(f);
        }
        let igv_slopes = pchip_slopes_split(&loads, &igv, knee_idx);
        let m_f_slopes = pchip_slopes_split(&loads, &m_f, knee_idx);
        debug_assert!(loads.len() >= 2 && loads[0] == 0.0 && loads[loads.len() - 1] == 1.0);
        Ok(Self {
            loads_pu: loads,
            igv_deg: igv,
            m_f_kg_s: m_f,
            igv_slopes,
            m_f_slopes,
            knee_idx,
            knee_load_pu: knee_load,
        })
    }

    /// Load (p.u.) at the end of the isotherm, where the IGV reaches its minimum loaded angle.
    #[must_use]
    pub fn knee_load_pu(&self) -> f64 {
        self.knee_load_pu
    }

    /// The tabulated nodes `(L, a*, M_f*)`.
    pub fn nodes(&self) -> impl Iterator<Item = (f64, f64, f64)> + '_ {
        self.loads_pu
            .iter()
            .zip(&self.igv_deg)
            .zip(&self.m_f_kg_s)
            .map(|((l, a), f)| (*l, *a, *f))
    }

    /// Scheduled inputs for `load_pu`, clamped to the tabulated range `[0, 1]` (a NaN load, which
    /// a validated [`crate::LoadProgramme`] never holds, gives NaN inputs).
    #[must_use]
    pub fn inputs(&self, load_pu: f64) -> ScheduledInputs {
        let l = load_pu.clamp(0.0, 1.0);
        // The interval [x_i, x_{i+1}] holding l; there are at least two nodes (see `from_model`).
        let last_interval = self.loads_pu.len().saturating_sub(2);
        let i = self
            .loads_pu
            .partition_point(|x| *x <= l)
            .saturating_sub(1)
            .min(last_interval);
        ScheduledInputs {
            igv_deg: hermite(
                &self.loads_pu,
                &self.igv_deg,
                &self.igv_slopes,
                self.knee_idx,
                i,
                l,
            ),
            m_f_kg_s: hermite(
                &self.loads_pu,
                &self.m_f_kg_s,
                &self.m_f_slopes,
                self.knee_idx,
                i,
                l,
            ),
        }
    }
}

/// Cubic Hermite evaluation on interval `i`; the knee node carries one slope per side.
fn hermite(x: &[f64], y: &[f64], slopes: &[f64], knee_idx: usize, i: usize, xq: f64) -> f64 {
    let h = x[i + 1] - x[i];
    let t = (xq - x[i]) / h;
    // slopes has n + 1 entries: index knee_idx is the left-side slope at the knee, knee_idx + 1
    // the right-side slope; nodes after the knee are shifted by one.
    let slope_at = |node: usize, right_side: bool| {
        if node < knee_idx || (node == knee_idx && !right_side) {
            slopes[node]
        } else {
            slopes[node + 1]
        }
    };
    let d0 = slope_at(i, true);
    let d1 = slope_at(i + 1, false);
    let t2 = t * t;
    let t3 = t2 * t;
    (2.0 * t3 - 3.0 * t2 + 1.0) * y[i]
        + (t3 - 2.0 * t2 + t) * h * d0
        + (-2.0 * t3 + 3.0 * t2) * y[i + 1]
        + (t3 - t2) * h * d1
}

/// PCHIP (Fritsch-Carlson) slopes on `[0, knee]` and `[knee, n)` separately.
fn pchip_slopes_split(x: &[f64], y: &[f64], knee_idx: usize) -> Vec<f64> {
    let mut left = pchip_slopes(&x[..=knee_idx], &y[..=knee_idx]);
    let right = pchip_slopes(&x[knee_idx..], &y[knee_idx..]);
    left.extend(right);
    left
}

/// Monotone piecewise-cubic slopes (Fritsch-Carlson with the three-point end formula).
fn pchip_slopes(x: &[f64], y: &[f64]) -> Vec<f64> {
    let n = x.len();
    if n < 2 {
        return vec![0.0; n];
    }
    let h: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
    let delta: Vec<f64> = (0..n - 1).map(|i| (y[i + 1] - y[i]) / h[i]).collect();
    if n == 2 {
        return vec![delta[0]; 2];
    }
    let mut d = vec![0.0; n];
    for i in 1..n - 1 {
        if delta[i - 1] * delta[i] > 0.0 {
            let w1 = 2.0 * h[i] + h[i - 1];
            let w2 = h[i] + 2.0 * h[i - 1];
            d[i] = (w1 + w2) / (w1 / delta[i - 1] + w2 / delta[i]);
        }
    }
    let end = |h0: f64, h1: f64, d0: f64, d1: f64| {
        let s = ((2.0 * h0 + h1) * d0 - h0 * d1) / (h0 + h1);
        if s * d0 <= 0.0 {
            0.0
        } else if d0 * d1 <= 0.0 && s.abs() > 3.0 * d0.abs() {
            3.0 * d0
        } else {
            s
        }
    };
    d[0] = end(h[0], h[1], delta[0], delta[1]);
    d[n - 1] = end(h[n - 2], h[n - 3], delta[n - 2], delta[n - 3]);
    d
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pchip_reproduces_nodes_and_is_monotone() {
        let x = [0.0, 1.0, 2.0, 3.0, 4.0];
        let y = [0.0, 1.0, 1.0, 3.0, 10.0];
        let slopes = pchip_slopes_split(&x, &y, 2);
        for i in 0..4 {
            assert!((hermite(&x, &y, &slopes, 2, i, x[i]) - y[i]).abs() < 1e-12);
            let mut prev = y[i];
            for k in 1..=20 {
                let v = hermite(&x, &y, &slopes, 2, i, x[i] + k as f64 / 20.0);
                assert!(v >= prev - 1e-12);
                prev = v;
            }
        }
    }
}
