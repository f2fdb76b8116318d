//! Fault isolation (issue 14, the paper's open problem 1): which fault hypothesis explains an
//! alarm, how large it is, and how sure the answer is. Plant-agnostic: a hypothesis is an
//! additive fault direction `R1`, `R2` on the realisation (method.md §3.1; a sensor bias on each
//! output, a bias on each input), or a measured unit response.
//!
//! - [`FaultResponse`]: the fault-to-residual transfer of a residual generator per hypothesis,
//!   static (DC) gain and step response over a window.
//! - [`IncidenceMatrix`]: the 0/1 signature matrix by a stated threshold rule, and
//!   [`Isolability`]: which hypotheses are isolable, structurally and directionally, with the
//!   reason when not (zero column, equal columns, parallel dynamic signatures).
//! - Schemes, both online ([`Monitor`], sample by sample) and batch ([`Isolator::isolate`]),
//!   deterministic:
//!   - `signature` ([`SignatureIsolator`]): the structured residual bank [`StructuredBank`]
//!     (design residuals plus parity residuals insensitive to one input each) and pattern
//!     matching against a three-valued signature matrix;
//!   - `glr` ([`Glr`]): the generalised likelihood ratio over the hypotheses with the
//!     covariance-weighted least-squares size of [`SizeEstimator`] and a margin calibrated on
//!     fault-free records ([`GlrCalibration`]).
//! - Every [`Decision`] carries the verdict (a hypothesis or `unknown`), the size with its
//!   confidence interval in the units of the fault direction, the decision sample (the isolation
//!   time from a known onset by [`Decision::isolation_delay`]) and the runner-up with its score.
//!
//! A typical flow for one design: [`FaultResponse::from_generator`] over `L + D` lags;
//! [`NoiseCalibration`] on fault-free residuals; [`SizeEstimator::new`]; [`GlrCalibration`] on
//! the same records (pseudo-alarm at the onset sample) for the margin and the variance
//! inflation; for `signature`, [`StructuredBank::new`], its fault-free outputs through
//! [`crate::evaluate::ThresholdCalibration`] for the firing thresholds, then [`SignatureIsolator::new`].

mod bank;
mod decision;
mod error;
mod estimate;
mod glr;
mod incidence;
mod isolability;
mod noise;
mod response;
mod scheme;
mod signature;

pub use bank::{BankConfig, BankFilter, BankState, StructuredBank};
pub use decision::{Candidate, Decision, Score, Verdict};
pub use error::IsolateError;
pub use estimate::{EstimatorConfig, SizeEstimate, SizeEstimator};
pub use glr::{Glr, GlrCalibration, GlrMonitor, MarginRule, WindowStats};
pub use incidence::{GainKind, IncidenceMatrix, IncidenceRule};
pub use isolability::{
    HypothesisIsolability, Isolability, IsolabilityConfig, NotIsolable, PairIsolability,
};
pub use noise::{NoiseCalibration, NoiseModel};
pub use response::FaultResponse;
pub use scheme::{Isolator, Monitor};
pub use signature::{Entry, SignatureConfig, SignatureIsolator, SignatureMonitor};
