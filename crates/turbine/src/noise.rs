//! Measurement noise (turbine-model.md §3.4): white Gaussian noise on the eight measured signals
//! `[alpha, m_f, p_ic, p_oc, p_ot, t_oc, t_ot, p_e]`, added at the sample instants. Each level is an
//! absolute standard deviation or a percentage of a reference value; a global scale multiplies all
//! of them. One seeded ChaCha8 stream draws eight standard normals per sample in signal order, so a
//! given seed gives the same noise whether it is applied after the simulation (open loop) or
//! inside the loop (closed loop).

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use crate::error::{Result, TurbineError};
use crate::signal::{N_SIGNALS, Signal, SignalMeans};

/// Noise level of one signal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum NoiseLevel {
    /// Standard deviation in the signal's SI unit (deg, kg/s, Pa, K, W).
    Absolute(f64),
    /// Standard deviation in percent of the signal's reference value in the [`SignalMeans`]
    /// passed to [`NoiseSpec::resolve`]: [`SignalMeans::base_load`] for "% of the base value"
    /// (as in §3.4), [`SignalMeans::from_trajectory`] for "% of the run mean".
    PercentOfReference(f64),
}

/// Noise levels of the eight signals and a global scale.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NoiseSpec {
    /// Levels in [`Signal`] order.
    pub levels: [NoiseLevel; N_SIGNALS],
    /// Global multiplier of every level (the regime study uses 0.1, 0.3, 1, 3).
    pub scale: f64,
}

/// Resolved absolute standard deviations (scale included), in [`Signal`] order.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NoiseSigmas {
    /// Standard deviations (deg, kg/s, Pa, Pa, Pa, K, K, W).
    pub sigma: [f64; N_SIGNALS],
}

impl NoiseSpec {
    /// The §3.4 instrument-class levels: 0.05 deg, 0.005 kg/s, 0.05 mbar, 0.01 bar, 0.1 mbar,
    /// 0.5 K, 0.5 K, 0.05 MW; scale 1.
    #[must_use]
    pub fn section_3_4() -> Self {
        Self {
            levels: [
                NoiseLevel::Absolute(0.05),
                NoiseLevel::Absolute(0.005),
                NoiseLevel::Absolute(5.0),
                NoiseLevel::Absolute(1000.0),
                NoiseLevel::Absolute(10.0),
                NoiseLevel::Absolute(0.5),
                NoiseLevel::Absolute(0.5),
                NoiseLevel::Absolute(0.05e6),
            ],
            scale: 1.0,
        }
    }

    /// No noise at all.
    #[must_use]
    pub fn none() -> Self {
        Self {
            levels: [NoiseLevel::Absolute(0.0); N_SIGNALS],
            scale: 0.0,
        }
    }

    /// The same levels with global scale `scale`.
    #[must_use]
    pub fn scaled(mut self, scale: f64) -> Self {
        self.scale = scale;
        self
    }

    /// The absolute standard deviations, percentages resolved against `reference`.
    ///
    /// # Errors
    /// [`TurbineError::InvalidConfig`] for a negative or non-finite level or scale, or a
    /// non-finite reference value behind a percentage.
    pub fn resolve(&self, reference: &SignalMeans) -> Result<NoiseSigmas> {
        if !(self.scale.is_finite() && self.scale >= 0.0) {
            return Err(TurbineError::InvalidConfig {
                name: "noise_scale",
                value: self.scale,
                reason: "must be finite and >= 0",
            });
        }
        let mut sigma = [0.0; N_SIGNALS];
        for (i, level) in self.levels.iter().enumerate() {
            let value = match *level {
                NoiseLevel::Absolute(s) => s,
                NoiseLevel::PercentOfReference(p) => {
                    let r = reference.get(Signal::ALL[i]);
                    if !r.is_finite() {
                        return Err(TurbineError::InvalidConfig {
                            name: "noise_reference",
                            value: r,
                            reason: "reference value must be finite",
                        });
                    }
                    p / 100.0 * r.abs()
                }
            };
            if !(value.is_finite() && value >= 0.0) {
                return Err(TurbineError::InvalidConfig {
                    name: "noise_sigma",
                    value,
                    reason: "must be finite and >= 0",
                });
            }
            sigma[i] = value * self.scale;
        }
        Ok(NoiseSigmas { sigma })
    }
}

impl NoiseSigmas {
    /// No noise.
    #[must_use]
    pub fn zero() -> Self {
        Self {
            sigma: [0.0; N_SIGNALS],
        }
    }
}

/// Seeded noise source: eight draws per sample, in [`Signal`] order.
#[derive(Debug, Clone)]
pub struct NoiseStream {
    rng: ChaCha8Rng,
    sigma: [f64; N_SIGNALS],
}

impl NoiseStream {
    /// A stream with standard deviations `sigmas` and seed `seed`.
    #[must_use]
    pub fn new(sigmas: &NoiseSigmas, seed: u64) -> Self {
        Self {
            rng: ChaCha8Rng::seed_from_u64(seed),
            sigma: sigmas.sigma,
        }
    }

    /// The noise of the next sample (always eight draws, even where sigma is zero).
    pub fn next_sample(&mut self) -> [f64; N_SIGNALS] {
        let mut out = [0.0; N_SIGNALS];
        for (o, s) in out.iter_mut().zip(self.sigma) {
            let z: f64 = StandardNormal.sample(&mut self.rng);
            *o = s * z;
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percent_levels_resolve_against_the_reference() {
        let mut spec = NoiseSpec::section_3_4().scaled(3.0);
        spec.levels[Signal::PE.index()] = NoiseLevel::PercentOfReference(0.1);
        let mut values = [1.0; N_SIGNALS];
        values[Signal::PE.index()] = 40.0e6;
        let sigmas = spec.resolve(&SignalMeans { values }).unwrap();
        assert!((sigmas.sigma[Signal::PE.index()] - 3.0 * 40.0e3).abs() < 1e-6);
        assert!((sigmas.sigma[Signal::TOt.index()] - 1.5).abs() < 1e-12);
        spec.scale = -1.0;
        assert!(spec.resolve(&SignalMeans { values }).is_err());
    }

    #[test]
    fn stream_has_the_requested_moments() {
        let spec = NoiseSpec::section_3_4();
        let sigmas = spec.resolve(&SignalMeans { values: [1.0; 8] }).unwrap();
        let mut stream = NoiseStream::new(&sigmas, 7);
        let n = 20_000;
        let (mut sum, mut sq) = (0.0, 0.0);
        for _ in 0..n {
            let v = stream.next_sample()[Signal::POc.index()];
            sum += v;
            sq += v * v;
        }
        let std = (sq / n as f64).sqrt();
        assert!((sum / n as f64).abs() < 30.0);
        assert!((std / 1000.0 - 1.0).abs() < 0.03, "{std}");
    }
}
