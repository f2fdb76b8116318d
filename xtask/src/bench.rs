//! `cargo xtask bench [--quick]`: the criterion benches of the workspace and their figures.
//!
//! Runs `cargo bench --workspace --bench '*'`: only the bench targets (criterion's options would
//! be refused by the libtest harness of the other targets), resolved with the whole workspace so
//! that the build reuses the dependencies of `cargo test --workspace --release`. `--quick` passes
//! `--warm-up-time 0.2 --measurement-time 0.5 --sample-size 10`, a smoke run whose figures are
//! rough (groups that set their own times keep them). Then prints one line per benchmark that ran: the mean time per iteration and, where the
//! bench declares a throughput, elements or bytes per second, read from criterion's
//! `<target>/criterion/<id>/new/{estimates,benchmark}.json`.

use std::path::Path;
use std::time::SystemTime;

use anyhow::{Context, bail};

use crate::json::{self, Json};
use crate::{USAGE, cargo, target_dir};

/// The criterion options of `--quick`.
pub(crate) const QUICK: &[&str] = &[
    "--warm-up-time",
    "0.2",
    "--measurement-time",
    "0.5",
    "--sample-size",
    "10",
];

pub(crate) fn run(root: &Path, args: &[String]) -> anyhow::Result<()> {
    let quick = match args {
        [] => false,
        [flag] if flag == "--quick" => true,
        _ => bail!("unknown options {args:?} for bench\n\n{USAGE}"),
    };
    let started = SystemTime::now();
    let mut cmd = cargo();
    cmd.current_dir(root)
        .args(["bench", "--workspace", "--bench", "*", "--"]);
    if quick {
        cmd.args(QUICK);
    }
    crate::run(cmd)?;
    let rows = collect(&target_dir(root).join("criterion"), started)?;
    if rows.is_empty() {
        bail!("no criterion estimates written by this run");
    }
    print!("{}", table(&rows));
    Ok(())
}

/// One benchmark's figures.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Figure {
    /// The benchmark id (`group/function/parameter`).
    pub(crate) id: String,
    /// The mean time per iteration, in nanoseconds.
    pub(crate) mean_ns: f64,
    /// The declared throughput per iteration: (`elem`, `B` or `bit`, amount).
    pub(crate) throughput: Option<(&'static str, f64)>,
}

/// The figures of every benchmark under `dir` whose estimates were written after `since`.
fn collect(dir: &Path, since: SystemTime) -> anyhow::Result<Vec<Figure>> {
    let mut rows = Vec::new();
    walk(dir, since, &mut rows)?;
    rows.sort_by(|a, b| a.id.cmp(&b.id));
    Ok(rows)
}

fn walk(dir: &Path, since: SystemTime, rows: &mut Vec<Figure>) -> anyhow::Result<()> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Ok(());
    };
    for entry in entries {
        let path = entry?.path();
        if !path.is_dir() {
            continue;
        }
        let estimates = path.join("new").join("estimates.json");
        let fresh = std::fs::metadata(&estimates)
            .and_then(|m| m.modified())
            .is_ok_and(|modified| modified >= since);
        if fresh {
            let read = |name: &str| {
                let file = path.join("new").join(name);
                std::fs::read_to_string(&file)
                    .with_context(|| format!("reading {}", file.display()))
            };
            rows.push(figure(&read("estimates.json")?, &read("benchmark.json")?)?);
        }
        walk(&path, since, rows)?;
    }
    Ok(())
}

/// A benchmark's figures from criterion's `estimates.json` and `benchmark.json`.
pub(crate) fn figure(estimates: &str, benchmark: &str) -> anyhow::Result<Figure> {
    let estimates = json::parse(estimates).context("parsing estimates.json")?;
    let benchmark = json::parse(benchmark).context("parsing benchmark.json")?;
    let mean_ns = estimates
        .get("mean")
        .and_then(|m| m.get("point_estimate"))
        .and_then(Json::text)
        .and_then(|t| t.parse::<f64>().ok())
        .context("estimates.json has no mean.point_estimate")?;
    let id = benchmark
        .get("full_id")
        .and_then(Json::text)
        .context("benchmark.json has no full_id")?
        .to_owned();
    let throughput = benchmark.get("throughput").and_then(|t| {
        [
            ("Elements", "elem"),
            ("Bytes", "B"),
            ("BytesDecimal", "B"),
            ("Bits", "bit"),
        ]
        .iter()
        .find_map(|(key, unit)| {
            let amount = t.get(key)?.text()?.parse::<f64>().ok()?;
            Some((*unit, amount))
        })
    });
    Ok(Figure {
        id,
        mean_ns,
        throughput,
    })
}

/// The figures as a table: id, mean time per iteration, throughput.
pub(crate) fn table(rows: &[Figure]) -> String {
    let width = rows.iter().map(|r| r.id.len()).max().unwrap_or(0).max(9);
    let mut out = format!(
        "\n{:<width$} {:>12} {:>16}\n",
        "benchmark", "time/iter", "throughput"
    );
    for row in rows {
        let throughput = row.throughput.map_or_else(String::new, |(unit, amount)| {
            format!("{:.3e} {unit}/s", amount / (row.mean_ns * 1e-9))
        });
        out.push_str(&format!(
            "{:<width$} {:>12} {throughput:>16}\n",
            row.id,
            format_ns(row.mean_ns)
        ));
    }
    out
}

fn format_ns(ns: f64) -> String {
    if ns >= 1e9 {
        format!("{:.3} s", ns * 1e-9)
    } else if ns >= 1e6 {
        format!("{:.3} ms", ns * 1e-6)
    } else if ns >= 1e3 {
        format!("{:.3} µs", ns * 1e-3)
    } else {
        format!("{ns:.1} ns")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_criterion_figures() {
        let estimates = r#"{"mean":{"confidence_interval":{"confidence_level":0.95,"lower_bound":1.0,"upper_bound":2.0},"point_estimate":2000000.0,"standard_error":1.0},"median":{"point_estimate":9}}"#;
        let benchmark = r#"{"group_id":"turbine","function_id":"simulate","value_str":"n=3","throughput":{"Elements":30000},"full_id":"turbine/simulate/n=3","directory_name":"turbine/simulate/n=3","title":"turbine/simulate/n=3"}"#;
        let fig = figure(estimates, benchmark).unwrap();
        assert_eq!(
            fig,
            Figure {
                id: "turbine/simulate/n=3".into(),
                mean_ns: 2e6,
                throughput: Some(("elem", 30000.0)),
            }
        );
        let line = table(&[fig]);
        assert!(line.contains("2.000 ms"), "{line}");
        assert!(line.contains("1.500e7 elem/s"), "{line}");
        let none = r#"{"full_id":"fdd/x","throughput":null}"#;
        assert_eq!(figure(estimates, none).unwrap().throughput, None);
        assert!(figure("{}", benchmark).is_err());
    }

    #[test]
    fn formats_durations() {
        assert_eq!(format_ns(12.0), "12.0 ns");
        assert_eq!(format_ns(1.5e6), "1.500 ms");
        assert_eq!(format_ns(2.5e9), "2.500 s");
    }
}
