//! The reports of a run: every output file rendered from the typed [`RunResults`], one module per
//! product. Rendering writes nothing: it returns [`Artifact`]s, which [`crate::output`] stages and
//! commits.

pub mod detection;
pub mod faults;
pub mod format;
pub mod isolation;
pub mod json;
pub mod notes;
pub mod paper;
pub mod protocol;
pub mod ratio;
mod regime_map;
pub mod regimes;
pub mod runs;
pub mod table1;
pub mod table2;

use std::fmt::Write as _;
use std::path::Path;

use anyhow::Context as _;

use self::format::fmt_num;
use crate::design::Design;
use crate::figures::{
    ConfusionFigure, DelayFigure, HeatMapFigure, PdCurveFigure, RatioPlot, ResidualFigure,
    RocFigure,
};
use crate::recording::LoggedRun;
use crate::results::RunResults;
use crate::scenario::Scenario;
use crate::signal;

/// What an output file holds.
#[derive(Debug, Clone)]
pub enum Content {
    /// Bytes written as they are.
    Bytes(Vec<u8>),
    /// A residual figure, drawn as PNG.
    ResidualFigure(ResidualFigure),
    /// The regime figure, drawn as PNG.
    RegimeFigure {
        /// Title.
        title: String,
        /// Subplots.
        plots: Vec<RatioPlot>,
    },
    /// Heat maps over two scales (the regime map), drawn as PNG.
    HeatMapFigure(HeatMapFigure),
    /// A confusion matrix (isolation), drawn as PNG.
    ConfusionFigure(ConfusionFigure),
    /// ROC curves, drawn as PNG.
    RocFigure(RocFigure),
    /// P_d against fault size, drawn as PNG.
    PdCurveFigure(PdCurveFigure),
    /// Detection-delay distributions, drawn as PNG.
    DelayFigure(DelayFigure),
    /// A Rerun recording.
    Recording(Box<LoggedRun>),
}

/// One output file, by its path relative to the output directory.
#[derive(Debug, Clone)]
pub struct Artifact {
    /// Relative path, e.g. `table1.md`.
    pub path: String,
    /// Its content.
    pub content: Content,
}

impl Artifact {
    fn bytes(path: &str, bytes: Vec<u8>) -> Self {
        Self {
            path: path.to_owned(),
            content: Content::Bytes(bytes),
        }
    }
}

/// Every output file of a run. `total_secs` is the wall time of the computation (for
/// `summary.json`'s timing object).
pub fn render(
    scn: &Scenario,
    scenario_path: &Path,
    results: &RunResults,
    total_secs: f64,
) -> anyhow::Result<Vec<Artifact>> {
    let main = results.main().context("the results have no main cell")?;
    let mut out = Vec::new();
    let (md, csv) = table1::files(scn, main)?;
    out.push(Artifact::bytes("table1.md", md.into_bytes()));
    out.push(Artifact::bytes("table1.csv", csv));
    if let Some(files) = table2::files(scn, main)? {
        out.push(Artifact::bytes("table2.md", files.markdown.into_bytes()));
        out.push(Artifact::bytes("table2.csv", files.cells_csv));
        out.push(Artifact::bytes("table2_detail.csv", files.detail_csv));
    }
    let regime_cells: Vec<_> = results.regimes().collect();
    if !regime_cells.is_empty() {
        let map = regime_map::regime_map(scn, results);
        let grid: Vec<_> = if map.is_some() {
            results
                .regime_grid
                .iter()
                .flatten()
                .filter_map(|&idx| results.cells.get(idx))
                .collect()
        } else {
            Vec::new()
        };
        let map_md = map.as_ref().map(regime_map::RegimeMap::markdown);
        let (md, csv, plots) = regimes::files(scn, main, &regime_cells, &grid, map_md.as_deref())?;
        out.push(Artifact::bytes("regimes.md", md.into_bytes()));
        out.push(Artifact::bytes("regimes.csv", csv));
        if let (Some(map), true) = (&map, scn.outputs.figures) {
            out.push(Artifact {
                path: "figures/regime_map.png".to_owned(),
                content: Content::HeatMapFigure(map.figure()),
            });
        }
        if scn.outputs.figures {
            out.push(Artifact {
                path: "figures/regimes.png".to_owned(),
                content: Content::RegimeFigure {
                    title: "Regime study: classical / robust ratios against the measurement-noise scale"
                        .to_owned(),
                    plots,
                },
            });
        }
    }
    out.extend(detection::files(scn, main)?);
    if !main.faults.is_empty() {
        out.push(Artifact::bytes("faults.csv", faults::csv(main)?));
    }
    for run in &main.logged {
        if run.write_recording {
            out.push(Artifact {
                path: format!("runs/{}.rrd", run.id),
                content: Content::Recording(Box::new(
                    runs::recording(scn, main, run)
                        .with_context(|| format!("the recording of `{}`", run.id))?,
                )),
            });
        }
        if run.figures {
            for (design, path) in [
                (Design::Classical, "figures/fig2.png"),
                (Design::Decoupled, "figures/fig3.png"),
            ] {
                out.push(Artifact {
                    path: path.to_owned(),
                    content: Content::ResidualFigure(runs::figure(scn, main, run, design)),
                });
            }
        }
    }
    for rec in &main.table2_recordings {
        out.push(Artifact {
            path: format!("runs/{}.rrd", rec.id),
            content: Content::Recording(Box::new(
                runs::table2_recording(scn, main, rec)
                    .with_context(|| format!("the Table-2 recording of {}", rec.signal))?,
            )),
        });
    }
    if let Some(iso) = &main.isolation {
        out.push(Artifact::bytes(
            "isolation.md",
            isolation::markdown(scn, main, iso).into_bytes(),
        ));
        out.push(Artifact::bytes("isolation.csv", isolation::csv(iso)?));
        if scn.outputs.figures {
            out.extend(
                isolation::figures(iso)
                    .into_iter()
                    .map(|(path, figure)| Artifact {
                        path,
                        content: Content::ConfusionFigure(figure),
                    }),
            );
        }
    }
    out.push(Artifact::bytes(
        "summary.json",
        json::summary(scn, scenario_path, results, main, total_secs)?,
    ));
    out.push(Artifact::bytes("models.json", json::models(main)?));
    Ok(out)
}

/// A short text summary for the terminal.
#[must_use]
pub fn console_summary(scn: &Scenario, results: &RunResults) -> String {
    let Some(main) = results.main() else {
        return String::new();
    };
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
    for (design, mse) in main.table1.mse_pct2.iter() {
        let _ = writeln!(
            text,
            "  {:<12}{}",
            design.name(),
            mse.iter()
                .map(|v| format!("{:>12}", fmt_num(*v)))
                .collect::<String>()
        );
    }
    if let Some(table) = &main.table2 {
        let _ = writeln!(text, "Table 2 (minimal detectable fault, % of mean)");
        let _ = writeln!(
            text,
            "  {:<12}{}",
            "",
            table
                .signals
                .iter()
                .map(|s| format!("{:>10}", signal::label(*s)))
                .collect::<String>()
        );
        for (design, cells) in table.cells.iter() {
            let _ = writeln!(
                text,
                "  {:<12}{}",
                design.name(),
                cells
                    .iter()
                    .map(|m| format!("{:>10}", m.mdf_pct.map_or(">cap".to_owned(), fmt_num)))
                    .collect::<String>()
            );
        }
    }
    let _ = writeln!(
        text,
        "models.json isolation: {}",
        json::ModelsIsolationJson::of(main).note
    );
    text
}
