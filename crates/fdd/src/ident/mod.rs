//! System identification (method.md §1, decisions 1-2): ARX by least squares, MISO ARMAX by the
//! prediction error method, and the common-`Q`, `P` / per-region `D_i` structure of the paper.
//!
//! All least-squares problems (ARX, the initialisations, every Gauss-Newton step) are solved by a
//! streaming blocked Householder QR of the stacked rows; the Gram matrix is never formed. The
//! prediction filters always run over the whole record and region membership only weights the
//! cost, so non-contiguous operating regions are handled without concatenating segments.
//!
//! # Example
//!
//! ```
//! use fdd::data::{IoData, Normalisation};
//! use fdd::ident::{self, PemConfig, ValidationConfig};
//! use nalgebra::DMatrix;
//! use rand::{RngExt, SeedableRng};
//! use rand_chacha::ChaCha8Rng;
//!
//! // y(t) = 1.2 y(t-1) - 0.5 y(t-2) + 0.8 u(t-1) + e(t) + 0.5 e(t-1) around a raw level of 10.
//! let mut rng = ChaCha8Rng::seed_from_u64(1);
//! let n = 2000;
//! let u: Vec<f64> = (0..n).map(|_| if rng.random::<bool>() { 1.0 } else { -1.0 }).collect();
//! let e: Vec<f64> = (0..n).map(|_| 0.1 * (rng.random::<f64>() - 0.5)).collect();
//! let mut y = vec![10.0; n];
//! for t in 2..n {
//!     let (y1, y2) = (y[t - 1] - 10.0, y[t - 2] - 10.0);
//!     y[t] = 10.0 + 1.2 * y1 - 0.5 * y2 + 0.8 * u[t - 1] + e[t] + 0.5 * e[t - 1];
//! }
//! let raw = IoData::unnamed(DMatrix::from_vec(n, 1, u), DMatrix::from_vec(n, 1, y), 0.1)?;
//! let norm = Normalisation::fit(&raw)?;
//! let data = norm.apply(&raw)?;
//! let fit = ident::armax(&data, 2, &PemConfig::standard())?;
//! assert!((fit.outputs[0].params.a()[0] + 1.2).abs() < 0.05);
//! let report = ident::validate(&fit.model, &data, None, &ValidationConfig::standard())?;
//! assert!(report.outputs[0].one_step_fit_pct.is_some_and(|fit_pct| fit_pct > 90.0));
//! # Ok::<(), fdd::FddError>(())
//! ```

mod armax;
mod arx;
mod error;
mod init;
mod pem;
mod poly;
mod predict;
mod predictor;
mod qr;
mod regional;
mod regression;
mod validate;
mod weights;

pub use self::armax::{
    ArmaxFit, MisoArmaxFit, MisoArmaxParams, armax, armax_miso, armax_miso_from,
};
pub use self::arx::{ArxFit, ArxOutputFit, arx};
pub use self::error::{IdentError, RankCause};
pub use self::pem::{PemConfig, PemSummary, StopReason};
pub use self::predict::{predict_one_step, prediction_errors, simulate};
pub use self::regional::{
    JointOutputFit, RegionOutputFit, RegionalConfig, RegionalFit, regional_armax,
};
pub use self::validate::{
    OutputValidation, RegionFit, ValidationConfig, ValidationReport, Whiteness, fit_pct, validate,
    whiteness,
};
pub use self::weights::{HardWeightRule, RegionWeights};
