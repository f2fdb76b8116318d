//! The regime map over measurement noise x process disturbance (issue 16, method.md decision 11)
//! through the `gtfdd` binary: the tiny protocol on a 2 x 2 map (noise x1, x2; process x0, x1).
//! The outputs hold the map (regimes.md section, regimes.csv rows per cell, figures/regime_map.png,
//! summary.json `regime_map` with every cell in `[process][noise]` order); the map's process-0 row
//! is the one-axis study itself (the same numbers), and the stochastic unknown inputs move the
//! fault-free residuals of the other row.

mod common;

use std::path::Path;

use common::{TINY, assert_success, edit, run_scenario, write_scenario};
use serde_json::Value;

fn two_by_two() -> String {
    edit(
        TINY,
        "[outputs]",
        "[regimes]\nnoise_scales = [1.0, 2.0]\nprocess_scales = [0.0, 1.0]\n\n[outputs]",
    )
}

#[test]
fn the_map_is_written_everywhere_and_its_process_zero_row_is_the_one_axis_study() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = write_scenario(dir.path(), "map.toml", &two_by_two());
    let out = dir.path().join("out");
    assert_success(&run_scenario(&scenario, &out, &[]));

    let md = std::fs::read_to_string(out.join("regimes.md")).unwrap();
    assert!(md.contains("## Map over measurement noise x process disturbance"));
    assert_eq!(md.matches("### Table ").count(), 4, "{md}");
    assert!(md.contains("### Where the paper's orderings hold"));

    let png = std::fs::read(out.join("figures/regime_map.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");

    let summary: Value =
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    let map = &summary["regime_map"];
    assert_eq!(map["noise_scales"], serde_json::json!([1.0, 2.0]));
    assert_eq!(map["process_scales"], serde_json::json!([0.0, 1.0]));
    let maps = map["maps"].as_array().unwrap();
    assert_eq!(maps.len(), 4);
    for ratio in maps {
        let median = ratio["median"].as_array().unwrap();
        assert_eq!(median.len(), 2);
        assert!(median.iter().all(|row| row.as_array().unwrap().len() == 2));
    }
    let cells = map["cells"].as_array().unwrap();
    for (p, row) in cells.iter().enumerate() {
        for (n, cell) in row.as_array().unwrap().iter().enumerate() {
            assert_eq!(cell["process_scale"], map["process_scales"][p]);
            assert_eq!(cell["noise_scale"], map["noise_scales"][n]);
        }
    }
    // The one-axis study runs at the main protocol's process scale (0 here): the map's first row.
    let one_axis = summary["regimes"].as_array().unwrap();
    assert_eq!(one_axis.len(), 2);
    for (n, cell) in one_axis.iter().enumerate() {
        assert_eq!(cell, &cells[0][n], "noise column {n}");
    }
    // The stochastic unknown inputs move the fault-free residuals.
    assert_ne!(
        cells[0][0]["table1"], cells[1][0]["table1"],
        "process scale 1 left Table 1 unchanged"
    );

    let csv = std::fs::read_to_string(out.join("regimes.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(&header[..3], ["noise_scale", "process_scale", "table"]);
    let mut pairs: Vec<(String, String)> = lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (f[0].to_owned(), f[1].to_owned())
        })
        .collect();
    pairs.sort();
    pairs.dedup();
    let expected: Vec<(String, String)> = [("1", "0"), ("1", "1"), ("2", "0"), ("2", "1")]
        .iter()
        .map(|(a, b)| ((*a).to_owned(), (*b).to_owned()))
        .collect();
    assert_eq!(pairs, expected);
    assert!(Path::new(&out.join("regimes.md")).exists());
}
