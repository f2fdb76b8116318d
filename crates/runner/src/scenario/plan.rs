//! The plan of a run: the cells it computes, one per (noise scale, process scale) pair of the
//! regime study plus the main protocol, in a fixed order. A pure function of the scenario, shared
//! by the pipeline (which runs the cells), the work estimate (which counts them) and sharded runs
//! (which split them).

use super::types::Scenario;

/// One cell of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cell {
    /// Noise scale relative to `[noise]`.
    pub noise_scale: f64,
    /// Process-disturbance scale (`[plant.process_noise]`'s sigmas times this).
    pub process_scale: f64,
    /// The main protocol: also the explicit fault runs, figures and recordings.
    pub main: bool,
}

impl Cell {
    /// Whether this is the cell of `noise_scale` and `process_scale` (equal to 1e-12, relative).
    #[must_use]
    pub fn is(&self, noise_scale: f64, process_scale: f64) -> bool {
        same(self.noise_scale, noise_scale) && same(self.process_scale, process_scale)
    }
}

fn same(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * a.abs().max(b.abs()).max(1.0)
}

/// The cells of a run, in a fixed order: the main protocol (noise scale 1 at the scenario's
/// process scale) first, then every other pair of the regime study, process scales outer, noise
/// scales inner, in the scenario's order.
#[must_use]
pub fn plan(scn: &Scenario) -> Vec<Cell> {
    let main_process = scn.plant.process_noise.scale;
    let mut cells = vec![Cell {
        noise_scale: 1.0,
        process_scale: main_process,
        main: true,
    }];
    if let Some(regimes) = &scn.regimes {
        for &process_scale in &regimes.process_scales {
            for &noise_scale in &regimes.noise_scales {
                if !cells.iter().any(|c| c.is(noise_scale, process_scale)) {
                    cells.push(Cell {
                        noise_scale,
                        process_scale,
                        main: false,
                    });
                }
            }
        }
    }
    cells
}

/// The shard (1-based) of each cell of `plan` among `count` shards: the cells in decreasing
/// estimated cost ([`super::limits::cell_costs`]; ties in plan order), each given to the shard
/// with the least cost so far (the lowest index on ties). A pure function of the scenario, so
/// every shard and the merge agree on it without talking to each other.
#[must_use]
pub fn shard_of_cells(scn: &Scenario, plan: &[Cell], count: usize) -> Vec<usize> {
    let count = count.max(1);
    let costs = super::limits::cell_costs(scn, plan);
    let mut order: Vec<usize> = (0..plan.len()).collect();
    order.sort_by(|&a, &b| costs[b].cmp(&costs[a]).then(a.cmp(&b)));
    let mut load = vec![0u128; count];
    let mut shard = vec![1; plan.len()];
    for idx in order {
        let (least, _) = load
            .iter()
            .enumerate()
            .min_by(|(i, a), (j, b)| a.cmp(b).then(i.cmp(j)))
            .unwrap_or((0, &0));
        load[least] = load[least].saturating_add(costs[idx]);
        shard[idx] = least + 1;
    }
    shard
}

/// The regime grid: for each process scale (rows) and noise scale (columns) of `[regimes]`, the
/// index of its cell in `plan` order.
#[must_use]
pub fn regime_grid(scn: &Scenario, plan: &[Cell]) -> Vec<Vec<usize>> {
    let Some(regimes) = &scn.regimes else {
        return Vec::new();
    };
    regimes
        .process_scales
        .iter()
        .map(|&p| {
            regimes
                .noise_scales
                .iter()
                .filter_map(|&n| plan.iter().position(|c| c.is(n, p)))
                .collect()
        })
        .collect()
}

/// The one-axis regime study: the noise scales at the main protocol's process scale (the row of
/// the grid that holds the main cell), as cell indices in the scenario's order.
#[must_use]
pub fn regime_cells(scn: &Scenario, plan: &[Cell]) -> Vec<usize> {
    let main_process = scn.plant.process_noise.scale;
    scn.regimes.as_ref().map_or_else(Vec::new, |regimes| {
        regimes
            .noise_scales
            .iter()
            .filter_map(|&n| plan.iter().position(|c| c.is(n, main_process)))
            .collect()
    })
}
