//! `cargo xtask tidy`: the architecture invariants, checked on the sources and the manifests.
//!
//! Also a test (`tidy` below), so the README's test command `cargo test --workspace --release`
//! runs it. The invariants (ARCHITECTURE.md):
//! - every `.rs` file of the workspace starts with a `//!` line;
//! - the rerun crate is used only in `crates/runner/src/recording/`, and only `runner` depends
//!   on it;
//! - `turbine` and `fdd` are pure libraries: their dependency trees (resolved for each alone, by
//!   `cargo tree`) hold no I/O, serde, rerun or application crate, their sources do no I/O
//!   (`std::fs`, `std::io`, `std::net`, `std::process`, `std::env`, printing), and `fdd` does not
//!   depend on `turbine`;
//! - every library denies `clippy::unwrap_used`, `clippy::expect_used` and `clippy::panic`
//!   outside its tests;
//! - the dependency table of ARCHITECTURE.md (between `<!-- tidy:dependencies -->` and
//!   `<!-- /tidy:dependencies -->`) lists exactly the dependencies of the manifests, the optional
//!   ones marked `(optional ...)`.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use anyhow::{Context, bail};

use crate::cargo;
use crate::json::{self, Json};

/// The only module (a directory) whose files may use the rerun crate.
const RECORDING: &str = "crates/runner/src/recording/";
/// The libraries that must stay pure.
const PURE: &[&str] = &["turbine", "fdd"];
/// Crates a pure library must not depend on, even indirectly (with every `serde*` and `re_*`).
const IMPURE: &[&str] = &[
    "rerun",
    "toml",
    "csv",
    "tempfile",
    "plotters",
    "image",
    "png",
    "indicatif",
    "console",
    "crossterm",
    "clap",
    "anyhow",
    "tokio",
    "reqwest",
    "ureq",
    "memmap2",
    "walkdir",
    "directories",
    "dirs",
];
/// What a pure library's sources must not contain (outside comments).
const IO_IN_SOURCE: &[&str] = &[
    "std::fs",
    "std::io",
    "std::net",
    "std::process",
    "std::env",
    "println!",
    "eprintln!",
    "print!",
    "eprint!",
];
/// The lints every library denies outside its tests.
const LIBRARY_DENIES: &[&str] = &[
    "clippy::unwrap_used",
    "clippy::expect_used",
    "clippy::panic",
];
const TABLE_START: &str = "<!-- tidy:dependencies -->";
const TABLE_END: &str = "<!-- /tidy:dependencies -->";

pub(crate) fn run(root: &Path) -> anyhow::Result<()> {
    let problems = check(root)?;
    if problems.is_empty() {
        println!("tidy: all invariants hold");
        return Ok(());
    }
    bail!(
        "tidy: {} problem(s):\n{}",
        problems.len(),
        problems.join("\n")
    )
}

/// Every broken invariant, one line each.
pub(crate) fn check(root: &Path) -> anyhow::Result<Vec<String>> {
    let mut problems = Vec::new();
    let sources = rust_sources(root)?;
    for (relative, text) in &sources {
        if !text.starts_with("//!") {
            problems.push(format!("{relative}: does not start with a `//!` line"));
        }
        if !relative.starts_with(RECORDING) {
            for (n, line) in code_lines(text) {
                if uses_crate(line, "rerun") {
                    problems.push(format!("{relative}:{n}: uses rerun (only {RECORDING} may)"));
                }
            }
        }
        problems.extend(flow_violations(relative, text));
        let pure_source = PURE
            .iter()
            .any(|name| relative.starts_with(&format!("crates/{name}/src/")));
        if pure_source {
            for (n, line) in code_lines(text) {
                for io in IO_IN_SOURCE.iter().filter(|io| contains_word(line, io)) {
                    problems.push(format!("{relative}:{n}: `{io}` in a pure library"));
                }
            }
        }
    }

    let metadata = metadata(root)?;
    for package in &metadata {
        let deps_on_rerun = package.deps.values().flatten().any(|d| d.name == "rerun");
        if deps_on_rerun && package.name != "runner" {
            problems.push(format!(
                "{}: depends on rerun (only runner may)",
                package.manifest
            ));
        }
        if let Some(lib) = &package.lib {
            let text = std::fs::read_to_string(lib)
                .with_context(|| format!("reading {}", lib.display()))?;
            if !denies_library_lints(&text) {
                problems.push(format!(
                    "{}: the library does not deny {} outside tests \
                     (#![cfg_attr(not(test), deny(...))])",
                    package.name,
                    LIBRARY_DENIES.join(", ")
                ));
            }
        }
    }
    for name in PURE {
        let tree = dependency_tree(root, name)?;
        problems.extend(impure_dependencies(name, &tree));
    }
    let architecture =
        std::fs::read_to_string(root.join("ARCHITECTURE.md")).context("reading ARCHITECTURE.md")?;
    match parse_table(&architecture) {
        Ok(table) => problems.extend(compare_table(&table, &metadata)),
        Err(err) => problems.push(format!("ARCHITECTURE.md: {err:#}")),
    }
    Ok(problems)
}

/// The runner's one-way flow (ARCHITECTURE.md): `pipeline` never imports `report` or `app`, and
/// `report` never imports `pipeline` or `app`.
const FLOW: &[(&str, &[&str])] = &[
    (
        "crates/runner/src/pipeline/",
        &["crate::report", "crate::app"],
    ),
    (
        "crates/runner/src/report/",
        &["crate::pipeline", "crate::app"],
    ),
];

/// The imports of `relative` that go against the one-way flow.
fn flow_violations(relative: &str, text: &str) -> Vec<String> {
    let mut problems = Vec::new();
    for (dir, forbidden) in FLOW {
        if !relative.starts_with(dir) {
            continue;
        }
        for (n, line) in code_lines(text) {
            for module in forbidden.iter().filter(|m| line.contains(*m)) {
                problems.push(format!(
                    "{relative}:{n}: uses {module} (the runner's flow is scenario -> pipeline -> report -> output -> app)"
                ));
            }
        }
    }
    problems
}

/// The `.rs` files under `crates/` and `xtask/` (without `target` and hidden directories), as
/// (path relative to `root` with `/`, text).
fn rust_sources(root: &Path) -> anyhow::Result<Vec<(String, String)>> {
    let mut files = Vec::new();
    for dir in ["crates", "xtask"] {
        walk_sources(root, &root.join(dir), &mut files)?;
    }
    files.sort();
    Ok(files)
}

fn walk_sources(root: &Path, dir: &Path, files: &mut Vec<(String, String)>) -> anyhow::Result<()> {
    let entries = std::fs::read_dir(dir).with_context(|| format!("reading {}", dir.display()))?;
    for entry in entries {
        let path = entry?.path();
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        if path.is_dir() {
            if name != "target" && !name.starts_with('.') {
                walk_sources(root, &path, files)?;
            }
        } else if name.ends_with(".rs") {
            let text = std::fs::read_to_string(&path)
                .with_context(|| format!("reading {}", path.display()))?;
            let relative = path.strip_prefix(root).unwrap_or(&path);
            files.push((relative.to_string_lossy().replace('\\', "/"), text));
        }
    }
    Ok(())
}

/// The lines that are not comments, numbered from 1, with a trailing `//` comment cut (a string
/// holding `//` is cut too, which can only hide a match, never invent one).
fn code_lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    text.lines().enumerate().filter_map(|(i, line)| {
        let code = line.find("//").map_or(line, |at| &line[..at]);
        let code = code.trim();
        (!code.is_empty()).then_some((i + 1, code))
    })
}

fn is_ident(c: char) -> bool {
    c.is_alphanumeric() || c == '_'
}

/// Whether `needle` occurs in `line` not glued to an identifier on either side (`std::io` in
/// `std::io::Write` yes, in `std::iox` no; `print!` in `eprint!` no).
fn contains_word(line: &str, needle: &str) -> bool {
    line.match_indices(needle).any(|(at, _)| {
        let before = line[..at].chars().next_back();
        let after = line[at + needle.len()..].chars().next();
        let starts_ident = needle.starts_with(is_ident);
        let ends_ident = needle.ends_with(is_ident);
        let glued_before = starts_ident && before.is_some_and(is_ident);
        let glued_after = ends_ident && after.is_some_and(is_ident);
        !(glued_before || glued_after)
    })
}

/// Whether a line of code uses the crate `name`: a path `name::...`, `use name`, `extern crate name`.
fn uses_crate(line: &str, name: &str) -> bool {
    let path = format!("{name}::");
    let used = |prefix: &str| {
        line.strip_prefix(prefix)
            .and_then(|rest| rest.strip_prefix(name))
            .is_some_and(|rest| !rest.starts_with(is_ident))
    };
    contains_word(line, &path) || used("use ") || used("pub use ") || used("extern crate ")
}

/// Whether a library root denies the three lints in a `#![...]` attribute (on one line or, as
/// rustfmt writes a long one, on several).
fn denies_library_lints(lib_rs: &str) -> bool {
    let code: String = code_lines(lib_rs)
        .flat_map(|(_, line)| line.chars())
        .filter(|c| !c.is_whitespace())
        .collect();
    code.match_indices("#![").any(|(at, _)| {
        let attribute = code[at..].split(']').next().unwrap_or_default();
        attribute.contains("deny(") && LIBRARY_DENIES.iter().all(|lint| attribute.contains(lint))
    })
}

/// A workspace package as its manifest declares it.
#[derive(Debug)]
struct Package {
    name: String,
    manifest: String,
    /// The library root, if the package has a library.
    lib: Option<PathBuf>,
    /// Per kind (`dependencies`, `dev-dependencies`, `build-dependencies`), its dependencies.
    deps: BTreeMap<&'static str, Vec<Dep>>,
}

#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord)]
struct Dep {
    name: String,
    optional: bool,
}

const KINDS: [&str; 3] = ["dependencies", "dev-dependencies", "build-dependencies"];

fn metadata(root: &Path) -> anyhow::Result<Vec<Package>> {
    let mut cmd = cargo();
    cmd.current_dir(root)
        .args(["metadata", "--no-deps", "--format-version", "1"]);
    let text = crate::output(cmd)?;
    parse_metadata(&text)
}

fn parse_metadata(text: &str) -> anyhow::Result<Vec<Package>> {
    let value = json::parse(text).context("parsing cargo metadata")?;
    let field = |v: &Json, key: &str| v.get(key).and_then(Json::text).map(str::to_owned);
    let mut packages = Vec::new();
    for p in value.get("packages").map(Json::items).unwrap_or_default() {
        let name = field(p, "name").context("a package without a name")?;
        let manifest = field(p, "manifest_path").unwrap_or_default();
        let lib = p
            .get("targets")
            .map(Json::items)
            .unwrap_or_default()
            .iter()
            .find_map(|t| {
                let is_lib = t
                    .get("kind")
                    .map(Json::items)
                    .unwrap_or_default()
                    .iter()
                    .any(|k| {
                        matches!(
                            k.text(),
                            Some("lib" | "rlib" | "dylib" | "cdylib" | "staticlib")
                        )
                    });
                is_lib
                    .then(|| field(t, "src_path").map(PathBuf::from))
                    .flatten()
            });
        let mut deps: BTreeMap<&'static str, Vec<Dep>> = BTreeMap::new();
        for d in p.get("dependencies").map(Json::items).unwrap_or_default() {
            let kind = match d.get("kind") {
                Some(Json::String(k)) if k == "dev" => KINDS[1],
                Some(Json::String(k)) if k == "build" => KINDS[2],
                _ => KINDS[0],
            };
            let dep_name = field(d, "rename")
                .or_else(|| field(d, "name"))
                .context("a dependency without a name")?;
            let dep = Dep {
                name: dep_name,
                optional: d.get("optional") == Some(&Json::Bool(true)),
            };
            let list = deps.entry(kind).or_default();
            if !list.contains(&dep) {
                list.push(dep);
            }
        }
        packages.push(Package {
            name,
            manifest,
            lib,
            deps,
        });
    }
    Ok(packages)
}

/// The package names in the normal dependency tree of `package`, resolved for it alone.
fn dependency_tree(root: &Path, package: &str) -> anyhow::Result<BTreeSet<String>> {
    let mut cmd = cargo();
    cmd.current_dir(root).args([
        "tree",
        "--package",
        package,
        "--edges",
        "normal",
        "--prefix",
        "none",
        "--format",
        "{p}",
        "--locked",
    ]);
    let text = crate::output(cmd)?;
    Ok(text
        .lines()
        .filter_map(|line| line.split_whitespace().next())
        .filter(|name| *name != package)
        .map(str::to_owned)
        .collect())
}

fn impure_dependencies(package: &str, tree: &BTreeSet<String>) -> Vec<String> {
    let mut problems = Vec::new();
    for dep in tree {
        let impure =
            IMPURE.contains(&dep.as_str()) || dep.starts_with("serde") || dep.starts_with("re_");
        if impure {
            problems.push(format!(
                "{package}: depends on {dep} (a pure library: no I/O, serde or rerun crate)"
            ));
        }
    }
    if package == "fdd" && tree.contains("turbine") {
        problems.push("fdd: depends on turbine (fdd is plant-agnostic)".to_owned());
    }
    problems
}

/// The dependency table of ARCHITECTURE.md: crate -> kind -> entries.
type Table = BTreeMap<String, BTreeMap<&'static str, Vec<Dep>>>;

/// Reads the table between the markers: a header row naming the crate column and the three
/// kinds, a separator row, then one row per crate. A cell lists entries separated by commas; an
/// entry is a crate name (backticks allowed), then optionally a note in parentheses; a note
/// starting with `optional` marks an optional dependency.
fn parse_table(text: &str) -> anyhow::Result<Table> {
    let start = text
        .find(TABLE_START)
        .with_context(|| format!("no {TABLE_START} section"))?;
    let body = &text[start + TABLE_START.len()..];
    let end = body
        .find(TABLE_END)
        .with_context(|| format!("no {TABLE_END} after {TABLE_START}"))?;
    let rows: Vec<Vec<String>> = body[..end]
        .lines()
        .map(str::trim)
        .filter(|line| line.starts_with('|'))
        .map(|line| {
            line.trim_matches('|')
                .split('|')
                .map(|cell| cell.trim().to_owned())
                .collect()
        })
        .collect();
    let Some((header, rest)) = rows.split_first() else {
        bail!("the dependency table is empty");
    };
    let expected = ["crate", KINDS[0], KINDS[1], KINDS[2]];
    if header.iter().map(String::as_str).ne(expected) {
        bail!(
            "the dependency table's header must be | {} |",
            expected.join(" | ")
        );
    }
    let mut table = Table::new();
    for row in rest.iter().filter(|row| {
        !row.iter()
            .all(|c| c.chars().all(|ch| matches!(ch, '-' | ':')))
    }) {
        if row.len() != expected.len() {
            bail!(
                "a row of the dependency table has {} cells: {row:?}",
                row.len()
            );
        }
        let name = row[0].trim_matches('`').to_owned();
        let mut kinds = BTreeMap::new();
        for (kind, cell) in KINDS.iter().zip(&row[1..]) {
            kinds.insert(*kind, parse_entries(cell)?);
        }
        if table.insert(name.clone(), kinds).is_some() {
            bail!("the dependency table has two rows for {name}");
        }
    }
    Ok(table)
}

fn parse_entries(cell: &str) -> anyhow::Result<Vec<Dep>> {
    let mut entries = Vec::new();
    let (mut depth, mut from) = (0usize, 0);
    let mut pieces = Vec::new();
    for (i, c) in cell.char_indices() {
        match c {
            '(' => depth += 1,
            ')' => depth = depth.saturating_sub(1),
            ',' if depth == 0 => {
                pieces.push(&cell[from..i]);
                from = i + 1;
            }
            _ => {}
        }
    }
    pieces.push(&cell[from..]);
    for piece in pieces.into_iter().map(str::trim).filter(|p| !p.is_empty()) {
        let (name, note) = piece.split_once('(').unwrap_or((piece, ""));
        let name = name.trim().trim_matches('`');
        if name.is_empty() || !name.chars().all(|c| is_ident(c) || c == '-') {
            bail!("`{piece}` is not a crate name with an optional (note)");
        }
        entries.push(Dep {
            name: name.to_owned(),
            optional: note.trim_start().starts_with("optional"),
        });
    }
    Ok(entries)
}

/// The differences between the table and the manifests, both ways.
fn compare_table(table: &Table, packages: &[Package]) -> Vec<String> {
    let mut problems = Vec::new();
    let empty = Vec::new();
    for package in packages {
        let Some(row) = table.get(&package.name) else {
            problems.push(format!(
                "ARCHITECTURE.md: the dependency table has no row for {}",
                package.name
            ));
            continue;
        };
        for kind in KINDS {
            let listed = row.get(kind).unwrap_or(&empty);
            let declared = package.deps.get(kind).unwrap_or(&empty);
            for dep in declared {
                match listed.iter().find(|l| l.name == dep.name) {
                    None => problems.push(format!(
                        "ARCHITECTURE.md: {} has {} in its {kind} (manifest) but not in the table",
                        package.name, dep.name
                    )),
                    Some(l) if l.optional != dep.optional => problems.push(format!(
                        "ARCHITECTURE.md: {} -> {} is {}optional in the manifest, mark it so in the table",
                        package.name,
                        dep.name,
                        if dep.optional { "" } else { "not " }
                    )),
                    Some(_) => {}
                }
            }
            for l in listed
                .iter()
                .filter(|l| !declared.iter().any(|d| d.name == l.name))
            {
                problems.push(format!(
                    "ARCHITECTURE.md: the table lists {} in the {kind} of {}, its manifest does not",
                    l.name, package.name
                ));
            }
        }
    }
    for name in table.keys() {
        if !packages.iter().any(|p| &p.name == name) {
            problems.push(format!(
                "ARCHITECTURE.md: the dependency table has a row for {name}, not a workspace crate"
            ));
        }
    }
    problems
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The invariants hold on this workspace.
    #[test]
    fn tidy() {
        let problems = check(&crate::project_root()).unwrap();
        assert!(problems.is_empty(), "\n{}", problems.join("\n"));
    }

    #[test]
    fn flags_imports_against_the_runner_flow() {
        let pipeline = "//! x\nuse crate::report::json;\n// crate::app in a comment\n";
        let found = flow_violations("crates/runner/src/pipeline/mod.rs", pipeline);
        assert_eq!(found.len(), 1, "{found:?}");
        assert!(found[0].starts_with("crates/runner/src/pipeline/mod.rs:2: uses crate::report"));
        assert!(flow_violations("crates/runner/src/app/mod.rs", pipeline).is_empty());
        let report = "//! x\nfn f() { crate::pipeline::run(); }\n";
        assert_eq!(
            flow_violations("crates/runner/src/report/x.rs", report).len(),
            1
        );
    }

    #[test]
    fn finds_uses_of_a_crate_in_code_only() {
        // Written with `CRATE` for the crate's name, so that this file does not use it.
        for used in [
            "use CRATE::RecordingStream;",
            "let rec = CRATE::RecordingStreamBuilder::new(\"x\");",
            "pub use CRATE;",
            "extern crate CRATE;",
            "x: &::CRATE::Foo",
        ] {
            let used = used.replace("CRATE", "rerun");
            let (_, line) = code_lines(&used).next().unwrap();
            assert!(uses_crate(line, "rerun"), "{used}");
        }
        for not_used in [
            "// CRATE::RecordingStream in a comment",
            "//! Rerun recordings",
            "println!(\"cargo:rerun-if-changed=build.rs\");",
            "use CRATE_like::X;",
            "let myCRATE::x = 1;",
        ] {
            let not_used = not_used.replace("CRATE", "rerun");
            let found = code_lines(&not_used).any(|(_, line)| uses_crate(line, "rerun"));
            assert!(!found, "{not_used}");
        }
    }

    #[test]
    fn finds_io_words_not_glued_to_identifiers() {
        assert!(contains_word("use std::io::Write;", "std::io"));
        assert!(contains_word("println!(\"x\")", "println!"));
        assert!(!contains_word("eprint!(\"x\")", "print!"));
        assert!(!contains_word("use mystd::iox;", "std::io"));
    }

    #[test]
    fn needs_the_three_denies_in_an_inner_attribute() {
        let good = "//! x\n#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used, clippy::panic))]\n";
        assert!(denies_library_lints(good));
        let formatted = "#![cfg_attr(\n    not(test),\n    deny(clippy::unwrap_used, clippy::expect_used, clippy::panic)\n)]\n";
        assert!(denies_library_lints(formatted));
        assert!(!denies_library_lints(
            "#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::panic))]"
        ));
        assert!(!denies_library_lints(
            "// #![deny(clippy::unwrap_used, clippy::expect_used, clippy::panic)]"
        ));
    }

    #[test]
    fn flags_impure_dependencies_and_fdd_on_turbine() {
        let tree: BTreeSet<String> = ["nalgebra", "serde_core", "re_log", "turbine", "csv"]
            .iter()
            .map(|s| (*s).to_owned())
            .collect();
        assert_eq!(impure_dependencies("fdd", &tree).len(), 4);
        assert_eq!(impure_dependencies("turbine", &tree).len(), 3);
    }

    const TABLE: &str = "intro
<!-- tidy:dependencies -->
| crate | dependencies | dev-dependencies | build-dependencies |
|---|---|---|---|
| `fdd` | nalgebra, `thiserror` | approx | |
| `runner` | fdd, rerun (optional, feature `rrd`, default on) | | |
<!-- /tidy:dependencies -->
";

    fn package(name: &str, deps: &[(&'static str, &str, bool)]) -> Package {
        let mut map: BTreeMap<&'static str, Vec<Dep>> = BTreeMap::new();
        for (kind, dep, optional) in deps {
            map.entry(kind).or_default().push(Dep {
                name: (*dep).to_owned(),
                optional: *optional,
            });
        }
        Package {
            name: name.to_owned(),
            manifest: format!("{name}/Cargo.toml"),
            lib: None,
            deps: map,
        }
    }

    #[test]
    fn the_dependency_table_matches_the_manifests_both_ways() {
        let table = parse_table(TABLE).unwrap();
        let fdd = package(
            "fdd",
            &[
                ("dependencies", "nalgebra", false),
                ("dependencies", "thiserror", false),
                ("dev-dependencies", "approx", false),
            ],
        );
        let runner = package(
            "runner",
            &[
                ("dependencies", "fdd", false),
                ("dependencies", "rerun", true),
            ],
        );
        assert_eq!(compare_table(&table, &[fdd, runner]), Vec::<String>::new());

        let fdd = package(
            "fdd",
            &[
                ("dependencies", "nalgebra", false),
                ("dependencies", "statrs", false),
                ("dev-dependencies", "approx", false),
            ],
        );
        let runner = package(
            "runner",
            &[
                ("dependencies", "fdd", false),
                ("dependencies", "rerun", false),
            ],
        );
        let xtask = package("xtask", &[("dependencies", "anyhow", false)]);
        let problems = compare_table(&table, &[fdd, runner, xtask]);
        assert_eq!(problems.len(), 4, "{problems:#?}");
        assert!(problems[0].contains("statrs"));
        assert!(problems[1].contains("thiserror"));
        assert!(problems[2].contains("not optional"));
        assert!(problems[3].contains("no row for xtask"));
    }

    #[test]
    fn refuses_a_malformed_table() {
        assert!(parse_table("no markers").is_err());
        let bad_header = TABLE.replace("| crate |", "| package |");
        assert!(parse_table(&bad_header).is_err());
        let bad_entry = TABLE.replace("approx", "approx x");
        assert!(parse_table(&bad_entry).is_err());
    }

    #[test]
    fn reads_dependencies_from_cargo_metadata() {
        let text = r#"{"packages":[{"name":"runner","manifest_path":"/ws/crates/runner/Cargo.toml",
            "targets":[{"kind":["lib"],"src_path":"/ws/crates/runner/src/lib.rs"},{"kind":["custom-build"],"src_path":"/ws/crates/runner/build.rs"}],
            "dependencies":[{"name":"rerun","kind":null,"optional":true,"rename":null},
                            {"name":"rustix","kind":null,"optional":true,"target":"cfg(unix)"},
                            {"name":"tempfile","kind":"dev","optional":false}]}]}"#;
        let packages = parse_metadata(text).unwrap();
        assert_eq!(packages.len(), 1);
        assert_eq!(
            packages[0].lib.as_deref(),
            Some(Path::new("/ws/crates/runner/src/lib.rs"))
        );
        assert_eq!(packages[0].deps["dependencies"].len(), 2);
        assert!(packages[0].deps["dependencies"][0].optional);
        assert_eq!(packages[0].deps["dev-dependencies"][0].name, "tempfile");
    }
}
