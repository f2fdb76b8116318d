//! Approximate diagonal of the process Jacobian (turbine-model.md §1, §5): the linear parts
//! `L_i = d(dx_i/dt)/dx_i` that [`crate::Method::Exponential`] integrates exactly. They come in
//! closed form from the flow slopes at the current point, so they cost no extra right-hand side:
//!
//! - inlet plenum (eq. 1.1): `L = g_in (dW_in/dp_ic - dW_c/dp_ic)`, `g_in = gamma_a R_a T_amb / V_in`;
//! - exhaust plenum (eq. 1.3): `L = g_ex (dW_t/dp_ot - dW_ex/dp_ot)`, `g_ex = gamma_g R_g T_ot / V_ex`;
//! - combustor mass (eq. 1.2), through `p_oc = m_b R_g T_3 / V_b` and `p_3 ~ p_oc`:
//!   `L = [W_c PR w'(PR)/w - W_t/(1 - r^2)] / m_b`, `r = p_ot/p_3`;
//! - combustor temperature (eq. 1.2) at fixed `m_b`: `L = (dE/dT_3) / (m_b cv_g)` with the energy
//!   flow `E` differentiated through `W_c`, `T_oc` and `W_t` (`W_t ~ p_3 / sqrt(T_3)`,
//!   `p_3 ~ T_3`), the outflow enthalpy and the internal energy of the stored mass.
//!
//! The pressure loss of §2.4 and the efficiency changes along the speed line are left out: the
//! entries are within about 10 % of a finite-difference Jacobian at base load (-57, -31, -5.9,
//! -6.4 1/s), and the integrator is fourth-order for any `L`, so they only need to be close.

use crate::plant::{Algebraic, Context, Model};

/// The four diagonal entries (1/s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct DiagonalRates {
    /// `d(dp_ic/dt)/dp_ic`.
    pub(crate) p_ic: f64,
    /// `d(dm_b/dt)/dm_b`.
    pub(crate) m_b: f64,
    /// `d(dT_3/dt)/dT_3`.
    pub(crate) t_3: f64,
    /// `d(dp_ot/dt)/dp_ot`.
    pub(crate) p_ot: f64,
}

impl Model {
    /// The diagonal entries at the point `alg` with combustor mass `m_b_kg` under `ctx`.
    pub(crate) fn diagonal_rates(
        &self,
        ctx: &Context,
        alg: &Algebraic,
        m_b_kg: f64,
    ) -> DiagonalRates {
        let exo = &ctx.exo;
        let c = &alg.compressor;
        let e = &alg.expander;
        let t_ot_k = alg.heat_soak.t_ot_k;
        // Plenums.
        let d_w_in = self
            .inlet
            .flow_slope(ctx.inlet_coef, exo.p_amb_pa, alg.p_ic_pa);
        let d_w_c = self.compressor.inlet_pressure_slope(c, alg.p_ic_pa);
        let d_w_t = e.back_pressure_slope(alg.p_3_pa);
        let d_w_ex = self.exhaust.flow_slope(alg.p_ot_pa, t_ot_k, exo.p_amb_pa);
        // Combustor: flow sensitivities to ln p_oc (kg/s).
        let r = 1.0 / e.pr_t;
        let compressor_flow = c.w_c_kg_s * c.pr * self.compressor.speed_line_slope(c) / c.w;
        let turbine_flow = e.w_t_kg_s / (1.0 - r * r);
        let air = &self.combustor.air;
        let gas = &self.combustor.gas;
        let t_3 = alg.t_3_k;
        let stored = m_b_kg * gas.cv();
        // dT_oc/d ln PR at fixed efficiency: kappa_a (T_amb / eta_c + T_oc - T_amb).
        let t_amb = ctx.exo.t_amb_k;
        let d_t_oc = self.compressor.kappa * (t_amb / c.eta_c + c.t_oc_k - t_amb);
        let dm_dt = c.w_c_kg_s + alg.w_f_kg_s - e.w_t_kg_s;
        // Flows and T_oc move with p_oc, i.e. with ln T_3 at fixed m_b; W_t also as 1/sqrt(T_3).
        let through_pressure = compressor_flow
            * (air.enthalpy(c.t_oc_k) - gas.internal_energy(t_3))
            + c.w_c_kg_s * air.cp_j_kgk * d_t_oc
            - (turbine_flow - 0.5 * e.w_t_kg_s) * gas.r_j_kgk * t_3;
        let d_energy = through_pressure / t_3 - e.w_t_kg_s * gas.cp_j_kgk - gas.cv() * dm_dt;
        DiagonalRates {
            p_ic: self.inlet.filling_gain(exo.t_amb_k) * (d_w_in - d_w_c),
            m_b: (compressor_flow - turbine_flow) / m_b_kg,
            t_3: d_energy / stored,
            p_ot: self.exhaust.filling_gain(t_ot_k) * (d_w_t - d_w_ex),
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::PlantSpec;
    use crate::actuators::ActuatorTargets;
    use crate::plant::{Exogenous, Plant, PlantState, idx};
    use crate::shaft::Connection;

    /// Central-difference diagonal of the full right-hand side.
    fn numeric_diagonal(
        plant: &Plant,
        state: &PlantState,
        targets: &ActuatorTargets,
        exo: &Exogenous,
    ) -> [f64; 4] {
        let x0 = state.to_array();
        [idx::P_IC, idx::M_B, idx::T_3, idx::P_OT].map(|i| {
            let dx = 1e-6 * x0[i];
            let f = |sign: f64| {
                let mut x = x0;
                x[i] += sign * dx;
                plant
                    .derivative(&PlantState::from_array(&x), targets, exo, Connection::Grid)
                    .unwrap()[i]
            };
            (f(1.0) - f(-1.0)) / (2.0 * dx)
        })
    }

    #[test]
    fn closed_forms_are_within_fifteen_percent_of_the_finite_difference_jacobian() {
        let plant = Plant::new(PlantSpec::nominal()).unwrap();
        let exo = Exogenous::nominal(plant.spec());
        let model = plant.model();
        for load in [0.2, 0.6, 1.0] {
            let steady = plant.trim_load(load, &exo).unwrap();
            let targets = ActuatorTargets {
                igv_deg: steady.igv_deg,
                fuel_kg_s: steady.m_f_kg_s,
            };
            let ctx = model.context(&exo, Connection::Grid);
            let rates = model.diagonal_rates(&ctx, &steady.point, steady.state.m_b_kg);
            let got = [rates.p_ic, rates.m_b, rates.t_3, rates.p_ot];
            let want = numeric_diagonal(&plant, &steady.state, &targets, &exo);
            for (k, (g, w)) in got.iter().zip(want).enumerate() {
                assert!(
                    (g / w - 1.0).abs() < 0.15,
                    "load {load} entry {k}: {g} vs {w}"
                );
            }
        }
    }
}
