//! The protocol paragraph every result file starts with: seeds, records, noise, model, thresholds
//! and units, taken from the scenario and the run.

use crate::results::CellResult;
use crate::scenario::{SAMPLE_SECS, Scenario};

/// The protocol paragraph shared by the tables.
pub fn protocol_text(scn: &Scenario, main: &CellResult) -> String {
    let test = &scn.test;
    let thr = &scn.thresholds;
    format!(
        "Protocol: scenario `{name}`, master seed {seed} (every stream derived from it). Identification record: \
         loads {ident_loads:?} % with {ident_dwell} s dwells and {ident_ramp} s ramps ({ident_n} samples at {ts} s); \
         validation record: loads {val_loads:?} %, {val_n} samples, other seeds. Open-loop scheduled inputs with \
         {exc:?} excitation. Measurement noise: turbine-model.md §3.4 levels x {noise}. Clustering: {method:?}, \
         M = {m} regions. Model: MIMO ARMAX order {order}, common Q, P, one D_i per region, PEM. Test records: \
         steady loads {test_loads:?} %, {test_n} samples each ({tr} s transient, {pre} s before the onset, {hor} s \
         horizon; the transient is lengthened to the slowest observer's, method.md §5), first inspected sample T0 = {t0}; S = {s} noise seeds per load; thresholds: {rule} rule \
         (P_fa = {pfa} over a test window, κ = {kappa}, {cal} calibration seeds per load over {real} excitation \
         realisations); measured false-alarm fractions on {fa} further fault-free seeds per load. Residuals are in \
         % of the signal mean (decision 6); fault sizes in % of the signal mean over the identification record.",
        name = scn.name,
        seed = scn.seed,
        ident_loads = scn.identification_record.loads_pct,
        ident_dwell = scn.identification_record.dwell_secs,
        ident_ramp = scn.identification_record.ramp_secs,
        ident_n = scn.identification_record.n_samples(),
        ts = SAMPLE_SECS,
        val_loads = scn.validation_record.loads_pct,
        val_n = scn.validation_record.n_samples(),
        exc = scn.programme.excitation,
        noise = scn.noise.scale,
        method = scn.clustering.method,
        m = scn.clustering.regions,
        order = scn.identification.order,
        test_loads = test.loads_pct,
        test_n = main.layout.n_samples,
        tr = test.transient_secs,
        pre = test.pre_onset_secs,
        hor = test.horizon_secs,
        t0 = main.layout.t0_idx,
        s = test.seeds,
        rule = thr.rule.name(),
        pfa = thr.false_alarm_probability,
        kappa = thr.kappa,
        cal = scn.calibration.seeds,
        real = scn.calibration.excitation_realisations,
        fa = test.false_alarm_seeds,
    )
}
