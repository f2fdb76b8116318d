//! Project tasks, run as `cargo xtask <task>` (see <https://github.com/matklad/cargo-xtask/>).
//!
//! - `reproduce [--quick] [--out DIR]`: regenerate the paper's tables and figures by running the
//!   committed paper scenario through the `gtfdd` binary (release build). Without `--quick` the
//!   outputs go to `results/`; with it, the short protocol writes to `target/reproduce-quick/`.
//! - `bench [--quick]`: run the criterion benches of `turbine` and `fdd` and print their figures.

use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{Context, bail};

const USAGE: &str = "usage: cargo xtask <task>

tasks:
  reproduce [--quick] [--out DIR]   regenerate Tables 1-2, Figures 2-3 and the regime study
                                    (full protocol into results/, --quick into target/reproduce-quick/)
  bench [--quick]                   run the criterion benches and summarise them";

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some((task, rest)) = args.split_first() else {
        println!("{USAGE}");
        return Ok(());
    };
    let root = project_root();
    match task.as_str() {
        "reproduce" => reproduce(&root, rest),
        "bench" => bench(&root, rest),
        "-h" | "--help" | "help" => {
            println!("{USAGE}");
            Ok(())
        }
        other => bail!("unknown task `{other}`\n\n{USAGE}"),
    }
}

fn project_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map_or_else(|| PathBuf::from("."), Path::to_path_buf)
}

fn cargo() -> Command {
    Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_owned()))
}

fn run(mut cmd: Command) -> anyhow::Result<()> {
    let shown = format!("{cmd:?}");
    let status = cmd.status().with_context(|| format!("starting {shown}"))?;
    if !status.success() {
        bail!("{shown} failed with {status}");
    }
    Ok(())
}

fn reproduce(root: &Path, args: &[String]) -> anyhow::Result<()> {
    let mut quick = false;
    let mut out: Option<PathBuf> = None;
    let mut iter = args.iter();
    while let Some(arg) = iter.next() {
        match arg.as_str() {
            "--quick" => quick = true,
            "--out" => {
                let dir = iter.next().context("--out needs a directory")?;
                out = Some(PathBuf::from(dir));
            }
            other => bail!("unknown option `{other}` for reproduce\n\n{USAGE}"),
        }
    }
    let (scenario, default_out) = if quick {
        (
            "scenarios/paper_quick.toml",
            root.join("target").join("reproduce-quick"),
        )
    } else {
        ("scenarios/paper.toml", root.join("results"))
    };
    let out = out.unwrap_or(default_out);
    let mut cmd = cargo();
    cmd.current_dir(root)
        .args([
            "run",
            "--release",
            "--package",
            "runner",
            "--bin",
            "gtfdd",
            "--",
        ])
        .args(["run", scenario, "--out"])
        .arg(&out);
    run(cmd)?;
    println!("reproduce: outputs written to {}", out.display());
    Ok(())
}

fn bench(root: &Path, args: &[String]) -> anyhow::Result<()> {
    let quick = match args {
        [] => false,
        [flag] if flag == "--quick" => true,
        _ => bail!("unknown options {args:?} for bench\n\n{USAGE}"),
    };
    let mut cmd = cargo();
    cmd.current_dir(root)
        .args(["bench", "--package", "turbine", "--package", "fdd", "--"]);
    if quick {
        cmd.args([
            "--warm-up-time",
            "1",
            "--measurement-time",
            "2",
            "--sample-size",
            "10",
        ]);
    }
    run(cmd)?;
    summarise_criterion(&criterion_dir(root))
}

fn criterion_dir(root: &Path) -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR")
        .map_or_else(|| root.join("target"), PathBuf::from)
        .join("criterion")
}

/// Prints one line per benchmark: its id, the mean time and, where criterion recorded a
/// throughput, elements per second.
fn summarise_criterion(dir: &Path) -> anyhow::Result<()> {
    let mut rows = Vec::new();
    collect_estimates(dir, dir, &mut rows)?;
    rows.sort_by(|a, b| a.0.cmp(&b.0));
    println!("\n{:<60} {:>14} {:>18}", "benchmark", "mean", "throughput");
    for (id, mean_ns, per_iter) in rows {
        let throughput = per_iter.map_or_else(String::new, |elements| {
            format!("{:.3e} elem/s", elements / (mean_ns * 1e-9))
        });
        println!("{id:<60} {:>14} {throughput:>18}", format_ns(mean_ns));
    }
    Ok(())
}

fn collect_estimates(
    root: &Path,
    dir: &Path,
    rows: &mut Vec<(String, f64, Option<f64>)>,
) -> anyhow::Result<()> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Ok(());
    };
    for entry in entries {
        let path = entry?.path();
        if !path.is_dir() {
            continue;
        }
        let estimates = path.join("new").join("estimates.json");
        if estimates.is_file() {
            let text = std::fs::read_to_string(&estimates)
                .with_context(|| format!("reading {}", estimates.display()))?;
            let bench = std::fs::read_to_string(path.join("new").join("benchmark.json"))
                .unwrap_or_default();
            if let Some(mean_ns) = json_number_after(&text, "\"mean\"", "\"point_estimate\"") {
                let per_iter = json_number_after(&bench, "\"throughput\"", "\"Elements\"");
                let id = path
                    .strip_prefix(root)
                    .unwrap_or(&path)
                    .display()
                    .to_string();
                rows.push((id, mean_ns, per_iter));
            }
        }
        collect_estimates(root, &path, rows)?;
    }
    Ok(())
}

/// The first number after `inner` that follows `outer` in a JSON text (enough for criterion's
/// flat estimate files, and no JSON dependency in xtask).
fn json_number_after(text: &str, outer: &str, inner: &str) -> Option<f64> {
    let rest = &text[text.find(outer)? + outer.len()..];
    let rest = &rest[rest.find(inner)? + inner.len()..];
    let start = rest.find(|c: char| c.is_ascii_digit() || c == '-')?;
    let rest = &rest[start..];
    let end = rest
        .find(|c: char| !(c.is_ascii_digit() || matches!(c, '.' | 'e' | 'E' | '-' | '+')))
        .unwrap_or(rest.len());
    rest[..end].parse().ok()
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
    fn reads_criterion_numbers() {
        let text = r#"{"mean":{"confidence_interval":{"lower_bound":1.0},"point_estimate":1234.5e0},"median":{"point_estimate":9}}"#;
        assert_eq!(
            json_number_after(text, "\"mean\"", "\"point_estimate\""),
            Some(1234.5)
        );
        let bench = r#"{"throughput":{"Elements":30000},"title":"x"}"#;
        assert_eq!(
            json_number_after(bench, "\"throughput\"", "\"Elements\""),
            Some(30000.0)
        );
        assert_eq!(
            json_number_after("{}", "\"mean\"", "\"point_estimate\""),
            None
        );
    }

    #[test]
    fn formats_durations() {
        assert_eq!(format_ns(12.0), "12.0 ns");
        assert_eq!(format_ns(1.5e6), "1.500 ms");
    }
}
