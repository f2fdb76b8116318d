//! Notes generated from findings: one note per cause, listing the cells it explains and stating the
//! measured numbers behind it, printed only when the run shows that cause.
//!
//! The explanations use steady-state quantities of the identified model (the model file of the
//! cell), so that they are facts of this run: for a residual generator with gain `K` on the
//! realisation of §2, the residual is `r = D_K(z)^{-1} [Q(z) y - P(z) u]` with
//! `D_K(z) = I + Σ_j (Q_j + K_j) z^-j` (method.md §3.1), so a constant sensor bias on `y_k` gives
//! the steady residual `D_K(1)^{-1} Q(1) e_k`, an actuator bias on `u_l` gives `D_K(1)^{-1} P(1) e_l`.
//! Divided by the component's threshold, that is the margin by which a 1 % fault clears the band:
//! the design with the larger margin detects smaller steps once the transient has passed.

use nalgebra::DMatrix;

use super::format::fmt_num;
use super::ratio::Ratio;
use crate::design::Design;
use crate::results::{CapCause, CellResult, Matrix, MdfAnswer, ModelFile, SignedSearch, Table2};
use crate::scenario::Scenario;
use crate::signal::{self, Signal};

fn to_matrix(rows: &Matrix) -> DMatrix<f64> {
    let n_rows = rows.len();
    let n_cols = rows.first().map_or(0, Vec::len);
    DMatrix::from_fn(n_rows, n_cols, |i, j| {
        rows.get(i)
            .and_then(|r| r.get(j))
            .copied()
            .unwrap_or(f64::NAN)
    })
}

/// Steady-state gains of one design: `[output][signal]`, % of the output's mean per % of the
/// faulty signal's mean (signals in [`Signal::ALL`] order), or `None` if `D_K(1)` is singular.
#[must_use]
pub fn steady_gains(model: &ModelFile, design: Design) -> Option<Vec<Vec<f64>>> {
    let m = model.outputs.len();
    let r = model.inputs.len();
    let k = to_matrix(&model.designs[design].k);
    let mut d_k = DMatrix::<f64>::identity(m, m);
    let mut q_1 = DMatrix::<f64>::identity(m, m);
    let mut p_1 = DMatrix::<f64>::zeros(m, r);
    for (j, q) in model.polynomial.q.iter().enumerate() {
        let q = to_matrix(q);
        if q.shape() != (m, m) || k.nrows() < (j + 1) * m {
            return None;
        }
        d_k += &q + k.rows(j * m, m);
        q_1 += q;
    }
    for p in &model.polynomial.p {
        p_1 += to_matrix(p);
    }
    let inv = d_k.try_inverse()?;
    let sensor = &inv * q_1;
    let actuator = &inv * p_1;
    // % of a channel's mean per normalised unit is 100 std / |mean|; the 100s cancel.
    let scale = |stats: Option<&crate::results::NormalisationEntry>| {
        stats.map_or(f64::NAN, |s| s.std / s.mean.abs())
    };
    Some(
        (0..m)
            .map(|out| {
                let out_scale = scale(model.normalisation.outputs.get(out));
                (0..r + m)
                    .map(|sig| {
                        let (gain, sig_scale) = if sig < r {
                            (
                                actuator[(out, sig)],
                                scale(model.normalisation.inputs.get(sig)),
                            )
                        } else {
                            (
                                sensor[(out, sig - r)],
                                scale(model.normalisation.outputs.get(sig - r)),
                            )
                        };
                        gain * out_scale / sig_scale
                    })
                    .collect()
            })
            .collect(),
    )
}

/// `|steady gain| / τ` of the faulted signal's own component (sensor) or of the component that
/// clears its band by the largest margin (actuator), per % of the mean.
fn margin(cell: &CellResult, scn: &Scenario, design: Design, sig: Signal) -> Option<f64> {
    let gains = steady_gains(&cell.model, design)?;
    let tau = &cell.model.designs[design]
        .thresholds
        .get(scn.thresholds.rule)
        .tau_pct;
    let column = sig.index();
    match signal::output_idx(sig) {
        Some(k) => Some(gains.get(k)?.get(column)?.abs() / tau.get(k)?),
        None => gains
            .iter()
            .zip(tau)
            .map(|(row, t)| row.get(column).map_or(0.0, |g| g.abs() / t))
            .fold(None, |best, v| Some(best.map_or(v, |b: f64| b.max(v)))),
    }
}

fn join(items: &[String]) -> String {
    match items.len() {
        0 => String::new(),
        1 => items[0].clone(),
        n => format!("{} and {}", items[..n - 1].join(", "), items[n - 1]),
    }
}

/// The Table-1 notes: one per robust design whose residual is not below the classical one on
/// some output.
#[must_use]
pub fn table1(scn: &Scenario, cell: &CellResult, ours: &[(Design, Vec<Ratio>)]) -> Vec<String> {
    let mut notes = Vec::new();
    let bound = cell.e_star.max_spectral_radius;
    let excluded: Vec<String> = cell
        .e_star
        .candidates
        .iter()
        .filter(|c| c.spectral_radius >= bound && c.j_max.is_some())
        .map(|c| format!("{} (ρ = {})", c.candidate, c.spectral_radius))
        .collect();
    if !excluded.is_empty() {
        notes.push(format!(
            "- E*: {} not eligible: ρ(A - E C) >= {bound}, so K = E would need a warm-up of more than {} samples \
             (5 time constants of its slowest mode; a zero of D_i next to the unit circle); E* = {} is the best of the others.",
            join(&excluded),
            (5.0 / -bound.ln()).round(),
            cell.e_star.chosen.as_deref().unwrap_or("none"),
        ));
    }
    for (design, ratios) in ours {
        let against: Vec<(usize, Ratio)> = ratios
            .iter()
            .enumerate()
            .filter(|(_, r)| r.against_robust())
            .map(|(k, r)| (k, *r))
            .collect();
        if against.is_empty() {
            continue;
        }
        let listed: Vec<String> = against
            .iter()
            .map(|(k, r)| format!("{} ({r})", signal::label(signal::OUTPUTS[*k])))
            .collect();
        let text = match design {
            Design::Decoupled => {
                let per_region: Vec<String> = against
                    .iter()
                    .map(|(k, _)| {
                        let values: Vec<String> = cell
                            .table1
                            .mse_region_pct2
                            .classical
                            .iter()
                            .zip(&cell.table1.mse_region_pct2.decoupled)
                            .map(|(c, d)| {
                                match (c.get(*k).copied().flatten(), d.get(*k).copied().flatten()) {
                                    (Some(c), Some(d)) => format!("{:.2}", c / d),
                                    _ => "—".to_owned(),
                                }
                            })
                            .collect();
                        format!(
                            "{} {}",
                            signal::label(signal::OUTPUTS[*k]),
                            values.join(" / ")
                        )
                    })
                    .collect();
                format!(
                    "- decoupled, against the paper's direction on {}: K = E* ({}) removes the state-coupled disturbance \
                     exactly only in the region whose E it is; elsewhere the mismatch E_j - E* remains, filtered by the zeros \
                     of D*. Per region (1 / 2 / 3, by increasing P_e) the classical / decoupled ratio is {}.",
                    join(&listed),
                    cell.e_star.chosen.as_deref().unwrap_or("none"),
                    join(&per_region)
                )
            }
            _ => format!(
                "- dead_beat, against the paper's direction on {}: the literal dead-beat residual is the equation error \
                 Q(z)y - P(z)u of order n = {}, a near {}-fold difference of the measurements that amplifies white \
                 measurement noise, while the classical observer low-passes it (method.md decision 9; regimes.md shows \
                 the ratio against the noise level).",
                join(&listed),
                scn.identification.order,
                scn.identification.order
            ),
        };
        notes.push(text);
    }
    notes
}

/// One search that ended at its cap without detection.
struct CapHit<'a> {
    design: Design,
    signal: Signal,
    load_pct: f64,
    search: &'a SignedSearch,
}

fn cap_hits(table: &Table2) -> Vec<CapHit<'_>> {
    let mut hits = Vec::new();
    for (design, cells) in table.cells.iter() {
        for (cell, &sig) in cells.iter().zip(&table.signals) {
            for load in &cell.per_load {
                for search in std::iter::once(&load.positive).chain(load.negative.as_ref()) {
                    if matches!(search.answer, MdfAnswer::NotDetected) {
                        hits.push(CapHit {
                            design,
                            signal: sig,
                            load_pct: load.load_pct,
                            search,
                        });
                    }
                }
            }
        }
    }
    hits
}

fn sign_word(sign: i8) -> &'static str {
    if sign > 0 { "positive" } else { "negative" }
}

/// The Table-2 notes on the caps: one per (signal, sign, cause) where some design's search ended at
/// that cap without detection, naming the loads and designs.
#[must_use]
pub fn table2_caps(table: &Table2) -> Vec<String> {
    let hits = cap_hits(table);
    let mut notes = Vec::new();
    let mut seen: Vec<(Signal, i8, String)> = Vec::new();
    for hit in &hits {
        let kind = match &hit.search.cap.cause {
            CapCause::SearchLimit => "limit".to_owned(),
            CapCause::Saturation { .. } => "saturation".to_owned(),
            CapCause::Unphysical { what, .. } => what.clone(),
        };
        let key = (hit.signal, hit.search.sign, kind.clone());
        if seen.contains(&key) {
            continue;
        }
        seen.push(key);
        let same: Vec<&CapHit<'_>> = hits
            .iter()
            .filter(|h| {
                h.signal == hit.signal
                    && h.search.sign == hit.search.sign
                    && std::mem::discriminant(&h.search.cap.cause)
                        == std::mem::discriminant(&hit.search.cap.cause)
            })
            .collect();
        let mut loads: Vec<String> = Vec::new();
        for h in &same {
            let detail = match &h.search.cap.cause {
                CapCause::SearchLimit => format!(
                    "{} % load (up to {} %)",
                    h.load_pct,
                    fmt_num(h.search.cap.size_pct)
                ),
                CapCause::Saturation { headroom } => format!(
                    "{} % load (the IGV sits {headroom:.2}° from its stop: {} saturates at {} % of the mean)",
                    h.load_pct,
                    sign_word(h.search.sign),
                    fmt_num(h.search.cap.size_pct)
                ),
                CapCause::Unphysical { failed_pct, .. } => format!(
                    "{} % load (between {} and {} %)",
                    h.load_pct,
                    fmt_num(h.search.cap.size_pct),
                    fmt_num(*failed_pct)
                ),
            };
            if !loads.contains(&detail) {
                loads.push(detail);
            }
        }
        let mut designs: Vec<&str> = same.iter().map(|h| h.design.name()).collect();
        designs.dedup();
        let label = signal::label(hit.signal);
        let text = match &hit.search.cap.cause {
            CapCause::SearchLimit => format!(
                "- {label}, {} sign: {} detect nothing up to the search limit `[mdf].max_pct` at {}.",
                sign_word(hit.search.sign),
                join(&designs.iter().map(|d| (*d).to_owned()).collect::<Vec<_>>()),
                join(&loads)
            ),
            CapCause::Saturation { .. } => format!(
                "- {label}, {} sign: the actuator saturates before any design detects it ({}) at {}; a larger bias acts as the \
                 saturated one, so the search stops there and the Table-2 cell takes the other sign where it is detected.",
                sign_word(hit.search.sign),
                join(&designs.iter().map(|d| (*d).to_owned()).collect::<Vec<_>>()),
                join(&loads)
            ),
            CapCause::Unphysical { what, .. } => format!(
                "- {label}, {} sign: a larger bias drives the plant out of its physical domain ({what}) at {}; {} detect \
                 nothing up to that boundary.",
                sign_word(hit.search.sign),
                join(&loads),
                join(&designs.iter().map(|d| (*d).to_owned()).collect::<Vec<_>>())
            ),
        };
        notes.push(text);
    }
    notes
}

/// The Table-2 notes on the ordering: one per (robust design, signal class) whose MDF is not below
/// the classical one, with the steady-state margins that explain it, and one on cells where neither
/// design detects anything.
#[must_use]
pub fn table2_order(
    scn: &Scenario,
    cell: &CellResult,
    table: &Table2,
    ours: &[(Design, Vec<Ratio>)],
) -> Vec<String> {
    let mut notes = Vec::new();
    for (design, ratios) in ours {
        for sensors in [true, false] {
            let against: Vec<(Signal, Ratio)> = Signal::ALL
                .iter()
                .zip(ratios)
                .filter(|(s, r)| {
                    signal::is_input(**s) != sensors
                        && table.cell(*design, **s).is_some()
                        && r.against_robust()
                })
                .map(|(s, r)| (*s, *r))
                .collect();
            if against.is_empty() {
                continue;
            }
            let listed: Vec<String> = against
                .iter()
                .map(|(s, r)| {
                    let margins = match (
                        margin(cell, scn, Design::Classical, *s),
                        margin(cell, scn, *design, *s),
                    ) {
                        (Some(c), Some(d)) => format!(
                            ", steady margin |g|/τ {} vs {} classical",
                            fmt_num(d),
                            fmt_num(c)
                        ),
                        _ => String::new(),
                    };
                    format!("{} (ratio {r}{margins})", signal::label(*s))
                })
                .collect();
            let why = match (design, sensors) {
                (Design::DeadBeat, true) => format!(
                    "the finite-memory residual Q(z)y - P(z)u sees a sensor step mostly in its first n = {} samples (its \
                     steady gain Q_kk(1) is small), and its thresholds are set by amplified white noise (decision 9)",
                    scn.identification.order
                ),
                (Design::DeadBeat, false) => "an actuator bias reaches the finite-memory residual through P(z) without the \
                     low-pass gain 1/D_K(1) that the classical observer applies to both the fault and the model mismatch"
                    .to_owned(),
                (_, true) => "K = E* makes the residual the innovation of one region: a sensor step passes through D*(z)^{-1} \
                     with a smaller steady gain than through the classical D_L(z)^{-1}, relative to the band each design needs"
                    .to_owned(),
                (_, false) => "an actuator bias moves every residual; with K = E* the steady response relative to the band is \
                     smaller than the classical observer's"
                    .to_owned(),
            };
            notes.push(format!(
                "- {}, not below classical on {}: {why}. A larger margin detects a smaller step once the transient has passed.",
                design.name(),
                join(&listed)
            ));
        }
        let undefined: Vec<String> = Signal::ALL
            .iter()
            .zip(ratios)
            .filter(|(s, r)| **r == Ratio::Undefined && table.cell(*design, **s).is_some())
            .map(|(s, _)| signal::label(*s).to_owned())
            .collect();
        if !undefined.is_empty() {
            notes.push(format!(
                "- {}: neither it nor the classical design detects {} up to the effective cap, so the two cannot be ordered.",
                design.name(),
                join(&undefined)
            ));
        }
    }
    notes
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::design::PerDesign;
    use crate::results::{
        ChannelStatistics, DesignModel, LoadMdf, MdfCell, NormalisationEntry, PerRule, Polynomial,
        SearchCap, ThresholdSet,
    };

    #[test]
    fn lists_join_with_commas_and_a_final_and() {
        let items: Vec<String> = ["a", "b", "c"].iter().map(|s| (*s).to_owned()).collect();
        assert_eq!(join(&items[..1]), "a");
        assert_eq!(join(&items[..2]), "a and b");
        assert_eq!(join(&items), "a, b and c");
        assert_eq!(join(&[]), "");
    }

    fn search(sign: i8, detected: Option<f64>, cap: f64, cause: CapCause) -> SignedSearch {
        SignedSearch {
            sign,
            answer: detected.map_or(MdfAnswer::NotDetected, |size_pct| MdfAnswer::Detected {
                size_pct,
                undetected_below_pct: None,
                median_delay_secs: Some(1.0),
            }),
            cap: SearchCap {
                size_pct: cap,
                cause,
            },
            runs: 20,
        }
    }

    fn cell(loads: Vec<LoadMdf>) -> MdfCell {
        MdfCell {
            mdf_pct: None,
            median_delay_secs: None,
            per_load: loads,
        }
    }

    /// α: the positive sign saturates at both loads without detection for every design (one note),
    /// the negative sign is detected (no note); M_f: detected below its surge cap (no note).
    fn table() -> Table2 {
        let saturated = |load_pct| LoadMdf {
            load_pct,
            positive: search(1, None, 2.87, CapCause::Saturation { headroom: 1.98 }),
            negative: Some(search(
                -1,
                Some(-2.1),
                72.0,
                CapCause::Saturation { headroom: 50.0 },
            )),
        };
        let fuel = LoadMdf {
            load_pct: 100.0,
            positive: search(
                1,
                Some(0.5),
                70.0,
                CapCause::Unphysical {
                    what: "surge".to_owned(),
                    failed_pct: 71.0,
                },
            ),
            negative: Some(search(-1, Some(-0.4), 100.0, CapCause::SearchLimit)),
        };
        let alpha = cell(vec![saturated(100.0), saturated(75.0)]);
        let m_f = cell(vec![fuel.clone(), fuel]);
        Table2 {
            signals: vec![Signal::Alpha, Signal::MFuel],
            loads_pct: vec![100.0, 75.0],
            cells: PerDesign::from_fn(|_| vec![alpha.clone(), m_f.clone()]),
        }
    }

    #[test]
    fn a_cap_note_appears_once_per_cause_and_only_where_a_search_ended_at_it() {
        let notes = table2_caps(&table());
        assert_eq!(notes.len(), 1, "{notes:?}");
        let note = &notes[0];
        assert!(
            note.starts_with("- α, positive sign: the actuator saturates"),
            "{note}"
        );
        assert!(
            note.contains("classical, decoupled and dead_beat"),
            "{note}"
        );
        assert!(
            note.contains("100 % load") && note.contains("75 % load"),
            "{note}"
        );
        assert!(
            note.contains("1.98°") && note.contains("2.8700 %"),
            "{note}"
        );
        assert!(!note.contains("M_f"), "{note}");
    }

    #[test]
    fn an_unphysical_cap_reports_its_interval() {
        let mut table = table();
        for cells in [&mut table.cells.classical, &mut table.cells.decoupled] {
            cells[1].per_load[0].positive.answer = MdfAnswer::NotDetected;
        }
        let notes = table2_caps(&table);
        let surge: Vec<&String> = notes.iter().filter(|n| n.contains("surge")).collect();
        assert_eq!(surge.len(), 1, "{notes:?}");
        assert!(
            surge[0].contains("between 70.0000 and 71.0000 %"),
            "{}",
            surge[0]
        );
        assert!(surge[0].contains("classical and decoupled"), "{}", surge[0]);
        assert!(!surge[0].contains("dead_beat"), "{}", surge[0]);
    }

    fn model(q1: f64, p1: f64, k1: f64) -> ModelFile {
        let one = NormalisationEntry {
            mean: 2.0,
            std: 2.0,
        };
        let design = DesignModel {
            k: vec![vec![k1]],
            w: vec![vec![1.0]],
            spectral_radius_a_minus_kc: 0.0,
            thresholds: PerRule::from_fn(|_| ThresholdSet {
                mean_pct: vec![0.0],
                tau_pct: vec![1.0],
            }),
        };
        ModelFile {
            schema_version: 3,
            description: String::new(),
            scenario: String::new(),
            sample_secs: 0.1,
            inputs: vec!["u".to_owned()],
            input_units: vec!["-".to_owned()],
            outputs: vec!["y".to_owned()],
            output_units: vec!["-".to_owned()],
            normalisation: ChannelStatistics {
                inputs: vec![one],
                outputs: vec![one],
            },
            polynomial: Polynomial {
                q: vec![vec![vec![q1]]],
                p: vec![vec![vec![p1]]],
                d: Vec::new(),
                lambda: Vec::new(),
            },
            a: vec![vec![-q1]],
            b: vec![vec![p1]],
            c: vec![vec![1.0]],
            e: Vec::new(),
            e_star: None,
            designs: PerDesign::from_fn(|_| design.clone()),
            columns: crate::results::ColumnNames {
                time: None,
                inputs: vec!["u".to_owned()],
                outputs: vec!["y".to_owned()],
            },
            regions: crate::results::RegionModel {
                method: "fcm".to_owned(),
                fuzzifier: 2.0,
                feature_mean: vec![0.0, 0.0],
                feature_std: vec![1.0, 1.0],
                centres: vec![vec![0.0, 0.0]],
                norm_matrices: None,
            },
            detection: crate::results::DetectionSettings {
                rule: "monte_carlo".to_owned(),
                consecutive_samples: 1,
                transient_samples: 50,
                window_samples: 100,
            },
            calibration: crate::results::CalibrationInfo {
                method: "monte_carlo".to_owned(),
                assumptions: String::new(),
                records: 300,
                window_samples: 100,
                false_alarm_probability: 0.01,
                kappa: 0.1,
                sigma_k: 4.0,
                block_samples: None,
                replicates: None,
                seed: None,
                held_out_samples: None,
            },
            data: Vec::new(),
            isolation: None,
        }
    }

    #[test]
    fn steady_gains_follow_d_k_q_and_p_at_z_equal_one() {
        // First order: Q = 1 - 0.5 z^-1, P = 0.3 z^-1. Dead-beat K = -Q_1 = 0.5: D_K = 1, so the
        // sensor gain is Q(1) = 0.5 and the actuator gain P(1) = 0.3.
        let gains = steady_gains(&model(-0.5, 0.3, 0.5), Design::DeadBeat).unwrap_or_default();
        assert!((gains[0][0] - 0.3).abs() < 1e-12, "{gains:?}");
        assert!((gains[0][1] - 0.5).abs() < 1e-12, "{gains:?}");
        // An observer pole at 0.8 (K = 0.5 - 0.8 + ... i.e. D_K = 1 - 0.8 z^-1): gains / 0.2.
        let gains = steady_gains(&model(-0.5, 0.3, -0.3), Design::Classical).unwrap_or_default();
        assert!((gains[0][0] - 1.5).abs() < 1e-12, "{gains:?}");
        assert!((gains[0][1] - 2.5).abs() < 1e-12, "{gains:?}");
        // D_K(1) = 0: no steady gain.
        assert!(steady_gains(&model(-0.5, 0.3, -0.5), Design::Classical).is_none());
    }
}
