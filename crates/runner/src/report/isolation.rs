//! `isolation.md`, `isolation.csv`, the `isolation` member of `summary.json` and the data of the
//! confusion-matrix figures (issue 14): which fault, how large, how sure, per design and scheme.

use std::fmt::Write as _;

use serde::Serialize;

use super::format::{csv_bytes, csv_num, fmt_num, md_table};
use super::json::Named;
use super::protocol::protocol_text;
use super::table2::cause_name;
use crate::design::{Design, PerDesign};
use crate::figures::ConfusionFigure;
use crate::results::{
    CellResult, ClassScore, ClassSizes, FiringThresholds, IsolabilityReason, IsolationProtocol,
    IsolationResult, LoadSignatures, NotEvaluable, Quantiles, Rate, SchemeResult, Scores,
    SignatureEntry, SignatureSource,
};
use crate::scenario::Scenario;
use crate::signal::{self, Signal};

/// The target correct classification rates of issue 14 at 2x MDF, open loop, classical design,
/// `glr`: sensor faults, actuator faults.
const TARGETS: (f64, f64) = (0.95, 0.90);

/// Display label of a class name (`alpha` -> `α`, `no_fault` -> `no fault`).
fn label(name: &str) -> String {
    match Signal::from_name(name) {
        Some(sig) => signal::label(sig).to_owned(),
        None => name.replace('_', " "),
    }
}

/// `2x`.
fn multiple_key(multiple: f64) -> String {
    format!("{multiple}x")
}

fn size_label(scores: &Scores) -> String {
    scores
        .size_multiple
        .map_or_else(|| "all sizes".to_owned(), |k| format!("{k}x MDF"))
}

fn fmt_rate(rate: Option<&Rate>) -> String {
    rate.map_or_else(
        || "—".to_owned(),
        |r| {
            format!(
                "{:.1} [{:.1}, {:.1}]",
                100.0 * r.estimate,
                100.0 * r.lower,
                100.0 * r.upper
            )
        },
    )
}

fn fmt_quantiles(q: Option<&Quantiles>) -> String {
    q.map_or_else(
        || "—".to_owned(),
        |q| format!("{} / {}", fmt_num(q.median), fmt_num(q.p90)),
    )
}

/// The schemes of every design in report order: `(design, scheme)`.
fn scheme_rows(iso: &IsolationResult) -> Vec<(Design, &SchemeResult)> {
    Design::ALL
        .into_iter()
        .flat_map(|d| iso.designs[d].schemes.iter().map(move |s| (d, s)))
        .collect()
}

/// Every `Scores` of a scheme: per size, then all sizes.
fn all_scores(scheme: &SchemeResult) -> impl Iterator<Item = &Scores> {
    scheme
        .by_size
        .iter()
        .chain(std::iter::once(&scheme.all_sizes))
}

fn class_headers(iso: &IsolationResult, first: &str, extra: &[&str]) -> Vec<String> {
    std::iter::once(first.to_owned())
        .chain(iso.classes.iter().map(|c| label(c)))
        .chain(extra.iter().map(|s| (*s).to_owned()))
        .collect()
}

/// The isolation paragraph after the shared protocol.
fn protocol_paragraph(p: &IsolationProtocol) -> String {
    let multiples: Vec<String> = p.size_multiples.iter().map(|k| multiple_key(*k)).collect();
    format!(
        "Isolation protocol: schemes {schemes}; single faults on all 8 signals (an actuator bias on α and M_f, a sensor \
         bias on each output) at {multiples} each signal's Table-2 minimal detectable fault, per design and test load \
         (the signed MDF of that load's search), at every test load {loads:?} %, over the S = {seeds} test seeds of \
         Table 2 (the same records: at 1x the runs are the search's own), plus the fault-free test records of the same \
         seeds (the `no fault` class). Records of {n} samples, first inspected sample T0 = {t0}, onset at sample {onset}, \
         horizon {horizon} samples. Residuals: {path}. Decision of a run: the detector of the {rule} rule scans \
         [T0, onset + horizon]; no alarm there is decided `no fault`; otherwise the scheme isolates from the first alarm \
         over a window of L = {window} samples (cut at the end of the record), its verdict (a fault, or `unknown`) is the \
         decided class. An alarm before the onset is a false alarm: the run is classified as the isolator decides and \
         also counted as a false alarm of its class (every alarm of a `no fault` run is one). Isolators per design and \
         load (the operating point is known): signatures over L + D lags (D = {lag} onset lags) in % of the output mean \
         per 1 % of the faulty signal's mean, the model's for the sensor biases (exact: the generator is linear in the \
         measured outputs) and the plant's measured noise-free response to an actuator bias of {reference} % towards the \
         actuator's larger headroom for α and M_f; noise model, `glr` margin (1 - α quantile of the largest gap between \
         the two best hypotheses over one fault-free window per record from a pseudo-alarm at the onset sample, \
         α = {alpha}, κ = {kappa}, n_min = {n_min}) and size-interval inflation from the first {cal} fault-free \
         calibration seeds of each load; `signature`: the design residuals plus one parity residual insensitive to \
         each input, firing at thresholds of the {rule} rule calibrated on the bank outputs of the same records over \
         every load, persistence {persistence} samples, settle {settle} samples, structural zero at most {zero} of the \
         column's largest peak gain, strong from {strong}. Correct classification rates with Wilson 95 % intervals, \
         Cohen's κ over the classes (`unknown` counts as disagreement); delays (decision sample - onset, s) and size \
         errors (|f̂ - f|, % of the signal mean) over the correctly classified runs without a false alarm; runs whose \
         plant left its physical domain are `failed` and not in the matrices.",
        schemes = p.schemes.join(", "),
        multiples = multiples.join(", "),
        loads = p.loads_pct,
        seeds = p.test_seeds,
        n = p.record_samples,
        t0 = p.first_inspected_sample,
        onset = p.onset_sample,
        horizon = p.horizon_samples,
        path = if p.open_loop {
            "open loop, by superposition (fault-free test residual plus size x unit response for a sensor bias; the \
             noise residual plus the residual of the bench's memoised noise-free faulty trajectory for an actuator bias)"
        } else {
            "closed loop, every run simulated (explicit path)"
        },
        rule = p.threshold_rule,
        window = p.window_samples,
        lag = p.max_onset_lag_samples,
        reference = fmt_num(p.reference_pct),
        alpha = p.margin_alpha,
        kappa = p.margin_kappa,
        n_min = p.min_samples,
        cal = p.calibration_seeds,
        persistence = p.persistence,
        settle = p.settle_samples,
        zero = p.zero_fraction,
        strong = p.strong_fraction,
    )
}

fn ccr_table(iso: &IsolationResult) -> String {
    let mut rows = Vec::new();
    for (design, scheme) in scheme_rows(iso) {
        for scores in all_scores(scheme) {
            let mut row = vec![format!(
                "{} {} {}",
                design.name(),
                scheme.scheme,
                size_label(scores)
            )];
            row.extend(scores.classes.iter().map(|c| fmt_rate(c.ccr.as_ref())));
            row.push(fmt_rate(scores.faults.as_ref()));
            row.push(fmt_rate(scores.overall.as_ref()));
            row.push(scores.kappa.map_or("—".to_owned(), |k| format!("{k:.3}")));
            rows.push(row);
        }
    }
    md_table(
        &class_headers(iso, "design, scheme, size", &["faults", "overall", "κ"]),
        &rows,
    )
}

/// One quantile row per design, scheme and size: `class` of every faulty class, then `all` of the
/// whole `Scores`.
fn quantile_table(
    iso: &IsolationResult,
    class: fn(&ClassScore) -> Option<&Quantiles>,
    all: fn(&Scores) -> Option<&Quantiles>,
) -> String {
    let mut rows = Vec::new();
    for (design, scheme) in scheme_rows(iso) {
        for scores in all_scores(scheme) {
            let mut row = vec![format!(
                "{} {} {}",
                design.name(),
                scheme.scheme,
                size_label(scores)
            )];
            row.extend(
                scores
                    .classes
                    .iter()
                    .filter(|c| c.class != "no_fault")
                    .map(|c| fmt_quantiles(class(c))),
            );
            row.push(fmt_quantiles(all(scores)));
            rows.push(row);
        }
    }
    let headers: Vec<String> = std::iter::once("design, scheme, size".to_owned())
        .chain(
            iso.classes
                .iter()
                .filter(|c| c.as_str() != "no_fault")
                .map(|c| label(c)),
        )
        .chain(std::iter::once("all faults".to_owned()))
        .collect();
    md_table(&headers, &rows)
}

fn confusion_table(iso: &IsolationResult, counts: &[Vec<u64>]) -> String {
    let headers: Vec<String> = std::iter::once("true \\ decided".to_owned())
        .chain(iso.decided.iter().map(|c| label(c)))
        .collect();
    let rows: Vec<Vec<String>> = iso
        .classes
        .iter()
        .zip(counts)
        .map(|(class, row)| {
            std::iter::once(label(class))
                .chain(row.iter().map(u64::to_string))
                .collect()
        })
        .collect();
    md_table(&headers, &rows)
}

fn alarm_table(iso: &IsolationResult) -> String {
    let mut rows = Vec::new();
    for design in Design::ALL {
        let Some(scheme) = iso.designs[design].schemes.first() else {
            continue;
        };
        let mut row = vec![design.name().to_owned()];
        row.extend(
            scheme
                .all_sizes
                .classes
                .iter()
                .map(|c| format!("{} / {} / {}", c.false_alarms, c.failed, c.runs)),
        );
        rows.push(row);
    }
    md_table(&class_headers(iso, "design", &[]), &rows)
}

fn fmt_sizes(sizes: &ClassSizes, actuator: bool) -> String {
    match &sizes.not_evaluable {
        None => {
            let list: Vec<String> = sizes.sizes_pct.iter().map(|s| fmt_num(*s)).collect();
            let mdf = sizes.mdf_pct.map_or("—".to_owned(), |m| {
                if actuator && m > 0.0 {
                    format!("+{}", fmt_num(m))
                } else {
                    fmt_num(m)
                }
            });
            format!("MDF {mdf}: {}", list.join(", "))
        }
        Some(reason) => format!("not evaluable: {}", not_evaluable_text(reason)),
    }
}

fn not_evaluable_text(reason: &NotEvaluable) -> String {
    match reason {
        NotEvaluable::NotSearched => "not in [mdf].signals".to_owned(),
        NotEvaluable::NotDetected { cap_pct, cause } => format!(
            "not detected up to {} % ({})",
            fmt_num(*cap_pct),
            cause_name(cause)
        ),
    }
}

fn sizes_table(iso: &IsolationResult, design: Design) -> String {
    let headers: Vec<String> = std::iter::once("signal".to_owned())
        .chain(iso.protocol.loads_pct.iter().map(|l| format!("{l} % load")))
        .collect();
    let rows: Vec<Vec<String>> = Signal::ALL
        .iter()
        .zip(&iso.designs[design].sizes)
        .map(|(&sig, per_load)| {
            std::iter::once(signal::label(sig).to_owned())
                .chain(per_load.iter().map(|s| fmt_sizes(s, signal::is_input(sig))))
                .collect()
        })
        .collect();
    md_table(&headers, &rows)
}

fn entry_text(entry: SignatureEntry, gain: f64) -> String {
    match entry {
        SignatureEntry::Strong => format!("**1** ({})", fmt_num(gain)),
        SignatureEntry::Weak => format!("0 ({})", fmt_num(gain)),
        SignatureEntry::Zero => format!("0* ({})", fmt_num(gain)),
    }
}

fn signature_table(iso: &IsolationResult, sig: &LoadSignatures) -> String {
    let headers: Vec<String> = std::iter::once("bank output \\ fault".to_owned())
        .chain(iso.classes.iter().take(Signal::ALL.len()).map(|c| label(c)))
        .collect();
    let rows: Vec<Vec<String>> = sig
        .components
        .iter()
        .zip(sig.entries.iter().zip(&sig.bank_peak_gain))
        .map(|(component, (entries, gains))| {
            std::iter::once(label(component))
                .chain(entries.iter().zip(gains).map(|(e, g)| entry_text(*e, *g)))
                .collect()
        })
        .collect();
    md_table(&headers, &rows)
}

fn reason_text(reason: &IsolabilityReason) -> String {
    match reason {
        IsolabilityReason::ZeroColumn => {
            "no bank output responds (zero incidence column)".to_owned()
        }
        IsolabilityReason::SameIncidence { other } => {
            format!("same incidence column as {}", label(other))
        }
        IsolabilityReason::ZeroResponse => "zero dynamic signature".to_owned(),
        IsolabilityReason::ParallelDynamic { other, cosine } => format!(
            "dynamic signature parallel to {}'s (|cos| = {cosine:.6})",
            label(other)
        ),
        IsolabilityReason::Other { description } => description.clone(),
    }
}

fn isolability_table(sig: &LoadSignatures) -> String {
    let headers: Vec<String> = [
        "fault",
        "signature",
        "structurally (signature)",
        "directionally (glr)",
        "nearest direction",
        "|cos| dynamic / static",
        "why not",
    ]
    .iter()
    .map(|s| (*s).to_owned())
    .collect();
    let yes_no = |b: bool| if b { "yes" } else { "no" }.to_owned();
    let rows: Vec<Vec<String>> = sig
        .isolability
        .iter()
        .map(|h| {
            vec![
                label(&h.class),
                match h.source {
                    SignatureSource::Model => "model",
                    SignatureSource::Measured => "measured",
                    SignatureSource::ModelFallback => "model (reference run unphysical)",
                }
                .to_owned(),
                yes_no(h.structurally_isolable),
                yes_no(h.directionally_isolable),
                h.nearest.as_deref().map_or("—".to_owned(), label),
                match (h.nearest_cosine, h.nearest_static_cosine) {
                    (Some(d), Some(s)) => format!("{d:.4} / {s:.4}"),
                    (Some(d), None) => format!("{d:.4} / —"),
                    _ => "—".to_owned(),
                },
                if h.reasons.is_empty() {
                    "—".to_owned()
                } else {
                    h.reasons
                        .iter()
                        .map(reason_text)
                        .collect::<Vec<_>>()
                        .join("; ")
                },
            ]
        })
        .collect();
    md_table(&headers, &rows)
}

fn firing_text(firing: Option<&FiringThresholds>, components: &[String]) -> String {
    let Some(firing) = firing else {
        return String::new();
    };
    let parts: Vec<String> = components
        .iter()
        .zip(firing.mean.iter().zip(&firing.tau))
        .map(|(c, (mu, tau))| format!("{}: {} ± {}", label(c), fmt_num(*mu), fmt_num(*tau)))
        .collect();
    format!(
        "Firing thresholds of the bank outputs (μ ± τ, % of the mean): {}.\n\n",
        parts.join(", ")
    )
}

/// The per-load correct classification rate of `class_idx` at the size multiple `multiple`.
fn load_rates(scores: &Scores, class_idx: usize) -> Vec<(u64, u64)> {
    scores
        .per_load
        .iter()
        .map(|load| {
            let row = load.get(class_idx);
            let total = row.map_or(0, |r| r.iter().sum());
            let correct = row.and_then(|r| r.get(class_idx)).copied().unwrap_or(0);
            (correct, total)
        })
        .collect()
}

/// The target lines: at 2x MDF, classical design, `glr` (when all were run, open loop).
fn target_lines(iso: &IsolationResult) -> Vec<String> {
    let p = &iso.protocol;
    let Some(scheme) = iso.scheme(Design::Classical, "glr") else {
        return vec!["- not measured: the `glr` scheme was not run.".to_owned()];
    };
    let Some(scores) = scheme
        .by_size
        .iter()
        .find(|s| s.size_multiple.is_some_and(|k| (k - 2.0).abs() < 1e-12))
    else {
        return vec!["- not measured: 2x is not among isolation.size_multiples.".to_owned()];
    };
    if !p.open_loop {
        return vec![
            "- not measured: the targets are stated for open loop, this run is closed loop."
                .to_owned(),
        ];
    }
    let signatures = &iso.designs[Design::Classical].signatures;
    let sizes = &iso.designs[Design::Classical].sizes;
    let mut lines = Vec::new();
    for (j, class) in scores.classes.iter().enumerate().take(Signal::ALL.len()) {
        let Some(&sig) = Signal::ALL.get(j) else {
            continue;
        };
        let target = if signal::is_input(sig) {
            TARGETS.1
        } else {
            TARGETS.0
        };
        let Some(rate) = &class.ccr else {
            lines.push(format!(
                "- {}: no runs (target {:.0} %): not evaluable at any load.",
                signal::label(sig),
                100.0 * target
            ));
            continue;
        };
        let met = rate.estimate >= target;
        let mut line = format!(
            "- {}: {:.1} % [{:.1}, {:.1}] ({}/{}), target {:.0} %: {}",
            signal::label(sig),
            100.0 * rate.estimate,
            100.0 * rate.lower,
            100.0 * rate.upper,
            rate.successes,
            rate.trials,
            100.0 * target,
            if met { "met" } else { "missed" }
        );
        if !met {
            let mut why = Vec::new();
            for (l, ((correct, total), load_pct)) in load_rates(scores, j)
                .into_iter()
                .zip(&p.loads_pct)
                .enumerate()
            {
                let fraction = if total > 0 {
                    format!("{correct}/{total}")
                } else {
                    "no runs".to_owned()
                };
                let mut reasons = Vec::new();
                if let Some(reason) = sizes
                    .get(j)
                    .and_then(|s| s.get(l))
                    .and_then(|s| s.not_evaluable.as_ref())
                {
                    reasons.push(not_evaluable_text(reason));
                }
                if let Some(h) = signatures.get(l).and_then(|s| s.isolability.get(j)) {
                    // The glr scheme separates directions; the incidence reasons are the
                    // signature bank's.
                    if let (Some(other), Some(cos)) = (&h.nearest, h.nearest_cosine) {
                        reasons.push(format!(
                            "glr: nearest direction {} at |cos| = {cos:.4}",
                            label(other)
                        ));
                    }
                    reasons.extend(h.reasons.iter().map(|r| match r {
                        IsolabilityReason::ZeroColumn | IsolabilityReason::SameIncidence { .. } => {
                            format!("signature bank: {}", reason_text(r))
                        }
                        _ => reason_text(r),
                    }));
                }
                let confused = scores
                    .per_load
                    .get(l)
                    .and_then(|m| m.get(j))
                    .map(|row| most_confused(iso, row, j))
                    .unwrap_or_default();
                why.push(format!(
                    "{load_pct} % load {fraction}{}{}",
                    confused,
                    if reasons.is_empty() {
                        String::new()
                    } else {
                        format!(" ({})", reasons.join("; "))
                    }
                ));
            }
            let _ = write!(line, "; per load: {}", why.join(", "));
        }
        line.push('.');
        lines.push(line);
    }
    lines
}

/// `, mostly decided X (n)` for the largest wrong column of a row.
fn most_confused(iso: &IsolationResult, row: &[u64], correct_idx: usize) -> String {
    row.iter()
        .enumerate()
        .filter(|(k, n)| *k != correct_idx && **n > 0)
        .max_by_key(|(k, n)| (**n, std::cmp::Reverse(*k)))
        .and_then(|(k, n)| {
            iso.decided
                .get(k)
                .map(|c| format!(", mostly {} ({n})", label(c)))
        })
        .unwrap_or_default()
}

/// `isolation.md`.
#[must_use]
pub fn markdown(scn: &Scenario, main: &CellResult, iso: &IsolationResult) -> String {
    let mut md = String::from("# Fault isolation: which fault, how large, how sure\n\n");
    let _ = writeln!(md, "{}\n", protocol_text(scn, main));
    let _ = writeln!(md, "{}\n", protocol_paragraph(&iso.protocol));
    md.push_str(
        "## Correct classification rate\n\nPer true class, % with the Wilson 95 % interval (`—`: no runs, the class is not \
         evaluable at any load, see Fault sizes); `faults`: over the faulty runs; `overall`: every run, `no fault` \
         included; κ: Cohen's kappa.\n\n",
    );
    md.push_str(&ccr_table(iso));
    md.push_str(
        "\n## Targets (measured, not tuned for)\n\nAt 2x MDF, open loop, the classical design with `glr`: at least 95 % for \
         each sensor fault and 90 % for α and M_f. Where a fault misses, its runs per load, the class it is mostly \
         taken for and what the signatures say:\n\n",
    );
    md.push_str(&target_lines(iso).join("\n"));
    md.push_str(
        "\n\n## Isolation delay\n\nDecision sample minus onset, s, `median / 90th percentile`, over the correctly classified \
         runs without a false alarm:\n\n",
    );
    md.push_str(&quantile_table(
        iso,
        |c| c.delay_secs.as_ref(),
        |s| s.delay_secs.as_ref(),
    ));
    md.push_str(
        "\n## Size-estimate error\n\n`|f̂ - f|` in % of the signal mean, `median / 90th percentile`, same runs (the estimate \
         is the scheme's best hypothesis's least-squares size at the decision):\n\n",
    );
    md.push_str(&quantile_table(
        iso,
        |c| c.size_error_pct.as_ref(),
        |s| s.size_error_pct.as_ref(),
    ));
    md.push_str(
        "\n## False alarms and failed runs\n\nPer class over every size: runs with a false alarm (an alarm before the \
         onset; for `no fault` any alarm) / runs whose plant left its physical domain (not in the matrices) / runs in \
         the matrices. The alarm is the detector's, the same for every scheme.\n\n",
    );
    md.push_str(&alarm_table(iso));
    md.push_str("\n## Confusion matrices\n\nRuns, true class (rows) x decided class (columns), every size together (isolation.csv has every size and load):\n\n");
    for (design, scheme) in scheme_rows(iso) {
        let _ = writeln!(
            md,
            "### {} design, `{}` (overall CCR {}, κ = {})\n",
            design.name(),
            scheme.scheme,
            fmt_rate(scheme.all_sizes.overall.as_ref()),
            scheme
                .all_sizes
                .kappa
                .map_or("—".to_owned(), |k| format!("{k:.3}"))
        );
        md.push_str(&confusion_table(iso, &scheme.all_sizes.confusion));
        md.push('\n');
    }
    md.push_str("## Fault sizes\n\nPer design, signal and test load: the signed Table-2 MDF of that load and the sizes run (% of the signal mean), or why the signal is not evaluable there:\n\n");
    for design in Design::ALL {
        let _ = writeln!(md, "### {} design\n", design.name());
        md.push_str(&sizes_table(iso, design));
        md.push('\n');
    }
    let p = &iso.protocol;
    let _ = writeln!(
        md,
        "## Signatures and isolability\n\nSignature matrix of the `signature` bank per design and load: entry `(i, j)` is the \
         peak over L + D = {} lags of the step response of bank output i to a unit (1 % of the mean) fault j, in % of the \
         output mean. Numeric threshold: **1** (strong, expected to fire) iff the gain is at least {} of the column's \
         largest; `0*` a structural zero, at most {} of it; `0` in between (don't care). A fault is structurally \
         isolable iff its 0/1 column is non-zero and differs from every other; directionally isolable (`glr`) iff its \
         whitened dynamic signature on the design residuals is non-zero and not parallel to another's (1 - |cos| > 1e-6); \
         the nearest direction and its cosine tell how hard the pair is at a given size.\n",
        p.window_samples + p.max_onset_lag_samples,
        p.strong_fraction,
        p.zero_fraction,
    );
    for design in Design::ALL {
        let d = &iso.designs[design];
        let _ = writeln!(md, "### {} design\n", design.name());
        if let Some(first) = d.signatures.first() {
            md.push_str(&firing_text(d.firing.as_ref(), &first.components));
        }
        for sig in &d.signatures {
            let _ = writeln!(
                md,
                "#### {} % load{}\n",
                sig.load_pct,
                sig.glr_margin
                    .map_or_else(String::new, |h| format!(" (glr margin h = {})", fmt_num(h)))
            );
            md.push_str(&signature_table(iso, sig));
            md.push('\n');
            md.push_str(&isolability_table(sig));
            md.push('\n');
        }
    }
    md
}

/// `isolation.csv`: one row per design, scheme, size multiple (`all`), load (`all`) and true
/// class, with the counts of every decided class, the rate and its interval, the false alarms,
/// failures, delays and size errors, and the protocol of the row.
///
/// # Errors
/// A CSV formatting failure.
pub fn csv(iso: &IsolationResult) -> anyhow::Result<Vec<u8>> {
    let p = &iso.protocol;
    let mut header: Vec<String> = [
        "design",
        "scheme",
        "size_multiple",
        "load_pct",
        "true_class",
        "size_pct",
    ]
    .iter()
    .map(|s| (*s).to_owned())
    .collect();
    header.extend(iso.decided.iter().map(|d| format!("decided_{d}")));
    header.extend(
        [
            "runs",
            "correct",
            "ccr",
            "ccr_lower",
            "ccr_upper",
            "false_alarms",
            "failed",
            "delay_median_secs",
            "delay_p90_secs",
            "size_error_median_pct",
            "size_error_p90_pct",
            "size_bias_median_pct",
            "kappa",
            "test_seeds_per_load",
            "calibration_seeds_per_load",
            "threshold_rule",
            "window_samples",
            "max_onset_lag_samples",
            "onset_sample",
            "horizon_samples",
        ]
        .iter()
        .map(|s| (*s).to_owned()),
    );
    let protocol = [
        p.test_seeds.to_string(),
        p.calibration_seeds.to_string(),
        p.threshold_rule.clone(),
        p.window_samples.to_string(),
        p.max_onset_lag_samples.to_string(),
        p.onset_sample.to_string(),
        p.horizon_samples.to_string(),
    ];
    let mut rows = Vec::new();
    for (design, scheme) in scheme_rows(iso) {
        for scores in all_scores(scheme) {
            let multiple = scores
                .size_multiple
                .map_or_else(|| "all".to_owned(), |k| k.to_string());
            let multiple_idx = scores
                .size_multiple
                .and_then(|k| p.size_multiples.iter().position(|m| *m == k));
            for (j, (class, counts)) in scores.classes.iter().zip(&scores.confusion).enumerate() {
                let mut row = vec![
                    design.name().to_owned(),
                    scheme.scheme.clone(),
                    multiple.clone(),
                    "all".to_owned(),
                    class.class.clone(),
                    String::new(),
                ];
                row.extend(counts.iter().map(u64::to_string));
                let rate = class.ccr.as_ref();
                row.extend([
                    class.runs.to_string(),
                    rate.map_or(0, |r| r.successes).to_string(),
                    csv_num(rate.map(|r| r.estimate)),
                    csv_num(rate.map(|r| r.lower)),
                    csv_num(rate.map(|r| r.upper)),
                    class.false_alarms.to_string(),
                    class.failed.to_string(),
                    csv_num(class.delay_secs.map(|q| q.median)),
                    csv_num(class.delay_secs.map(|q| q.p90)),
                    csv_num(class.size_error_pct.map(|q| q.median)),
                    csv_num(class.size_error_pct.map(|q| q.p90)),
                    csv_num(class.size_bias_pct),
                    csv_num(scores.kappa),
                ]);
                row.extend(protocol.iter().cloned());
                rows.push(row);
                for (l, load_counts) in scores.per_load.iter().enumerate() {
                    let Some(counts) = load_counts.get(j) else {
                        continue;
                    };
                    let size = multiple_idx
                        .and_then(|m| {
                            iso.designs[design]
                                .sizes
                                .get(j)
                                .and_then(|s| s.get(l))
                                .and_then(|s| s.sizes_pct.get(m))
                        })
                        .copied();
                    let runs: u64 = counts.iter().sum();
                    let correct = counts.get(j).copied().unwrap_or(0);
                    let mut row = vec![
                        design.name().to_owned(),
                        scheme.scheme.clone(),
                        multiple.clone(),
                        p.loads_pct.get(l).map_or_else(String::new, f64::to_string),
                        class.class.clone(),
                        csv_num(size),
                    ];
                    row.extend(counts.iter().map(u64::to_string));
                    row.extend([
                        runs.to_string(),
                        correct.to_string(),
                        csv_num((runs > 0).then(|| correct as f64 / runs as f64)),
                    ]);
                    row.extend(std::iter::repeat_n(String::new(), 10));
                    row.extend(protocol.iter().cloned());
                    rows.push(row);
                }
            }
        }
    }
    csv_bytes(&header, &rows)
}

/// The scores of a confusion matrix in `summary.json`.
#[derive(Debug, Serialize)]
pub struct ScoresJson<'a> {
    /// `confusion[true][decided]`.
    pub confusion: Named<Named<u64>>,
    /// `ccr[class]`, and `faults`, `overall`.
    pub ccr: Named<Option<&'a Rate>>,
    /// Cohen's kappa.
    pub kappa: Option<f64>,
    /// `delay_secs[class]` and `all_faults`.
    pub delay_secs: Named<Option<&'a Quantiles>>,
    /// `size_error_pct[class]` and `all_faults` (`|f̂ - f|`, % of the mean).
    pub size_error_pct: Named<Option<&'a Quantiles>>,
    /// False-alarm runs per class.
    pub false_alarms: Named<u64>,
    /// Failed runs per class.
    pub failed: Named<u64>,
}

/// The `isolation` member of `summary.json`.
#[derive(Debug, Serialize)]
pub struct IsolationJson<'a> {
    /// The protocol.
    pub protocol: &'a IsolationProtocol,
    /// True classes.
    pub classes: &'a [String],
    /// Decided classes.
    pub decided: &'a [String],
    /// `confusion[design][scheme][true][decided]`, every size together.
    pub confusion: PerDesign<Named<Named<Named<u64>>>>,
    /// `ccr[design][scheme][class]` (with `faults` and `overall`), every size together.
    pub ccr: PerDesign<Named<Named<Option<&'a Rate>>>>,
    /// `kappa[design][scheme]`, every size together.
    pub kappa: PerDesign<Named<Option<f64>>>,
    /// `delay_secs[design][scheme][class]`, every size together.
    pub delay_secs: PerDesign<Named<Named<Option<&'a Quantiles>>>>,
    /// `size_error_pct[design][scheme][class]`, every size together.
    pub size_error_pct: PerDesign<Named<Named<Option<&'a Quantiles>>>>,
    /// `by_size[design][scheme]["2x"]`: the same per size multiple.
    pub by_size: PerDesign<Named<Named<ScoresJson<'a>>>>,
    /// `sizes[design][signal]`: per load, the sizes run or why not.
    pub sizes: PerDesign<Named<&'a Vec<ClassSizes>>>,
    /// `signatures[design]`: per load, the signature matrix and the isolability.
    pub signatures: PerDesign<&'a Vec<LoadSignatures>>,
    /// `firing_thresholds[design]` of the `signature` bank outputs.
    pub firing_thresholds: PerDesign<Option<&'a FiringThresholds>>,
}

fn scores_json<'a>(iso: &'a IsolationResult, scores: &'a Scores) -> ScoresJson<'a> {
    let per_class = |f: &dyn Fn(&'a crate::results::ClassScore) -> u64| {
        Named(
            scores
                .classes
                .iter()
                .map(|c| (c.class.clone(), f(c)))
                .collect(),
        )
    };
    ScoresJson {
        confusion: confusion_json(iso, &scores.confusion),
        ccr: ccr_json(scores),
        kappa: scores.kappa,
        delay_secs: quantiles_json(
            scores,
            |c| c.delay_secs.as_ref(),
            scores.delay_secs.as_ref(),
        ),
        size_error_pct: quantiles_json(
            scores,
            |c| c.size_error_pct.as_ref(),
            scores.size_error_pct.as_ref(),
        ),
        false_alarms: per_class(&|c| c.false_alarms),
        failed: per_class(&|c| c.failed),
    }
}

fn confusion_json(iso: &IsolationResult, counts: &[Vec<u64>]) -> Named<Named<u64>> {
    Named(
        iso.classes
            .iter()
            .zip(counts)
            .map(|(class, row)| {
                (
                    class.clone(),
                    Named(
                        iso.decided
                            .iter()
                            .cloned()
                            .zip(row.iter().copied())
                            .collect(),
                    ),
                )
            })
            .collect(),
    )
}

fn ccr_json(scores: &Scores) -> Named<Option<&Rate>> {
    Named(
        scores
            .classes
            .iter()
            .map(|c| (c.class.clone(), c.ccr.as_ref()))
            .chain([
                ("faults".to_owned(), scores.faults.as_ref()),
                ("overall".to_owned(), scores.overall.as_ref()),
            ])
            .collect(),
    )
}

fn quantiles_json<'a>(
    scores: &'a Scores,
    pick: fn(&'a crate::results::ClassScore) -> Option<&'a Quantiles>,
    all: Option<&'a Quantiles>,
) -> Named<Option<&'a Quantiles>> {
    Named(
        scores
            .classes
            .iter()
            .filter(|c| c.class != "no_fault")
            .map(|c| (c.class.clone(), pick(c)))
            .chain(std::iter::once(("all_faults".to_owned(), all)))
            .collect(),
    )
}

/// `[design][scheme]`: `value` of every scheme of every design.
fn per_scheme<'a, T>(
    iso: &'a IsolationResult,
    value: impl Fn(&'a SchemeResult) -> T,
) -> PerDesign<Named<T>> {
    PerDesign::from_fn(|d| {
        Named(
            iso.designs[d]
                .schemes
                .iter()
                .map(|s| (s.scheme.clone(), value(s)))
                .collect(),
        )
    })
}

/// The `isolation` member of `summary.json`.
#[must_use]
pub fn json(iso: &IsolationResult) -> IsolationJson<'_> {
    IsolationJson {
        protocol: &iso.protocol,
        classes: &iso.classes,
        decided: &iso.decided,
        confusion: per_scheme(iso, |s| confusion_json(iso, &s.all_sizes.confusion)),
        ccr: per_scheme(iso, |s| ccr_json(&s.all_sizes)),
        kappa: per_scheme(iso, |s| s.all_sizes.kappa),
        delay_secs: per_scheme(iso, |s| {
            quantiles_json(
                &s.all_sizes,
                |c| c.delay_secs.as_ref(),
                s.all_sizes.delay_secs.as_ref(),
            )
        }),
        size_error_pct: per_scheme(iso, |s| {
            quantiles_json(
                &s.all_sizes,
                |c| c.size_error_pct.as_ref(),
                s.all_sizes.size_error_pct.as_ref(),
            )
        }),
        by_size: per_scheme(iso, |s| {
            Named(
                s.by_size
                    .iter()
                    .map(|scores| {
                        (
                            scores.size_multiple.map_or_else(String::new, multiple_key),
                            scores_json(iso, scores),
                        )
                    })
                    .collect(),
            )
        }),
        sizes: PerDesign::from_fn(|d| {
            Named(
                Signal::ALL
                    .iter()
                    .map(|s| s.name().to_owned())
                    .zip(iso.designs[d].sizes.iter())
                    .collect(),
            )
        }),
        signatures: PerDesign::from_fn(|d| &iso.designs[d].signatures),
        firing_thresholds: PerDesign::from_fn(|d| iso.designs[d].firing.as_ref()),
    }
}

/// The path of the confusion-matrix figure of `design` under `scheme`: the `glr` scheme (the one
/// the targets name), or the only scheme run, at `figures/isolation_<design>.png`; the other at
/// `figures/isolation_<design>_<scheme>.png`.
fn figure_path(iso: &IsolationResult, design: Design, scheme: &str) -> String {
    let primary = iso
        .protocol
        .schemes
        .iter()
        .find(|s| s.as_str() == "glr")
        .or_else(|| iso.protocol.schemes.first());
    if primary.is_some_and(|p| p == scheme) {
        format!("figures/isolation_{}.png", design.name())
    } else {
        format!("figures/isolation_{}_{scheme}.png", design.name())
    }
}

/// The confusion-matrix figure of every design and scheme, with its path (see `figure_path`):
/// every size together, the `no fault` class first.
#[must_use]
pub fn figures(iso: &IsolationResult) -> Vec<(String, ConfusionFigure)> {
    let p = &iso.protocol;
    let sizes: Vec<String> = p.size_multiples.iter().map(|k| multiple_key(*k)).collect();
    let n_faults = Signal::ALL.len();
    // Figure order: `no fault`, then the faults; decided: the same, `unknown` last.
    let order: Vec<usize> = std::iter::once(n_faults).chain(0..n_faults).collect();
    let classes: Vec<String> = order
        .iter()
        .filter_map(|&i| iso.classes.get(i))
        .map(|c| label(c))
        .collect();
    let unknown_col = n_faults + 1;
    let mut out = Vec::new();
    for (design, scheme) in scheme_rows(iso) {
        let scores = &scheme.all_sizes;
        let counts: Vec<Vec<u64>> = order
            .iter()
            .map(|&t| {
                let row = scores.confusion.get(t);
                order
                    .iter()
                    .chain(std::iter::once(&unknown_col))
                    .map(|&d| row.and_then(|r| r.get(d)).copied().unwrap_or(0))
                    .collect()
            })
            .collect();
        let figure = ConfusionFigure {
            title: format!(
                "Isolation, {} design, {} (sizes {} MDF together)",
                design.name(),
                scheme.scheme,
                sizes.join(", ")
            ),
            classes: classes.clone(),
            counts,
            notes: vec![
                format!(
                    "Correct classification, % [Wilson 95 % interval]: overall {}, faulty runs {}; kappa {}.",
                    fmt_rate(scores.overall.as_ref()),
                    fmt_rate(scores.faults.as_ref()),
                    scores.kappa.map_or("—".to_owned(), |k| format!("{k:.3}"))
                ),
                format!(
                    "Single faults at every test load {:?} %, S = {} test seeds each, plus the fault-free \
                     records; {} (see isolation.md).",
                    p.loads_pct,
                    p.test_seeds,
                    if p.open_loop {
                        "open loop, by superposition"
                    } else {
                        "closed loop, every run simulated"
                    }
                ),
            ],
        };
        out.push((figure_path(iso, design, &scheme.scheme), figure));
    }
    out
}
