//! `table1.md` and `table1.csv`: the fault-free residual mean squares of every design, ours beside
//! the paper's, with the classical / robust ratios and the per-region values.

use std::fmt::Write as _;

use super::format::{csv_bytes, fmt_num, md_table, output_headers};
use super::paper;
use super::protocol::protocol_text;
use super::ratio::{ratio_rows, ratios};
use crate::design::Design;
use crate::results::CellResult;
use crate::scenario::Scenario;
use crate::signal;

/// `table1.md` and `table1.csv` of the main cell.
pub fn files(scn: &Scenario, main: &CellResult) -> anyhow::Result<(String, Vec<u8>)> {
    let mse = &main.table1.mse_pct2;
    let mut rows = Vec::new();
    for design in Design::ALL {
        let mut row = vec![format!("ours: {}", design.name())];
        row.extend(mse[design].iter().map(|v| fmt_num(*v)));
        rows.push(row);
    }
    let mut paper_row = vec!["paper: classical observer".to_owned()];
    paper_row.extend(paper::TABLE1_CLASSICAL.iter().map(|v| fmt_num(*v)));
    rows.push(paper_row);
    let mut paper_row = vec!["paper: \"dead-beat\" observer (its robust design)".to_owned()];
    paper_row.extend(paper::TABLE1_ROBUST.iter().map(|v| fmt_num(*v)));
    rows.push(paper_row);
    let ours_dec = ratios(&mse.classical, &mse.decoupled);
    let ours_db = ratios(&mse.classical, &mse.dead_beat);
    let paper = ratios(&paper::TABLE1_CLASSICAL, &paper::TABLE1_ROBUST);
    let ratio_rows = ratio_rows(&ours_dec, &ours_db, &paper);
    let notes = super::notes::table1(
        scn,
        main,
        &[
            (Design::Decoupled, ours_dec.clone()),
            (Design::DeadBeat, ours_db.clone()),
        ],
    );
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
        for (region, values) in main.table1.mse_region_pct2[design].iter().enumerate() {
            let mut row = vec![format!(
                "{} region {} ({} samples)",
                design.name(),
                region + 1,
                main.table1.region_samples[region]
            )];
            row.extend(values.iter().map(|v| fmt_num(v.unwrap_or(f64::NAN))));
            region_rows.push(row);
        }
    }
    md.push_str(&md_table(&output_headers("design, region"), &region_rows));
    md.push_str("\nWhere ours goes against the paper's direction:\n\n");
    if notes.is_empty() {
        md.push_str("- nowhere: every output follows the paper's ordering.\n");
    } else {
        md.push_str(&notes.join("\n"));
        md.push('\n');
    }
    let mut csv_rows = Vec::new();
    for design in Design::ALL {
        let mut row = vec!["mse_pct2".to_owned(), design.name().to_owned()];
        row.extend(mse[design].iter().map(|v| v.to_string()));
        csv_rows.push(row);
    }
    for (name, values) in [
        ("paper_classical", paper::TABLE1_CLASSICAL),
        ("paper_dead_beat", paper::TABLE1_ROBUST),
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
