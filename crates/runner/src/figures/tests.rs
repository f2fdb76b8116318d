//! Tests of the figure layouts (what a reader sees: tick labels, legend entries, extents, text
//! boxes, styles) and of the PNGs (size, determinism), on synthetic data of every kind. With
//! `GTFDD_FIGURES_DEMO=<dir>` the example figures are also written there for a look.

use std::path::{Path, PathBuf};

use super::layout::Mark;
use super::lines::DIAGONAL;
use super::regimes::{RATIO_ONE, RATIO_ONE_LABEL, X_LABEL};
use super::residuals::{ALARM_LINE, BAND, ONSET, RESIDUAL};
use super::style::{BLACK, Dash, MISSING, WHITE, diverging};
use super::*;

// ---------------------------------------------------------------- synthetic data

fn regime_plots() -> Vec<RatioPlot> {
    // The scales as the study computes them (0.1 * 3 is not 0.3 in binary).
    let scales = [0.1, 0.1 * 3.0, 1.0, 3.0];
    let signal = |label: &str, ratios: [f64; 4]| Series {
        label: label.to_owned(),
        points: scales.iter().copied().zip(ratios).collect(),
        reference: false,
    };
    let paper = |value: f64| Series {
        label: "paper (median over signals)".to_owned(),
        points: vec![(0.1, value), (3.0, value)],
        reference: true,
    };
    vec![
        RatioPlot {
            title: "Table 1: classical / decoupled (fault-free mean square)".to_owned(),
            y_label: "ratio".to_owned(),
            series: vec![
                signal("p_ic", [6.6, 1.3, 1.5, 1.6]),
                signal("p_oc", [10.5, 2.9, 1.0, 1.2]),
                signal("T_ot", [4.1, 1.3, 1.0, 1.0]),
                signal("P_e", [52.0, 17.0, 4.3, 1.6]),
                paper(13.0),
            ],
        },
        RatioPlot {
            title: "Table 2: classical / decoupled (minimal detectable fault)".to_owned(),
            y_label: "ratio".to_owned(),
            series: vec![
                signal("α", [0.42, 0.31, 1.4, f64::NAN]),
                signal("M_f", [0.12, 0.21, 0.3, 0.28]),
                signal("p_ic", [1.7, 1.05, 1.4, 1.9]),
                signal("P_e", [1.2, 0.85, 0.52, 0.38]),
                paper(7.6),
            ],
        },
    ]
}

fn residual_figure(detection_secs: Option<f64>) -> ResidualFigure {
    let time_secs: Vec<f64> = (0..500).map(|k| f64::from(k) * 0.1).collect();
    let panel = |label: &str, gain: f64| ResidualPanel {
        label: label.to_owned(),
        values: time_secs
            .iter()
            .map(|t| gain * ((t * 3.0).sin() + if *t > 25.0 { 3.0 } else { 0.0 }))
            .collect(),
        mean: 0.1 * gain,
        threshold: 1.5 * gain,
    };
    ResidualFigure {
        title: "Fig. 2, classical observer: p_ot sensor bias of 2.00 % at 25.0 s, 75 % load"
            .to_owned(),
        time_secs: time_secs.clone(),
        onset_secs: 25.0,
        detection_secs,
        panels: vec![panel("r_p_ic (p_ic)", 0.02), panel("r_p_ot (p_ot)", 0.7)],
    }
}

fn heat_map() -> HeatMapFigure {
    let t1 = vec![
        vec![
            HeatCell::Value(28.4),
            HeatCell::Value(9.1),
            HeatCell::Value(2.2),
            HeatCell::Value(1.1),
        ],
        vec![
            HeatCell::Value(19.0),
            HeatCell::Value(6.3),
            HeatCell::Value(1.7),
            HeatCell::Value(0.94),
        ],
        vec![
            HeatCell::Value(8.2),
            HeatCell::Value(3.1),
            HeatCell::Value(1.02),
            HeatCell::Value(0.61),
        ],
        vec![
            HeatCell::Value(2.4),
            HeatCell::Missing,
            HeatCell::Value(0.55),
            HeatCell::Value(0.33),
        ],
    ];
    let t2 = vec![
        vec![
            HeatCell::Value(1.3),
            HeatCell::Value(1.05),
            HeatCell::Value(0.8),
            HeatCell::Below(0.03),
        ],
        vec![
            HeatCell::Value(1.6),
            HeatCell::Value(1.2),
            HeatCell::Value(0.9),
            HeatCell::Value(0.45),
        ],
        vec![
            HeatCell::Value(2.7),
            HeatCell::Value(1.9),
            HeatCell::Above(1.4),
            HeatCell::Value(0.7),
        ],
        vec![
            HeatCell::Value(4.4),
            HeatCell::Value(3.0),
            HeatCell::Value(2.1),
            HeatCell::Value(1.25),
        ],
    ];
    let panel = |title: &str, cells: Vec<Vec<HeatCell>>, reference| HeatMapPanel {
        title: title.to_owned(),
        cells,
        reference: Some(reference),
    };
    HeatMapFigure {
        title: "Regime map: classical / robust ratios over measurement noise x process disturbance"
            .to_owned(),
        row_label: "process-disturbance scale".to_owned(),
        column_label: "measurement-noise scale".to_owned(),
        rows: vec![0.0, 0.3, 1.0, 3.0],
        columns: vec![0.1, 0.1 * 3.0, 1.0, 3.0],
        value_label: "ratio classical / robust".to_owned(),
        reference_label: "paper".to_owned(),
        panels: vec![
            panel("Table 1: classical / decoupled", t1.clone(), 12.0),
            panel("Table 1: classical / dead_beat", t1, 12.0),
            panel("Table 2: classical / decoupled", t2.clone(), 7.6),
            panel("Table 2: classical / dead_beat", t2, 7.6),
        ],
        notes: vec!["Synthetic data.".to_owned()],
    }
}

fn classes() -> Vec<String> {
    [
        "no fault", "α", "M_f", "p_ic", "p_oc", "p_ot", "T_oc", "T_ot", "P_e",
    ]
    .map(String::from)
    .to_vec()
}

fn confusion() -> ConfusionFigure {
    let n = classes().len();
    let counts = (0..n)
        .map(|t| {
            (0..=n)
                .map(|d| match (t, d) {
                    (t, d) if t == d => 52 - 3 * t as u64,
                    (1, 2) | (2, 1) => 6,
                    (t, d) if d == n => t as u64 % 3,
                    (t, d) if d + 1 == t => 2,
                    _ => 0,
                })
                .collect()
        })
        .collect();
    ConfusionFigure {
        title: "Isolation, classical design, glr (2x MDF, 60 runs per class)".to_owned(),
        classes: classes(),
        counts,
        notes: vec!["Synthetic data.".to_owned()],
    }
}

fn confusion_long_names() -> ConfusionFigure {
    let mut figure = confusion();
    figure.classes = figure
        .classes
        .iter()
        .map(|c| format!("{c} sensor bias"))
        .collect();
    figure
}

const DETECTORS: [&str; 4] = ["threshold", "chi2", "cusum", "glr"];
const DESIGNS: [&str; 3] = ["classical", "decoupled", "dead_beat"];

fn roc() -> RocFigure {
    let panel = |title: &str, skill: f64| RocPanel {
        title: title.to_owned(),
        curves: DETECTORS
            .iter()
            .enumerate()
            .flat_map(|(d, detector)| {
                DESIGNS.iter().enumerate().map(move |(g, design)| RocCurve {
                    detector: (*detector).to_owned(),
                    design: (*design).to_owned(),
                    points: (0..=24)
                        .map(|k| {
                            let p_fa = f64::from(k) / 24.0;
                            let power = 1.0 + skill * (1.0 + d as f64 * 0.6 + g as f64 * 0.3);
                            RocPoint {
                                p_fa,
                                p_d: p_fa.powf(1.0 / power),
                            }
                        })
                        .collect(),
                })
            })
            .collect(),
    };
    RocFigure {
        title: "ROC at 1x MDF: P_d against P_fa (threshold swept over the calibration seeds)"
            .to_owned(),
        panels: ["α", "M_f", "p_ic", "p_oc", "p_ot", "T_oc", "T_ot", "P_e"]
            .iter()
            .enumerate()
            .map(|(i, s)| panel(&format!("{s} bias"), 0.5 + i as f64 * 0.4))
            .collect(),
        notes: vec!["Synthetic data.".to_owned()],
    }
}

fn wilson(p: f64, n: f64) -> (f64, f64) {
    let z = 1.96_f64;
    let centre = (p + z * z / (2.0 * n)) / (1.0 + z * z / n);
    let half = z / (1.0 + z * z / n) * (p * (1.0 - p) / n + z * z / (4.0 * n * n)).sqrt();
    (centre - half, centre + half)
}

fn pd_curves() -> PdCurveFigure {
    let sizes = [0.1, 0.2, 0.5, 1.0, 2.0, 5.0];
    let panel = |title: &str, mdf: f64| PdPanel {
        title: title.to_owned(),
        curves: DETECTORS[..2]
            .iter()
            .enumerate()
            .flat_map(|(d, detector)| {
                DESIGNS.iter().enumerate().map(move |(g, design)| PdCurve {
                    detector: (*detector).to_owned(),
                    group: (*design).to_owned(),
                    points: sizes
                        .iter()
                        .map(|&size| {
                            let scale = mdf * (1.0 + 0.5 * g as f64) / (1.0 + 0.4 * d as f64);
                            let p_d = 1.0 - (-(size / scale).powi(2)).exp();
                            let (low, high) = wilson(p_d, 20.0);
                            PdPoint {
                                size,
                                p_d,
                                low,
                                high,
                            }
                        })
                        .collect(),
                })
            })
            .collect(),
    };
    PdCurveFigure {
        title: "P_d against fault size (abrupt faults, S = 20 seeds)".to_owned(),
        size_label: "fault size [% of mean]".to_owned(),
        group_title: "design".to_owned(),
        panels: vec![
            panel("p_ot sensor bias", 0.4),
            panel("T_ot sensor bias", 1.2),
        ],
        notes: vec!["Synthetic data.".to_owned()],
    }
}

fn delays() -> DelayFigure {
    let sizes = [1.0, 2.0, 4.0];
    let panel = |title: &str, base: f64| DelayPanel {
        title: title.to_owned(),
        series: DETECTORS[..3]
            .iter()
            .enumerate()
            .flat_map(|(d, detector)| {
                DESIGNS[..2]
                    .iter()
                    .enumerate()
                    .map(move |(g, design)| DelaySeries {
                        detector: (*detector).to_owned(),
                        group: (*design).to_owned(),
                        points: sizes
                            .iter()
                            .map(|&size| {
                                let median_secs =
                                    base * (1.0 + 0.3 * g as f64) / (size * (1.0 + 0.5 * d as f64));
                                DelayPoint {
                                    size,
                                    median_secs,
                                    p90_secs: 2.2 * median_secs,
                                }
                            })
                            .collect(),
                    })
            })
            .collect(),
    };
    DelayFigure {
        title: "Detection delays (median, 90th percentile)".to_owned(),
        size_label: "fault size [x MDF]".to_owned(),
        group_title: "design".to_owned(),
        panels: vec![
            panel("p_ot sensor bias", 12.0),
            panel("T_ot sensor bias", 30.0),
            panel("α actuator bias", 20.0),
        ],
        notes: vec!["Synthetic data.".to_owned()],
    }
}

fn all_layouts() -> Vec<(&'static str, FigureLayout)> {
    vec![
        ("residuals", residual_layout(&residual_figure(Some(25.3)))),
        ("residuals_missed", residual_layout(&residual_figure(None))),
        ("regimes", regime_layout("Regime study", &regime_plots())),
        ("regime_map", heat_map_layout(&heat_map()).unwrap()),
        (
            "isolation_classical",
            confusion_layout(&confusion()).unwrap(),
        ),
        (
            "isolation_long_names",
            confusion_layout(&confusion_long_names()).unwrap(),
        ),
        ("roc", roc_layout(&roc())),
        ("pd_curves", pd_curve_layout(&pd_curves())),
        ("delays", delay_layout(&delays())),
    ]
}

fn lines_of(panel: &Panel) -> Vec<Stroke> {
    panel
        .marks
        .iter()
        .filter_map(|m| match m {
            Mark::Line { stroke, .. } => Some(*stroke),
            _ => None,
        })
        .collect()
}

// ---------------------------------------------------------------- every kind

#[test]
fn every_panel_has_its_data_inside_its_axes() {
    for (name, layout) in all_layouts() {
        assert!(!layout.panels.is_empty(), "{name}");
        for panel in &layout.panels {
            assert!(panel.data_inside_axes(), "{name}: `{}`", panel.title);
            let extent = panel.data_extent().unwrap();
            assert!(
                panel.x.contains(extent.x_min) && panel.x.contains(extent.x_max),
                "{name}"
            );
            assert!(
                panel.y.contains(extent.y_min) && panel.y.contains(extent.y_max),
                "{name}"
            );
            for tick in panel.x.ticks.iter().chain(&panel.y.ticks) {
                assert!(
                    panel.x.contains(tick.value) || panel.y.contains(tick.value),
                    "{name}"
                );
            }
        }
    }
}

#[test]
fn no_two_texts_overlap_and_all_fit_the_image() {
    for (name, layout) in all_layouts() {
        let canvas = layout.canvas();
        let labels = layout.labels();
        for (i, a) in labels.iter().enumerate() {
            assert!(
                canvas.contains(&a.bounds()),
                "{name}: `{}` leaves the image",
                a.text
            );
            for b in &labels[i + 1..] {
                assert!(
                    !a.bounds().overlaps(&b.bounds()),
                    "{name}: `{}` {:?} overlaps `{}` {:?}",
                    a.text,
                    a.bounds(),
                    b.text,
                    b.bounds()
                );
            }
        }
    }
}

#[test]
fn legends_and_colour_bars_stay_outside_the_data() {
    for (name, layout) in all_layouts() {
        let canvas = layout.canvas();
        for legend in &layout.legends {
            assert!(canvas.contains(&legend.frame), "{name}");
            for entry in &legend.entries {
                assert!(
                    legend.frame.contains(&entry.text.bounds()),
                    "{name}: `{}`",
                    entry.label
                );
            }
            for panel in &layout.panels {
                assert!(
                    !legend.frame.overlaps(&panel.outer_bounds()),
                    "{name}: `{}`",
                    panel.title
                );
            }
        }
        for bar in &layout.color_bars {
            for panel in &layout.panels {
                assert!(!bar.frame.overlaps(&panel.frame), "{name}");
                for label in bar.labels() {
                    assert!(
                        !label.bounds().overlaps(&panel.frame),
                        "{name}: `{}`",
                        label.text
                    );
                }
            }
        }
        // Panels do not overlap each other either.
        for (i, a) in layout.panels.iter().enumerate() {
            for b in &layout.panels[i + 1..] {
                assert!(!a.outer_bounds().overlaps(&b.outer_bounds()), "{name}");
            }
        }
    }
}

#[test]
fn png_has_the_layout_size_and_the_same_bytes_twice() {
    let dir = tempfile::tempdir().unwrap();
    for (name, layout) in all_layouts() {
        let a = dir.path().join(format!("{name}-a.png"));
        let b = dir.path().join(format!("{name}-b.png"));
        draw(&a, &layout).unwrap();
        draw(&b, &layout).unwrap();
        let bytes = std::fs::read(&a).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{name}");
        let width = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
        let height = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
        assert_eq!(
            (width, height),
            (layout.width_px, layout.height_px),
            "{name}"
        );
        assert!(
            bytes.len() > 5_000,
            "{name}: {} bytes, nearly empty",
            bytes.len()
        );
        assert!(
            bytes == std::fs::read(&b).unwrap(),
            "{name}: two draws differ"
        );
    }
    // A layout computed twice is the same value.
    assert_eq!(all_layouts(), all_layouts());
}

#[test]
fn example_figures_render() {
    let dir: PathBuf = std::env::var_os("GTFDD_FIGURES_DEMO").map_or_else(
        || std::env::temp_dir().join(format!("gtfdd-figures-{}", std::process::id())),
        PathBuf::from,
    );
    std::fs::create_dir_all(&dir).unwrap();
    for (name, layout) in all_layouts() {
        let path = dir.join(format!("{name}.png"));
        draw(&path, &layout).unwrap();
        assert!(Path::new(&path).is_file());
    }
    if std::env::var_os("GTFDD_FIGURES_DEMO").is_none() {
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

// ---------------------------------------------------------------- regimes.png

#[test]
fn regime_ticks_are_the_study_scales_with_short_labels() {
    let layout = regime_layout("Regime study", &regime_plots());
    for panel in &layout.panels {
        assert_eq!(panel.x.tick_labels(), ["0.1", "0.3", "1", "3"]);
        assert_eq!(panel.x.scale, Scale::Log10);
        assert_eq!(panel.y.scale, Scale::Log10);
        assert_eq!(panel.x.label, X_LABEL);
        assert!(panel.x.label.contains("(log)") && panel.y.label.contains("(log)"));
        // The x ticks sit at the scales, and their labels do not touch.
        let boxes: Vec<PixelRect> = panel.x_tick_labels().iter().map(Label::bounds).collect();
        assert_eq!(boxes.len(), 4);
        for pair in boxes.windows(2) {
            assert!(pair[0].right + 20 < pair[1].left, "{boxes:?}");
        }
        // The y ticks read as numbers a person writes (no float noise).
        for label in panel.y.tick_labels() {
            assert!(label.len() <= 4, "{label}");
        }
    }
}

#[test]
fn regime_legend_names_every_signal_once_then_the_references() {
    let layout = regime_layout("Regime study", &regime_plots());
    assert_eq!(layout.legends.len(), 1);
    assert_eq!(
        layout.legends[0].labels(),
        [
            "p_ic",
            "p_oc",
            "T_ot",
            "P_e",
            "α",
            "M_f",
            "paper (median over signals)",
            RATIO_ONE_LABEL
        ]
    );
    assert_eq!(layout.legends[0].title.as_ref().unwrap().text, "signal");
}

#[test]
fn regime_paper_line_is_black_dashed_and_unlike_every_signal() {
    let layout = regime_layout("Regime study", &regime_plots());
    let legend = &layout.legends[0];
    let swatch = |label: &str| {
        legend
            .entries
            .iter()
            .find(|e| e.label == label)
            .map(|e| e.swatch.clone())
            .unwrap()
    };
    let Swatch::Line(paper) = swatch("paper (median over signals)") else {
        panic!("the paper entry is a line")
    };
    assert_eq!(paper.colour, BLACK);
    assert_ne!(paper.dash, Dash::Solid);
    for panel in &layout.panels {
        let strokes = lines_of(panel);
        let paper_lines = strokes.iter().filter(|s| **s == paper).count();
        assert_eq!(paper_lines, 1, "`{}`", panel.title);
        // Every other line is a signal (solid, in colour) or the grey ratio-1 line.
        let mut signal_colours = Vec::new();
        for s in strokes.iter().filter(|s| **s != paper && **s != RATIO_ONE) {
            assert_ne!(s.colour, BLACK);
            assert_ne!(s.colour, paper.colour);
            assert_eq!(s.dash, Dash::Solid);
            signal_colours.push(s.colour);
        }
        assert!(!signal_colours.is_empty());
        // Distinct colours per signal in the panel (one line per signal here, no gaps but α's).
        let markers: Vec<Rgb> = panel
            .marks
            .iter()
            .filter_map(|m| match m {
                Mark::Markers { marker, .. } => Some(marker.colour),
                _ => None,
            })
            .collect();
        for (i, a) in markers.iter().enumerate() {
            assert!(
                !markers[i + 1..].contains(a),
                "`{}`: colour reused",
                panel.title
            );
        }
        // The ratio-1 reference line.
        assert!(
            panel.marks.iter().any(
                |m| matches!(m, Mark::HLine { y, stroke } if *y == 1.0 && *stroke == RATIO_ONE)
            )
        );
    }
    // One colour per signal over the whole figure: p_ic's lines have its legend colour in both
    // panels.
    let Swatch::LineMarker(p_ic, _) = swatch("p_ic") else {
        panic!("a line with a marker")
    };
    for (panel, plot) in layout.panels.iter().zip(regime_plots()) {
        let data = &plot
            .series
            .iter()
            .find(|s| s.label == "p_ic")
            .unwrap()
            .points;
        let line = panel.marks.iter().find_map(|m| match m {
            Mark::Line { points, stroke }
                if points.first().map(|p| (p.x, p.y)) == data.first().copied() =>
            {
                Some(*stroke)
            }
            _ => None,
        });
        assert_eq!(line, Some(p_ic), "`{}`", panel.title);
    }
}

#[test]
fn a_gap_in_a_series_breaks_its_line() {
    let layout = regime_layout("Regime study", &regime_plots());
    // α has three finite points then NaN: one line of three points and three markers.
    let alpha_colour = match &layout.legends[0].entries[4].swatch {
        Swatch::LineMarker(stroke, _) => stroke.colour,
        _ => panic!("a line with a marker"),
    };
    let alpha_lines: Vec<usize> = layout.panels[1]
        .marks
        .iter()
        .filter_map(|m| match m {
            Mark::Line { points, stroke } if stroke.colour == alpha_colour => Some(points.len()),
            _ => None,
        })
        .collect();
    assert_eq!(alpha_lines, [3]);
}

// ---------------------------------------------------------------- Figures 2-3

#[test]
fn residual_legend_names_the_band_the_onset_and_the_alarm() {
    let layout = residual_layout(&residual_figure(Some(25.3)));
    assert_eq!(
        layout.legends[0].labels(),
        [
            "residual",
            "upper and lower thresholds μ ± τ",
            "fault onset (25.0 s)",
            "alarm (25.3 s)"
        ]
    );
    let missed = residual_layout(&residual_figure(None));
    assert_eq!(
        missed.legends[0].labels(),
        [
            "residual",
            "upper and lower thresholds μ ± τ",
            "fault onset (25.0 s)",
            "no alarm after the onset"
        ]
    );
    for panel in &missed.panels {
        assert!(
            !panel
                .marks
                .iter()
                .any(|m| matches!(m, Mark::VLine { stroke, .. } if *stroke == ALARM_LINE))
        );
    }
}

#[test]
fn residual_panels_mark_band_onset_and_alarm() {
    let figure = residual_figure(Some(25.3));
    let layout = residual_layout(&figure);
    assert_eq!(layout.panels.len(), 2);
    for (panel, data) in layout.panels.iter().zip(&figure.panels) {
        let has = |want: &Mark| panel.marks.iter().any(|m| m == want);
        assert!(
            has(&Mark::VLine {
                x: 25.0,
                stroke: ONSET
            }),
            "`{}`",
            panel.title
        );
        assert!(has(&Mark::VLine {
            x: 25.3,
            stroke: ALARM_LINE
        }));
        assert!(has(&Mark::HLine {
            y: data.mean + data.threshold,
            stroke: BAND
        }));
        assert!(has(&Mark::HLine {
            y: data.mean - data.threshold,
            stroke: BAND
        }));
        assert_eq!(
            panel.x.label.is_empty(),
            panel.title != layout.panels[1].title
        );
        assert_eq!(panel.y.label, "% of mean");
    }
    // The band is visible on white and differs from the residual, onset and alarm lines.
    assert!(BAND.colour.luminance() < 0.75, "{:?}", BAND.colour);
    for other in [RESIDUAL, ONSET, ALARM_LINE] {
        assert_ne!(BAND.colour, other.colour);
    }
    assert_ne!(ONSET, ALARM_LINE);
}

// ---------------------------------------------------------------- heat map

#[test]
fn heat_map_cells_print_their_values() {
    let figure = heat_map();
    let layout = heat_map_layout(&figure).unwrap();
    assert_eq!(layout.panels.len(), 4);
    for (panel, data) in layout.panels.iter().zip(&figure.panels) {
        let cells: Vec<(&String, Rgb, bool)> = panel
            .marks
            .iter()
            .filter_map(|m| match m {
                Mark::Cell {
                    text: Some(text),
                    fill,
                    crossed,
                    ..
                } => Some((text, *fill, *crossed)),
                _ => None,
            })
            .collect();
        assert_eq!(cells.len(), 16);
        for ((text, fill, crossed), cell) in cells.iter().zip(data.cells.iter().flatten()) {
            assert_eq!(**text, cell.text());
            match cell {
                HeatCell::Value(v) => assert_eq!(**text, short_number(*v)),
                HeatCell::Below(v) => assert_eq!(**text, format!("< {}", short_number(*v))),
                HeatCell::Above(v) => assert_eq!(**text, format!("> {}", short_number(*v))),
                HeatCell::Missing => {
                    assert_eq!(**text, MISSING_TEXT);
                    assert_eq!(*fill, MISSING);
                }
            }
            assert_eq!(*crossed, matches!(cell, HeatCell::Missing));
        }
        assert_eq!(panel.x.tick_labels(), ["0.1", "0.3", "1", "3"]);
        assert_eq!(panel.y.tick_labels(), ["0", "0.3", "1", "3"]);
        assert_eq!(panel.x.label, "measurement-noise scale");
        assert_eq!(panel.y.label, "process-disturbance scale");
    }
    let texts: Vec<String> = heat_map().panels[2]
        .cells
        .iter()
        .flatten()
        .map(|c| c.text())
        .collect();
    assert_eq!(texts[3], "< 0.03");
    assert_eq!(texts[10], "> 1.4");
    assert_eq!(texts[0], "1.3");
}

#[test]
fn heat_map_colours_diverge_around_one_and_mark_the_paper() {
    let layout = heat_map_layout(&heat_map()).unwrap();
    assert_eq!(layout.color_bars.len(), 4);
    let bar = &layout.color_bars[0];
    let ColourScale::DivergingLog { half_range_decades } = bar.scale else {
        panic!("a diverging log scale")
    };
    // 28.4 is the largest cell: 1.45 decades, rounded up to 2.
    assert!((half_range_decades - 2.0).abs() < 1e-12);
    assert!(
        (bar.axis.min * bar.axis.max - 1.0).abs() < 1e-12,
        "symmetric about 1"
    );
    assert_eq!(
        bar.axis.tick_labels(),
        ["0.01", "0.03", "0.1", "0.3", "1", "3", "10", "30", "100"]
    );
    assert_eq!(bar.scale.colour(1.0), Some(diverging(0.0)));
    let above = bar.scale.colour(5.0).unwrap();
    let below = bar.scale.colour(0.2).unwrap();
    assert!(
        above.2 > above.0 && below.0 > below.2,
        "blue above 1, red below"
    );
    assert_eq!(bar.scale.colour(0.0), None);
    assert_eq!(
        bar.marks,
        [Tick {
            value: 12.0,
            label: "paper 12".to_owned()
        }]
    );
    assert_eq!(layout.color_bars[2].marks[0].label, "paper 7.6");
    assert!(
        layout
            .notes
            .iter()
            .any(|n| n.text.starts_with("Colour: log scale centred on 1"))
    );
    // A missing cell reads n/a on grey, never a colour of the scale.
    assert_ne!(MISSING, WHITE);
}

#[test]
fn heat_map_rejects_cells_that_do_not_match_the_scales() {
    let mut figure = heat_map();
    figure.panels[1].cells[2].pop();
    let err = heat_map_layout(&figure).unwrap_err().to_string();
    assert!(err.contains("4 rows x 4 columns"), "{err}");
}

// ---------------------------------------------------------------- confusion matrix

#[test]
fn confusion_cells_hold_the_counts_with_unknown_last() {
    let figure = confusion();
    let layout = confusion_layout(&figure).unwrap();
    let panel = &layout.panels[0];
    let mut decided = classes();
    decided.push(UNKNOWN.to_owned());
    assert_eq!(
        panel.x.tick_labels(),
        decided.iter().map(String::as_str).collect::<Vec<_>>()
    );
    assert_eq!(panel.x.label, "decided class");
    assert_eq!(panel.y.label, "true class");
    // Rows top to bottom in class order, each with its number of runs.
    let rows: Vec<String> = panel.y_tick_labels().into_iter().map(|l| l.text).collect();
    assert_eq!(rows.last().unwrap(), "no fault (n = 52)");
    let first_row_top = panel.y_tick_labels().last().unwrap().y_px;
    assert!(
        first_row_top < panel.y_tick_labels()[0].y_px,
        "first class at the top"
    );
    let texts: Vec<&str> = panel
        .marks
        .iter()
        .filter_map(|m| match m {
            Mark::Cell { text: Some(t), .. } => Some(t.as_str()),
            _ => None,
        })
        .collect();
    let expected: Vec<String> = figure.counts.iter().flatten().map(u64::to_string).collect();
    assert_eq!(
        texts,
        expected.iter().map(String::as_str).collect::<Vec<_>>()
    );
    let total: u64 = figure.counts.iter().flatten().sum();
    let shown: u64 = texts.iter().map(|t| t.parse::<u64>().unwrap()).sum();
    assert_eq!(shown, total);
    // The diagonal is outlined: one closed line per class.
    assert_eq!(lines_of(panel).len(), classes().len());
}

#[test]
fn long_class_names_turn_the_decided_labels_upright() {
    assert!(
        !confusion_layout(&confusion()).unwrap().panels[0]
            .x
            .rotate_labels
    );
    let layout = confusion_layout(&confusion_long_names()).unwrap();
    let panel = &layout.panels[0];
    assert!(panel.x.rotate_labels);
    for label in panel.x_tick_labels() {
        let b = label.bounds();
        assert!(label.vertical && b.height() > b.width(), "`{}`", label.text);
        assert!(
            b.top >= panel.frame.bottom,
            "`{}` below the matrix",
            label.text
        );
    }
}

#[test]
fn confusion_rejects_a_matrix_without_the_unknown_column() {
    let mut figure = confusion();
    for row in &mut figure.counts {
        row.pop();
    }
    let err = confusion_layout(&figure).unwrap_err().to_string();
    assert!(err.contains("unknown"), "{err}");
}

// ---------------------------------------------------------------- line figures

fn legend_labels(layout: &FigureLayout) -> Vec<Vec<String>> {
    layout
        .legends
        .iter()
        .map(|l| l.entries.iter().map(|e| e.label.clone()).collect())
        .collect()
}

#[test]
fn roc_panels_span_the_unit_square_with_the_diagonal() {
    let layout = roc_layout(&roc());
    assert_eq!(layout.panels.len(), 8);
    for panel in &layout.panels {
        for axis in [&panel.x, &panel.y] {
            assert!(axis.contains(0.0) && axis.contains(1.0));
            assert!(axis.min >= -0.05 && axis.max <= 1.05);
            assert_eq!(axis.tick_labels(), ["0", "0.2", "0.4", "0.6", "0.8", "1"]);
        }
        assert!(lines_of(panel).contains(&DIAGONAL));
        assert_eq!(panel.frame.width(), panel.frame.height(), "square panels");
    }
    // Axis labels on the outer panels: x on the bottom row, y on the left column.
    let x_labelled: Vec<bool> = layout
        .panels
        .iter()
        .map(|p| !p.x.label.is_empty())
        .collect();
    assert_eq!(
        x_labelled,
        [false, false, false, false, true, true, true, true]
    );
    assert_eq!(layout.panels[4].x.label, ROC_X_LABEL);
    assert_eq!(layout.panels[0].y.label, ROC_Y_LABEL);
    assert!(layout.panels[1].y.label.is_empty());
    assert_eq!(
        legend_labels(&layout),
        [
            DETECTORS.map(String::from).to_vec(),
            DESIGNS.map(String::from).to_vec(),
            vec![CHANCE_LABEL.to_owned()]
        ]
    );
}

#[test]
fn one_line_style_per_detector_and_one_colour_per_design() {
    for layout in [
        roc_layout(&roc()),
        pd_curve_layout(&pd_curves()),
        delay_layout(&delays()),
    ] {
        for panel in &layout.panels {
            let strokes: Vec<Stroke> = lines_of(panel)
                .into_iter()
                .filter(|s| *s != DIAGONAL)
                .collect();
            assert!(!strokes.is_empty());
            // (colour, dash) pairs are unique: each curve is told apart from every other.
            for (i, a) in strokes.iter().enumerate() {
                assert!(
                    !strokes[i + 1..]
                        .iter()
                        .any(|b| a.colour == b.colour && a.dash == b.dash)
                );
            }
        }
        let detectors = &layout.legends[0];
        let dashes: Vec<Dash> = detectors
            .entries
            .iter()
            .map(|e| match &e.swatch {
                Swatch::Line(s) | Swatch::LineMarker(s, _) => s.dash,
                other => panic!("{other:?}"),
            })
            .collect();
        for (i, a) in dashes.iter().enumerate() {
            assert!(!dashes[i + 1..].contains(a), "{dashes:?}");
        }
        let colours: Vec<Rgb> = layout.legends[1]
            .entries
            .iter()
            .map(|e| match &e.swatch {
                Swatch::Line(s) => s.colour,
                other => panic!("{other:?}"),
            })
            .collect();
        for (i, a) in colours.iter().enumerate() {
            assert!(!colours[i + 1..].contains(a) && *a != BLACK);
        }
    }
}

#[test]
fn pd_curves_have_a_log_size_axis_and_their_wilson_bands() {
    let figure = pd_curves();
    let layout = pd_curve_layout(&figure);
    for panel in &layout.panels {
        assert_eq!(panel.x.scale, Scale::Log10);
        assert_eq!(panel.x.tick_labels(), ["0.1", "0.3", "1", "3"]);
        let bands = panel
            .marks
            .iter()
            .filter(|m| matches!(m, Mark::Fill { .. }))
            .count();
        assert_eq!(bands, 6, "one band per curve");
        assert_eq!(
            panel.y.tick_labels(),
            ["0", "0.2", "0.4", "0.6", "0.8", "1"]
        );
    }
    assert_eq!(layout.panels[1].x.label, "fault size [% of mean] (log)");
    assert_eq!(layout.panels[0].y.label, PD_Y_LABEL);
    assert_eq!(legend_labels(&layout)[2], [BAND_LABEL]);
    // The first band's polygon runs along the upper ends and back along the lower ones.
    let Mark::Fill { polygon, .. } = &layout.panels[0].marks[0] else {
        panic!("bands are drawn first")
    };
    let curve = &figure.panels[0].curves[0];
    assert_eq!(polygon.len(), 2 * curve.points.len());
    assert_eq!(polygon[0].y, curve.points[0].high);
    assert_eq!(polygon.last().unwrap().y, curve.points[0].low);
}

#[test]
fn delays_show_medians_with_whiskers_to_the_90th_percentile() {
    let figure = delays();
    let layout = delay_layout(&figure);
    let panel = &layout.panels[0];
    let whiskers: Vec<(f64, f64, f64)> = panel
        .marks
        .iter()
        .filter_map(|m| match m {
            Mark::Whisker { x, low, high, .. } => Some((*x, *low, *high)),
            _ => None,
        })
        .collect();
    let series = &figure.panels[0].series;
    assert_eq!(whiskers.len(), series.len() * 3);
    let first = series[0].points[0];
    assert_eq!(
        (whiskers[0].1, whiskers[0].2),
        (first.median_secs, first.p90_secs)
    );
    // Series at one size are spread sideways, in order, within a tenth of a decade.
    let xs: Vec<f64> = whiskers.iter().step_by(3).map(|w| w.0).collect();
    for pair in xs.windows(2) {
        assert!(pair[0] < pair[1]);
    }
    assert!((xs.last().unwrap() / xs[0]).log10() < 0.15);
    assert_eq!(panel.y.min, 0.0);
    assert_eq!(panel.y.label, DELAY_Y_LABEL);
    assert_eq!(panel.x.label, "fault size [x MDF] (log)");
    assert_eq!(
        panel.x.tick_labels(),
        ["1", "2", "4"],
        "the sizes run are the ticks"
    );
    assert_eq!(legend_labels(&layout).len(), 2, "detectors and designs");
    assert_eq!(layout.notes[0].text, WHISKER_NOTE);
}
