//! The effective cap of an actuator fault search (Table 2 and the detection study): the largest
//! size the search may try. `[mdf].max_pct` (or the study's scan cap), lowered to the saturation
//! size of the actuator (the distance from its mean position to its mechanical stop), then to the
//! last size at which the plant stays in its physical domain: the scan sizes are tried from the
//! top down to the largest one the plant survives, and the boundary between it and the smallest
//! failing size is bisected geometrically to the search's relative tolerance (decision 8's
//! bisection, applied to the physical boundary).

use fdd::evaluate::{MdfConfig, scan_sizes};

use super::bench::Bench;
use crate::results::{CapCause, SearchCap};
use crate::signal::Signal;

/// Where an actuator saturates: the headroom to its stop in the actuator's own unit (deg for the
/// IGV) and the search size it corresponds to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Saturation {
    /// Distance from the mean position to the stop, actuator units.
    pub headroom: f64,
    /// The search size at which the fault reaches the stop (% of the mean, or % of the mean per
    /// minute for a drift).
    pub size: f64,
}

/// The saturation of an actuator bias of sign `sign` on `sig` at test load `load_idx`, as a bias
/// size in % of the signal mean: the IGV in open loop (`None` for any other signal, or where the
/// mean position is not known, as in closed loop).
#[must_use]
pub fn saturation(bench: &Bench<'_>, sig: Signal, load_idx: usize, sign: i8) -> Option<Saturation> {
    if sig != Signal::Alpha {
        return None;
    }
    let position = *bench.igv_positions_deg().get(load_idx)?;
    let spec = bench.plant_spec();
    let headroom = if sign > 0 {
        spec.igv_max_deg - position
    } else {
        position - spec.igv_min_deg
    }
    .max(0.0);
    Some(Saturation {
        headroom,
        size: 100.0 * headroom / bench.mean(sig).abs(),
    })
}

/// The effective cap under `config` (see the module docs). `physical(size)` is `None` when the
/// fault at magnitude `size` keeps the plant in its domain, otherwise what failed.
pub fn effective_cap(
    config: &MdfConfig,
    saturation: Option<Saturation>,
    mut physical: impl FnMut(f64) -> anyhow::Result<Option<String>>,
) -> anyhow::Result<SearchCap> {
    let mut cap = SearchCap {
        size_pct: config.max_size_pct,
        cause: CapCause::SearchLimit,
    };
    if let Some(sat) = saturation
        && sat.size < cap.size_pct
    {
        cap = SearchCap {
            size_pct: sat.size,
            cause: CapCause::Saturation {
                headroom: sat.headroom,
            },
        };
    }
    let Some(mut what) = physical(cap.size_pct)? else {
        return Ok(cap);
    };
    let mut failed_pct = cap.size_pct;
    let limit = failed_pct;
    for &size in scan_sizes(config)?.iter().rev().filter(|&&s| s < limit) {
        match physical(size)? {
            Some(failure) => {
                what = failure;
                failed_pct = size;
            }
            None => {
                // Bisect the boundary between `size` (survived) and `failed_pct` (failed).
                let mut survived = size;
                for _ in 0..config.max_bisections {
                    if failed_pct - survived <= config.rel_tol * failed_pct {
                        break;
                    }
                    let mid = (survived * failed_pct).sqrt();
                    match physical(mid)? {
                        Some(failure) => {
                            what = failure;
                            failed_pct = mid;
                        }
                        None => survived = mid,
                    }
                }
                return Ok(SearchCap {
                    size_pct: survived,
                    cause: CapCause::Unphysical { what, failed_pct },
                });
            }
        }
    }
    // Even the smallest scan size fails: nothing below it survives.
    Ok(SearchCap {
        size_pct: config.min_size_pct,
        cause: CapCause::Unphysical { what, failed_pct },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn config() -> MdfConfig {
        MdfConfig {
            min_size_pct: 0.01,
            max_size_pct: 100.0,
            n_scan_points: 13,
            rel_tol: 0.01,
            max_bisections: 40,
            ..MdfConfig::standard(20)
        }
    }

    #[test]
    fn the_physical_boundary_is_bisected_to_the_tolerance() {
        let boundary = 7.3;
        let cap = effective_cap(&config(), None, |size| {
            Ok((size > boundary).then(|| "surge".to_owned()))
        })
        .unwrap();
        let CapCause::Unphysical { what, failed_pct } = &cap.cause else {
            panic!("{cap:?}");
        };
        assert_eq!(what, "surge");
        assert!(cap.size_pct <= boundary && boundary < *failed_pct);
        assert!(failed_pct - cap.size_pct <= 0.01 * failed_pct, "{cap:?}");
    }

    #[test]
    fn saturation_lowers_the_cap_and_a_surviving_plant_keeps_it() {
        let sat = Saturation {
            headroom: 3.0,
            size: 4.0,
        };
        let cap = effective_cap(&config(), Some(sat), |_| Ok(None)).unwrap();
        assert_eq!(cap.size_pct, 4.0);
        assert_eq!(cap.cause, CapCause::Saturation { headroom: 3.0 });
        let cap = effective_cap(&config(), None, |_| Ok(None)).unwrap();
        assert_eq!(cap.size_pct, 100.0);
        assert_eq!(cap.cause, CapCause::SearchLimit);
    }

    #[test]
    fn a_plant_failing_at_every_size_caps_at_the_smallest() {
        let cap = effective_cap(&config(), None, |_| Ok(Some("flameout".to_owned()))).unwrap();
        assert_eq!(cap.size_pct, 0.01);
        assert!(matches!(cap.cause, CapCause::Unphysical { .. }));
    }
}
