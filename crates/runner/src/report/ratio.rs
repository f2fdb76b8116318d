//! Ratios classical / robust of Tables 1-2. A minimal detectable fault may be "not detected up to
//! its cap", so a Table-2 ratio may only be known as a bound, taken against that cap.

use crate::design::Design;
use crate::results::{MdfAnswer, MdfCell, Table2};
use crate::signal::Signal;

/// A ratio classical / robust.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Ratio {
    /// Both sides known.
    Exact(f64),
    /// The robust side is not detected up to its cap: the ratio is below this value.
    Below(f64),
    /// The classical side is not detected up to its cap: the ratio is above this value.
    Above(f64),
    /// Neither side is detected up to its cap (or the cell does not exist).
    Undefined,
}

impl Ratio {
    /// `num / den`, `Undefined` unless finite.
    #[must_use]
    pub fn of(num: f64, den: f64) -> Self {
        let value = num / den;
        if value.is_finite() {
            Self::Exact(value)
        } else {
            Self::Undefined
        }
    }

    /// The ratio of two MDF cells (magnitudes); an undetected cell counts as its search cap, which
    /// turns the ratio into a bound.
    #[must_use]
    pub fn of_mdf(num: &MdfCell, den: &MdfCell) -> Self {
        match (num.mdf_pct, den.mdf_pct) {
            (Some(a), Some(b)) => Self::of(a.abs(), b.abs()),
            (Some(a), None) => match Self::of(a.abs(), cap_pct(den)) {
                Self::Exact(v) => Self::Below(v),
                other => other,
            },
            (None, Some(b)) => match Self::of(cap_pct(num), b.abs()) {
                Self::Exact(v) => Self::Above(v),
                other => other,
            },
            (None, None) => Self::Undefined,
        }
    }

    /// The value when both sides are known (the JSON and CSV cell; a bound is `null`/empty there,
    /// the MDF cells beside it carry the caps).
    #[must_use]
    pub fn exact(self) -> Option<f64> {
        match self {
            Self::Exact(v) => Some(v),
            _ => None,
        }
    }

    /// The robust design is known to be better (the paper's direction).
    #[must_use]
    pub fn favours_robust(self) -> bool {
        match self {
            Self::Exact(v) => v > 1.0,
            Self::Above(v) => v >= 1.0,
            Self::Below(_) | Self::Undefined => false,
        }
    }

    /// The robust design is known to be no better (against the paper's direction).
    #[must_use]
    pub fn against_robust(self) -> bool {
        match self {
            Self::Exact(v) | Self::Below(v) => v <= 1.0,
            Self::Above(_) | Self::Undefined => false,
        }
    }

    /// The CSV cell: the exact value, or empty.
    #[must_use]
    pub fn csv(self) -> String {
        self.exact().map_or_else(String::new, |v| v.to_string())
    }
}

impl std::fmt::Display for Ratio {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Exact(v) => write!(f, "{v:.2}"),
            Self::Below(v) => write!(f, "< {v:.2}"),
            Self::Above(v) => write!(f, "> {v:.2}"),
            Self::Undefined => f.write_str("—"),
        }
    }
}

/// Element-wise `num / den`.
#[must_use]
pub fn ratios(num: &[f64], den: &[f64]) -> Vec<Ratio> {
    num.iter()
        .zip(den)
        .map(|(a, b)| Ratio::of(*a, *b))
        .collect()
}

/// The size up to which an undetected cell was searched: the smallest effective cap among the
/// loads where the search found nothing (infinite when every load detected).
#[must_use]
pub fn cap_pct(cell: &MdfCell) -> f64 {
    cell.per_load
        .iter()
        .filter_map(|load| {
            let best = load.best();
            matches!(best.answer, MdfAnswer::NotDetected).then_some(best.cap.size_pct)
        })
        .fold(f64::INFINITY, f64::min)
}

/// The Table-2 ratios classical / `robust` for all 8 signals (`Undefined` where a signal was not
/// searched).
#[must_use]
pub fn mdf_ratios(table: &Table2, robust: Design) -> Vec<Ratio> {
    Signal::ALL
        .iter()
        .map(
            |&sig| match (table.cell(Design::Classical, sig), table.cell(robust, sig)) {
                (Some(classical), Some(robust)) => Ratio::of_mdf(classical, robust),
                _ => Ratio::Undefined,
            },
        )
        .collect()
}

/// The three ratio rows (ours twice, the paper's) of Tables 1 and 2.
#[must_use]
pub fn ratio_rows(ours_dec: &[Ratio], ours_db: &[Ratio], paper: &[Ratio]) -> Vec<Vec<String>> {
    [
        ("ours: classical / decoupled", ours_dec),
        ("ours: classical / dead_beat", ours_db),
        ("paper: classical / \"dead-beat\"", paper),
    ]
    .into_iter()
    .map(|(label, values)| {
        std::iter::once(label.to_owned())
            .chain(values.iter().map(ToString::to_string))
            .collect()
    })
    .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::results::{CapCause, LoadMdf, SearchCap, SignedSearch};

    fn mdf(size_pct: Option<f64>, cap_pct: f64) -> MdfCell {
        let answer = size_pct.map_or(MdfAnswer::NotDetected, |size_pct| MdfAnswer::Detected {
            size_pct,
            undetected_below_pct: None,
            median_delay_secs: Some(0.1),
        });
        MdfCell {
            mdf_pct: size_pct,
            median_delay_secs: size_pct.map(|_| 0.1),
            per_load: vec![LoadMdf {
                load_pct: 100.0,
                positive: SignedSearch {
                    sign: 1,
                    answer,
                    cap: SearchCap {
                        size_pct: cap_pct,
                        cause: CapCause::SearchLimit,
                    },
                    runs: 20,
                },
                negative: None,
            }],
        }
    }

    #[test]
    fn an_undetected_mdf_makes_its_ratio_a_bound_at_the_cap() {
        let detected = mdf(Some(3.0), 100.0);
        let capped = mdf(None, 60.0);
        assert_eq!(
            Ratio::of_mdf(&detected, &mdf(Some(1.5), 100.0)),
            Ratio::Exact(2.0)
        );
        // The robust side is undetected up to 60 %: classical / robust < 3 / 60.
        assert_eq!(Ratio::of_mdf(&detected, &capped), Ratio::Below(0.05));
        assert_eq!(Ratio::of_mdf(&capped, &detected), Ratio::Above(20.0));
        assert_eq!(Ratio::of_mdf(&capped, &capped), Ratio::Undefined);
        assert_eq!(Ratio::Below(0.05).to_string(), "< 0.05");
        assert_eq!(Ratio::Above(20.0).to_string(), "> 20.00");
        assert_eq!(Ratio::Undefined.to_string(), "—");
        assert_eq!(Ratio::Below(0.05).exact(), None);
        assert_eq!(Ratio::Below(0.05).csv(), "");
    }

    #[test]
    fn the_paper_direction_counts_only_what_is_known() {
        assert!(Ratio::Exact(1.2).favours_robust());
        assert!(!Ratio::Exact(1.0).favours_robust());
        assert!(Ratio::Exact(1.0).against_robust());
        assert!(Ratio::Above(2.0).favours_robust());
        assert!(!Ratio::Above(0.5).favours_robust());
        assert!(!Ratio::Above(0.5).against_robust());
        assert!(Ratio::Below(0.03).against_robust());
        assert!(!Ratio::Below(3.0).against_robust());
        assert!(!Ratio::Undefined.favours_robust());
        assert!(!Ratio::Undefined.against_robust());
        assert_eq!(Ratio::of(1.0, 0.0), Ratio::Undefined);
    }
}
