//! Steady-state trim (turbine-model.md §5 "Initialise"): a damped Newton solve of the process
//! equilibrium `W_in = W_c`, `W_c + W_f = W_t`, the combustor energy balance and `W_t = W_ex`, with
//! the heat soak settled (`T_m = T_t,exp`), for given inputs or with the inputs partly free and
//! pinned by targets on `P_e` and/or `T_ot`; plus [`Plant::trim_load`], which applies the IGV
//! isotherm logic of §4 to a load set-point (table 3.3). Non-convergence is a typed error.

use nalgebra::{DMatrix, DVector};

use crate::error::{Result, TurbineError, check_finite_input};
use crate::plant::{Algebraic, Exogenous, Model, Operating, Plant, PlantState};
use crate::sensors::Sensors;
use crate::shaft::Connection;

/// Newton iteration limit.
const MAX_ITERATIONS: usize = 100;
/// Convergence threshold on the infinity norm of the scaled residual.
const TOLERANCE: f64 = 1e-12;

/// What the trim holds fixed and what it solves for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TrimProblem {
    /// Both inputs given: solve the process states only.
    Inputs {
        /// IGV angle (deg).
        igv_deg: f64,
        /// Fuel flow (kg/s).
        m_f_kg_s: f64,
    },
    /// IGV given, fuel free, `P_e` pinned.
    PowerAtIgv {
        /// IGV angle (deg).
        igv_deg: f64,
        /// Electrical power target (W).
        p_e_w: f64,
    },
    /// Both inputs free, `P_e` and `T_ot` pinned (the isotherm of §4).
    PowerOnIsotherm {
        /// Electrical power target (W).
        p_e_w: f64,
        /// Exhaust temperature target (K).
        t_ot_k: f64,
    },
    /// IGV given, fuel free, `T_ot` pinned (e.g. the end of the isotherm at minimum IGV).
    ExhaustTemperatureAtIgv {
        /// IGV angle (deg).
        igv_deg: f64,
        /// Exhaust temperature target (K).
        t_ot_k: f64,
    },
}

/// Starting point of the Newton iteration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrimGuess {
    /// Compressor-inlet pressure (Pa).
    pub p_ic_pa: f64,
    /// Compressor-discharge pressure (Pa).
    pub p_oc_pa: f64,
    /// Turbine inlet temperature (K).
    pub t_3_k: f64,
    /// Exhaust plenum pressure (Pa).
    pub p_ot_pa: f64,
    /// IGV angle (deg), used when the IGV is free.
    pub igv_deg: f64,
    /// Fuel flow (kg/s), used when the fuel is free.
    pub m_f_kg_s: f64,
}

/// A converged steady operating point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SteadyState {
    /// IGV angle (deg).
    pub igv_deg: f64,
    /// Fuel flow (kg/s).
    pub m_f_kg_s: f64,
    /// Full state with actuators and sensors at rest.
    pub state: PlantState,
    /// Algebraic quantities at the point.
    pub point: Algebraic,
    /// Newton iterations used.
    pub iterations: usize,
    /// Infinity norm of the final scaled residual.
    pub residual: f64,
}

impl TrimGuess {
    /// A generic cold start, independent of the load: mid-range pressures and temperature.
    #[must_use]
    pub fn cold(plant: &Plant, exo: &Exogenous) -> Self {
        Self::cold_for(plant.model(), exo)
    }

    /// [`TrimGuess::cold`] for the model alone.
    pub(crate) fn cold_for(model: &Model, exo: &Exogenous) -> Self {
        let spec = &model.spec;
        let c = &model.calibration;
        Self {
            p_ic_pa: exo.p_amb_pa - 500.0,
            p_oc_pa: 0.75 * c.p_oc0_pa * exo.p_amb_pa / spec.p_amb_pa,
            t_3_k: 1100.0,
            p_ot_pa: exo.p_amb_pa + 1500.0,
            igv_deg: 0.5 * (spec.igv_min_load_deg + spec.igv_open_deg),
            m_f_kg_s: 0.6 * c.m_f0_kg_s,
        }
    }

    /// A warm start from a converged point.
    #[must_use]
    pub fn from_steady(steady: &SteadyState) -> Self {
        Self {
            p_ic_pa: steady.point.p_ic_pa,
            p_oc_pa: steady.point.p_oc_pa,
            t_3_k: steady.point.t_3_k,
            p_ot_pa: steady.point.p_ot_pa,
            igv_deg: steady.igv_deg,
            m_f_kg_s: steady.m_f_kg_s,
        }
    }
}

impl Plant {
    /// Steady state for given inputs from a cold guess (grid-connected).
    ///
    /// # Errors
    /// [`TurbineError::InvalidInput`] for invalid inputs, [`TurbineError::TrimNotConverged`].
    pub fn trim(&self, igv_deg: f64, m_f_kg_s: f64, exo: &Exogenous) -> Result<SteadyState> {
        self.model().trim(igv_deg, m_f_kg_s, exo)
    }

    /// Steady state for the load set-point `load_pu` (p.u. of base power, in `[0, 1]`) with the
    /// IGV schedule of §4: IGV at its minimum loaded angle while `T_ot` stays below the isotherm,
    /// otherwise on the isotherm `T_ot = T_iso` with the IGV opening up to fully open at base load.
    /// Starts from a cold guess.
    ///
    /// # Errors
    /// [`TurbineError::LoadOutOfRange`], [`TurbineError::TrimNotConverged`].
    pub fn trim_load(&self, load_pu: f64, exo: &Exogenous) -> Result<SteadyState> {
        self.model().trim_load(load_pu, exo)
    }

    /// Damped Newton solve of `problem` from `guess` (grid-connected, speed = grid speed).
    ///
    /// # Errors
    /// [`TurbineError::InvalidInput`] for non-finite or out-of-range inputs/targets,
    /// [`TurbineError::TrimNotConverged`] if the scaled residual does not fall below 1e-12.
    pub fn trim_with(
        &self,
        problem: &TrimProblem,
        guess: &TrimGuess,
        exo: &Exogenous,
    ) -> Result<SteadyState> {
        self.model().trim_with(problem, guess, exo)
    }
}

impl Model {
    /// Steady state for given inputs from a cold guess (grid-connected).
    ///
    /// # Errors
    /// [`TurbineError::InvalidInput`] for invalid inputs, [`TurbineError::TrimNotConverged`].
    pub(crate) fn trim(&self, igv_deg: f64, m_f_kg_s: f64, exo: &Exogenous) -> Result<SteadyState> {
        let problem = TrimProblem::Inputs { igv_deg, m_f_kg_s };
        self.trim_with(&problem, &TrimGuess::cold_for(self, exo), exo)
    }

    /// Steady state for the load set-point `load_pu` (p.u. of base power, in `[0, 1]`) with the
    /// IGV schedule of §4: IGV at its minimum loaded angle while `T_ot` stays below the isotherm,
    /// otherwise on the isotherm `T_ot = T_iso` with the IGV opening up to fully open at base load.
    /// Starts from a cold guess.
    ///
    /// # Errors
    /// [`TurbineError::LoadOutOfRange`], [`TurbineError::TrimNotConverged`].
    pub(crate) fn trim_load(&self, load_pu: f64, exo: &Exogenous) -> Result<SteadyState> {
        if !(0.0..=1.0).contains(&load_pu) {
            return Err(TurbineError::LoadOutOfRange {
                load_pu,
                min_pu: 0.0,
                max_pu: 1.0,
            });
        }
        let spec = &self.spec;
        let p_e_w = load_pu * spec.base_p_e_w;
        let t_iso = self.isotherm_k();
        let cold = TrimGuess::cold_for(self, exo);
        let at_min = self.trim_with(
            &TrimProblem::PowerAtIgv {
                igv_deg: spec.igv_min_load_deg,
                p_e_w,
            },
            &cold,
            exo,
        );
        let guess = match &at_min {
            Ok(steady) if steady.point.heat_soak.t_ot_k <= t_iso => return at_min,
            Ok(steady) => TrimGuess::from_steady(steady),
            Err(_) => cold,
        };
        let iso = self.trim_with(
            &TrimProblem::PowerOnIsotherm {
                p_e_w,
                t_ot_k: t_iso,
            },
            &guess,
            exo,
        )?;
        if iso.igv_deg <= spec.igv_open_deg {
            return Ok(iso);
        }
        // Beyond the end of the isotherm: IGV fully open, exhaust temperature above T_iso.
        self.trim_with(
            &TrimProblem::PowerAtIgv {
                igv_deg: spec.igv_open_deg,
                p_e_w,
            },
            &TrimGuess::from_steady(&iso),
            exo,
        )
    }

    /// Damped Newton solve of `problem` from `guess` (grid-connected, speed = grid speed).
    ///
    /// # Errors
    /// [`TurbineError::InvalidInput`] for non-finite or out-of-range inputs/targets,
    /// [`TurbineError::TrimNotConverged`] if the scaled residual does not fall below 1e-12.
    pub(crate) fn trim_with(
        &self,
        problem: &TrimProblem,
        guess: &TrimGuess,
        exo: &Exogenous,
    ) -> Result<SteadyState> {
        exo.validate()?;
        self.check_problem(problem)?;
        let scales = Scales::new(self, exo);
        let mut z = scales.unknowns(problem, guess);
        let mut r = self.residual(problem, &scales, exo, &z);
        let mut norm = inf_norm(&r);
        let mut iterations = 0;
        while !(norm < TOLERANCE) {
            if iterations == MAX_ITERATIONS || !norm.is_finite() {
                return Err(TurbineError::TrimNotConverged {
                    iterations,
                    residual: norm,
                });
            }
            iterations += 1;
            let dz = self.newton_step(problem, &scales, exo, &z, &r);
            let Some((z_new, r_new, norm_new)) =
                dz.and_then(|dz| self.backtrack(problem, &scales, exo, &z, &dz, norm))
            else {
                return Err(TurbineError::TrimNotConverged {
                    iterations,
                    residual: norm,
                });
            };
            (z, r, norm) = (z_new, r_new, norm_new);
        }
        let (p_ic, p_oc, t_3, p_ot, igv_deg, m_f_kg_s) = scales.physical(problem, &z);
        let m_b = self.combustor.mass(p_oc, t_3);
        let unknowns = [p_ic, p_oc, t_3, p_ot, igv_deg, m_f_kg_s];
        let t_m = self.steady_algebraic(exo, unknowns, None).expander.t_exp_k;
        let point = self.steady_algebraic(exo, unknowns, Some(t_m));
        let state = PlantState {
            p_ic_pa: p_ic,
            m_b_kg: m_b,
            t_3_k: t_3,
            p_ot_pa: p_ot,
            t_m_k: t_m,
            igv_deg,
            z_v_kg_s: m_f_kg_s,
            w_f_kg_s: m_f_kg_s,
            sensors: Sensors::steady(&point.process_outputs()),
            speed_pu: exo.grid_speed_pu,
        };
        Ok(SteadyState {
            igv_deg,
            m_f_kg_s,
            state,
            point,
            iterations,
            residual: norm,
        })
    }

    /// The Newton step `dz = -J^-1 r` with a central-difference Jacobian in the scaled
    /// unknowns; `None` if the Jacobian is singular.
    fn newton_step(
        &self,
        problem: &TrimProblem,
        scales: &Scales,
        exo: &Exogenous,
        z: &[f64],
        r: &[f64],
    ) -> Option<DVector<f64>> {
        let n = z.len();
        let step = 1e-6;
        let mut jac = DMatrix::<f64>::zeros(n, n);
        for j in 0..n {
            let mut zp = z.to_vec();
            zp[j] += step;
            let mut zm = z.to_vec();
            zm[j] -= step;
            let rp = self.residual(problem, scales, exo, &zp);
            let rm = self.residual(problem, scales, exo, &zm);
            for i in 0..n {
                jac[(i, j)] = (rp[i] - rm[i]) / (2.0 * step);
            }
        }
        let rhs = DVector::from_iterator(n, r.iter().map(|v| -v));
        jac.lu().solve(&rhs)
    }

    /// Backtracking on the residual norm along `dz`, within physical bounds: the accepted
    /// unknowns, their residual and its norm, or `None` if 40 halvings do not decrease it.
    fn backtrack(
        &self,
        problem: &TrimProblem,
        scales: &Scales,
        exo: &Exogenous,
        z: &[f64],
        dz: &DVector<f64>,
        norm: f64,
    ) -> Option<(Vec<f64>, Vec<f64>, f64)> {
        let mut lambda = 1.0;
        for _ in 0..40 {
            let mut trial: Vec<f64> = z
                .iter()
                .zip(dz.iter())
                .map(|(a, d)| a + lambda * d)
                .collect();
            scales.clamp(self, problem, &mut trial);
            let r_trial = self.residual(problem, scales, exo, &trial);
            let norm_trial = inf_norm(&r_trial);
            if norm_trial < norm || norm_trial < TOLERANCE {
                return Some((trial, r_trial, norm_trial));
            }
            lambda *= 0.5;
        }
        None
    }

    fn check_problem(&self, problem: &TrimProblem) -> Result<()> {
        let spec = &self.spec;
        let check_igv = |igv_deg: f64| -> Result<()> {
            check_finite_input("igv_deg", igv_deg)?;
            if !(spec.igv_min_deg..=spec.igv_max_deg).contains(&igv_deg) {
                return Err(TurbineError::InvalidInput {
                    name: "igv_deg",
                    value: igv_deg,
                    reason: "outside the IGV mechanical range",
                });
            }
            Ok(())
        };
        match *problem {
            TrimProblem::Inputs { igv_deg, m_f_kg_s } => {
                check_igv(igv_deg)?;
                check_finite_input("m_f_kg_s", m_f_kg_s)?;
                if !(m_f_kg_s > 0.0) {
                    return Err(TurbineError::InvalidInput {
                        name: "m_f_kg_s",
                        value: m_f_kg_s,
                        reason: "must be > 0 for a steady state",
                    });
                }
                Ok(())
            }
            TrimProblem::PowerAtIgv { igv_deg, p_e_w } => {
                check_igv(igv_deg)?;
                check_finite_input("p_e_w", p_e_w)
            }
            TrimProblem::PowerOnIsotherm { p_e_w, t_ot_k } => {
                check_finite_input("p_e_w", p_e_w)?;
                check_finite_input("t_ot_k", t_ot_k)
            }
            TrimProblem::ExhaustTemperatureAtIgv { igv_deg, t_ot_k } => {
                check_igv(igv_deg)?;
                check_finite_input("t_ot_k", t_ot_k)
            }
        }
    }

    /// Algebraic quantities (grid-connected) for `[p_ic, p_oc, T_3, p_ot, igv, m_f]`; `t_m_k = None`
    /// settles the heat soak.
    fn steady_algebraic(
        &self,
        exo: &Exogenous,
        unknowns: [f64; 6],
        t_m_k: Option<f64>,
    ) -> Algebraic {
        let [p_ic, p_oc, t_3, p_ot, igv_deg, m_f] = unknowns;
        let ctx = self.context(exo, Connection::Grid);
        let m_b = self.combustor.mass(p_oc, t_3);
        self.algebraic_exact(
            &ctx,
            &Operating {
                p_ic_pa: p_ic,
                m_b_kg: m_b,
                t_3_k: t_3,
                p_ot_pa: p_ot,
                t_m_k,
                igv_deg,
                w_f_kg_s: m_f,
                speed_pu: exo.grid_speed_pu,
            },
        )
    }

    /// Scaled steady residual for the scaled unknowns `z`.
    fn residual(
        &self,
        problem: &TrimProblem,
        scales: &Scales,
        exo: &Exogenous,
        z: &[f64],
    ) -> Vec<f64> {
        let (p_ic, p_oc, t_3, p_ot, igv_deg, m_f) = scales.physical(problem, z);
        let alg = self.steady_algebraic(exo, [p_ic, p_oc, t_3, p_ot, igv_deg, m_f], None);
        let w_c = alg.compressor.w_c_kg_s;
        let w_t = alg.expander.w_t_kg_s;
        let energy = w_c * self.combustor.air.enthalpy(alg.compressor.t_oc_k)
            + self
                .combustor
                .heat_per_kg_fuel(exo.lhv_mult, exo.eta_b_mult)
                * m_f
            - w_t * self.combustor.gas.enthalpy(t_3);
        let mut r = vec![
            (alg.w_in_kg_s - w_c) / scales.flow,
            (w_c + m_f - w_t) / scales.flow,
            energy / scales.enthalpy_flow,
            (w_t - alg.w_ex_kg_s) / scales.flow,
        ];
        match *problem {
            TrimProblem::Inputs { .. } => {}
            TrimProblem::PowerAtIgv { p_e_w, .. } => {
                r.push((alg.shaft.p_e_w - p_e_w) / scales.power)
            }
            TrimProblem::PowerOnIsotherm { p_e_w, t_ot_k } => {
                r.push((alg.shaft.p_e_w - p_e_w) / scales.power);
                r.push((alg.heat_soak.t_ot_k - t_ot_k) / scales.temperature);
            }
            TrimProblem::ExhaustTemperatureAtIgv { t_ot_k, .. } => {
                r.push((alg.heat_soak.t_ot_k - t_ot_k) / scales.temperature);
            }
        }
        r
    }
}

/// Scaling of unknowns and residuals to order one.
struct Scales {
    p_amb: f64,
    p_oc: f64,
    t_3: f64,
    igv: f64,
    m_f: f64,
    flow: f64,
    enthalpy_flow: f64,
    power: f64,
    temperature: f64,
}

impl Scales {
    fn new(model: &Model, exo: &Exogenous) -> Self {
        let c = &model.calibration;
        let spec = &model.spec;
        Self {
            p_amb: exo.p_amb_pa,
            p_oc: c.p_oc0_pa,
            t_3: c.t_30_k,
            igv: spec.igv_open_deg,
            m_f: c.m_f0_kg_s,
            flow: c.w_c0_kg_s,
            enthalpy_flow: c.w_t0_kg_s * c.cp_gas_j_kgk * c.t_30_k,
            power: spec.base_p_e_w,
            temperature: spec.base_t_ot_k,
        }
    }

    fn unknowns(&self, problem: &TrimProblem, g: &TrimGuess) -> Vec<f64> {
        let mut z = vec![
            g.p_ic_pa / self.p_amb,
            g.p_oc_pa / self.p_oc,
            g.t_3_k / self.t_3,
            g.p_ot_pa / self.p_amb,
        ];
        match problem {
            TrimProblem::Inputs { .. } => {}
            TrimProblem::PowerAtIgv { .. } | TrimProblem::ExhaustTemperatureAtIgv { .. } => {
                z.push(g.m_f_kg_s / self.m_f);
            }
            TrimProblem::PowerOnIsotherm { .. } => {
                z.push(g.igv_deg / self.igv);
                z.push(g.m_f_kg_s / self.m_f);
            }
        }
        z
    }

    /// `(p_ic, p_oc, T_3, p_ot, igv, m_f)` from the scaled unknowns.
    fn physical(&self, problem: &TrimProblem, z: &[f64]) -> (f64, f64, f64, f64, f64, f64) {
        let get = |i: usize| z.get(i).copied().unwrap_or(f64::NAN);
        let (igv, m_f) = match *problem {
            TrimProblem::Inputs { igv_deg, m_f_kg_s } => (igv_deg, m_f_kg_s),
            TrimProblem::PowerAtIgv { igv_deg, .. }
            | TrimProblem::ExhaustTemperatureAtIgv { igv_deg, .. } => (igv_deg, get(4) * self.m_f),
            TrimProblem::PowerOnIsotherm { .. } => (get(4) * self.igv, get(5) * self.m_f),
        };
        (
            get(0) * self.p_amb,
            get(1) * self.p_oc,
            get(2) * self.t_3,
            get(3) * self.p_amb,
            igv,
            m_f,
        )
    }

    /// Keeps a Newton trial inside the physical domain (below surge, positive flows).
    fn clamp(&self, plant: &Model, problem: &TrimProblem, z: &mut [f64]) {
        let spec = &plant.spec;
        if let Some(v) = z.get_mut(0) {
            *v = v.clamp(0.7, 1.0 - 1.0 / self.p_amb);
        }
        if let Some(v) = z.get_mut(2) {
            *v = v.clamp(400.0 / self.t_3, 3000.0 / self.t_3);
        }
        if let Some(v) = z.get_mut(3) {
            *v = v.clamp(1.0 + 1.0 / self.p_amb, 1.5);
        }
        let (i_igv, i_mf) = match problem {
            TrimProblem::Inputs { .. } => (None, None),
            TrimProblem::PowerAtIgv { .. } | TrimProblem::ExhaustTemperatureAtIgv { .. } => {
                (None, Some(4))
            }
            TrimProblem::PowerOnIsotherm { .. } => (Some(4), Some(5)),
        };
        if let Some(v) = i_igv.and_then(|i| z.get_mut(i)) {
            *v = v.clamp(spec.igv_min_deg / self.igv, spec.igv_max_deg / self.igv);
        }
        if let Some(v) = i_mf.and_then(|i| z.get_mut(i)) {
            *v = v.clamp(1e-3, 3.0);
        }
        // Pressure ratio between 1.05 and just below the surge line of the current IGV angle.
        let (p_ic, _, _, _, igv, _) = self.physical(problem, z);
        let cond = plant.compressor.conditions(spec.t_amb_k, 1.0, 1.0, 1.0);
        let f_a = 1.0 - plant.compressor.k_a_per_deg * (plant.compressor.igv_open_deg - igv);
        let pr_s = 1.0 + cond.pr_s_scale * f_a.max(1e-3).powf(plant.compressor.c_a);
        if let Some(v) = z.get_mut(1) {
            let lo = 1.05 * p_ic / self.p_oc;
            let hi = (1.0 + 0.9999 * (pr_s - 1.0)) * p_ic / self.p_oc;
            *v = v.clamp(lo, hi.max(lo));
        }
    }
}

fn inf_norm(r: &[f64]) -> f64 {
    r.iter().fold(0.0_f64, |acc, v| {
        if v.is_nan() {
            f64::NAN
        } else {
            acc.max(v.abs())
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::PlantSpec;

    #[test]
    fn base_inputs_trim_to_the_base_point() {
        let plant = Plant::new(PlantSpec::nominal()).unwrap();
        let exo = Exogenous::nominal(plant.spec());
        let c = plant.calibration();
        let steady = plant.trim(84.0, c.m_f0_kg_s, &exo).unwrap();
        assert!((steady.point.p_oc_pa / c.p_oc0_pa - 1.0).abs() < 1e-9);
        assert!((steady.point.shaft.p_e_w / 41.89e6 - 1.0).abs() < 1e-9);
        assert!((steady.point.heat_soak.t_ot_k - 819.15).abs() < 1e-7);
    }

    #[test]
    fn invalid_inputs_are_typed_errors() {
        let plant = Plant::new(PlantSpec::nominal()).unwrap();
        let exo = Exogenous::nominal(plant.spec());
        assert!(matches!(
            plant.trim(f64::NAN, 2.0, &exo),
            Err(TurbineError::InvalidInput { .. })
        ));
        assert!(matches!(
            plant.trim(90.0, 2.0, &exo),
            Err(TurbineError::InvalidInput { .. })
        ));
        assert!(matches!(
            plant.trim(84.0, -1.0, &exo),
            Err(TurbineError::InvalidInput { .. })
        ));
        assert!(matches!(
            plant.trim_load(1.2, &exo),
            Err(TurbineError::LoadOutOfRange { .. })
        ));
    }

    #[test]
    fn infeasible_target_is_a_typed_non_convergence() {
        let plant = Plant::new(PlantSpec::nominal()).unwrap();
        let exo = Exogenous::nominal(plant.spec());
        // Three times base power with the IGV at its minimum loaded angle does not exist.
        let problem = TrimProblem::PowerAtIgv {
            igv_deg: 57.0,
            p_e_w: 3.0 * 41.89e6,
        };
        let result = plant.trim_with(&problem, &TrimGuess::cold(&plant, &exo), &exo);
        assert!(
            matches!(result, Err(TurbineError::TrimNotConverged { residual, .. }) if residual > 1e-12),
            "{result:?}"
        );
    }
}
