//! System identification (method.md §1, decisions 1-2): ARX by least squares, MISO ARMAX by the
//! prediction error method, and the common-`Q`, `P` / per-region `D_i` structure of the paper.
//!
//! All least-squares problems (ARX, the initialisations, every Gauss-Newton step) are solved by a
//! streaming blocked Householder QR of the stacked rows; the Gram matrix is never formed. The
//! prediction filters always run over the whole record and region membership only weights the
//! cost, so non-contiguous operating regions are handled without concatenating segments.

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
