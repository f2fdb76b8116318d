//! The plant parameter set: one typed, documented, validated struct ([`PlantSpec`]) whose
//! defaults are turbine-model.md §3.1 (and the base-load data of §3.2 from which
//! [`crate::PlantCalibration`] derives the remaining constants). A keyed interface
//! ([`PlantSpec::set`], [`PlantSpec::get`], [`PlantSpec::names`]) lets a scenario file override any
//! parameter by its name; every name carries its unit.

use crate::error::{Result, TurbineError};

/// What a parameter value must satisfy (checked by [`PlantSpec::set`] and [`PlantSpec::validate`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Constraint {
    /// Finite.
    Finite,
    /// Finite and `> 0`.
    Positive,
    /// Finite and `>= 0`.
    NonNegative,
    /// `0 < v < 1`.
    OpenUnit,
    /// `0 < v <= 1`.
    UnitInterval,
    /// `0 <= v <= 1`.
    ClosedUnit,
    /// Finite and `> 1`.
    AboveOne,
}

impl Constraint {
    /// Whether `value` satisfies the constraint.
    #[must_use]
    pub fn admits(self, value: f64) -> bool {
        if !value.is_finite() {
            return false;
        }
        match self {
            Constraint::Finite => true,
            Constraint::Positive => value > 0.0,
            Constraint::NonNegative => value >= 0.0,
            Constraint::OpenUnit => value > 0.0 && value < 1.0,
            Constraint::UnitInterval => value > 0.0 && value <= 1.0,
            Constraint::ClosedUnit => (0.0..=1.0).contains(&value),
            Constraint::AboveOne => value > 1.0,
        }
    }

    /// Human-readable form of the constraint (used in error messages).
    #[must_use]
    pub fn describe(self) -> &'static str {
        match self {
            Constraint::Finite => "must be finite",
            Constraint::Positive => "must be finite and > 0",
            Constraint::NonNegative => "must be finite and >= 0",
            Constraint::OpenUnit => "must lie in (0, 1)",
            Constraint::UnitInterval => "must lie in (0, 1]",
            Constraint::ClosedUnit => "must lie in [0, 1]",
            Constraint::AboveOne => "must be finite and > 1",
        }
    }
}

/// Description of one parameter of [`PlantSpec`] (see [`PlantSpec::names`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParamInfo {
    /// Key, with the unit as suffix (`v_b_m3`, `tau_a_secs`, `lhv_j_kg`).
    pub name: &'static str,
    /// SI unit (`-` for dimensionless).
    pub unit: &'static str,
    /// What the parameter is, with the spec's symbol and tag.
    pub doc: &'static str,
    /// The §3.1/§3.2 default.
    pub default: f64,
    /// Validity constraint on the value alone (cross-parameter checks are in [`PlantSpec::validate`]).
    pub constraint: Constraint,
}

macro_rules! plant_params {
    ($( $field:ident : $unit:literal = $default:expr, $constraint:ident, $doc:literal; )*) => {
        /// All plant parameters (turbine-model.md §3.1-3.2), SI units, one `f64` per parameter.
        ///
        /// [`PlantSpec::nominal`] gives the published defaults; [`PlantSpec::set`] overrides one by
        /// name with validation. Derived constants (K_t, C_in, C_ex, W_ch0, eta_c0, eta_t0, L0, cp_g,
        /// ...) are not here: [`crate::PlantCalibration`] computes them from the base-load data below.
        #[derive(Debug, Clone, PartialEq)]
        pub struct PlantSpec {
            $( #[doc = concat!($doc, "; unit: ", $unit)] pub $field: f64, )*
        }

        const PARAMS: &[ParamInfo] = &[
            $( ParamInfo { name: stringify!($field), unit: $unit, doc: $doc, default: $default,
                constraint: Constraint::$constraint }, )*
        ];

        impl PlantSpec {
            /// The published parameter set (§3.1 and the ISO base-load data of §3.2).
            #[must_use]
            pub fn nominal() -> Self {
                Self { $( $field: $default, )* }
            }

            /// Value of the parameter `name`.
            ///
            /// # Errors
            /// [`TurbineError::UnknownParameter`] if `name` is not in [`PlantSpec::names`].
            pub fn get(&self, name: &str) -> Result<f64> {
                match name {
                    $( stringify!($field) => Ok(self.$field), )*
                    _ => Err(TurbineError::UnknownParameter { name: name.to_owned() }),
                }
            }

            fn slot(&mut self, name: &str) -> Option<&mut f64> {
                match name {
                    $( stringify!($field) => Some(&mut self.$field), )*
                    _ => None,
                }
            }

            fn values(&self) -> [f64; PARAMS.len()] {
                [ $( self.$field, )* ]
            }
        }
    };
}

plant_params! {
    p_amb_pa: "Pa" = 101_325.0, Positive, "ambient pressure of the base-load data (ISO), p_amb";
    t_amb_k: "K" = 288.15, Positive, "ambient temperature of the base-load data (ISO), T_amb";
    base_p_e_w: "W" = 41.89e6, Positive, "base-load electrical power P_e (source S11)";
    base_eta_el: "-" = 0.320, OpenUnit, "base-load electrical efficiency (heat rate 11 247 kJ/kWh) (source S11)";
    base_t_ot_k: "K" = 819.15, Positive, "base-load exhaust temperature T_ot (546 C) (source S11); also the IGV isotherm of §4";
    base_w_ex_kg_s: "kg/s" = 145.83, Positive, "base-load exhaust flow W_ex = W_t0 (525 t/h) (source S11)";
    base_pr: "-" = 12.2, AboveOne, "compressor pressure ratio at base load (assumed)";
    base_eta_c: "-" = 0.87, OpenUnit, "compressor isentropic efficiency at base load (assumed)";
    base_dp_inlet_pa: "Pa" = 1000.0, Positive, "intake pressure loss at base load (10 mbar) (source S14)";
    base_dp_exhaust_pa: "Pa" = 2500.0, Positive, "exhaust duct/stack pressure loss at base load (25 mbar) (source S14)";
    base_eta_mech: "-" = 0.971, OpenUnit, "bearings x load gear x generator efficiency at base load; closes the energy balance for cp_g (derived/assumed)";
    r_air_j_kgk: "J/(kg K)" = 287.05, Positive, "gas constant of air R_a (assumed)";
    cp_air_j_kgk: "J/(kg K)" = 1005.0, Positive, "specific heat of air cp_a (assumed)";
    gamma_air: "-" = 1.400, AboveOne, "isentropic filling factor of the inlet plenum gamma_a (assumed)";
    r_gas_j_kgk: "J/(kg K)" = 287.0, Positive, "gas constant of the combustion gas R_g (derived)";
    gamma_gas: "-" = 1.346, AboveOne, "isentropic filling factor of the exhaust plenum gamma_g (derived)";
    lhv_j_kg: "J/kg" = 47.0e6, Positive, "lower heating value of the natural gas LHV (assumed)";
    eta_burner: "-" = 0.99, UnitInterval, "combustion efficiency eta_b (assumed)";
    combustor_dp_frac: "-" = 0.035, OpenUnit, "combustor pressure loss dp/p at base eps0 (assumed)";
    pr_surge: "-" = 14.4, AboveOne, "speed-line top (surge) pressure ratio at design speed and IGV open PR_s0 (assumed)";
    speed_line_s: "-" = 0.88, OpenUnit, "corrected flow at the surge end of the speed line, fraction of choke s (assumed)";
    speed_line_k: "-" = 3.0, Positive, "speed-line shape exponent k (w = s + (1-s)(1-x)^(1/k)) (assumed)";
    choke_speed_exp: "-" = 1.2, Finite, "choke-flow speed exponent a_N (assumed)";
    surge_speed_exp: "-" = 2.0, Finite, "surge pressure-ratio speed exponent b_N (assumed)";
    surge_igv_exp: "-" = 1.0, Finite, "surge pressure-ratio IGV exponent c_a (assumed)";
    eff_flow_curv: "-" = 8.0, NonNegative, "compressor efficiency curvature in flow c_w (assumed)";
    eff_flow_peak: "-" = 0.94, Positive, "speed-line position of peak efficiency w_pk (assumed)";
    eff_igv_curv_per_deg2: "1/deg^2" = 4.1e-5, NonNegative, "compressor efficiency curvature in IGV angle c_ig (assumed)";
    eff_speed_curv: "-" = 0.5, NonNegative, "compressor efficiency curvature in corrected speed c_N (assumed)";
    igv_flow_slope_per_deg: "1/deg" = 0.0096, NonNegative, "IGV capacity slope k_a (f_a = 1 - k_a (84 - a)) (derived)";
    igv_open_deg: "deg" = 84.0, Finite, "IGV fully open (base load) angle; reference of f_a and eta_c (source S12)";
    igv_min_load_deg: "deg" = 57.0, Finite, "minimum IGV angle in loaded operation (schedule lower bound) (source S12)";
    igv_min_deg: "deg" = 34.0, Finite, "IGV mechanical minimum (start-up) angle; actuator clamp (source S12)";
    igv_max_deg: "deg" = 86.0, Finite, "IGV mechanical maximum angle; actuator clamp (assumed)";
    eff_turbine_curv: "-" = 1.0, NonNegative, "turbine efficiency curvature in velocity ratio c_t (assumed)";
    phi_smoothing_pa: "Pa" = 50.0, Positive, "smoothing pressure d of the duct-flow law phi (assumed)";
    v_in_m3: "m^3" = 150.0, Positive, "inlet plenum volume V_in (assumed)";
    v_b_m3: "m^3" = 10.0, Positive, "lumped compressor-discharge/combustor volume V_b (assumed)";
    v_ex_m3: "m^3" = 300.0, Positive, "exhaust plenum volume V_ex (assumed)";
    ha0_w_k: "W/K" = 20.0e3, NonNegative, "hot-section heat-transfer conductance at base flow hA0 (assumed)";
    c_m_j_k: "J/K" = 2.4e6, Positive, "hot-section metal heat capacity C_m (assumed)";
    ha_flow_exp: "-" = 0.8, Finite, "flow exponent of the heat-transfer conductance (assumed)";
    loss_l2_w: "W" = 0.80e6, NonNegative, "load-dependent mechanical/generator loss at base L2 (assumed)";
    tau_a_secs: "s" = 0.5, Positive, "IGV actuator time constant tau_a (assumed)";
    r_a_deg_s: "deg/s" = 5.0, Positive, "IGV actuator rate limit r_a (assumed)";
    tau_v_secs: "s" = 0.2, Positive, "fuel valve positioner time constant tau_v (source S6)";
    tau_fs_secs: "s" = 0.1, Positive, "fuel control/manifold time constant tau_fs (source S6)";
    tau_p_secs: "s" = 0.05, Positive, "pressure transmitter time constant tau_p (assumed)";
    tau_toc_secs: "s" = 2.5, Positive, "compressor-discharge thermocouple time constant tau_Toc (assumed)";
    k_rs: "-" = 0.8, ClosedUnit, "radiation-shield direct fraction K_rs (source S6)";
    tau_rs_secs: "s" = 15.0, Positive, "radiation-shield time constant tau_rs (source S6)";
    tau_tc_secs: "s" = 2.5, Positive, "exhaust thermocouple time constant tau_tc (source S6)";
    tau_pe_secs: "s" = 0.2, Positive, "power transducer time constant tau_P (assumed)";
    inertia_h_secs: "s" = 5.0, Positive, "shaft inertia constant H (islanded only) (assumed)";
    s_base_va: "VA" = 50.0e6, Positive, "generator rating S_b (islanded only) (assumed)";
    lean_limit_far: "-" = 0.003, NonNegative, "lean blow-out fuel-air ratio W_f/W_c; below it the run ends with a flame-out (assumed)";
}

impl PlantSpec {
    /// Every parameter with unit, documentation, default and constraint, in declaration order.
    #[must_use]
    pub fn names() -> &'static [ParamInfo] {
        PARAMS
    }

    /// Checks one override `(name, value)` against the parameter table alone (the name exists, the
    /// value satisfies its [`Constraint`]), without a parameter set: what a scenario loader can
    /// check key by key. [`PlantSpec::set`] applies the same check.
    ///
    /// # Errors
    /// [`TurbineError::UnknownParameter`] for an unknown name, [`TurbineError::InvalidParameter`]
    /// for NaN, infinity or a value outside the constraint.
    pub fn check(name: &str, value: f64) -> Result<()> {
        let info = PARAMS
            .iter()
            .find(|info| info.name == name)
            .ok_or_else(|| TurbineError::UnknownParameter {
                name: name.to_owned(),
            })?;
        if !info.constraint.admits(value) {
            return Err(invalid(name, value, info.constraint.describe()));
        }
        Ok(())
    }

    /// Sets the parameter `name` to `value` after checking the value's own constraint
    /// ([`PlantSpec::check`]).
    ///
    /// Cross-parameter consistency (e.g. IGV angle ordering) is checked by [`PlantSpec::validate`],
    /// which [`crate::Plant::new`] calls.
    ///
    /// # Errors
    /// As [`PlantSpec::check`].
    pub fn set(&mut self, name: &str, value: f64) -> Result<()> {
        Self::check(name, value)?;
        match self.slot(name) {
            Some(slot) => {
                *slot = value;
                Ok(())
            }
            None => Err(TurbineError::UnknownParameter {
                name: name.to_owned(),
            }),
        }
    }

    /// Checks every value against its constraint and the cross-parameter relations.
    ///
    /// # Errors
    /// [`TurbineError::InvalidParameter`] naming the first offending parameter.
    pub fn validate(&self) -> Result<()> {
        for (info, value) in PARAMS.iter().zip(self.values()) {
            if !info.constraint.admits(value) {
                return Err(invalid(info.name, value, info.constraint.describe()));
            }
        }
        if !(self.pr_surge > self.base_pr) {
            return Err(invalid("pr_surge", self.pr_surge, "must exceed base_pr"));
        }
        if !(self.igv_min_deg < self.igv_min_load_deg) {
            return Err(invalid(
                "igv_min_deg",
                self.igv_min_deg,
                "must be below igv_min_load_deg",
            ));
        }
        if !(self.igv_min_load_deg < self.igv_open_deg) {
            return Err(invalid(
                "igv_min_load_deg",
                self.igv_min_load_deg,
                "must be below igv_open_deg",
            ));
        }
        if !(self.igv_open_deg <= self.igv_max_deg) {
            return Err(invalid(
                "igv_max_deg",
                self.igv_max_deg,
                "must be at least igv_open_deg",
            ));
        }
        let f_a_min = 1.0 - self.igv_flow_slope_per_deg * (self.igv_open_deg - self.igv_min_deg);
        if !(f_a_min > 0.0) {
            return Err(invalid(
                "igv_flow_slope_per_deg",
                self.igv_flow_slope_per_deg,
                "IGV capacity factor must stay positive down to igv_min_deg",
            ));
        }
        if !(self.base_dp_inlet_pa < self.p_amb_pa) {
            return Err(invalid(
                "base_dp_inlet_pa",
                self.base_dp_inlet_pa,
                "must be below p_amb_pa",
            ));
        }
        if !(self.base_t_ot_k > self.t_amb_k) {
            return Err(invalid(
                "base_t_ot_k",
                self.base_t_ot_k,
                "must exceed t_amb_k",
            ));
        }
        if !(self.r_air_j_kgk < self.cp_air_j_kgk) {
            return Err(invalid(
                "r_air_j_kgk",
                self.r_air_j_kgk,
                "must be below cp_air_j_kgk",
            ));
        }
        Ok(())
    }
}

fn invalid(name: &str, value: f64, reason: &'static str) -> TurbineError {
    TurbineError::InvalidParameter {
        name: name.to_owned(),
        value,
        reason,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nominal_is_valid_and_matches_table() {
        let spec = PlantSpec::nominal();
        spec.validate().unwrap();
        for info in PlantSpec::names() {
            assert_eq!(spec.get(info.name).unwrap(), info.default, "{}", info.name);
            assert!(!info.doc.is_empty());
        }
    }

    #[test]
    fn set_round_trips_and_rejects_bad_values() {
        let mut spec = PlantSpec::nominal();
        spec.set("v_b_m3", 12.5).unwrap();
        assert_eq!(spec.v_b_m3, 12.5);
        assert_eq!(spec.get("v_b_m3").unwrap(), 12.5);
        assert!(matches!(
            spec.set("v_b_m3", -1.0),
            Err(TurbineError::InvalidParameter { value, .. }) if value == -1.0
        ));
        assert!(matches!(
            spec.set("eta_burner", 1.2),
            Err(TurbineError::InvalidParameter { .. })
        ));
        assert!(matches!(
            spec.set("tau_a_secs", f64::NAN),
            Err(TurbineError::InvalidParameter { .. })
        ));
        assert!(matches!(
            spec.set("no_such_param", 1.0),
            Err(TurbineError::UnknownParameter { .. })
        ));
        assert_eq!(
            spec.v_b_m3, 12.5,
            "a rejected set leaves the value unchanged"
        );
    }

    #[test]
    fn single_overrides_are_checked_against_the_table() {
        let cases = [
            ("v_b_m3", 3.0, true),
            ("v_b_m3", 0.0, false),
            ("v_b_m3", f64::NAN, false),
            ("eta_burner", 1.0, true),
            ("eta_burner", 1.01, false),
            ("k_rs", 0.0, true),
            ("k_rs", -0.1, false),
            ("base_pr", 1.0, false),
            ("choke_speed_exp", -2.0, true),
            ("choke_speed_exp", f64::INFINITY, false),
            ("loss_l2_w", 0.0, true),
        ];
        for (name, value, ok) in cases {
            assert_eq!(
                PlantSpec::check(name, value).is_ok(),
                ok,
                "{name} = {value}"
            );
            let mut spec = PlantSpec::nominal();
            assert_eq!(spec.set(name, value).is_ok(), ok, "{name} = {value}");
        }
        assert!(matches!(
            PlantSpec::check("v_b_m3", 0.0),
            Err(TurbineError::InvalidParameter { value, .. }) if value == 0.0
        ));
        assert!(matches!(
            PlantSpec::check("v_b", 3.0),
            Err(TurbineError::UnknownParameter { .. })
        ));
    }

    #[test]
    fn validate_catches_direct_field_edits() {
        let mut spec = PlantSpec::nominal();
        spec.base_eta_c = 1.3;
        assert!(matches!(
            spec.validate(),
            Err(TurbineError::InvalidParameter { ref name, .. }) if name == "base_eta_c"
        ));
        let mut spec = PlantSpec::nominal();
        spec.igv_min_load_deg = 90.0;
        assert!(spec.validate().is_err());
    }
}
