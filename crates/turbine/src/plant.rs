//! The assembled plant (turbine-model.md §1-§2): component instances built from one validated
//! [`PlantSpec`] and its [`PlantCalibration`], the 15/16-element state vector [`PlantState`], the
//! exogenous (unknown-input) conditions [`Exogenous`], and the right-hand side `f(x, u)` that
//! evaluates the components in the order of §2 and returns every algebraic quantity.

use crate::actuators::{ActuatorTargets, Actuators};
use crate::calibration::PlantCalibration;
use crate::combustor::Combustor;
use crate::compressor::{
    Compressor, CompressorConditions, CompressorPoint, CompressorPowers, SpeedPowers,
};
use crate::error::{Result, TurbineError, check_finite_input};
use crate::exhaust::Exhaust;
use crate::expander::{Expander, ExpanderPoint, ExpanderPowers};
use crate::heat_soak::{HeatSoak, HeatSoakPoint};
use crate::inlet::Inlet;
use crate::linearise::DiagonalRates;
use crate::params::PlantSpec;
use crate::schedule::LoadSchedule;
use crate::sensors::{ProcessOutputs, SensorStates, Sensors};
use crate::shaft::{Connection, Shaft, ShaftPoint};
use crate::thermo::PowerNear;

/// Number of states including the islanded shaft speed (grid-connected runs use the first 15).
pub const N_STATES: usize = 16;

/// State indices into [`PlantState::to_array`] (the order of the table in §1).
pub mod idx {
    /// Compressor-inlet plenum pressure `p_ic` (Pa).
    pub const P_IC: usize = 0;
    /// Combustor gas mass `m_b` (kg).
    pub const M_B: usize = 1;
    /// Combustor gas temperature `T_3` (K).
    pub const T_3: usize = 2;
    /// Exhaust plenum pressure `p_ot` (Pa).
    pub const P_OT: usize = 3;
    /// Hot-section metal temperature `T_m` (K).
    pub const T_M: usize = 4;
    /// Actual IGV angle `a` (deg).
    pub const IGV: usize = 5;
    /// Fuel valve position `z_v` (kg/s).
    pub const Z_V: usize = 6;
    /// Fuel flow to the burners `W_f` (kg/s).
    pub const W_F: usize = 7;
    /// First sensor state (`y_pic`); the seven sensor states follow in eq. 1.7 order.
    pub const SENSORS: usize = 8;
    /// Shaft speed `N` (p.u.), a state when islanded only.
    pub const SPEED: usize = 15;
}

/// The plant state (§1): 15 states grid-connected, plus the shaft speed when islanded.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantState {
    /// Compressor-inlet plenum pressure `p_ic` (Pa).
    pub p_ic_pa: f64,
    /// Combustor gas mass `m_b` (kg).
    pub m_b_kg: f64,
    /// Combustor gas (turbine inlet) temperature `T_3` (K).
    pub t_3_k: f64,
    /// Exhaust plenum pressure `p_ot` (Pa).
    pub p_ot_pa: f64,
    /// Hot-section metal temperature `T_m` (K).
    pub t_m_k: f64,
    /// Actual IGV angle `a` (deg).
    pub igv_deg: f64,
    /// Fuel valve position `z_v` (kg/s equivalent).
    pub z_v_kg_s: f64,
    /// Actual fuel flow to the burners `W_f` (kg/s).
    pub w_f_kg_s: f64,
    /// Sensor states `[y_pic, y_poc, y_pot, y_Toc, x_rs, y_Tot, y_Pe]` (Pa, Pa, Pa, K, K, K, W).
    pub sensors: SensorStates,
    /// Shaft speed `N` (p.u.); follows the grid when grid-connected.
    pub speed_pu: f64,
}

impl PlantState {
    /// The state as an array in the order of [`idx`].
    #[must_use]
    pub fn to_array(&self) -> [f64; N_STATES] {
        let s = &self.sensors;
        [
            self.p_ic_pa,
            self.m_b_kg,
            self.t_3_k,
            self.p_ot_pa,
            self.t_m_k,
            self.igv_deg,
            self.z_v_kg_s,
            self.w_f_kg_s,
            s[0],
            s[1],
            s[2],
            s[3],
            s[4],
            s[5],
            s[6],
            self.speed_pu,
        ]
    }

    /// The state from an array in the order of [`idx`].
    #[must_use]
    pub fn from_array(x: &[f64; N_STATES]) -> Self {
        Self {
            p_ic_pa: x[idx::P_IC],
            m_b_kg: x[idx::M_B],
            t_3_k: x[idx::T_3],
            p_ot_pa: x[idx::P_OT],
            t_m_k: x[idx::T_M],
            igv_deg: x[idx::IGV],
            z_v_kg_s: x[idx::Z_V],
            w_f_kg_s: x[idx::W_F],
            sensors: [x[8], x[9], x[10], x[11], x[12], x[13], x[14]],
            speed_pu: x[idx::SPEED],
        }
    }

    /// Noise-free sensor readings `[y_pic, y_poc, y_pot, y_Toc, y_Tot, y_Pe]` (Pa, Pa, Pa, K, K, W).
    #[must_use]
    pub fn readings(&self) -> [f64; 6] {
        Sensors::readings(&self.sensors)
    }
}

/// Exogenous conditions (unknown inputs, §4 and §4.1), held over a sample: ambient state, grid
/// speed, fuel heating value and combustion efficiency multipliers, health multipliers and,
/// islanded only, the electrical load.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Exogenous {
    /// Ambient temperature (K).
    pub t_amb_k: f64,
    /// Ambient pressure (Pa).
    pub p_amb_pa: f64,
    /// Grid speed `f_grid / 50` (p.u.); the shaft speed when grid-connected.
    pub grid_speed_pu: f64,
    /// Compressor choke-flow multiplier (fouling: below 1).
    pub flow_mult: f64,
    /// Compressor efficiency multiplier (fouling: below 1).
    pub eta_c_mult: f64,
    /// Turbine efficiency multiplier.
    pub eta_t_mult: f64,
    /// Turbine flow capacity (`K_t`) multiplier.
    pub k_t_mult: f64,
    /// Fuel heating value multiplier `1 + x` (gas composition, §4.1): `LHV m`.
    pub lhv_mult: f64,
    /// Combustion efficiency multiplier `1 + x` (§4.1): `min(eta_b m, 1)`.
    pub eta_b_mult: f64,
    /// Electrical load when islanded (W); ignored when grid-connected.
    pub load_w: f64,
}

impl Exogenous {
    /// The base-data ambient of `spec`, synchronous speed, clean engine, load = base power.
    #[must_use]
    pub fn nominal(spec: &PlantSpec) -> Self {
        Self {
            t_amb_k: spec.t_amb_k,
            p_amb_pa: spec.p_amb_pa,
            grid_speed_pu: 1.0,
            flow_mult: 1.0,
            eta_c_mult: 1.0,
            eta_t_mult: 1.0,
            k_t_mult: 1.0,
            lhv_mult: 1.0,
            eta_b_mult: 1.0,
            load_w: spec.base_p_e_w,
        }
    }

    /// Checks that every value is finite and physically possible.
    ///
    /// # Errors
    /// [`TurbineError::InvalidInput`] naming the first offending value.
    pub fn validate(&self) -> Result<()> {
        let positive = [
            ("t_amb_k", self.t_amb_k),
            ("p_amb_pa", self.p_amb_pa),
            ("flow_mult", self.flow_mult),
            ("eta_c_mult", self.eta_c_mult),
            ("eta_t_mult", self.eta_t_mult),
            ("k_t_mult", self.k_t_mult),
            ("lhv_mult", self.lhv_mult),
            ("eta_b_mult", self.eta_b_mult),
        ];
        for (name, value) in positive {
            check_finite_input(name, value)?;
            if !(value > 0.0) {
                return Err(TurbineError::InvalidInput {
                    name,
                    value,
                    reason: "must be > 0",
                });
            }
        }
        check_finite_input("grid_speed_pu", self.grid_speed_pu)?;
        if !(0.5..=1.5).contains(&self.grid_speed_pu) {
            return Err(TurbineError::InvalidInput {
                name: "grid_speed_pu",
                value: self.grid_speed_pu,
                reason: "must lie in [0.5, 1.5]",
            });
        }
        check_finite_input("load_w", self.load_w)
    }
}

/// Every algebraic quantity of §2 at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Algebraic {
    /// Compressor-inlet plenum pressure `p_ic` (Pa).
    pub p_ic_pa: f64,
    /// Inlet duct flow `W_in` (kg/s).
    pub w_in_kg_s: f64,
    /// Compressor operating point.
    pub compressor: CompressorPoint,
    /// Combustor plenum pressure `p_oc` (Pa).
    pub p_oc_pa: f64,
    /// Turbine inlet pressure `p_3` (Pa).
    pub p_3_pa: f64,
    /// Turbine inlet temperature `T_3` (K).
    pub t_3_k: f64,
    /// Turbine operating point.
    pub expander: ExpanderPoint,
    /// Heat soak (Q_m, T_ot).
    pub heat_soak: HeatSoakPoint,
    /// Exhaust plenum pressure `p_ot` (Pa).
    pub p_ot_pa: f64,
    /// Stack flow `W_ex` (kg/s).
    pub w_ex_kg_s: f64,
    /// Power split.
    pub shaft: ShaftPoint,
    /// Actual IGV angle (deg).
    pub igv_deg: f64,
    /// Actual fuel flow (kg/s).
    pub w_f_kg_s: f64,
    /// Shaft speed (p.u.).
    pub speed_pu: f64,
    /// Power seen by the power transducer: `P_e` grid-connected, the load islanded (W).
    pub p_e_sensed_w: f64,
}

impl Algebraic {
    /// The process values the sensors see `[p_ic, p_oc, p_ot, T_oc, T_ot, P_e]`.
    #[inline]
    #[must_use]
    pub fn process_outputs(&self) -> ProcessOutputs {
        [
            self.p_ic_pa,
            self.p_oc_pa,
            self.p_ot_pa,
            self.compressor.t_oc_k,
            self.heat_soak.t_ot_k,
            self.p_e_sensed_w,
        ]
    }

    /// Fuel-air ratio `W_f / W_c`.
    #[must_use]
    pub fn fuel_air_ratio(&self) -> f64 {
        self.w_f_kg_s / self.compressor.w_c_kg_s
    }
}

/// The power-law evaluators of the right-hand side, reused across its evaluations (exact where
/// asked or needed, binomial series about the last exact base otherwise; see [`PowerNear`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PowerCache {
    compressor: CompressorPowers,
    expander: ExpanderPowers,
    heat_soak: PowerNear,
}

/// The operating point the algebraic relations of §2 are evaluated at: the process states,
/// the actuator positions and the speed (`t_m_k = None`: steady heat soak).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Operating {
    pub(crate) p_ic_pa: f64,
    pub(crate) m_b_kg: f64,
    pub(crate) t_3_k: f64,
    pub(crate) p_ot_pa: f64,
    pub(crate) t_m_k: Option<f64>,
    pub(crate) igv_deg: f64,
    pub(crate) w_f_kg_s: f64,
    pub(crate) speed_pu: f64,
}

/// Terms held over one sample (from [`Exogenous`]), precomputed once per sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Context {
    pub(crate) exo: Exogenous,
    pub(crate) connection: Connection,
    pub(crate) inlet_coef: f64,
    pub(crate) compressor: CompressorConditions,
    /// `eta_b LHV` with the §4.1 multipliers (J/kg).
    pub(crate) heat_per_kg_fuel: f64,
}

/// The plant: parameters, calibration, components and the IGV/fuel load schedule.
#[derive(Debug, Clone)]
pub struct Plant {
    model: Model,
    schedule: LoadSchedule,
}

/// The physics of the plant: the validated parameters, their calibration and the component
/// instances. A [`Plant`] is a model together with the load schedule trimmed on it.
#[derive(Debug, Clone)]
pub(crate) struct Model {
    pub(crate) spec: PlantSpec,
    pub(crate) calibration: PlantCalibration,
    pub(crate) inlet: Inlet,
    pub(crate) compressor: Compressor,
    pub(crate) combustor: Combustor,
    pub(crate) expander: Expander,
    pub(crate) heat_soak: HeatSoak,
    pub(crate) exhaust: Exhaust,
    pub(crate) shaft: Shaft,
    pub(crate) actuators: Actuators,
    pub(crate) sensors: Sensors,
}

impl Plant {
    /// Validates `spec`, calibrates it on the base-load data and computes the load schedule.
    ///
    /// # Errors
    /// [`TurbineError::InvalidParameter`], [`TurbineError::Calibration`], or a trim error if the
    /// schedule cannot be computed for this parameter set.
    pub fn new(spec: PlantSpec) -> Result<Self> {
        let model = Model::new(spec)?;
        let schedule = LoadSchedule::from_model(&model)?;
        Ok(Self { model, schedule })
    }

    /// The physics (parameters, calibration, components).
    pub(crate) fn model(&self) -> &Model {
        &self.model
    }

    /// The parameter set.
    #[must_use]
    pub fn spec(&self) -> &PlantSpec {
        &self.model.spec
    }

    /// The derived constants.
    #[must_use]
    pub fn calibration(&self) -> &PlantCalibration {
        &self.model.calibration
    }

    /// The open-loop IGV/fuel schedule `a*(L)`, `M_f*(L)` of §4 (table 3.3).
    #[must_use]
    pub fn schedule(&self) -> &LoadSchedule {
        &self.schedule
    }

    /// The IGV isotherm of §4: the base-load exhaust temperature (K).
    #[must_use]
    pub fn isotherm_k(&self) -> f64 {
        self.model.isotherm_k()
    }

    /// Base-load electrical power (W).
    #[must_use]
    pub fn base_power_w(&self) -> f64 {
        self.model.spec.base_p_e_w
    }

    /// Largest diagonal rate `|d f_i / d x_i|` (1/s) of the process and sensor states at the
    /// base-load point (the inlet plenum, about 57 1/s with the §3.1 volumes); infinity if the
    /// base point cannot be trimmed.
    #[must_use]
    pub fn fastest_rate_per_secs(&self) -> f64 {
        self.model.fastest_rate_per_secs()
    }

    /// All algebraic quantities of `state` under `exo` (e.g. to inspect a trimmed point).
    ///
    /// # Errors
    /// [`TurbineError::InvalidInput`] if `exo` is not valid.
    pub fn evaluate(
        &self,
        state: &PlantState,
        exo: &Exogenous,
        connection: Connection,
    ) -> Result<Algebraic> {
        self.model.evaluate(state, exo, connection)
    }

    /// Time derivative of `state` (all 16 components; the speed derivative is zero when
    /// grid-connected) with the actuators driven to `targets`.
    ///
    /// # Errors
    /// [`TurbineError::InvalidInput`] if `exo` is not valid.
    pub fn derivative(
        &self,
        state: &PlantState,
        targets: &ActuatorTargets,
        exo: &Exogenous,
        connection: Connection,
    ) -> Result<[f64; N_STATES]> {
        self.model.derivative(state, targets, exo, connection)
    }
}

impl Model {
    /// Validates `spec`, calibrates it and builds the components.
    fn new(spec: PlantSpec) -> Result<Self> {
        let calibration = PlantCalibration::from_spec(&spec)?;
        Ok(Self {
            inlet: Inlet::new(&spec, &calibration),
            compressor: Compressor::new(&spec, &calibration),
            combustor: Combustor::new(&spec, &calibration),
            expander: Expander::new(&spec, &calibration),
            heat_soak: HeatSoak::new(&spec, &calibration),
            exhaust: Exhaust::new(&spec, &calibration),
            shaft: Shaft::new(&spec, &calibration),
            actuators: Actuators::new(&spec),
            sensors: Sensors::new(&spec),
            spec,
            calibration,
        })
    }

    /// The IGV isotherm of §4: the base-load exhaust temperature (K).
    pub(crate) fn isotherm_k(&self) -> f64 {
        self.spec.base_t_ot_k
    }

    pub(crate) fn power_cache(&self) -> PowerCache {
        PowerCache {
            compressor: self.compressor.powers(),
            expander: self.expander.powers(),
            heat_soak: self.heat_soak.power(),
        }
    }

    pub(crate) fn context(&self, exo: &Exogenous, connection: Connection) -> Context {
        let compressor = self.compressor.conditions(
            exo.t_amb_k,
            exo.grid_speed_pu,
            exo.flow_mult,
            exo.eta_c_mult,
        );
        self.context_with(exo, connection, compressor)
    }

    /// [`Model::context`] with the corrected-speed powers by their series
    /// ([`Compressor::conditions_near`]), for the sample-to-sample path of a run.
    pub(crate) fn context_near(
        &self,
        exo: &Exogenous,
        connection: Connection,
        powers: &mut SpeedPowers,
    ) -> Context {
        let compressor = self.compressor.conditions_near(
            exo.t_amb_k,
            exo.grid_speed_pu,
            exo.flow_mult,
            exo.eta_c_mult,
            powers,
        );
        self.context_with(exo, connection, compressor)
    }

    fn context_with(
        &self,
        exo: &Exogenous,
        connection: Connection,
        compressor: CompressorConditions,
    ) -> Context {
        Context {
            exo: *exo,
            connection,
            inlet_coef: self.inlet.ambient_coefficient(exo.p_amb_pa, exo.t_amb_k),
            compressor,
            heat_per_kg_fuel: self
                .combustor
                .heat_per_kg_fuel(exo.lhv_mult, exo.eta_b_mult),
        }
    }

    /// The compressor conditions at shaft speed `speed_pu`: those of the sample when
    /// grid-connected, recomputed when islanded (the speed is then a state).
    pub(crate) fn conditions_at(&self, ctx: &Context, speed_pu: f64) -> CompressorConditions {
        let exo = &ctx.exo;
        match ctx.connection {
            Connection::Grid => ctx.compressor,
            Connection::Islanded => {
                self.compressor
                    .conditions(exo.t_amb_k, speed_pu, exo.flow_mult, exo.eta_c_mult)
            }
        }
    }

    /// [`Model::algebraic`] with exact power laws (for trims and single evaluations).
    pub(crate) fn algebraic_exact(&self, ctx: &Context, op: &Operating) -> Algebraic {
        let cond = self.conditions_at(ctx, op.speed_pu);
        self.algebraic::<true>(ctx, &cond, &mut self.power_cache(), &mut true, op)
    }

    /// All algebraic quantities for the operating point `op` (§2 order) with the compressor
    /// conditions `cond`. `op.t_m_k = None` evaluates the steady heat soak (`T_m = T_t,exp`,
    /// `Q_m = 0`). The power laws come from `powers`: exactly if `EXACT`, else by their series,
    /// `ok` turning false if one of them is out of its range ([`PowerNear::eval`]).
    #[inline(always)]
    pub(crate) fn algebraic<const EXACT: bool>(
        &self,
        ctx: &Context,
        cond: &CompressorConditions,
        powers: &mut PowerCache,
        ok: &mut bool,
        op: &Operating,
    ) -> Algebraic {
        let exo = &ctx.exo;
        let &Operating {
            p_ic_pa,
            m_b_kg,
            t_3_k,
            p_ot_pa,
            t_m_k,
            igv_deg,
            w_f_kg_s,
            speed_pu,
        } = op;
        // 2.1 inlet duct, 2.2 combustor pressure, 2.3 compressor.
        let w_in_kg_s = self.inlet.flow(ctx.inlet_coef, exo.p_amb_pa, p_ic_pa);
        let p_oc_pa = self.combustor.pressure(m_b_kg, t_3_k);
        let compressor = self.compressor.evaluate_with::<EXACT>(
            cond,
            p_ic_pa,
            p_oc_pa,
            igv_deg,
            &mut powers.compressor,
            ok,
        );
        // 2.4 combustor pressure loss, 2.5 turbine.
        let p_3_pa = self
            .combustor
            .exit_pressure(compressor.w_c_kg_s, compressor.t_oc_k, p_oc_pa);
        let expander = self.expander.evaluate_with::<EXACT>(
            p_3_pa,
            t_3_k,
            p_ot_pa,
            speed_pu,
            exo.k_t_mult,
            exo.eta_t_mult,
            &mut powers.expander,
            ok,
        );
        // 1.5 heat soak.
        let heat_soak = match t_m_k {
            Some(t_m) => self.heat_soak.evaluate_with::<EXACT>(
                expander.w_t_kg_s,
                expander.t_exp_k,
                t_m,
                &mut powers.heat_soak,
                ok,
            ),
            None => HeatSoakPoint {
                q_m_w: 0.0,
                t_ot_k: expander.t_exp_k,
            },
        };
        // 2.6 exhaust, 2.7 shaft.
        let w_ex_kg_s = self.exhaust.flow(p_ot_pa, heat_soak.t_ot_k, exo.p_amb_pa);
        let shaft = self.shaft.evaluate(expander.p_t_w, compressor.p_c_w);
        let p_e_sensed_w = match ctx.connection {
            Connection::Grid => shaft.p_e_w,
            Connection::Islanded => exo.load_w,
        };
        Algebraic {
            p_ic_pa,
            w_in_kg_s,
            compressor,
            p_oc_pa,
            p_3_pa,
            t_3_k,
            expander,
            heat_soak,
            p_ot_pa,
            w_ex_kg_s,
            shaft,
            igv_deg,
            w_f_kg_s,
            speed_pu,
            p_e_sensed_w,
        }
    }

    /// Right-hand side `dx/dt = f(x, u)` of §1 with every algebraic quantity, the power laws
    /// evaluated exactly (they become the references of the series). `igv_deg`, `w_f_kg_s` are
    /// the actuator positions the process sees (the states themselves, or their exact values);
    /// the actuators are driven to `targets`, held over the sample.
    pub(crate) fn rhs(
        &self,
        ctx: &Context,
        powers: &mut PowerCache,
        x: &[f64; N_STATES],
        drive: [f64; 2],
        targets: &ActuatorTargets,
    ) -> ([f64; N_STATES], Algebraic) {
        let ok = &mut true;
        match ctx.connection {
            Connection::Grid => {
                self.rhs_core::<true, false>(ctx, powers, ok, x, drive, Some(targets))
            }
            Connection::Islanded => {
                self.rhs_core::<true, true>(ctx, powers, ok, x, drive, Some(targets))
            }
        }
    }

    /// [`Model::rhs`] with the power laws by their series about the references in `powers`,
    /// falling back to [`Model::rhs`] if one of them is out of range.
    pub(crate) fn rhs_near(
        &self,
        ctx: &Context,
        powers: &mut PowerCache,
        x: &[f64; N_STATES],
        drive: [f64; 2],
        targets: &ActuatorTargets,
    ) -> ([f64; N_STATES], Algebraic) {
        let mut ok = true;
        let near = match ctx.connection {
            Connection::Grid => self.rhs_series::<false>(ctx, powers, &mut ok, x, drive, targets),
            Connection::Islanded => {
                self.rhs_series::<true>(ctx, powers, &mut ok, x, drive, targets)
            }
        };
        if ok {
            near
        } else {
            self.rhs(ctx, powers, x, drive, targets)
        }
    }

    /// The derivatives alone (the stages after the first), the power laws by their series with
    /// the exact fallback of [`Model::rhs_near`]. With `targets = None` the actuator rates are
    /// left at zero, for the integrators that take the actuator positions from their exact path.
    pub(crate) fn rates(
        &self,
        ctx: &Context,
        powers: &mut PowerCache,
        x: &[f64; N_STATES],
        drive: [f64; 2],
        targets: Option<&ActuatorTargets>,
    ) -> [f64; N_STATES] {
        let mut ok = true;
        let near = match ctx.connection {
            Connection::Grid => {
                self.rates_of::<false, false>(ctx, powers, &mut ok, x, drive, targets)
            }
            Connection::Islanded => {
                self.rates_of::<false, true>(ctx, powers, &mut ok, x, drive, targets)
            }
        };
        if ok {
            return near;
        }
        let ok = &mut true;
        match ctx.connection {
            Connection::Grid => self.rates_of::<true, false>(ctx, powers, ok, x, drive, targets),
            Connection::Islanded => self.rates_of::<true, true>(ctx, powers, ok, x, drive, targets),
        }
    }

    /// One monomorphised full right-hand side with series power laws.
    #[inline(never)]
    fn rhs_series<const ISLANDED: bool>(
        &self,
        ctx: &Context,
        powers: &mut PowerCache,
        ok: &mut bool,
        x: &[f64; N_STATES],
        drive: [f64; 2],
        targets: &ActuatorTargets,
    ) -> ([f64; N_STATES], Algebraic) {
        self.rhs_core::<false, ISLANDED>(ctx, powers, ok, x, drive, Some(targets))
    }

    /// One monomorphised derivative evaluation: without a call on its path (the islanded
    /// conditions and the exact powers are other instances), so it keeps its values in
    /// registers.
    #[inline(never)]
    fn rates_of<const EXACT: bool, const ISLANDED: bool>(
        &self,
        ctx: &Context,
        powers: &mut PowerCache,
        ok: &mut bool,
        x: &[f64; N_STATES],
        drive: [f64; 2],
        targets: Option<&ActuatorTargets>,
    ) -> [f64; N_STATES] {
        self.rhs_core::<EXACT, ISLANDED>(ctx, powers, ok, x, drive, targets)
            .0
    }

    /// The body of the right-hand side (§1), inlined into each instance so that what an
    /// instance does not use is not computed.
    #[inline(always)]
    fn rhs_core<const EXACT: bool, const ISLANDED: bool>(
        &self,
        ctx: &Context,
        powers: &mut PowerCache,
        ok: &mut bool,
        x: &[f64; N_STATES],
        drive: [f64; 2],
        targets: Option<&ActuatorTargets>,
    ) -> ([f64; N_STATES], Algebraic) {
        let speed_pu = if ISLANDED {
            x[idx::SPEED]
        } else {
            ctx.exo.grid_speed_pu
        };
        let cond = if ISLANDED {
            self.conditions_at(ctx, speed_pu)
        } else {
            ctx.compressor
        };
        let [igv_deg, w_f_kg_s] = drive;
        let op = Operating {
            p_ic_pa: x[idx::P_IC],
            m_b_kg: x[idx::M_B],
            t_3_k: x[idx::T_3],
            p_ot_pa: x[idx::P_OT],
            t_m_k: Some(x[idx::T_M]),
            igv_deg,
            w_f_kg_s,
            speed_pu,
        };
        let alg = self.algebraic::<EXACT>(ctx, &cond, powers, ok, &op);
        let mut dx = [0.0; N_STATES];
        dx[idx::P_IC] =
            self.inlet
                .dp_ic_dt(ctx.exo.t_amb_k, alg.w_in_kg_s, alg.compressor.w_c_kg_s);
        let rates = self.combustor.rates(
            alg.compressor.w_c_kg_s,
            alg.compressor.t_oc_k,
            w_f_kg_s,
            alg.expander.w_t_kg_s,
            x[idx::M_B],
            x[idx::T_3],
            ctx.heat_per_kg_fuel,
        );
        dx[idx::M_B] = rates.dm_b_dt;
        dx[idx::T_3] = rates.dt_3_dt;
        // The stack flow's T_ot^(-1/2) folded into dp_ot/dt (no division on the critical path).
        dx[idx::P_OT] = self.exhaust.dp_ot_dt_with(
            alg.heat_soak.t_ot_k,
            alg.expander.w_t_kg_s,
            self.exhaust.pressure_term(alg.p_ot_pa, ctx.exo.p_amb_pa),
        );
        dx[idx::T_M] = self.heat_soak.dt_m_dt(alg.heat_soak.q_m_w);
        if let Some(targets) = targets {
            dx[idx::IGV] = self.actuators.igv_rate(targets.igv_deg, x[idx::IGV]);
            let (dz, dw) = self
                .actuators
                .fuel_rates(targets.fuel_kg_s, x[idx::Z_V], x[idx::W_F]);
            dx[idx::Z_V] = dz;
            dx[idx::W_F] = dw;
        }
        let sensor_states = [x[8], x[9], x[10], x[11], x[12], x[13], x[14]];
        let sensor_rates = self.sensors.rates(&alg.process_outputs(), &sensor_states);
        dx[idx::SENSORS..idx::SENSORS + 7].copy_from_slice(&sensor_rates);
        dx[idx::SPEED] = if ISLANDED {
            self.shaft
                .dn_dt(alg.shaft.p_e_w, ctx.exo.load_w, x[idx::SPEED])
        } else {
            0.0
        };
        (dx, alg)
    }

    /// The diagonal rates of [`Model::diagonal_rates`] at the base-load point (IGV open, base
    /// fuel, nominal ambient); `None` if it cannot be trimmed.
    pub(crate) fn base_diagonal_rates(&self) -> Option<DiagonalRates> {
        let exo = Exogenous::nominal(&self.spec);
        let steady = self
            .trim(self.spec.igv_open_deg, self.calibration.m_f0_kg_s, &exo)
            .ok()?;
        let ctx = self.context(&exo, Connection::Grid);
        Some(self.diagonal_rates(&ctx, &steady.point, steady.state.m_b_kg))
    }

    /// See [`Plant::fastest_rate_per_secs`].
    fn fastest_rate_per_secs(&self) -> f64 {
        let exo = Exogenous::nominal(&self.spec);
        let Ok(steady) = self.trim(self.spec.igv_open_deg, self.calibration.m_f0_kg_s, &exo) else {
            return f64::INFINITY;
        };
        let targets = ActuatorTargets {
            igv_deg: steady.igv_deg,
            fuel_kg_s: steady.m_f_kg_s,
        };
        let x0 = steady.state.to_array();
        let base = self.derivative(&steady.state, &targets, &exo, Connection::Grid);
        let mut fastest = self.sensors.inv_tau_p;
        for i in [idx::P_IC, idx::M_B, idx::T_3, idx::P_OT] {
            let mut x = x0;
            let dx = 1e-6 * x0[i].abs();
            x[i] += dx;
            let perturbed = self.derivative(
                &PlantState::from_array(&x),
                &targets,
                &exo,
                Connection::Grid,
            );
            if let (Ok(a), Ok(b)) = (&base, perturbed) {
                fastest = fastest.max(((b[i] - a[i]) / dx).abs());
            }
        }
        fastest
    }

    /// See [`Plant::evaluate`].
    pub(crate) fn evaluate(
        &self,
        state: &PlantState,
        exo: &Exogenous,
        connection: Connection,
    ) -> Result<Algebraic> {
        exo.validate()?;
        let ctx = self.context(exo, connection);
        let speed_pu = match connection {
            Connection::Grid => exo.grid_speed_pu,
            Connection::Islanded => state.speed_pu,
        };
        Ok(self.algebraic_exact(
            &ctx,
            &Operating {
                p_ic_pa: state.p_ic_pa,
                m_b_kg: state.m_b_kg,
                t_3_k: state.t_3_k,
                p_ot_pa: state.p_ot_pa,
                t_m_k: Some(state.t_m_k),
                igv_deg: state.igv_deg,
                w_f_kg_s: state.w_f_kg_s,
                speed_pu,
            },
        ))
    }

    /// See [`Plant::derivative`].
    pub(crate) fn derivative(
        &self,
        state: &PlantState,
        targets: &ActuatorTargets,
        exo: &Exogenous,
        connection: Connection,
    ) -> Result<[f64; N_STATES]> {
        exo.validate()?;
        let ctx = self.context(exo, connection);
        let x = state.to_array();
        let mut x_used = x;
        if connection == Connection::Grid {
            x_used[idx::SPEED] = exo.grid_speed_pu;
        }
        let drive = [state.igv_deg, state.w_f_kg_s];
        Ok(self
            .rhs(&ctx, &mut self.power_cache(), &x_used, drive, targets)
            .0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trimmed_states_are_equilibria_of_the_right_hand_side() {
        let plant = Plant::new(PlantSpec::nominal()).unwrap();
        let exo = Exogenous::nominal(plant.spec());
        for load in [0.2, 0.6, 1.0] {
            let steady = plant.trim_load(load, &exo).unwrap();
            let targets = ActuatorTargets {
                igv_deg: steady.igv_deg,
                fuel_kg_s: steady.m_f_kg_s,
            };
            let dx = plant
                .derivative(&steady.state, &targets, &exo, Connection::Grid)
                .unwrap();
            let x = steady.state.to_array();
            for i in 0..N_STATES {
                // Rates relative to the state's magnitude per second.
                assert!(
                    dx[i].abs() < 1e-7 * x[i].abs().max(1.0),
                    "load {load} state {i}: {}",
                    dx[i]
                );
            }
            let point = plant
                .evaluate(&steady.state, &exo, Connection::Grid)
                .unwrap();
            assert_eq!(point, steady.point);
        }
    }

    #[test]
    fn islanded_speed_responds_to_the_power_balance() {
        let plant = Plant::new(PlantSpec::nominal()).unwrap();
        let mut exo = Exogenous::nominal(plant.spec());
        let steady = plant
            .trim(84.0, plant.calibration().m_f0_kg_s, &exo)
            .unwrap();
        let targets = ActuatorTargets {
            igv_deg: 84.0,
            fuel_kg_s: steady.m_f_kg_s,
        };
        exo.load_w = steady.point.shaft.p_e_w - 5.0e6;
        let dx = plant
            .derivative(&steady.state, &targets, &exo, Connection::Islanded)
            .unwrap();
        assert!((dx[idx::SPEED] - 5.0e6 / (2.0 * 5.0 * 50.0e6)).abs() < 1e-9);
        let grid = plant
            .derivative(&steady.state, &targets, &exo, Connection::Grid)
            .unwrap();
        assert_eq!(grid[idx::SPEED], 0.0);
    }
}
