//! The output files: Tables 1-2 and the regime study (Markdown and CSV, the paper's values beside
//! ours, with the protocol stated in each file), `summary.json`, `models.json`, the explicit fault
//! runs (`faults.csv`), the figures and the recordings. All are staged and committed together.

use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

use anyhow::Context;
use fdd::evaluate::MdfAnswer;
use fdd::norms::CandidateId;
use nalgebra::DMatrix;
use serde_json::{Value, json};
use turbine::SignalMeans;

use crate::figures::{self, RatioPlot, Series};
use crate::output::Staging;
use crate::pipeline::detection::{Mdf, RULES};
use crate::pipeline::model::DirectOutcome;
use crate::pipeline::residuals::Design;
use crate::pipeline::runs::Logged;
use crate::pipeline::{ScaleResult, Timings};
use crate::plant::PlantSetup;
use crate::recording;
use crate::scenario::{MdfSearch, SAMPLE_SECS, Scenario};
use crate::signal::{self, Signal};

/// The paper's Table 1 (mean squares of the fault-free residuals), outputs p_ic .. P_e.
pub const PAPER_TABLE1_CLASSICAL: [f64; 6] = [13.29, 7.56, 15.34, 20.22, 21.57, 19.70];
/// The paper's Table 1, its robust ("dead-beat") observer.
pub const PAPER_TABLE1_ROBUST: [f64; 6] = [1.04, 1.22, 0.67, 1.55, 1.58, 0.70];
/// The paper's Table 2 (minimal detectable faults, % of mean), signals α .. P_e.
pub const PAPER_TABLE2_CLASSICAL: [f64; 8] = [4.0, 4.0, 5.0, 7.0, 5.0, 5.0, 2.5, 1.7];
/// The paper's Table 2, its robust ("dead-beat") observer.
pub const PAPER_TABLE2_ROBUST: [f64; 8] = [0.8, 1.3, 0.08, 0.08, 0.8, 0.7, 0.05, 0.2];

fn fmt_num(value: f64) -> String {
    if !value.is_finite() {
        return "—".to_owned();
    }
    let abs = value.abs();
    if abs != 0.0 && !(1e-3..1e4).contains(&abs) {
        format!("{value:.3e}")
    } else {
        format!("{value:.4}")
    }
}

/// A ratio classical / robust. A minimal detectable fault may be "not detected up to its cap", so
/// a Table-2 ratio may only be known as a bound.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Ratio {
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
    fn of(num: f64, den: f64) -> Self {
        let value = num / den;
        if value.is_finite() {
            Self::Exact(value)
        } else {
            Self::Undefined
        }
    }

    /// The ratio of two MDF cells; an undetected cell counts as its search cap, which turns the
    /// ratio into a bound.
    fn of_mdf(num: &Mdf, den: &Mdf) -> Self {
        match (num.size_pct, den.size_pct) {
            (Some(a), Some(b)) => Self::of(a, b),
            (Some(a), None) => match Self::of(a, mdf_cap(den)) {
                Self::Exact(v) => Self::Below(v),
                other => other,
            },
            (None, Some(b)) => match Self::of(mdf_cap(num), b) {
                Self::Exact(v) => Self::Above(v),
                other => other,
            },
            (None, None) => Self::Undefined,
        }
    }

    /// The value when both sides are known (the JSON and CSV cell; a bound is `null`/empty there,
    /// the MDF cells beside it carry the caps).
    fn exact(self) -> Option<f64> {
        match self {
            Self::Exact(v) => Some(v),
            _ => None,
        }
    }

    /// The robust design is known to be better (the paper's direction).
    fn favours_robust(self) -> bool {
        match self {
            Self::Exact(v) => v > 1.0,
            Self::Above(v) => v >= 1.0,
            Self::Below(_) | Self::Undefined => false,
        }
    }

    /// The robust design is known to be no better (against the paper's direction).
    fn against_robust(self) -> bool {
        match self {
            Self::Exact(v) | Self::Below(v) => v <= 1.0,
            Self::Above(_) | Self::Undefined => false,
        }
    }

    fn csv(self) -> String {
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

fn ratios(num: &[f64], den: &[f64]) -> Vec<Ratio> {
    num.iter()
        .zip(den)
        .map(|(a, b)| Ratio::of(*a, *b))
        .collect()
}

/// The Table-2 ratios classical / `robust` for all 8 signals (`Undefined` where a signal was not
/// searched).
fn mdf_ratios(cfg: &MdfSearch, table: &[Vec<Mdf>], robust: Design) -> Vec<Ratio> {
    Signal::ALL
        .iter()
        .map(|&sig| {
            cfg.signals
                .iter()
                .position(|s| *s == sig)
                .map_or(Ratio::Undefined, |c| {
                    Ratio::of_mdf(
                        &table[Design::Classical as usize][c],
                        &table[robust as usize][c],
                    )
                })
        })
        .collect()
}

/// The three ratio rows (ours twice, the paper's) of Tables 1 and 2.
fn ratio_rows(ours_dec: &[Ratio], ours_db: &[Ratio], paper: &[Ratio]) -> Vec<Vec<String>> {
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

fn md_table(header: &[String], rows: &[Vec<String>]) -> String {
    let mut text = format!(
        "| {} |\n|{}|\n",
        header.join(" | "),
        header.iter().map(|_| "---").collect::<Vec<_>>().join("|")
    );
    for row in rows {
        let _ = writeln!(text, "| {} |", row.join(" | "));
    }
    text
}

fn csv_bytes(header: &[String], rows: &[Vec<String>]) -> anyhow::Result<Vec<u8>> {
    let mut writer = csv::Writer::from_writer(Vec::new());
    writer.write_record(header)?;
    for row in rows {
        writer.write_record(row)?;
    }
    writer
        .into_inner()
        .map_err(|err| anyhow::anyhow!("formatting a CSV file: {err}"))
}

/// The size up to which an undetected MDF was searched: the smallest cap among the loads where the
/// search found nothing (infinite when every load detected).
fn mdf_cap(mdf: &Mdf) -> f64 {
    mdf.per_load
        .iter()
        .filter_map(|r| match r.answer {
            MdfAnswer::NotDetected { cap_pct } => Some(cap_pct),
            MdfAnswer::Detected { .. } => None,
        })
        .fold(f64::INFINITY, f64::min)
}

fn fmt_mdf(mdf: &Mdf) -> String {
    match (mdf.size_pct, mdf.median_delay_secs) {
        (Some(size), Some(delay)) => format!("{} % ({delay:.1} s)", fmt_num(size)),
        (Some(size), None) => format!("{} %", fmt_num(size)),
        (None, _) => format!("> {} % (not detected)", fmt_num(mdf_cap(mdf))),
    }
}

/// The protocol paragraph shared by the tables.
fn protocol_text(scn: &Scenario, main: &ScaleResult) -> String {
    let test = &scn.test;
    let thr = &scn.thresholds;
    format!(
        "Protocol: scenario `{name}`, master seed {seed} (every stream derived from it). Identification record: \
         loads {ident_loads:?} % with {ident_dwell} s dwells and {ident_ramp} s ramps ({ident_n} samples at {ts} s); \
         validation record: loads {val_loads:?} %, {val_n} samples, other seeds. Open-loop scheduled inputs with \
         {exc:?} excitation. Measurement noise: turbine-model.md §3.4 levels x {noise}. Clustering: {method:?}, \
         M = {m} regions. Model: MIMO ARMAX order {order}, common Q, P, one D_i per region, PEM. Test records: \
         steady loads {test_loads:?} %, {test_n} samples each ({tr} s transient, {pre} s before the onset, {hor} s \
         horizon; the transient is lengthened to the slowest observer's, method.md §5), first inspected sample T0 = {t0}; S = {s} noise seeds per load; thresholds: {rule} rule \
         (P_fa = {pfa} over a test window, κ = {kappa}, {cal} calibration seeds per load over {real} excitation \
         realisations); measured false-alarm fractions on {fa} further fault-free seeds per load. Residuals are in \
         % of the signal mean (decision 6); fault sizes in % of the signal mean over the identification record.",
        name = scn.name,
        seed = scn.seed,
        ident_loads = scn.identification_record.loads_pct,
        ident_dwell = scn.identification_record.dwell_secs,
        ident_ramp = scn.identification_record.ramp_secs,
        ident_n = scn.identification_record.n_samples(),
        ts = SAMPLE_SECS,
        val_loads = scn.validation_record.loads_pct,
        val_n = scn.validation_record.n_samples(),
        exc = scn.programme.excitation,
        noise = scn.noise.scale,
        method = scn.clustering.method,
        m = scn.clustering.regions,
        order = scn.identification.order,
        test_loads = test.loads_pct,
        test_n = main.detection.layout.n_samples,
        tr = test.transient_secs,
        pre = test.pre_onset_secs,
        hor = test.horizon_secs,
        t0 = main.detection.layout.t0_idx,
        s = test.seeds,
        rule = thr.rule.name(),
        pfa = thr.false_alarm_probability,
        kappa = thr.kappa,
        cal = scn.calibration.seeds,
        real = scn.calibration.excitation_realisations,
        fa = test.false_alarm_seeds,
    )
}

fn output_headers(first: &str) -> Vec<String> {
    std::iter::once(first.to_owned())
        .chain(signal::OUTPUTS.iter().map(|s| signal::label(*s).to_owned()))
        .collect()
}

fn all_headers(first: &str) -> Vec<String> {
    std::iter::once(first.to_owned())
        .chain(Signal::ALL.iter().map(|s| signal::label(*s).to_owned()))
        .collect()
}

fn table1_files(scn: &Scenario, main: &ScaleResult) -> anyhow::Result<(String, Vec<u8>)> {
    let mse = &main.table1.mse;
    let mut rows = Vec::new();
    for design in Design::ALL {
        let mut row = vec![format!("ours: {}", design.name())];
        row.extend(mse[design as usize].iter().map(|v| fmt_num(*v)));
        rows.push(row);
    }
    let mut paper_row = vec!["paper: classical observer".to_owned()];
    paper_row.extend(PAPER_TABLE1_CLASSICAL.iter().map(|v| fmt_num(*v)));
    rows.push(paper_row);
    let mut paper_row = vec!["paper: \"dead-beat\" observer (its robust design)".to_owned()];
    paper_row.extend(PAPER_TABLE1_ROBUST.iter().map(|v| fmt_num(*v)));
    rows.push(paper_row);
    let ours_dec = ratios(&mse[0], &mse[1]);
    let ours_db = ratios(&mse[0], &mse[2]);
    let paper = ratios(&PAPER_TABLE1_CLASSICAL, &PAPER_TABLE1_ROBUST);
    let ratio_rows = ratio_rows(&ours_dec, &ours_db, &paper);
    let mut notes = Vec::new();
    for (k, sig) in signal::OUTPUTS.iter().enumerate() {
        if ours_dec[k].against_robust() {
            notes.push(format!(
                "- {}: the decoupled residual is not below the classical one (ratio {}), against the paper's direction. \
                 K = E* removes the state-coupled disturbance only in the region whose E is E*; in the other regions \
                 the mismatch E_j - E* remains, filtered by the slow zeros of D*.",
                signal::label(*sig),
                ours_dec[k]
            ));
        }
        if ours_db[k].against_robust() {
            notes.push(format!(
                "- {}: the dead-beat residual is above the classical one (ratio {}). The paper's ordering does not hold \
                 for the literal dead-beat design at this noise level: its residual is the equation error Q(z)y - P(z)u, \
                 a near double difference that amplifies white measurement noise, while the classical observer low-passes \
                 it (method.md decision 9; see regimes.md).",
                signal::label(*sig),
                ours_db[k]
            ));
        }
    }
    let mut md = String::from("# Table 1: fault-free residual mean squares\n\n");
    let _ = writeln!(md, "{}\n", protocol_text(scn, main));
    let _ = writeln!(
        md,
        "Mean square of each residual component over the validation record after T0, in %² of the signal's mean \
         value. The paper's \"dead-beat observer\" row is its robust design, which is our `decoupled` design \
         (K = E*, method.md decision 4); our `dead_beat` row is the literal finite-memory design.\n"
    );
    md.push_str(&md_table(
        &output_headers("residual mean square [%²]"),
        &rows,
    ));
    md.push_str("\nRatios classical / robust (above 1: the robust design has the smaller residual, the paper's direction):\n\n");
    md.push_str(&md_table(&output_headers("ratio"), &ratio_rows));
    md.push_str(
        "\nAbsolute levels: our plant's noise is instrument-class (turbine-model.md §3.4), so our mean squares are orders \
         of magnitude below the paper's (decision 6); the comparable figures are the ratios.\n",
    );
    md.push_str("\nPer region (validation samples assigned to regions by the clustering; regions sorted by increasing P_e):\n\n");
    let mut region_rows = Vec::new();
    for design in Design::ALL {
        for (region, values) in main.table1.mse_region[design as usize].iter().enumerate() {
            let mut row = vec![format!(
                "{} region {} ({} samples)",
                design.name(),
                region + 1,
                main.table1.region_samples[region]
            )];
            row.extend(values.iter().map(|v| fmt_num(*v)));
            region_rows.push(row);
        }
    }
    md.push_str(&md_table(&output_headers("design, region"), &region_rows));
    md.push_str("\nNotes where ours goes against the paper's direction:\n\n");
    if notes.is_empty() {
        md.push_str("- none: every output follows the paper's ordering.\n");
    } else {
        md.push_str(&notes.join("\n"));
        md.push('\n');
    }
    let mut csv_rows = Vec::new();
    for design in Design::ALL {
        let mut row = vec!["mse_pct2".to_owned(), design.name().to_owned()];
        row.extend(mse[design as usize].iter().map(|v| v.to_string()));
        csv_rows.push(row);
    }
    for (name, values) in [
        ("paper_classical", PAPER_TABLE1_CLASSICAL),
        ("paper_dead_beat", PAPER_TABLE1_ROBUST),
    ] {
        let mut row = vec!["mse_pct2".to_owned(), name.to_owned()];
        row.extend(values.iter().map(|v| v.to_string()));
        csv_rows.push(row);
    }
    for (name, values) in [
        ("classical/decoupled", &ours_dec),
        ("classical/dead_beat", &ours_db),
        ("paper classical/dead_beat", &paper),
    ] {
        let mut row = vec!["ratio".to_owned(), name.to_owned()];
        row.extend(values.iter().map(|v| v.csv()));
        csv_rows.push(row);
    }
    let mut header = vec!["quantity".to_owned(), "design".to_owned()];
    header.extend(signal::OUTPUTS.iter().map(|s| s.name().to_owned()));
    Ok((md, csv_bytes(&header, &csv_rows)?))
}

fn table2_files(scn: &Scenario, main: &ScaleResult) -> anyhow::Result<Option<(String, Vec<u8>)>> {
    let (Some(mdf_cfg), Some(table)) = (&scn.mdf, &main.detection.mdf) else {
        return Ok(None);
    };
    let col_of = |sig: Signal| mdf_cfg.signals.iter().position(|s| *s == sig);
    let mut rows = Vec::new();
    for design in Design::ALL {
        let mut row = vec![format!("ours: {}", design.name())];
        row.extend(Signal::ALL.iter().map(|&sig| {
            col_of(sig).map_or("—".to_owned(), |c| fmt_mdf(&table[design as usize][c]))
        }));
        rows.push(row);
    }
    for (label, values) in [
        ("paper: classical observer", PAPER_TABLE2_CLASSICAL),
        (
            "paper: \"dead-beat\" observer (its robust design)",
            PAPER_TABLE2_ROBUST,
        ),
    ] {
        let mut row = vec![label.to_owned()];
        row.extend(values.iter().map(|v| format!("{} %", fmt_num(*v))));
        rows.push(row);
    }
    let ours_dec = mdf_ratios(mdf_cfg, table, Design::Decoupled);
    let ours_db = mdf_ratios(mdf_cfg, table, Design::DeadBeat);
    let paper = ratios(&PAPER_TABLE2_CLASSICAL, &PAPER_TABLE2_ROBUST);
    let ratio_rows = ratio_rows(&ours_dec, &ours_db, &paper);
    let mut notes = Vec::new();
    for (idx, sig) in Signal::ALL.iter().enumerate() {
        for (design, values, reason) in [
            (
                Design::Decoupled,
                &ours_dec,
                "the decoupled residual matches the innovations of one region only; where E* fits the test regions poorly, or where the fault direction is itself the decoupled one (K = E* lets a sensor step pass through its D*-filter with a large direct term that the thresholds also see), the classical observer's band is no wider",
            ),
            (
                Design::DeadBeat,
                &ours_db,
                "the finite-memory residual forgets a step fault after n = 2 samples (it sees the difference, not the level) and its thresholds are set by amplified white noise (decision 9)",
            ),
        ] {
            if values[idx].against_robust() {
                notes.push(format!(
                    "- {}: the {} MDF is not below the classical one (ratio {}): {reason}.",
                    signal::label(*sig),
                    design.name(),
                    values[idx]
                ));
            } else if values[idx] == Ratio::Undefined && col_of(*sig).is_some() {
                notes.push(format!(
                    "- {}: neither classical nor {} detects this fault up to the search cap, so the two cannot be \
                     ordered.",
                    signal::label(*sig),
                    design.name()
                ));
            }
        }
    }
    // Plant limits: searches capped below [mdf].max_pct, and the IGV's headroom at each test load.
    for (c, &sig) in mdf_cfg.signals.iter().enumerate() {
        for (l, load) in scn.test.loads_pct.iter().enumerate() {
            let cap = table[0][c]
                .cap_pct
                .get(l)
                .copied()
                .unwrap_or(mdf_cfg.max_pct);
            if cap < mdf_cfg.max_pct {
                notes.push(format!(
                    "- {} at {load} % load: an actuator bias above {} % of the mean drives the plant out of its \
                     physical domain (surge or flame-out), so the search stops at that size.",
                    signal::label(sig),
                    fmt_num(cap)
                ));
            }
        }
    }
    if let Some((alpha_idx, headroom)) = igv_headroom(scn, main) {
        for (l, load) in scn.test.loads_pct.iter().enumerate() {
            let (head_deg, head_pct) = headroom[l];
            let limited = Design::ALL.iter().any(|&d| {
                match table[d as usize][alpha_idx].per_load[l].answer {
                    MdfAnswer::Detected { size_pct, .. } => size_pct > head_pct,
                    MdfAnswer::NotDetected { .. } => true,
                }
            });
            if limited {
                notes.push(format!(
                    "- α at {load} % load: the IGV sits {head_deg:.2}° below its mechanical stop, so a positive \
                     actuator bias saturates at {} % of the mean; larger biases act as that step.",
                    fmt_num(head_pct)
                ));
            }
        }
    }
    let mut md = String::from("# Table 2: minimal detectable faults\n\n");
    let _ = writeln!(md, "{}\n", protocol_text(scn, main));
    let _ = writeln!(
        md,
        "Smallest abrupt fault, in % of the signal's mean, detected in at least {:.0} % of the S = {} seeds at every \
         test load (the worst load is reported), a seed alarming before the onset counting as a miss; detection: some \
         residual component leaves its band within {} s of the onset. Search: {} logarithmic scan points from {} % to \
         {} %, then bisection to {} relative (decision 8). Sensor faults are output biases (superposition path); the \
         α and M_f faults are actuator biases through the non-linear plant. In brackets: the median detection delay at \
         that size.\n",
        100.0 * mdf_cfg.detection_fraction,
        scn.test.seeds,
        scn.test.horizon_secs,
        mdf_cfg.scan_points,
        mdf_cfg.min_pct,
        mdf_cfg.max_pct,
        mdf_cfg.bisection_rel_tol
    );
    md.push_str(&md_table(&all_headers("minimal detectable fault"), &rows));
    md.push_str(
        "\nRatios classical / robust (above 1: the robust design detects smaller faults, the paper's direction; \
         `< x`: the robust design detects nothing up to its search cap, so the ratio is below x = classical MDF / cap; \
         `> x`: the classical one detects nothing up to its cap; `—`: neither does):\n\n",
    );
    md.push_str(&md_table(&all_headers("ratio"), &ratio_rows));
    md.push_str("\nFalse alarms measured on fault-free seeds (fraction of test windows with an alarm; target P_fa for the Monte Carlo rule):\n\n");
    let mut fa_rows = Vec::new();
    for design in Design::ALL {
        let dd = &main.detection.designs[design as usize];
        let mut row = vec![design.name().to_owned()];
        for (rule_idx, _) in RULES.iter().enumerate() {
            let fa = &dd.false_alarms[rule_idx];
            row.push(format!(
                "{:.4} ({}/{})",
                fa.fraction(),
                fa.n_alarmed,
                fa.n_runs
            ));
        }
        fa_rows.push(row);
    }
    let fa_header: Vec<String> = std::iter::once("design".to_owned())
        .chain(RULES.iter().map(|r| format!("{} rule", r.name())))
        .collect();
    md.push_str(&md_table(&fa_header, &fa_rows));
    let _ = writeln!(
        md,
        "\nThe paper's rule ((1 + κ) max over one fault-free record) is shown for comparison: on test windows as long as \
         its calibration record a large fraction of fault-free seeds cross it, so it cannot define a minimal \
         detectable fault (decision 7). The Monte Carlo rule's measured fraction lies below its target by design: \
         the quantile is taken at 1 - P_fa / m (a Bonferroni split over the m components, exact only for \
         independent ones) and then multiplied by 1 + κ, so P_fa is an upper bound, not a rate met exactly. Without \
         the margin (κ = 0) the calibration meets its target within the binomial band (the fdd test \
         `monte_carlo_false_alarm_fraction_is_within_the_binomial_band_of_its_target`).\n"
    );
    md.push_str("Per test load (MDF in %, `>` = not detected up to the cap):\n\n");
    let mut load_rows = Vec::new();
    for design in Design::ALL {
        for (l, load) in scn.test.loads_pct.iter().enumerate() {
            let mut row = vec![format!("{} at {load} %", design.name())];
            for &sig in &Signal::ALL {
                row.push(col_of(sig).map_or("—".to_owned(), |c| {
                    match table[design as usize][c].per_load[l].answer {
                        MdfAnswer::Detected { size_pct, .. } => fmt_num(size_pct),
                        MdfAnswer::NotDetected { cap_pct } => format!("> {cap_pct}"),
                    }
                }));
            }
            load_rows.push(row);
        }
    }
    md.push_str(&md_table(&all_headers("design, load"), &load_rows));
    md.push_str("\nNotes where ours goes against the paper's direction:\n\n");
    if notes.is_empty() {
        md.push_str("- none: every signal follows the paper's ordering.\n");
    } else {
        md.push_str(&notes.join("\n"));
        md.push('\n');
    }
    let mut header = vec![
        "design".to_owned(),
        "signal".to_owned(),
        "mdf_pct".to_owned(),
        "detected".to_owned(),
        "median_delay_secs".to_owned(),
    ];
    header.extend(scn.test.loads_pct.iter().map(|l| format!("mdf_pct_at_{l}")));
    header.push("paper_classical_pct".to_owned());
    header.push("paper_dead_beat_pct".to_owned());
    let mut csv_rows = Vec::new();
    for design in Design::ALL {
        for (c, &sig) in mdf_cfg.signals.iter().enumerate() {
            let mdf = &table[design as usize][c];
            let mut row = vec![
                design.name().to_owned(),
                sig.name().to_owned(),
                mdf.size_pct.map_or_else(String::new, |v| v.to_string()),
                mdf.size_pct.is_some().to_string(),
                mdf.median_delay_secs
                    .map_or_else(String::new, |v| v.to_string()),
            ];
            row.extend(mdf.per_load.iter().map(|r| match r.answer {
                MdfAnswer::Detected { size_pct, .. } => size_pct.to_string(),
                MdfAnswer::NotDetected { .. } => String::new(),
            }));
            row.push(PAPER_TABLE2_CLASSICAL[sig.index()].to_string());
            row.push(PAPER_TABLE2_ROBUST[sig.index()].to_string());
            csv_rows.push(row);
        }
    }
    Ok(Some((md, csv_bytes(&header, &csv_rows)?)))
}

/// Per test load, the IGV headroom to its mechanical stop in degrees and in % of the mean α, with
/// α's column in the Table-2 signals.
fn igv_headroom(scn: &Scenario, main: &ScaleResult) -> Option<(usize, Vec<(f64, f64)>)> {
    let alpha_idx = scn
        .mdf
        .as_ref()?
        .signals
        .iter()
        .position(|s| *s == Signal::Alpha)?;
    let headroom = main
        .igv_positions_deg
        .iter()
        .map(|&igv| {
            let head = (main.igv_stop_deg - igv).max(0.0);
            (head, 100.0 * head / main.alpha_mean.abs())
        })
        .collect();
    Some((alpha_idx, headroom))
}

/// Ratios of the regime study at one scale: `[T1 classical/decoupled, T1 classical/dead_beat]` per
/// output and `[T2 ...]` per signal.
struct RegimeRatios {
    scale: f64,
    t1: [Vec<Ratio>; 2],
    t2: [Vec<Ratio>; 2],
    fa: Vec<f64>,
}

fn regime_ratios(scn: &Scenario, result: &ScaleResult) -> RegimeRatios {
    let mse = &result.table1.mse;
    let t1 = [ratios(&mse[0], &mse[1]), ratios(&mse[0], &mse[2])];
    let t2 = match (&scn.mdf, &result.detection.mdf) {
        (Some(cfg), Some(table)) => [
            mdf_ratios(cfg, table, Design::Decoupled),
            mdf_ratios(cfg, table, Design::DeadBeat),
        ],
        _ => [vec![Ratio::Undefined; 8], vec![Ratio::Undefined; 8]],
    };
    let rule_idx = RULES
        .iter()
        .position(|r| *r == scn.thresholds.rule)
        .unwrap_or(0);
    let fa = result
        .detection
        .designs
        .iter()
        .map(|d| d.false_alarms[rule_idx].fraction())
        .collect();
    RegimeRatios {
        scale: result.scale,
        t1,
        t2,
        fa,
    }
}

fn regimes_files(
    scn: &Scenario,
    main: &ScaleResult,
    regimes: &[ScaleResult],
) -> anyhow::Result<(String, Vec<u8>, Vec<RatioPlot>)> {
    let per_scale: Vec<RegimeRatios> = regimes.iter().map(|r| regime_ratios(scn, r)).collect();
    let mut md = String::from("# Regime study: where the paper's ordering holds\n\n");
    let _ = writeln!(
        md,
        "The whole pipeline (identification included) is repeated with the measurement noise of turbine-model.md §3.4 \
         scaled by {:?}, on the same seeds (common random numbers). Each cell is a ratio classical / robust: above 1 \
         the robust design wins, the paper's direction (a Table-2 cell `< x` or `> x` is a bound, where one design \
         detects nothing up to its search cap; the count in brackets takes a bound only when it decides the \
         direction; regimes.csv and summary.json leave a bound empty, and the MDF cells of summary.json carry the \
         caps). Which design wins depends on whether the equation error is \
         dominated by measurement noise (a parity residual amplifies white noise, a low-pass observer attenuates it) \
         or by low-frequency model mismatch across operating points (a slow observer integrates it, a finite-memory \
         one forgets it) (method.md decision 9).\n\n{}\n",
        regimes.iter().map(|r| r.scale).collect::<Vec<_>>(),
        protocol_text(scn, main)
    );
    let paper_t1 = ratios(&PAPER_TABLE1_CLASSICAL, &PAPER_TABLE1_ROBUST);
    let paper_t2 = ratios(&PAPER_TABLE2_CLASSICAL, &PAPER_TABLE2_ROBUST);
    let mut csv_rows = Vec::new();
    for (title, t_idx, which, headers, paper) in [
        (
            "Table 1 ratio classical / decoupled",
            1,
            0,
            output_headers("noise scale"),
            &paper_t1,
        ),
        (
            "Table 1 ratio classical / dead_beat",
            1,
            1,
            output_headers("noise scale"),
            &paper_t1,
        ),
        (
            "Table 2 ratio classical / decoupled",
            2,
            0,
            all_headers("noise scale"),
            &paper_t2,
        ),
        (
            "Table 2 ratio classical / dead_beat",
            2,
            1,
            all_headers("noise scale"),
            &paper_t2,
        ),
    ] {
        let mut rows = Vec::new();
        for r in &per_scale {
            let values = if t_idx == 1 {
                &r.t1[which]
            } else {
                &r.t2[which]
            };
            let wins = values.iter().filter(|v| v.favours_robust()).count();
            let mut row = vec![format!(
                "{} ({wins}/{} in the paper's direction)",
                r.scale,
                values.len()
            )];
            row.extend(values.iter().map(ToString::to_string));
            rows.push(row);
            let mut csv_row = vec![
                format!("table{t_idx}"),
                if which == 0 {
                    "classical/decoupled"
                } else {
                    "classical/dead_beat"
                }
                .to_owned(),
                r.scale.to_string(),
            ];
            csv_row.extend(values.iter().map(|v| v.csv()));
            if t_idx == 1 {
                csv_row.extend([String::new(), String::new()]);
            }
            csv_rows.push(csv_row);
        }
        let mut paper_row = vec!["paper".to_owned()];
        paper_row.extend(paper.iter().map(ToString::to_string));
        rows.push(paper_row);
        let _ = writeln!(md, "## {title}\n");
        md.push_str(&md_table(&headers, &rows));
        md.push('\n');
    }
    md.push_str(
        "## False alarms (Monte Carlo rule, fraction of fault-free test windows with an alarm)\n\n",
    );
    let mut fa_rows = Vec::new();
    for r in &per_scale {
        let mut row = vec![r.scale.to_string()];
        row.extend(r.fa.iter().map(|v| format!("{v:.4}")));
        fa_rows.push(row);
    }
    let fa_header: Vec<String> = std::iter::once("noise scale".to_owned())
        .chain(Design::ALL.iter().map(|d| d.name().to_owned()))
        .collect();
    md.push_str(&md_table(&fa_header, &fa_rows));
    let mut header = vec![
        "table".to_owned(),
        "ratio".to_owned(),
        "noise_scale".to_owned(),
    ];
    header.extend(Signal::ALL.iter().map(|s| s.name().to_owned()));
    // Table 1 rows have six outputs: shift them under the output columns.
    let csv_rows: Vec<Vec<String>> = csv_rows
        .into_iter()
        .map(|row| {
            if row[0] == "table1" {
                let mut shifted = row[..3].to_vec();
                shifted.extend([String::new(), String::new()]);
                shifted.extend(row[3..9].iter().cloned());
                shifted
            } else {
                row
            }
        })
        .collect();
    let series = |t_idx: usize, which: usize, signals: &[Signal]| -> Vec<Series> {
        let mut out: Vec<Series> = signals
            .iter()
            .enumerate()
            .map(|(c, sig)| Series {
                label: signal::label(*sig).to_owned(),
                points: per_scale
                    .iter()
                    .map(|r| {
                        let ratio = if t_idx == 1 {
                            r.t1[which][c]
                        } else {
                            r.t2[which][sig.index()]
                        };
                        (r.scale, ratio.exact().unwrap_or(f64::NAN))
                    })
                    .collect(),
                reference: false,
            })
            .collect();
        let paper = if t_idx == 1 { &paper_t1 } else { &paper_t2 };
        let mut sorted: Vec<f64> = paper.iter().filter_map(|r| r.exact()).collect();
        sorted.sort_by(f64::total_cmp);
        let median = crate::pipeline::runs::median(&sorted).unwrap_or(f64::NAN);
        let (lo, hi) = (
            per_scale.first().map_or(0.1, |r| r.scale),
            per_scale.last().map_or(3.0, |r| r.scale),
        );
        out.push(Series {
            label: "paper (median over signals)".to_owned(),
            points: vec![(lo, median), (hi, median)],
            reference: true,
        });
        out
    };
    let plots = vec![
        RatioPlot {
            title: "Table 1: classical / decoupled (fault-free mean square)".to_owned(),
            y_label: "ratio".to_owned(),
            series: series(1, 0, &signal::OUTPUTS),
        },
        RatioPlot {
            title: "Table 1: classical / dead_beat (fault-free mean square)".to_owned(),
            y_label: "ratio".to_owned(),
            series: series(1, 1, &signal::OUTPUTS),
        },
        RatioPlot {
            title: "Table 2: classical / decoupled (minimal detectable fault)".to_owned(),
            y_label: "ratio".to_owned(),
            series: series(2, 0, &Signal::ALL),
        },
        RatioPlot {
            title: "Table 2: classical / dead_beat (minimal detectable fault)".to_owned(),
            y_label: "ratio".to_owned(),
            series: series(2, 1, &Signal::ALL),
        },
    ];
    Ok((md, csv_bytes(&header, &csv_rows)?, plots))
}

fn matrix_json(m: &DMatrix<f64>) -> Value {
    Value::Array(
        (0..m.nrows())
            .map(|i| Value::Array((0..m.ncols()).map(|j| json!(m[(i, j)])).collect()))
            .collect(),
    )
}

fn mdf_json(mdf: &Mdf, loads: &[f64]) -> Value {
    json!({
        "mdf_pct": mdf.size_pct,
        "detected": mdf.size_pct.is_some(),
        "median_delay_secs": mdf.median_delay_secs,
        "per_load": mdf.per_load.iter().zip(loads).zip(&mdf.cap_pct).map(|((r, load), cap)| json!({
            "load_pct": load,
            "search_cap_pct": cap,
            "mdf_pct": match r.answer { MdfAnswer::Detected { size_pct, .. } => Some(size_pct), MdfAnswer::NotDetected { .. } => None },
            "undetected_below_pct": match r.answer { MdfAnswer::Detected { undetected_below_pct, .. } => undetected_below_pct, MdfAnswer::NotDetected { .. } => None },
            "runs": r.n_runs,
        })).collect::<Vec<_>>(),
    })
}

fn tables_json(scn: &Scenario, result: &ScaleResult) -> (Value, Value, Value) {
    let mut t1 = serde_json::Map::new();
    for design in Design::ALL {
        let row: serde_json::Map<String, Value> = signal::OUTPUTS
            .iter()
            .zip(&result.table1.mse[design as usize])
            .map(|(s, v)| (s.name().to_owned(), json!(v)))
            .collect();
        t1.insert(design.name().to_owned(), Value::Object(row));
    }
    for (name, values) in [
        ("paper_classical", PAPER_TABLE1_CLASSICAL),
        ("paper_dead_beat", PAPER_TABLE1_ROBUST),
    ] {
        let row: serde_json::Map<String, Value> = signal::OUTPUTS
            .iter()
            .zip(values)
            .map(|(s, v)| (s.name().to_owned(), json!(v)))
            .collect();
        t1.insert(name.to_owned(), Value::Object(row));
    }
    let mut t2 = serde_json::Map::new();
    let mut t2_detail = serde_json::Map::new();
    if let (Some(cfg), Some(table)) = (&scn.mdf, &result.detection.mdf) {
        for design in Design::ALL {
            let mut row = serde_json::Map::new();
            let mut detail = serde_json::Map::new();
            for (c, sig) in cfg.signals.iter().enumerate() {
                row.insert(
                    sig.name().to_owned(),
                    json!(table[design as usize][c].size_pct),
                );
                detail.insert(
                    sig.name().to_owned(),
                    mdf_json(&table[design as usize][c], &scn.test.loads_pct),
                );
            }
            t2.insert(design.name().to_owned(), Value::Object(row));
            t2_detail.insert(design.name().to_owned(), Value::Object(detail));
        }
        for (name, values) in [
            ("paper_classical", PAPER_TABLE2_CLASSICAL),
            ("paper_dead_beat", PAPER_TABLE2_ROBUST),
        ] {
            let row: serde_json::Map<String, Value> = Signal::ALL
                .iter()
                .zip(values)
                .map(|(s, v)| (s.name().to_owned(), json!(v)))
                .collect();
            t2.insert(name.to_owned(), Value::Object(row));
        }
    }
    (
        Value::Object(t1),
        Value::Object(t2),
        Value::Object(t2_detail),
    )
}

fn false_alarms_json(result: &ScaleResult) -> Value {
    let mut out = serde_json::Map::new();
    for design in Design::ALL {
        let dd = &result.detection.designs[design as usize];
        let per_rule: serde_json::Map<String, Value> = RULES
            .iter()
            .zip(&dd.false_alarms)
            .map(|(rule, fa)| {
                (
                    rule.name().to_owned(),
                    json!({
                        "fraction": fa.fraction(),
                        "alarmed_runs": fa.n_alarmed,
                        "runs": fa.n_runs,
                        "alarm_sample_rate": fa.sample_rate,
                    }),
                )
            })
            .collect();
        out.insert(design.name().to_owned(), Value::Object(per_rule));
    }
    Value::Object(out)
}

fn identification_json(result: &ScaleResult) -> Value {
    let ident = &result.ident;
    let outputs: Vec<Value> = ident
        .validation
        .outputs
        .iter()
        .zip(signal::OUTPUTS)
        .map(|(v, sig)| {
            json!({
                "signal": sig.name(),
                "one_step_fit_pct": v.one_step_fit_pct,
                "simulation_fit_pct": v.simulation_fit_pct,
                "regions": v.regions.iter().map(|r| json!({
                    "samples": r.n_samples,
                    "one_step_fit_pct": r.one_step_fit_pct,
                    "simulation_fit_pct": r.simulation_fit_pct,
                })).collect::<Vec<_>>(),
                "whiteness_max_abs_autocorrelation": v.whiteness.autocorrelation.iter().fold(0.0_f64, |a, b| a.max(b.abs())),
                "whiteness_band": v.whiteness.band,
                "whiteness_lags_outside": v.whiteness.n_outside,
            })
        })
        .collect();
    let global: Vec<Value> = ident
        .fit
        .global
        .outputs
        .iter()
        .map(|o| {
            json!({
                "iterations": o.summary.iterations,
                "stop_reason": format!("{:?}", o.summary.stop_reason),
                "cost": o.summary.cost,
                "lambda": o.summary.lambda,
            })
        })
        .collect();
    let c = &ident.clustering;
    json!({
        "validation": outputs,
        "stage_a": global,
        "clustering": {
            "objective": c.objective,
            "iterations": c.iterations,
            "converged": c.converged,
            "region_fractions": c.fractions,
            "agreement_with_load_dwells": c.load_agreement,
            "adjusted_rand_index_vs_loads": c.load_ari,
            "centres_raw_units": matrix_json(&c.centres),
            "centre_columns": Signal::ALL.iter().map(|s| s.name()).collect::<Vec<_>>(),
        },
    })
}

fn e_star_json(result: &ScaleResult) -> Value {
    let sel = &result.ident.selection;
    let candidates: Vec<Value> = sel
        .candidates
        .iter()
        .map(|cand| {
            let id = match cand.id {
                CandidateId::Region(i) => format!("E_{}", i + 1),
                CandidateId::Mean => "E_mean".to_owned(),
                _ => "other".to_owned(),
            };
            let score = cand.score.as_ref().map(|s| json!({
                "j_max": {"h2": s.j_max.h2, "hinf": s.j_max.hinf, "dc": s.j_max.dc},
                "j_weighted": s.j_weighted.as_ref().map(|j| json!({"h2": j.h2, "hinf": j.hinf, "dc": j.dc})),
                "disturbance_norm_per_region": s.disturbance.iter().map(|t| json!({"h2": t.h2, "hinf": t.hinf, "dc": t.dc})).collect::<Vec<_>>(),
                "fault_norm": {"h2": s.fault.h2, "hinf": s.fault.hinf, "dc": s.fault.dc},
            }));
            json!({"candidate": id, "spectral_radius": cand.spectral_radius, "score": score})
        })
        .collect();
    json!({
        "criterion": format!("{:?}", sel.criterion),
        "chosen": sel.chosen_candidate().map(|c| match c.id {
            CandidateId::Region(i) => format!("E_{}", i + 1),
            CandidateId::Mean => "E_mean".to_owned(),
            _ => "other".to_owned(),
        }),
        "candidates": candidates,
    })
}

fn direct_json(result: &ScaleResult) -> Value {
    Value::Array(
        result
            .ident
            .direct
            .iter()
            .map(|(form, outcome)| match outcome {
                DirectOutcome::Feasible { rank, n_residuals, h_ac_norm, h_ed_norm } => json!({
                    "form": form, "feasible": true, "rank": rank, "residuals": n_residuals,
                    "h_ac_norm": h_ac_norm, "h_ed_norm": h_ed_norm,
                }),
                DirectOutcome::Infeasible { rank, required } => json!({
                    "form": form, "feasible": false, "rank": rank, "required_rank_at_most": required,
                    "reason": "no residual row H = W C satisfies H A_c = 0 and H E_d = 0: rank(Psi) = 2m (method.md §3.4)",
                }),
                DirectOutcome::Failed(message) => json!({"form": form, "feasible": false, "error": message}),
            })
            .collect(),
    )
}

fn timings_json(timings: &Timings) -> Value {
    Value::Object(
        timings
            .0
            .iter()
            .map(|(k, v)| (k.clone(), json!(v)))
            .collect(),
    )
}

fn regimes_json(scn: &Scenario, regimes: &[ScaleResult]) -> Value {
    let exact = |values: &[Ratio]| values.iter().map(|r| r.exact()).collect::<Vec<_>>();
    Value::Array(
        regimes
            .iter()
            .map(|r| {
                let (t1, t2, _) = tables_json(scn, r);
                let ratios = regime_ratios(scn, r);
                json!({
                    "noise_scale": r.scale,
                    "table1": t1,
                    "table2": t2,
                    "table1_ratio_classical_over_decoupled": exact(&ratios.t1[0]),
                    "table1_ratio_classical_over_dead_beat": exact(&ratios.t1[1]),
                    "table2_ratio_classical_over_decoupled": exact(&ratios.t2[0]),
                    "table2_ratio_classical_over_dead_beat": exact(&ratios.t2[1]),
                    "false_alarm_fraction": ratios.fa,
                })
            })
            .collect(),
    )
}

fn protocol_json(
    scn: &Scenario,
    setup: &PlantSetup,
    main: &ScaleResult,
    means: &SignalMeans,
) -> Value {
    let sigmas = setup
        .noise(&scn.noise, 1.0)
        .map(|s| s.sigma.to_vec())
        .unwrap_or_default();
    json!({
        "scenario": scn.name,
        "seeds": scn.test.seeds,
        "seeds_meaning": "S, the noise seeds per test load of every Table-2 detection fraction (decision 8)",
        "master_seed": scn.seed,
        "sample_secs": SAMPLE_SECS,
        "records": {
            "identification": {"loads_pct": scn.identification_record.loads_pct, "dwell_secs": scn.identification_record.dwell_secs, "ramp_secs": scn.identification_record.ramp_secs, "samples": scn.identification_record.n_samples()},
            "validation": {"loads_pct": scn.validation_record.loads_pct, "dwell_secs": scn.validation_record.dwell_secs, "ramp_secs": scn.validation_record.ramp_secs, "samples": scn.validation_record.n_samples()},
            "calibration": {"seeds_per_load": scn.calibration.seeds, "excitation_realisations_per_load": scn.calibration.excitation_realisations, "samples": main.detection.layout.n_samples},
            "test": {"loads_pct": scn.test.loads_pct, "samples": main.detection.layout.n_samples, "transient_secs_min": scn.test.transient_secs, "pre_onset_secs": scn.test.pre_onset_secs, "horizon_secs": scn.test.horizon_secs, "onset_sample": main.detection.layout.onset_idx, "first_inspected_sample": main.detection.layout.t0_idx, "seeds_per_load": scn.test.seeds, "false_alarm_seeds_per_load": scn.test.false_alarm_seeds},
        },
        "noise": {"scale": scn.noise.scale, "sigma_si": sigmas, "signals": Signal::ALL.iter().map(|s| s.name()).collect::<Vec<_>>()},
        "signal_means": Signal::ALL.iter().map(|s| (s.name().to_owned(), json!(means.get(*s)))).collect::<serde_json::Map<_, _>>(),
        "threshold_rule": scn.thresholds.rule.name(),
        "false_alarm_probability": scn.thresholds.false_alarm_probability,
        "kappa": scn.thresholds.kappa,
        "consecutive_samples": scn.thresholds.consecutive_samples,
        "false_alarm_fractions": false_alarms_json(main),
        "clustering": {"method": format!("{:?}", scn.clustering.method), "regions": scn.clustering.regions, "weights": format!("{:?}", scn.clustering.weights)},
        "identification": {"order": scn.identification.order, "arx_lags": scn.identification.arx_lags, "stage_c": scn.identification.stage_c},
        "classical_poles": main.ident.classical_poles,
        "e_star_norm": scn.observers.e_star_norm.name(),
        "mdf": scn.mdf.as_ref().map(|m| json!({"signals": m.signals.iter().map(|s| s.name()).collect::<Vec<_>>(), "min_pct": m.min_pct, "max_pct": m.max_pct, "scan_points": m.scan_points, "bisection_rel_tol": m.bisection_rel_tol, "detection_fraction": m.detection_fraction})),
    })
}

fn models_json(scn: &Scenario, main: &ScaleResult) -> Value {
    let ident = &main.ident;
    let sys = &ident.sys;
    let designs: serde_json::Map<String, Value> = Design::ALL
        .iter()
        .map(|&d| {
            let generator = &ident.design(d).generator;
            let thresholds: serde_json::Map<String, Value> = RULES
                .iter()
                .map(|rule| {
                    let t = main.detection.thresholds(d, *rule);
                    (
                        rule.name().to_owned(),
                        json!({"mean_pct": t.mean(), "tau_pct": t.tau()}),
                    )
                })
                .collect();
            (
                d.name().to_owned(),
                json!({
                    "K": matrix_json(generator.k()),
                    "W": matrix_json(generator.w()),
                    "spectral_radius_a_minus_kc": generator.spectral_radius(),
                    "thresholds": thresholds,
                }),
            )
        })
        .collect();
    let model = ident.model();
    json!({
        "description": "Identified model in normalised units (inputs and outputs minus mean, over std, of the identification record) and the residual generators; thresholds in % of the signal means. State space: x(t+1) = A x + B u + E_i d, y = C x + d; generator x̂(t+1) = A x̂ + B u + K (y - C x̂), r = W (y - C x̂).",
        "scenario": scn.name,
        "inputs": turbine::INPUT_NAMES,
        "outputs": turbine::OUTPUT_NAMES,
        "normalisation": {
            "inputs": ident.norm.inputs().iter().map(|s| json!({"mean": s.mean, "std": s.std})).collect::<Vec<_>>(),
            "outputs": ident.norm.outputs().iter().map(|s| json!({"mean": s.mean, "std": s.std})).collect::<Vec<_>>(),
        },
        "polynomial": {
            "Q": model.q().iter().map(matrix_json).collect::<Vec<_>>(),
            "P": model.p().iter().map(matrix_json).collect::<Vec<_>>(),
            "D": (0..model.n_regions()).map(|i| model.d(i).map(|d| d.iter().map(matrix_json).collect::<Vec<_>>())).collect::<Vec<_>>(),
            "Lambda": (0..model.n_regions()).map(|i| model.lambda(i).map(matrix_json)).collect::<Vec<_>>(),
        },
        "A": matrix_json(sys.a()),
        "B": matrix_json(sys.b()),
        "C": matrix_json(sys.c()),
        "E": sys.e_all().iter().map(matrix_json).collect::<Vec<_>>(),
        "E_star": ident.selection.e_star().map(matrix_json),
        "designs": designs,
    })
}

fn faults_csv(main: &ScaleResult) -> anyhow::Result<Vec<u8>> {
    let header: Vec<String> = [
        "fault",
        "kind",
        "signal",
        "load_pct",
        "onset_secs",
        "size_pct",
        "size_si",
        "design",
        "runs",
        "detected",
        "pre_onset_alarms",
        "missed",
        "failed",
        "median_delay_secs",
    ]
    .iter()
    .map(|s| (*s).to_owned())
    .collect();
    let mut rows = Vec::new();
    for run in &main.faults {
        for (design, stats) in Design::ALL.iter().zip(&run.per_design) {
            rows.push(vec![
                run.name.clone(),
                run.kind.name().to_owned(),
                run.signal.name().to_owned(),
                run.load_pct.to_string(),
                run.onset_secs.to_string(),
                run.size_pct.to_string(),
                run.size_si.to_string(),
                design.name().to_owned(),
                stats.n_runs.to_string(),
                stats.n_detected.to_string(),
                stats.n_pre_onset.to_string(),
                stats.n_missed.to_string(),
                stats.n_failed.to_string(),
                stats
                    .median_delay_secs
                    .map_or_else(String::new, |v| v.to_string()),
            ]);
        }
    }
    csv_bytes(&header, &rows)
}

fn json_bytes(value: &Value) -> anyhow::Result<Vec<u8>> {
    let mut bytes = serde_json::to_vec_pretty(value).context("serialising JSON")?;
    bytes.push(b'\n');
    Ok(bytes)
}

/// Writes every output of a run into `staging`.
#[allow(clippy::too_many_arguments)]
pub fn write_all(
    staging: &mut Staging,
    scn: &Scenario,
    scenario_path: &Path,
    setup: &PlantSetup,
    means: &SignalMeans,
    main: &ScaleResult,
    regimes: &[ScaleResult],
    logged: &[Logged],
    timings: &Timings,
    started: Instant,
) -> anyhow::Result<()> {
    let (md, csv) = table1_files(scn, main)?;
    staging.write("table1.md", md.as_bytes())?;
    staging.write("table1.csv", &csv)?;
    if let Some((md, csv)) = table2_files(scn, main)? {
        staging.write("table2.md", md.as_bytes())?;
        staging.write("table2.csv", &csv)?;
    }
    if !regimes.is_empty() {
        let (md, csv, plots) = regimes_files(scn, main, regimes)?;
        staging.write("regimes.md", md.as_bytes())?;
        staging.write("regimes.csv", &csv)?;
        if scn.outputs.figures {
            let path = staging.path_for("figures/regimes.png")?;
            figures::draw_regimes(
                &path,
                "Regime study: classical / robust ratios against the measurement-noise scale",
                &plots,
            )?;
        }
    }
    if !main.faults.is_empty() {
        staging.write("faults.csv", &faults_csv(main)?)?;
    }
    for entry in logged {
        if let Some(rel) = &entry.rrd_path {
            let path = staging.path_for(rel)?;
            recording::write(&path, &entry.run)?;
        }
        for (design, figure) in &entry.figures {
            let name = match design {
                Design::Classical => "figures/fig2.png",
                _ => "figures/fig3.png",
            };
            let path = staging.path_for(name)?;
            figures::draw_residuals(&path, figure)?;
        }
    }
    let (t1, t2, t2_detail) = tables_json(scn, main);
    let mut stage_times = timings.clone();
    for (stage, secs) in &main.timings.0 {
        stage_times.0.push((format!("main: {stage}"), *secs));
    }
    for r in regimes.iter().filter(|r| (r.scale - 1.0).abs() > 1e-12) {
        let total: f64 = r.timings.0.iter().map(|(_, s)| s).sum();
        stage_times
            .0
            .push((format!("regime noise x{}", r.scale), total));
    }
    stage_times.0.push((
        "total before writing outputs".to_owned(),
        started.elapsed().as_secs_f64(),
    ));
    let summary = json!({
        "gtfdd_version": env!("CARGO_PKG_VERSION"),
        "rerun_sdk_version": recording::RERUN_VERSION,
        "rrd_enabled": recording::ENABLED && scn.outputs.rrd,
        "scenario_file": scenario_path.display().to_string(),
        "units": {"table1": "%^2 of the signal mean", "table2": "% of the signal mean", "delays": "s"},
        "table1": t1,
        "table2": t2,
        "table2_detail": t2_detail,
        "regimes": regimes_json(scn, regimes),
        "protocol": protocol_json(scn, setup, main, means),
        "identification": identification_json(main),
        "e_star": e_star_json(main),
        "direct_design": direct_json(main),
        "faults": main.faults.iter().map(|f| json!({
            "name": f.name, "kind": f.kind.name(), "signal": f.signal.name(), "load_pct": f.load_pct,
            "size_pct": f.size_pct, "size_si": f.size_si,
            "per_design": Design::ALL.iter().zip(&f.per_design).map(|(d, s)| (d.name().to_owned(), json!({
                "runs": s.n_runs, "detected": s.n_detected, "pre_onset_alarms": s.n_pre_onset,
                "missed": s.n_missed, "failed": s.n_failed, "median_delay_secs": s.median_delay_secs,
            }))).collect::<serde_json::Map<_, _>>(),
        })).collect::<Vec<_>>(),
        "timing": {"wall_time_secs": timings_json(&stage_times), "threads": rayon::current_num_threads()},
    });
    staging.write("summary.json", &json_bytes(&summary)?)?;
    staging.write("models.json", &json_bytes(&models_json(scn, main))?)?;
    Ok(())
}

/// A short text summary for the terminal.
#[must_use]
pub fn console_summary(scn: &Scenario, main: &ScaleResult) -> String {
    let mut text = format!(
        "scenario `{}`: Table 1 (residual mean square, %²)\n",
        scn.name
    );
    let _ = writeln!(
        text,
        "  {:<12}{}",
        "",
        signal::OUTPUTS
            .iter()
            .map(|s| format!("{:>12}", signal::label(*s)))
            .collect::<String>()
    );
    for design in Design::ALL {
        let _ = writeln!(
            text,
            "  {:<12}{}",
            design.name(),
            main.table1.mse[design as usize]
                .iter()
                .map(|v| format!("{:>12}", fmt_num(*v)))
                .collect::<String>()
        );
    }
    if let (Some(cfg), Some(table)) = (&scn.mdf, &main.detection.mdf) {
        let _ = writeln!(text, "Table 2 (minimal detectable fault, % of mean)");
        let _ = writeln!(
            text,
            "  {:<12}{}",
            "",
            cfg.signals
                .iter()
                .map(|s| format!("{:>10}", signal::label(*s)))
                .collect::<String>()
        );
        for design in Design::ALL {
            let _ = writeln!(
                text,
                "  {:<12}{}",
                design.name(),
                table[design as usize]
                    .iter()
                    .map(|m| format!("{:>10}", m.size_pct.map_or(">cap".to_owned(), fmt_num)))
                    .collect::<String>()
            );
        }
    }
    text
}

#[cfg(test)]
mod tests {
    use fdd::evaluate::MdfReport;

    use super::*;

    fn mdf(size_pct: Option<f64>, cap_pct: f64) -> Mdf {
        let answer = size_pct.map_or(MdfAnswer::NotDetected { cap_pct }, |size_pct| {
            MdfAnswer::Detected {
                size_pct,
                undetected_below_pct: None,
                median_delay_samples: 1.0,
            }
        });
        Mdf {
            size_pct,
            median_delay_secs: size_pct.map(|_| 0.1),
            per_load: vec![MdfReport {
                answer,
                scan: Vec::new(),
                bisection: Vec::new(),
                n_runs: 20,
            }],
            cap_pct: vec![cap_pct],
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
