//! Shaft and generator (turbine-model.md §2.7 and eq. 1.4): shaft power `P_sh = P_t - P_c`,
//! lumped bearing/gear/generator losses `P_loss = L0 + L2 (P_sh / P_sh0)^2`, electrical power
//! `P_e = P_sh - P_loss`, and, islanded only, the speed `dN/dt = (P_e - P_load) / (2 H S_b N)`.

use crate::calibration::PlantCalibration;
use crate::params::PlantSpec;

/// How the generator is connected (§1.4).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Connection {
    /// Synchronous with the grid: `N = f_grid / 50` is an input, 15 states.
    Grid,
    /// Islanded on a load: the shaft speed is the 16th state, driven by the load power. There is
    /// no speed governor in this crate: an open-loop programme whose fuel does not match the load
    /// lets the speed drift until the run ends with a typed [`crate::Unphysical`] error.
    Islanded,
}

/// Shaft losses and inertia.
#[derive(Debug, Clone, PartialEq)]
pub struct Shaft {
    /// Constant loss `L0` (W).
    pub l0_w: f64,
    /// Load-dependent loss at base `L2` (W).
    pub l2_w: f64,
    /// `1 / P_sh0` (1/W).
    pub inv_p_sh0: f64,
    /// `1 / (2 H S_b)` (1/J).
    pub inv_two_h_sb: f64,
}

/// Power split at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShaftPoint {
    /// Shaft power `P_sh` (W).
    pub p_sh_w: f64,
    /// Losses `P_loss` (W).
    pub p_loss_w: f64,
    /// Generator output `P_e` (W).
    pub p_e_w: f64,
}

impl Shaft {
    /// Builds the shaft from the calibration (L0, P_sh0) and the inertia parameters.
    #[must_use]
    pub fn new(spec: &PlantSpec, calibration: &PlantCalibration) -> Self {
        Self {
            l0_w: calibration.l0_w,
            l2_w: spec.loss_l2_w,
            inv_p_sh0: 1.0 / calibration.p_sh0_w,
            inv_two_h_sb: 1.0 / (2.0 * spec.inertia_h_secs * spec.s_base_va),
        }
    }

    /// Power split for turbine power `p_t` and compressor power `p_c` (§2.7).
    #[inline]
    #[must_use]
    pub fn evaluate(&self, p_t_w: f64, p_c_w: f64) -> ShaftPoint {
        let p_sh_w = p_t_w - p_c_w;
        let ratio = p_sh_w * self.inv_p_sh0;
        let p_loss_w = self.l0_w + self.l2_w * ratio * ratio;
        ShaftPoint {
            p_sh_w,
            p_loss_w,
            p_e_w: p_sh_w - p_loss_w,
        }
    }

    /// Speed derivative `dN/dt` (1/s) (eq. 1.4) for generator output `p_e` and load `p_load`.
    #[inline]
    #[must_use]
    pub fn dn_dt(&self, p_e_w: f64, p_load_w: f64, speed_pu: f64) -> f64 {
        (p_e_w - p_load_w) * self.inv_two_h_sb / speed_pu
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base_losses_give_published_power() {
        let spec = PlantSpec::nominal();
        let c = PlantCalibration::from_spec(&spec).unwrap();
        let shaft = Shaft::new(&spec, &c);
        let point = shaft.evaluate(c.p_t0_w, c.p_c0_w);
        assert!(
            (point.p_e_w - spec.base_p_e_w).abs() < 1e-3,
            "{}",
            point.p_e_w
        );
        assert!((point.p_e_w / point.p_sh_w - 0.971).abs() < 1e-9);
        // One MW of surplus accelerates a 5 s x 50 MVA shaft at 1/500 p.u./s.
        assert!((shaft.dn_dt(1.0e6, 0.0, 1.0) - 0.002).abs() < 1e-12);
    }
}
