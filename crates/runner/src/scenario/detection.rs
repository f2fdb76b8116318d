//! The validated `[detection]` section: the residual-evaluation study of issue 15 (which
//! detectors, their parameters, the fault shapes and the statistics' settings).

/// A detector of the study: the paper's band, the Monte Carlo band and the statistical detectors
/// of `fdd::evaluate` (chi-square, CUSUM per component and on the chi-square, GLR).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum DetectorChoice {
    /// The per-component band with the paper's single-record `(1 + κ) max` thresholds (the
    /// comparison row).
    Paper,
    /// The per-component band with the thresholds of `[thresholds].rule` (Monte Carlo by default).
    Threshold,
    /// The squared Mahalanobis norm over `chi2_window_samples`.
    Chi2,
    /// The two-sided CUSUM per standardised component.
    Cusum,
    /// The one-sided CUSUM on the chi-square statistic.
    CusumChi2,
    /// The window-limited GLR for a step of unknown size and onset.
    Glr,
}

impl DetectorChoice {
    /// Every detector, in report order.
    pub const ALL: [Self; 6] = [
        Self::Paper,
        Self::Threshold,
        Self::Chi2,
        Self::Cusum,
        Self::CusumChi2,
        Self::Glr,
    ];

    /// Name in files and tables.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Paper => "paper",
            Self::Threshold => "threshold",
            Self::Chi2 => "chi2",
            Self::Cusum => "cusum",
            Self::CusumChi2 => "cusum_chi2",
            Self::Glr => "glr",
        }
    }

    /// The detector named `name`.
    #[must_use]
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|d| d.name() == name)
    }
}

/// A fault shape of the study, applied to every `[mdf]` signal (actuator faults on the inputs,
/// sensor faults on the outputs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum FaultShape {
    /// A step bias at the onset (Table 2's fault), size in % of the mean.
    Abrupt,
    /// A ramp from the onset, rate in % of the mean per minute.
    Drift,
    /// A step that is on for `intermittent_duty` of every `intermittent_period_secs`, size in %.
    Intermittent,
}

impl FaultShape {
    /// Every shape, in report order.
    pub const ALL: [Self; 3] = [Self::Abrupt, Self::Drift, Self::Intermittent];

    /// Name in files and tables.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Abrupt => "abrupt",
            Self::Drift => "drift",
            Self::Intermittent => "intermittent",
        }
    }

    /// The unit of a size of this shape.
    #[must_use]
    pub fn unit(self) -> &'static str {
        match self {
            Self::Drift => "% of mean per minute",
            Self::Abrupt | Self::Intermittent => "% of mean",
        }
    }
}

/// `[detection]`, every default resolved (scenarios/README.md documents each key).
#[derive(Debug, Clone, PartialEq)]
pub struct DetectionStudy {
    /// Detectors, distinct, in the file's order.
    pub detectors: Vec<DetectorChoice>,
    /// Chi-square moving window `w`, samples (default 1).
    pub chi2_window_samples: usize,
    /// Shift `δ` (standard deviations) the CUSUMs are tuned to: drift `ν = δ / 2` per component,
    /// `δ² / 2` on the chi-square (default 1).
    pub cusum_shift_sigma: f64,
    /// GLR longest onset lag `M`, samples (default 200).
    pub glr_window_samples: usize,
    /// GLR lag spacing `r` (default 1.2).
    pub glr_lag_ratio: f64,
    /// Fault shapes, distinct, `abrupt` always among them.
    pub shapes: Vec<FaultShape>,
    /// Drift-rate scan start, % of mean per minute (default 0.001).
    pub drift_min_pct_per_min: f64,
    /// Drift-rate scan end (cap), % of mean per minute (default 100).
    pub drift_max_pct_per_min: f64,
    /// Intermittent burst period, s (default 10).
    pub intermittent_period_secs: f64,
    /// Intermittent duty, fraction of each period on (default 0.5).
    pub intermittent_duty: f64,
    /// Fault-free duration of the false-alarm-rate run of each test load, hours (default 24).
    pub far_hours: f64,
    /// Thresholds of each ROC curve, at least 20 (default 41).
    pub roc_points: usize,
}

impl DetectionStudy {
    /// Samples of one false-alarm-rate run.
    #[must_use]
    pub fn far_samples(&self) -> usize {
        super::types::samples_in(self.far_hours * 3600.0)
    }
}
