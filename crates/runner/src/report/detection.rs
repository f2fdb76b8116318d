//! The `[detection]` study's files: `detection.md` and `detection.csv` (each stating its
//! protocol), the figures `roc.png`, `pd_curves.png`, `delays.png`, and the `detection` object of
//! `summary.json` (`mdf[detector][design][signal]`, `mdf_drift`, `mdf_intermittent`, `roc`,
//! `auc`, `pd`, `delays`, `far_per_hour`, `summary`).

use std::fmt::Write as _;

use serde_json::{Map, Value, json};

use super::format::{csv_bytes, csv_num, fmt_num, md_table};
use super::protocol::protocol_text;
use super::{Artifact, Content};
use crate::design::Design;
use crate::figures::{
    DelayFigure, DelayPanel, DelayPoint, DelaySeries, PdCurve, PdCurveFigure, PdPanel, PdPoint,
    RocCurve, RocFigure, RocPanel, RocPoint, WHISKER_NOTE,
};
use crate::results::{CellResult, DetectionResults, DetectorSweep, MdfCell, SignalSweep};
use crate::scenario::Scenario;
use crate::signal::{self, Signal};

/// The protocol of the study, for every file.
#[must_use]
pub fn protocol(scn: &Scenario, det: &DetectionResults) -> String {
    let Some(study) = &scn.detection else {
        return String::new();
    };
    let mdf = scn.mdf.as_ref();
    format!(
        "Detection study (issue 15), {loop_kind}. Every detector is calibrated on the same {c} fault-free \
         calibration records (seeds x loads, inspected from T0 to the end of a test window; the seeds of a load \
         run on {real} excitation trajectories, seed k on trajectory k mod {real}) to the same target \
         false-alarm probability per test window P_fa = {pfa} with margin κ = {kappa} (decision 7), for the \
         test loads pooled (one load can exceed it where its residuals are wider than the others'): the bands \
         `threshold` (the `{rule}` rule, per component, Bonferroni over the components) and `paper` (the paper's \
         single-record (1 + κ) max rule, kept for comparison) take their thresholds from Table 2's calibration; \
         `chi2` (squared Mahalanobis norm, window {w} samples), `cusum` (two-sided per standardised component), \
         `cusum_chi2` (one-sided on the chi-square), both tuned to a shift of {shift} σ (drift ν = δ/2 per component, \
         δ²/2 on the chi-square), and `glr` (window-limited, M = {m} samples, lag ratio {ratio}) whiten with the \
         mean and covariance pooled from the calibration records and take h = (1 + κ) × the (1 - P_fa) quantile of \
         their per-record maxima. Minimal detectable faults: the smallest size detected in at least {frac} % of the \
         S = {s} seeds at every test load (the worst load reported; actuator faults in both signs, the better one), \
         a pre-onset alarm counting as a miss, by {k} log-spaced scan points then bisection (decision 8), searched up \
         to the scan cap ({max} % of the mean; drift rates {dmin} to {dmax} % of the mean per minute), actuator \
         faults only up to the effective cap of Table 2 (the IGV's saturation, for a drift the rate that \
         reaches the stop at the end of the record, and the bisected boundary of the plant's physical domain). Shapes: abrupt (step bias at the onset), drift (ramp from the onset, rate in % of \
         the mean per minute, so after the {hor} s horizon it has reached rate x {hor_min} %), intermittent (the step \
         on for {duty} of every {period} s from the onset). Sweeps: abrupt faults at {mult} x the reference MDF (the \
         `threshold` detector's, per design and signal), over every load and seed; P_d with Wilson 95 % intervals; \
         delays from the onset to the first alarm. ROC at 1x: P_fa(h) is the fraction of calibration records whose \
         statistic exceeds h in the inspected window, P_d(h) the fraction of faulty runs exceeding h within the \
         horizon; {roc} thresholds from h = +∞ to h = -∞ at evenly spaced ranks of the calibration maxima; AUC by \
         trapezoids. False alarms per hour: one fault-free record of {hours} h per test load (after T0), simulated \
         once and shared by every design and detector, alarms counted with a restart after each, exact Poisson 95 % \
         intervals; the same record cut into test-window-long pieces gives the measured per-window P_fa (Wilson 95 %). \
         Summary (ProDiMES style): TPR = P_d pooled over signals, loads and seeds at 1x and 2x the reference MDF, FPR \
         = the measured per-window P_fa, median latency of the detected runs.",
        loop_kind = if det.closed_loop {
            "closed loop (every run simulated)"
        } else {
            "open loop (sensor faults by superposition, actuator faults through the non-linear plant)"
        },
        c = det.calibration_records,
        real = scn.calibration.excitation_realisations,
        pfa = det.p_fa_target,
        kappa = det.kappa,
        rule = scn.thresholds.rule.name(),
        w = study.chi2_window_samples,
        shift = study.cusum_shift_sigma,
        m = study.glr_window_samples,
        ratio = study.glr_lag_ratio,
        frac = 100.0 * mdf.map_or(0.95, |m| m.detection_fraction),
        s = scn.test.seeds,
        k = mdf.map_or(0, |m| m.scan_points),
        max = mdf.map_or(f64::NAN, |m| m.max_pct),
        dmin = study.drift_min_pct_per_min,
        dmax = study.drift_max_pct_per_min,
        hor = scn.test.horizon_secs,
        hor_min = scn.test.horizon_secs / 60.0,
        duty = study.intermittent_duty,
        period = study.intermittent_period_secs,
        mult = det
            .multiples
            .iter()
            .map(|m| m.to_string())
            .collect::<Vec<_>>()
            .join(", "),
        roc = study.roc_points,
        hours = study.far_hours,
    )
}

/// The study's files (none when the run has no study).
pub fn files(scn: &Scenario, main: &CellResult) -> anyhow::Result<Vec<Artifact>> {
    let Some(det) = &main.detection else {
        return Ok(Vec::new());
    };
    let mut out = vec![
        Artifact::bytes("detection.md", markdown(scn, main, det).into_bytes()),
        Artifact::bytes("detection.csv", csv(scn, det)?),
    ];
    if scn.outputs.figures {
        out.push(Artifact {
            path: "figures/roc.png".to_owned(),
            content: Content::RocFigure(roc_figure(det)),
        });
        out.push(Artifact {
            path: "figures/pd_curves.png".to_owned(),
            content: Content::PdCurveFigure(pd_figure(det)),
        });
        out.push(Artifact {
            path: "figures/delays.png".to_owned(),
            content: Content::DelayFigure(delay_figure(det)),
        });
    }
    Ok(out)
}

fn mdf_text(cell: &MdfCell) -> String {
    match (cell.mdf_pct, cell.median_delay_secs) {
        (Some(v), Some(delay)) => format!("{} ({} s)", fmt_num(v), fmt_num(delay)),
        (Some(v), None) => fmt_num(v),
        (None, _) => "not detected".to_owned(),
    }
}

fn signal_headers(first: &str, signals: &[Signal]) -> Vec<String> {
    std::iter::once(first.to_owned())
        .chain(signals.iter().map(|s| signal::label(*s).to_owned()))
        .collect()
}

fn markdown(scn: &Scenario, main: &CellResult, det: &DetectionResults) -> String {
    let mut md = String::from("# Detection: detectors, fault shapes and detection statistics\n\n");
    let _ = writeln!(md, "{}\n", protocol_text(scn, main));
    let _ = writeln!(md, "{}\n", protocol(scn, det));
    md.push_str("## Thresholds\n\nCalibrated threshold h of each detector (the bands' statistic is in units of their per-component thresholds, h = 1):\n\n");
    let header: Vec<String> = std::iter::once("detector".to_owned())
        .chain(Design::ALL.iter().map(|d| d.name().to_owned()))
        .collect();
    let rows: Vec<Vec<String>> = det
        .thresholds
        .iter()
        .map(|t| {
            std::iter::once(t.detector.clone())
                .chain(Design::ALL.iter().map(|&d| fmt_num(t.h[d])))
                .collect()
        })
        .collect();
    md.push_str(&md_table(&header, &rows));
    for shape in &det.mdf {
        let _ = writeln!(
            md,
            "\n## Minimal detectable {} faults ({}; Table 2 per detector)\n\nIn brackets: the median delay at that size. The `paper` row is the paper's threshold rule.\n",
            shape.shape, shape.unit
        );
        let mut rows = Vec::new();
        for (k, row) in shape.rows.iter().enumerate() {
            for d in Design::ALL {
                rows.push(
                    std::iter::once(format!(
                        "{} / {}",
                        det.detectors.get(k).map_or("?", String::as_str),
                        d.name()
                    ))
                    .chain(row[d].iter().map(mdf_text))
                    .collect(),
                );
            }
        }
        md.push_str(&md_table(
            &signal_headers("detector / design", &det.signals),
            &rows,
        ));
    }
    md.push_str("\n## Summary (ProDiMES style)\n\nTPR and median latency pooled over signals, loads and seeds of the sweeps, at 1x and 2x the reference MDF; FPR: measured per-window false-alarm probability on the long fault-free runs, with its Wilson 95 % interval.\n\n");
    let header: Vec<String> = [
        "design",
        "detector",
        "TPR 1x",
        "median latency 1x [s]",
        "TPR 2x",
        "median latency 2x [s]",
        "FPR per window",
        "P_fa target",
    ]
    .map(str::to_owned)
    .to_vec();
    let rows: Vec<Vec<String>> = det
        .summary
        .iter()
        .map(|r| {
            vec![
                r.design.clone(),
                r.detector.clone(),
                format!("{} ({} runs)", fmt_num(r.tpr_1x), r.runs_1x),
                r.median_latency_1x_secs.map_or("—".to_owned(), fmt_num),
                format!("{} ({} runs)", fmt_num(r.tpr_2x), r.runs_2x),
                r.median_latency_2x_secs.map_or("—".to_owned(), fmt_num),
                format!(
                    "{} [{}, {}] ({} windows)",
                    fmt_num(r.fpr),
                    fmt_num(r.fpr_low),
                    fmt_num(r.fpr_high),
                    r.fpr_windows
                ),
                fmt_num(det.p_fa_target),
            ]
        })
        .collect();
    md.push_str(&md_table(&header, &rows));
    md.push_str("\n## Area under the ROC curves at 1x the reference MDF\n\n");
    let mut rows = Vec::new();
    for d in Design::ALL {
        for (k, name) in det.detectors.iter().enumerate() {
            let mut row = vec![format!("{name} / {}", d.name())];
            for sig in &det.signals {
                let auc = sweep_of(det, d, *sig)
                    .and_then(|s| s.detectors.get(k))
                    .map_or(f64::NAN, |x| x.auc);
                row.push(fmt_num(auc));
            }
            rows.push(row);
        }
    }
    md.push_str(&md_table(
        &signal_headers("detector / design", &det.signals),
        &rows,
    ));
    md.push_str("\n## P_d and delays against fault size\n\nPer design and signal, at multiples of the reference MDF: P_d [Wilson 95 %], median / 90th percentile / maximum delay in s. Every point is in `detection.csv` (table `pd`).\n\n");
    let header: Vec<String> = std::iter::once("design / signal / detector".to_owned())
        .chain(det.multiples.iter().map(|m| format!("{m}x")))
        .collect();
    let mut rows = Vec::new();
    for sweep in &det.sweeps {
        for ds in &sweep.detectors {
            let mut row = vec![format!(
                "{} / {} / {}",
                sweep.design, sweep.signal, ds.detector
            )];
            for p in &ds.points {
                let delay = p.delay.map_or("—".to_owned(), |d| {
                    format!(
                        "{}/{}/{}",
                        fmt_num(d.median_secs),
                        fmt_num(d.p90_secs),
                        fmt_num(d.max_secs)
                    )
                });
                row.push(format!(
                    "{} [{}, {}]; {delay}",
                    fmt_num(p.p_d),
                    fmt_num(p.p_d_low),
                    fmt_num(p.p_d_high)
                ));
            }
            rows.push(row);
        }
    }
    md.push_str(&md_table(&header, &rows));
    md.push_str("\n## False alarms per hour\n\nOne fault-free record per test load; alarms per hour [Poisson 95 %] and the measured per-window P_fa [Wilson 95 %] beside the target.\n\n");
    let header: Vec<String> = [
        "load %",
        "hours",
        "design",
        "detector",
        "alarms",
        "per hour [95 %]",
        "per-window P_fa [95 %]",
        "target",
    ]
    .map(str::to_owned)
    .to_vec();
    let mut rows = Vec::new();
    for load in &det.far {
        for e in &load.entries {
            rows.push(vec![
                load.load_pct.to_string(),
                load.hours.to_string(),
                e.design.clone(),
                e.detector.clone(),
                e.alarms.to_string(),
                format!(
                    "{} [{}, {}]",
                    fmt_num(e.per_hour),
                    fmt_num(e.per_hour_low),
                    fmt_num(e.per_hour_high)
                ),
                format!(
                    "{} [{}, {}] ({}/{})",
                    fmt_num(e.alarmed_windows as f64 / e.windows.max(1) as f64),
                    fmt_num(e.window_p_fa_low),
                    fmt_num(e.window_p_fa_high),
                    e.alarmed_windows,
                    e.windows
                ),
                fmt_num(det.p_fa_target),
            ]);
        }
    }
    md.push_str(&md_table(&header, &rows));
    md
}

/// The sweep of `design` and `signal`, if any.
fn sweep_of(det: &DetectionResults, design: Design, signal: Signal) -> Option<&SignalSweep> {
    det.sweeps
        .iter()
        .find(|s| s.design == design.name() && s.signal == signal.name())
}

/// `detection.csv`: one long table; the first row states the protocol.
fn csv(scn: &Scenario, det: &DetectionResults) -> anyhow::Result<Vec<u8>> {
    let header: Vec<String> = [
        "table", "shape", "detector", "design", "signal", "load_pct", "x", "value", "low", "high",
        "n", "note",
    ]
    .map(str::to_owned)
    .to_vec();
    let row = |fields: [&str; 12]| fields.iter().map(|f| (*f).to_owned()).collect::<Vec<_>>();
    let mut rows = vec![row([
        "protocol",
        "",
        "",
        "",
        "",
        "",
        "",
        "",
        "",
        "",
        "",
        &protocol(scn, det),
    ])];
    let num = |v: f64| csv_num(Some(v).filter(|x| x.is_finite()));
    for t in &det.thresholds {
        for d in Design::ALL {
            rows.push(row([
                "threshold",
                "",
                &t.detector,
                d.name(),
                "",
                "",
                "",
                &num(t.h[d]),
                "",
                "",
                "",
                "",
            ]));
        }
    }
    for shape in &det.mdf {
        for (k, r) in shape.rows.iter().enumerate() {
            let name = det.detectors.get(k).map_or("", String::as_str);
            for d in Design::ALL {
                for (sig, cell) in det.signals.iter().zip(&r[d]) {
                    rows.push(row([
                        "mdf",
                        &shape.shape,
                        name,
                        d.name(),
                        sig.name(),
                        "",
                        "",
                        &csv_num(cell.mdf_pct),
                        "",
                        "",
                        "",
                        &format!(
                            "{}; median delay {} s",
                            shape.unit,
                            csv_num(cell.median_delay_secs)
                        ),
                    ]));
                }
            }
        }
    }
    for sweep in &det.sweeps {
        for ds in &sweep.detectors {
            for p in &ds.points {
                rows.push(row([
                    "pd",
                    "abrupt",
                    &ds.detector,
                    &sweep.design,
                    &sweep.signal,
                    "",
                    &num(p.size_pct),
                    &num(p.p_d),
                    &num(p.p_d_low),
                    &num(p.p_d_high),
                    &p.runs.to_string(),
                    &format!(
                        "{}x reference MDF; {} pre-onset alarms",
                        p.multiple, p.pre_onset
                    ),
                ]));
                if let Some(delay) = p.delay {
                    for (what, v) in [
                        ("delay_median_secs", delay.median_secs),
                        ("delay_p90_secs", delay.p90_secs),
                        ("delay_max_secs", delay.max_secs),
                    ] {
                        rows.push(row([
                            what,
                            "abrupt",
                            &ds.detector,
                            &sweep.design,
                            &sweep.signal,
                            "",
                            &num(p.size_pct),
                            &num(v),
                            "",
                            "",
                            &p.detected.to_string(),
                            &format!("{}x reference MDF", p.multiple),
                        ]));
                    }
                }
            }
            rows.push(row([
                "auc",
                "abrupt",
                &ds.detector,
                &sweep.design,
                &sweep.signal,
                "",
                &num(sweep.reference_mdf_pct),
                &num(ds.auc),
                "",
                "",
                &ds.roc.len().to_string(),
                "1x reference MDF",
            ]));
            for pt in &ds.roc {
                rows.push(row([
                    "roc",
                    "abrupt",
                    &ds.detector,
                    &sweep.design,
                    &sweep.signal,
                    "",
                    &num(pt[0]),
                    &num(pt[1]),
                    "",
                    "",
                    "",
                    "x = P_fa per window, value = P_d",
                ]));
            }
        }
    }
    for load in &det.far {
        for e in &load.entries {
            let load_pct = num(load.load_pct);
            rows.push(row([
                "far_per_hour",
                "",
                &e.detector,
                &e.design,
                "",
                &load_pct,
                &num(load.hours),
                &num(e.per_hour),
                &num(e.per_hour_low),
                &num(e.per_hour_high),
                &e.alarms.to_string(),
                "x = hours; n = alarms",
            ]));
            rows.push(row([
                "window_p_fa",
                "",
                &e.detector,
                &e.design,
                "",
                &load_pct,
                &num(det.p_fa_target),
                &num(e.alarmed_windows as f64 / e.windows.max(1) as f64),
                &num(e.window_p_fa_low),
                &num(e.window_p_fa_high),
                &e.windows.to_string(),
                "x = target",
            ]));
        }
    }
    for r in &det.summary {
        for (what, v, n) in [
            ("tpr_1x", r.tpr_1x, r.runs_1x),
            ("tpr_2x", r.tpr_2x, r.runs_2x),
            ("fpr", r.fpr, r.fpr_windows),
        ] {
            rows.push(row([
                what,
                "abrupt",
                &r.detector,
                &r.design,
                "",
                "",
                "",
                &num(v),
                "",
                "",
                &n.to_string(),
                "",
            ]));
        }
        for (what, v) in [
            ("median_latency_1x_secs", r.median_latency_1x_secs),
            ("median_latency_2x_secs", r.median_latency_2x_secs),
        ] {
            rows.push(row([
                what,
                "abrupt",
                &r.detector,
                &r.design,
                "",
                "",
                "",
                &csv_num(v),
                "",
                "",
                "",
                "",
            ]));
        }
    }
    csv_bytes(&header, &rows)
}

/// Per signal (in `det.signals` order): `curve(sweep, detector sweep)` of every design with a sweep
/// and every detector, the content of one panel of the figures.
fn per_signal<T>(
    det: &DetectionResults,
    curve: impl Fn(&SignalSweep, &DetectorSweep) -> T,
) -> Vec<(Signal, Vec<T>)> {
    det.signals
        .iter()
        .map(|&sig| {
            let curves = Design::ALL
                .iter()
                .filter_map(|&d| sweep_of(det, d, sig))
                .flat_map(|sweep| sweep.detectors.iter().map(|ds| curve(sweep, ds)))
                .collect();
            (sig, curves)
        })
        .collect()
}

/// One panel per signal, one curve per detector and design.
fn roc_figure(det: &DetectionResults) -> RocFigure {
    RocFigure {
        title: "ROC curves at 1x the reference minimal detectable fault".to_owned(),
        panels: per_signal(det, |sweep, ds| RocCurve {
            detector: ds.detector.clone(),
            design: sweep.design.clone(),
            points: ds
                .roc
                .iter()
                .map(|p| RocPoint {
                    p_fa: p[0],
                    p_d: p[1],
                })
                .collect(),
        })
        .into_iter()
        .map(|(sig, curves)| RocPanel {
            title: format!("{} abrupt fault", signal::label(sig)),
            curves,
        })
        .collect(),
        notes: vec![format!(
            "P_fa per test window from the {} calibration records; P_d within the horizon.",
            det.calibration_records
        )],
    }
}

fn pd_figure(det: &DetectionResults) -> PdCurveFigure {
    PdCurveFigure {
        title: "Detection probability against abrupt fault size".to_owned(),
        size_label: "fault size [x reference MDF]".to_owned(),
        group_title: "design".to_owned(),
        panels: per_signal(det, |sweep, ds| PdCurve {
            detector: ds.detector.clone(),
            group: sweep.design.clone(),
            points: ds
                .points
                .iter()
                .map(|p| PdPoint {
                    size: p.multiple,
                    p_d: p.p_d,
                    low: p.p_d_low,
                    high: p.p_d_high,
                })
                .collect(),
        })
        .into_iter()
        .map(|(sig, curves)| PdPanel {
            title: signal::label(sig).to_owned(),
            curves,
        })
        .collect(),
        notes: vec!["Reference MDF: the threshold detector's, per design and signal.".to_owned()],
    }
}

fn delay_figure(det: &DetectionResults) -> DelayFigure {
    DelayFigure {
        title: "Detection delays against abrupt fault size".to_owned(),
        size_label: "fault size [x reference MDF]".to_owned(),
        group_title: "design".to_owned(),
        panels: per_signal(det, |sweep, ds| DelaySeries {
            detector: ds.detector.clone(),
            group: sweep.design.clone(),
            points: ds
                .points
                .iter()
                .filter_map(|p| {
                    p.delay.map(|d| DelayPoint {
                        size: p.multiple,
                        median_secs: d.median_secs,
                        p90_secs: d.p90_secs,
                    })
                })
                .collect(),
        })
        .into_iter()
        .map(|(sig, series)| DelayPanel {
            title: signal::label(sig).to_owned(),
            series,
        })
        .collect(),
        notes: vec![WHISKER_NOTE.to_owned()],
    }
}

/// A finite number, or `null`.
fn number(v: f64) -> Value {
    if v.is_finite() { json!(v) } else { Value::Null }
}

/// `{detector: {design: {signal: size}}}` of one shape.
fn mdf_json(det: &DetectionResults, shape: &str) -> Value {
    let mut by_detector = Map::new();
    if let Some(table) = det.mdf.iter().find(|s| s.shape == shape) {
        for (k, row) in table.rows.iter().enumerate() {
            let mut by_design = Map::new();
            for d in Design::ALL {
                let by_signal: Map<String, Value> = det
                    .signals
                    .iter()
                    .zip(&row[d])
                    .map(|(sig, cell)| {
                        (
                            sig.name().to_owned(),
                            cell.mdf_pct.map_or(Value::Null, number),
                        )
                    })
                    .collect();
                by_design.insert(d.name().to_owned(), Value::Object(by_signal));
            }
            if let Some(name) = det.detectors.get(k) {
                by_detector.insert(name.clone(), Value::Object(by_design));
            }
        }
    }
    Value::Object(by_detector)
}

/// `{design: {signal: {detector: f(sweep)}}}`.
fn sweep_json(
    det: &DetectionResults,
    f: impl Fn(&crate::results::DetectorSweep) -> Value,
) -> Value {
    let mut by_design = Map::new();
    for d in Design::ALL {
        let mut by_signal = Map::new();
        for sweep in det.sweeps.iter().filter(|s| s.design == d.name()) {
            let by_detector: Map<String, Value> = sweep
                .detectors
                .iter()
                .map(|ds| (ds.detector.clone(), f(ds)))
                .collect();
            by_signal.insert(sweep.signal.clone(), Value::Object(by_detector));
        }
        by_design.insert(d.name().to_owned(), Value::Object(by_signal));
    }
    Value::Object(by_design)
}

/// The `detection` object of `summary.json`, when the run has a study.
#[must_use]
pub fn json(scn: &Scenario, main: &CellResult) -> Option<Value> {
    let det = main.detection.as_ref()?;
    let far: Map<String, Value> = det
        .far
        .iter()
        .map(|load| {
            let mut by_design = Map::new();
            for d in Design::ALL {
                let by_detector: Map<String, Value> = load
                    .entries
                    .iter()
                    .filter(|e| e.design == d.name())
                    .map(|e| {
                        (
                            e.detector.clone(),
                            json!({
                                "per_hour": number(e.per_hour),
                                "low": number(e.per_hour_low),
                                "high": number(e.per_hour_high),
                                "alarms": e.alarms,
                                "hours": number(load.hours),
                                "window_p_fa": number(e.alarmed_windows as f64 / e.windows.max(1) as f64),
                                "window_p_fa_low": number(e.window_p_fa_low),
                                "window_p_fa_high": number(e.window_p_fa_high),
                                "windows": e.windows,
                            }),
                        )
                    })
                    .collect();
                by_design.insert(d.name().to_owned(), Value::Object(by_detector));
            }
            (format!("{}", load.load_pct), Value::Object(by_design))
        })
        .collect();
    let thresholds: Map<String, Value> = det
        .thresholds
        .iter()
        .map(|t| {
            let by_design: Map<String, Value> = Design::ALL
                .iter()
                .map(|&d| (d.name().to_owned(), number(t.h[d])))
                .collect();
            (t.detector.clone(), Value::Object(by_design))
        })
        .collect();
    let summary: Vec<Value> = det
        .summary
        .iter()
        .map(|r| {
            json!({
                "design": r.design,
                "detector": r.detector,
                "tpr_1x": number(r.tpr_1x),
                "tpr_2x": number(r.tpr_2x),
                "median_latency_1x_secs": r.median_latency_1x_secs.map_or(Value::Null, number),
                "median_latency_2x_secs": r.median_latency_2x_secs.map_or(Value::Null, number),
                "fpr": number(r.fpr),
                "fpr_low": number(r.fpr_low),
                "fpr_high": number(r.fpr_high),
            })
        })
        .collect();
    Some(json!({
        "protocol": protocol(scn, det),
        "units": {
            "mdf": "% of the signal mean",
            "mdf_drift": "% of the signal mean per minute",
            "mdf_intermittent": "% of the signal mean",
            "delays": "s",
            "far_per_hour": "alarms per hour",
        },
        "detectors": det.detectors,
        "p_fa_target": number(det.p_fa_target),
        "kappa": number(det.kappa),
        "thresholds": Value::Object(thresholds),
        "mdf": mdf_json(det, "abrupt"),
        "mdf_drift": mdf_json(det, "drift"),
        "mdf_intermittent": mdf_json(det, "intermittent"),
        "reference_mdf": {
            "detector": "threshold",
            "multiples": det.multiples,
        },
        "roc": sweep_json(det, |ds| json!(ds.roc.iter().map(|p| [number(p[0]), number(p[1])]).collect::<Vec<_>>())),
        "auc": sweep_json(det, |ds| number(ds.auc)),
        "pd": sweep_json(det, |ds| {
            json!(ds.points.iter().map(|p| json!({
                "multiple": p.multiple,
                "size_pct": number(p.size_pct),
                "p_d": number(p.p_d),
                "low": number(p.p_d_low),
                "high": number(p.p_d_high),
                "runs": p.runs,
            })).collect::<Vec<_>>())
        }),
        "delays": sweep_json(det, |ds| {
            json!(ds.points.iter().map(|p| json!({
                "multiple": p.multiple,
                "median_secs": p.delay.map_or(Value::Null, |d| number(d.median_secs)),
                "p90_secs": p.delay.map_or(Value::Null, |d| number(d.p90_secs)),
                "max_secs": p.delay.map_or(Value::Null, |d| number(d.max_secs)),
            })).collect::<Vec<_>>())
        }),
        "far_per_hour": Value::Object(far),
        "summary": summary,
    }))
}
