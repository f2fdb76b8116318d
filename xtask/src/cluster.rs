//! `cargo xtask cluster`: the scripts that run a scenario as shards on a cluster and merge them.
//!
//! - `--slurm N SCENARIO`: writes one bash script that, run on a Slurm login node, submits a job
//!   array of N tasks (task K runs `gtfdd run SCENARIO --shard K/N --out PARTS`) and a merge job
//!   that starts when every task has succeeded (`--dependency=afterok`), writing the outputs of an
//!   unsharded run into OUT (`gtfdd merge PARTS --out OUT`).
//! - `--parallel N SCENARIO`: writes the same as a GNU parallel script for one or several hosts.
//!
//! Nothing but the `gtfdd` binary is needed on the cluster: the script names the binary, the
//! scenario, the part directory and the output directory by absolute paths (all overridable by
//! environment variables when the script runs), and the cluster's own `sbatch` or `parallel`.
//! Shards are deterministic (a fixed plan of cells, one seeded stream per run), so a failed task
//! is rerun alone and the merge still gives the bytes of an unsharded run.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, bail, ensure};

const USAGE: &str = "usage: cargo xtask cluster (--slurm N | --parallel N) SCENARIO
                          [--script FILE] [--parts DIR] [--out DIR] [--binary PATH]
                          [--cpus-per-task C] [--time HH:MM:SS]

  --slurm N            a Slurm job array of N shards and a dependent merge job
  --parallel N         N shards run by GNU parallel (`-j` jobs at once, `--sshloginfile` for hosts)
  --script FILE        where to write the script (default target/cluster/<scenario>-<engine>.sh)
  --parts DIR          the shards' part files (default target/cluster/<scenario>-parts)
  --out DIR            the merged outputs (default target/cluster/<scenario>-results)
  --binary PATH        the gtfdd binary the tasks run (default target/release/gtfdd)
  --cpus-per-task C    Slurm: CPUs per shard, also its thread count (default 2)
  --time HH:MM:SS      Slurm: the time limit of a shard and of the merge (default 02:00:00)";

/// The cluster engine.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Engine {
    Slurm,
    Parallel,
}

impl Engine {
    fn name(self) -> &'static str {
        match self {
            Self::Slurm => "slurm",
            Self::Parallel => "parallel",
        }
    }
}

/// What the script runs.
#[derive(Debug, Clone, PartialEq)]
struct Plan {
    engine: Engine,
    shards: usize,
    scenario: PathBuf,
    script: PathBuf,
    parts: PathBuf,
    out: PathBuf,
    binary: PathBuf,
    cpus_per_task: usize,
    time: String,
}

pub(crate) fn run(root: &Path, args: &[String]) -> anyhow::Result<()> {
    if args.iter().any(|a| a == "-h" || a == "--help") {
        println!("{USAGE}");
        return Ok(());
    }
    let plan = parse(root, args)?;
    let text = match plan.engine {
        Engine::Slurm => slurm_script(&plan),
        Engine::Parallel => parallel_script(&plan),
    };
    if let Some(dir) = plan.script.parent() {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    let tmp = plan.script.with_extension("sh.tmp");
    std::fs::write(&tmp, text).with_context(|| format!("writing {}", tmp.display()))?;
    set_executable(&tmp)?;
    std::fs::rename(&tmp, &plan.script)
        .with_context(|| format!("renaming {} to {}", tmp.display(), plan.script.display()))?;
    println!("wrote {}", plan.script.display());
    match plan.engine {
        Engine::Slurm => println!(
            "submit it on the login node: bash {}   (or run one shard locally: bash {} shard K)",
            plan.script.display(),
            plan.script.display()
        ),
        Engine::Parallel => println!(
            "run it: JOBS=2 bash {}   (several hosts: HOSTS=hosts.txt bash {})",
            plan.script.display(),
            plan.script.display()
        ),
    }
    if !plan.binary.exists() {
        println!(
            "note: {} does not exist yet; build it with `cargo build --release -p runner` (or set GTFDD when the script runs)",
            plan.binary.display()
        );
    }
    Ok(())
}

#[cfg(unix)]
fn set_executable(path: &Path) -> anyhow::Result<()> {
    use std::os::unix::fs::PermissionsExt as _;
    std::fs::set_permissions(path, std::fs::Permissions::from_mode(0o755))
        .with_context(|| format!("making {} executable", path.display()))
}

#[cfg(not(unix))]
fn set_executable(_path: &Path) -> anyhow::Result<()> {
    Ok(())
}

fn parse(root: &Path, args: &[String]) -> anyhow::Result<Plan> {
    let mut engine = None;
    let mut scenario = None;
    let (mut script, mut parts, mut out, mut binary) = (None, None, None, None);
    let mut cpus_per_task = 2;
    let mut time = "02:00:00".to_owned();
    let mut it = args.iter();
    while let Some(arg) = it.next() {
        let mut value = |name: &str| {
            it.next()
                .cloned()
                .with_context(|| format!("{name} needs a value\n\n{USAGE}"))
        };
        match arg.as_str() {
            "--slurm" | "--parallel" => {
                ensure!(
                    engine.is_none(),
                    "give one of --slurm and --parallel\n\n{USAGE}"
                );
                let text = value(arg)?;
                let shards: usize = text.parse().with_context(|| {
                    format!("{arg} {text}: the shard count must be a whole number\n\n{USAGE}")
                })?;
                ensure!(
                    (1..=10_000).contains(&shards),
                    "{arg} {shards}: the shard count must lie in [1, 10000]"
                );
                let kind = if arg == "--slurm" {
                    Engine::Slurm
                } else {
                    Engine::Parallel
                };
                engine = Some((kind, shards));
            }
            "--script" => script = Some(PathBuf::from(value(arg)?)),
            "--parts" => parts = Some(PathBuf::from(value(arg)?)),
            "--out" => out = Some(PathBuf::from(value(arg)?)),
            "--binary" => binary = Some(PathBuf::from(value(arg)?)),
            "--cpus-per-task" => {
                let text = value(arg)?;
                cpus_per_task = text
                    .parse()
                    .ok()
                    .filter(|c| (1..=1024).contains(c))
                    .with_context(|| {
                        format!("--cpus-per-task {text}: a whole number in [1, 1024]")
                    })?;
            }
            "--time" => {
                time = value(arg)?;
                ensure!(
                    valid_time(&time),
                    "--time {time}: write the limit as HH:MM:SS (or D-HH:MM:SS)"
                );
            }
            flag if flag.starts_with('-') => bail!("unknown option {flag}\n\n{USAGE}"),
            path => {
                ensure!(
                    scenario.is_none(),
                    "one scenario only (got {path} as well)\n\n{USAGE}"
                );
                scenario = Some(PathBuf::from(path));
            }
        }
    }
    let Some((engine, shards)) = engine else {
        bail!("give --slurm N or --parallel N\n\n{USAGE}");
    };
    let scenario = scenario.with_context(|| format!("give the scenario file\n\n{USAGE}"))?;
    let scenario = absolute(root, &scenario);
    ensure!(
        scenario.is_file(),
        "{}: no such scenario file",
        scenario.display()
    );
    let stem = scenario
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("scenario")
        .to_owned();
    let cluster_dir = crate::target_dir(root).join("cluster");
    let script = script.map_or_else(
        || cluster_dir.join(format!("{stem}-{}.sh", engine.name())),
        |p| absolute(root, &p),
    );
    let parts = parts.map_or_else(
        || cluster_dir.join(format!("{stem}-parts")),
        |p| absolute(root, &p),
    );
    let out = out.map_or_else(
        || cluster_dir.join(format!("{stem}-results")),
        |p| absolute(root, &p),
    );
    let binary = binary.map_or_else(
        || crate::target_dir(root).join("release").join("gtfdd"),
        |p| absolute(root, &p),
    );
    Ok(Plan {
        engine,
        shards,
        scenario,
        script,
        parts,
        out,
        binary,
        cpus_per_task,
        time,
    })
}

fn valid_time(text: &str) -> bool {
    let (days, clock) = text.split_once('-').unwrap_or(("0", text));
    let fields: Vec<&str> = clock.split(':').collect();
    days.chars().all(|c| c.is_ascii_digit())
        && fields.len() == 3
        && fields
            .iter()
            .all(|f| f.len() == 2 && f.chars().all(|c| c.is_ascii_digit()))
}

fn absolute(root: &Path, path: &Path) -> PathBuf {
    if path.is_absolute() {
        path.to_path_buf()
    } else {
        std::env::current_dir()
            .unwrap_or_else(|_| root.to_path_buf())
            .join(path)
    }
}

/// A path as a single-quoted shell word.
fn quoted(path: &Path) -> String {
    format!("'{}'", path.display().to_string().replace('\'', r"'\''"))
}

/// The variables every script starts with: overridable when the script runs. Written as
/// `NAME=${NAME:-'value'}` (unquoted: an assignment is not split, and the single quotes of the
/// default are removed as they would not be inside double quotes).
fn header(plan: &Plan, engine_line: &str) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "#!/usr/bin/env bash");
    let _ = writeln!(
        s,
        "# Written by `cargo xtask cluster --{} {} {}`.",
        plan.engine.name(),
        plan.shards,
        plan.scenario.display()
    );
    let _ = writeln!(s, "{engine_line}");
    let _ = writeln!(
        s,
        "# Every shard computes a fixed share of the scenario's cells (balanced by estimated cost) and"
    );
    let _ = writeln!(
        s,
        "# writes one part file; `gtfdd merge` checks that every cell is there exactly once, from the"
    );
    let _ = writeln!(
        s,
        "# same scenario and build, and writes the outputs of an unsharded run (byte-identical, the"
    );
    let _ = writeln!(
        s,
        "# timing member of summary.json aside). A failed shard can be rerun alone."
    );
    let _ = writeln!(s, "set -euo pipefail");
    let _ = writeln!(s, "GTFDD=${{GTFDD:-{}}}", quoted(&plan.binary));
    let _ = writeln!(s, "SCENARIO=${{SCENARIO:-{}}}", quoted(&plan.scenario));
    let _ = writeln!(s, "PARTS=${{PARTS:-{}}}", quoted(&plan.parts));
    let _ = writeln!(s, "OUT=${{OUT:-{}}}", quoted(&plan.out));
    let _ = writeln!(s, "SHARDS={}", plan.shards);
    s
}

fn slurm_script(plan: &Plan) -> String {
    let mut s = header(
        plan,
        "# On the login node: `bash THIS_SCRIPT` submits the shards as a job array and the merge as a\n\
         # job that waits for all of them; `bash THIS_SCRIPT shard K` runs shard K here.",
    );
    let _ = writeln!(s, "CPUS={}", plan.cpus_per_task);
    let _ = writeln!(s, "TIME='{}'", plan.time);
    s.push_str(
        r#"SELF="$(readlink -f "${BASH_SOURCE[0]}")"
mkdir -p "$PARTS"

case "${1:-submit}" in
  submit)
    export GTFDD SCENARIO PARTS OUT
    array=$(sbatch --parsable --export=ALL --job-name=gtfdd-shards --array="1-$SHARDS" \
      --cpus-per-task="$CPUS" --time="$TIME" --output="$PARTS/shard-%a.log" "$SELF" shard)
    merge=$(sbatch --parsable --export=ALL --job-name=gtfdd-merge \
      --dependency="afterok:${array%%;*}" --cpus-per-task=1 --time="$TIME" \
      --output="$PARTS/merge.log" "$SELF" merge)
    echo "submitted shards as job array $array and the merge as job $merge"
    echo "outputs: $OUT (logs in $PARTS)"
    ;;
  shard)
    k="${2:-${SLURM_ARRAY_TASK_ID:?run by sbatch --array, or give the shard: $0 shard K}}"
    export RAYON_NUM_THREADS="${SLURM_CPUS_PER_TASK:-$CPUS}"
    exec "$GTFDD" run "$SCENARIO" --shard "$k/$SHARDS" --out "$PARTS" --quiet
    ;;
  merge)
    exec "$GTFDD" merge "$PARTS" --out "$OUT" --quiet
    ;;
  *)
    echo "usage: $0 [submit | shard K | merge]" >&2
    exit 2
    ;;
esac
"#,
    );
    s
}

fn parallel_script(plan: &Plan) -> String {
    let mut s = header(
        plan,
        "# `JOBS=2 bash THIS_SCRIPT` runs the shards JOBS at a time with GNU parallel on this host;\n\
         # `HOSTS=hosts.txt` spreads them over the hosts listed there (`parallel --sshloginfile`;\n\
         # every host must see the binary, the scenario and PARTS at the same paths).",
    );
    s.push_str(
        r#"JOBS="${JOBS:-2}"
command -v parallel >/dev/null || { echo "GNU parallel is not installed (e.g. apt install parallel)" >&2; exit 2; }
mkdir -p "$PARTS"
hosts=()
if [ -n "${HOSTS:-}" ]; then hosts=(--sshloginfile "$HOSTS"); fi
parallel --halt now,fail=1 --jobs "$JOBS" "${hosts[@]}" \
  "$GTFDD" run "$SCENARIO" --shard "{}/$SHARDS" --out "$PARTS" --quiet ::: $(seq 1 "$SHARDS")
"$GTFDD" merge "$PARTS" --out "$OUT" --quiet
echo "outputs: $OUT"
"#,
    );
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(list: &[&str]) -> Vec<String> {
        list.iter().map(|s| (*s).to_owned()).collect()
    }

    fn root() -> PathBuf {
        crate::project_root()
    }

    #[test]
    fn parses_an_engine_a_count_and_the_scenario() -> anyhow::Result<()> {
        let scenario = root().join("scenarios/paper_quick.toml");
        let scenario = scenario.display().to_string();
        let plan = parse(&root(), &args(&["--slurm", "8", &scenario]))?;
        assert_eq!((plan.engine, plan.shards), (Engine::Slurm, 8));
        assert!(plan.script.ends_with("cluster/paper_quick-slurm.sh"));
        assert!(plan.parts.ends_with("cluster/paper_quick-parts"));
        let script = slurm_script(&plan);
        assert!(script.contains("SHARDS=8"));
        assert!(script.contains("--array=\"1-$SHARDS\""));
        assert!(script.contains("--dependency=\"afterok:"));
        assert!(script.contains("--shard \"$k/$SHARDS\""));
        let plan = parse(&root(), &args(&["--parallel", "3", &scenario]))?;
        let script = parallel_script(&plan);
        assert!(script.contains("::: $(seq 1 \"$SHARDS\")"));
        assert!(script.contains("merge \"$PARTS\" --out \"$OUT\""));
        Ok(())
    }

    #[test]
    fn rejects_bad_counts_times_and_missing_parts() {
        let scenario = root().join("scenarios/paper_quick.toml");
        let scenario = scenario.display().to_string();
        for bad in [
            args(&["--slurm", "0", &scenario]),
            args(&["--slurm", "x", &scenario]),
            args(&["--slurm", "2", "--parallel", "2", &scenario]),
            args(&["--slurm", "2"]),
            args(&[&scenario]),
            args(&["--slurm", "2", "no/such.toml"]),
            args(&["--slurm", "2", "--time", "2h", &scenario]),
            args(&["--slurm", "2", "--frobnicate", &scenario]),
        ] {
            assert!(parse(&root(), &bad).is_err(), "{bad:?}");
        }
        assert!(valid_time("1-00:30:00") && valid_time("02:00:00") && !valid_time("2:00"));
    }

    #[test]
    fn quotes_paths_for_the_shell() -> anyhow::Result<()> {
        assert_eq!(quoted(Path::new("/a b/c'd")), r"'/a b/c'\''d'");
        // The header's defaults expand to the paths themselves in bash.
        let dir = std::env::temp_dir().join(format!("xtask-cluster-{}", std::process::id()));
        std::fs::create_dir_all(&dir)?;
        let scenario = dir.join("my scenario's.toml");
        std::fs::write(&scenario, "")?;
        let plan = parse(
            &root(),
            &args(&[
                "--parallel",
                "2",
                &scenario.display().to_string(),
                "--binary",
                "/opt/g t/gtfdd",
            ]),
        )?;
        let script = format!(
            "{}\nprintf '%s\\n' \"$GTFDD\" \"$SCENARIO\"",
            header(&plan, "#")
        );
        let out = std::process::Command::new("bash")
            .arg("-c")
            .arg(&script)
            .env_remove("GTFDD")
            .env_remove("SCENARIO")
            .output()?;
        std::fs::remove_dir_all(&dir)?;
        assert_eq!(
            String::from_utf8_lossy(&out.stdout),
            format!("/opt/g t/gtfdd\n{}\n", scenario.display())
        );
        Ok(())
    }
}
