//! Protocol step 5: Table 1, the mean square of every fault-free residual component over the
//! validation record after T0 (%² of the signal mean, decision 6), overall and per region.

use super::model::Identified;
use super::residuals::mean_squares;
use crate::design::PerDesign;
use crate::results::Table1;

/// Table 1 on the validation record; `t0_idx` is the first inspected sample.
pub fn table1(
    ident: &Identified,
    val_record: &turbine::Record,
    t0_idx: usize,
    n_regions: usize,
) -> anyhow::Result<Table1> {
    let labels = &ident.validation_labels;
    let mut region_samples = vec![0; n_regions];
    for &label in labels.iter().skip(t0_idx) {
        if let Some(count) = region_samples.get_mut(label) {
            *count += 1;
        }
    }
    let residuals = PerDesign::try_from_fn(|d| ident.design(d).run_record(val_record))?;
    let mse_pct2 = residuals.map(|_, r| mean_squares(r, t0_idx));
    let mse_region_pct2 = residuals.map(|_, r| {
        let mut sums = vec![vec![0.0; r.ncols()]; n_regions];
        for (t, &label) in labels.iter().enumerate().skip(t0_idx) {
            if let Some(acc) = sums.get_mut(label) {
                for (k, value) in acc.iter_mut().enumerate() {
                    *value += r[(t, k)] * r[(t, k)];
                }
            }
        }
        sums.into_iter()
            .zip(&region_samples)
            .map(|(acc, &count)| {
                acc.into_iter()
                    .map(|sum| (count > 0).then(|| sum / count as f64))
                    .collect()
            })
            .collect()
    });
    Ok(Table1 {
        mse_pct2,
        mse_region_pct2,
        region_samples,
    })
}
