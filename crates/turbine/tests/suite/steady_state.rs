//! Table 3.3, energy balance, cold-start trim and non-linearity of the static gains.

use turbine::{Exogenous, Plant, PlantSpec};

/// Table 3.3 rows: load, alpha, M_f, p_ic [bar], p_oc [bar], p_ot [bar], T_oc, T_ot, P_e [MW].
const TABLE_3_3: [[f64; 9]; 4] = [
    [
        1.0, 84.0, 2.785, 1.0033, 12.240, 1.0383, 633.6, 819.2, 41.89,
    ],
    [
        0.8, 69.6, 2.349, 1.0057, 10.433, 1.0321, 605.8, 819.1, 33.51,
    ],
    [0.6, 57.0, 1.931, 1.0076, 8.834, 1.0273, 581.7, 813.5, 25.13],
    [0.4, 57.0, 1.533, 1.0076, 8.320, 1.0259, 571.3, 730.8, 16.76],
];

#[test]
fn table_3_3_is_reproduced_within_half_a_percent() {
    let plant = Plant::new(PlantSpec::nominal()).unwrap();
    let exo = Exogenous::nominal(plant.spec());
    for row in TABLE_3_3 {
        let steady = plant.trim_load(row[0], &exo).unwrap();
        let p = &steady.point;
        let got = [
            steady.igv_deg,
            steady.m_f_kg_s,
            p.p_ic_pa / 1e5,
            p.p_oc_pa / 1e5,
            p.p_ot_pa / 1e5,
            p.compressor.t_oc_k,
            p.heat_soak.t_ot_k,
            p.shaft.p_e_w / 1e6,
        ];
        for (k, (g, want)) in got.iter().zip(&row[1..]).enumerate() {
            let rel = (g - want).abs() / want;
            eprintln!(
                "load {} signal {k}: {g:.5} vs {want} ({:.3} %)",
                row[0],
                100.0 * rel
            );
            assert!(rel < 0.005, "load {} signal {k}: {g} vs {want}", row[0]);
        }
    }
}

#[test]
fn steady_energy_and_mass_balances_close() {
    let plant = Plant::new(PlantSpec::nominal()).unwrap();
    let exo = Exogenous::nominal(plant.spec());
    let spec = plant.spec();
    let cp_g = plant.calibration().cp_gas_j_kgk;
    for load in [0.2, 0.4, 0.6, 0.8, 1.0] {
        let s = plant.trim_load(load, &exo).unwrap();
        let p = &s.point;
        let fuel_heat = spec.eta_burner * s.m_f_kg_s * spec.lhv_j_kg;
        let shaft = p.expander.p_t_w - p.compressor.p_c_w;
        let exhaust_rise = p.expander.w_t_kg_s * cp_g * (p.heat_soak.t_ot_k - 288.15)
            - p.compressor.w_c_kg_s * spec.cp_air_j_kgk * (spec.t_amb_k - 288.15);
        let rel = (fuel_heat - shaft - exhaust_rise).abs() / fuel_heat;
        assert!(rel < 1e-6, "load {load}: {rel:e}");
        let mass = (p.compressor.w_c_kg_s + s.m_f_kg_s - p.w_ex_kg_s).abs() / p.w_ex_kg_s;
        assert!(mass < 1e-9, "load {load}: {mass:e}");
        assert!((p.w_in_kg_s - p.compressor.w_c_kg_s).abs() < 1e-9 * p.w_in_kg_s);
    }
}

#[test]
fn trim_converges_from_a_cold_guess_at_every_load() {
    let plant = Plant::new(PlantSpec::nominal()).unwrap();
    let exo = Exogenous::nominal(plant.spec());
    for i in 0..=16 {
        let load = 0.2 + 0.05 * f64::from(i);
        let load = load.min(1.0);
        let steady = plant.trim_load(load, &exo).unwrap();
        assert!((steady.point.shaft.p_e_w / (load * 41.89e6) - 1.0).abs() < 1e-9);
        assert!(steady.point.heat_soak.t_ot_k <= plant.isotherm_k() + 1e-6);
        // The plain trim of the scheduled inputs, from its own cold guess, finds the same point.
        let again = plant.trim(steady.igv_deg, steady.m_f_kg_s, &exo).unwrap();
        assert!((again.point.p_oc_pa - steady.point.p_oc_pa).abs() < 1e-3);
    }
    let knee = plant.schedule().knee_load_pu();
    assert!(
        knee > 0.6 && knee < 0.64,
        "isotherm ends near 62 % load: {knee}"
    );
}

#[test]
fn schedule_interpolates_the_trimmed_points() {
    let plant = Plant::new(PlantSpec::nominal()).unwrap();
    let exo = Exogenous::nominal(plant.spec());
    for load in [0.33, 0.55, 0.77, 0.91] {
        let exact = plant.trim_load(load, &exo).unwrap();
        let scheduled = plant.schedule().inputs(load);
        assert!((scheduled.igv_deg - exact.igv_deg).abs() < 0.02, "{load}");
        assert!(
            (scheduled.m_f_kg_s / exact.m_f_kg_s - 1.0).abs() < 1e-4,
            "{load}"
        );
    }
}

/// Static gains `dy/du` (y in bar, bar, bar, K, K, MW) by central differences of the trim.
fn static_gains(plant: &Plant, load: f64) -> [[f64; 6]; 2] {
    let exo = Exogenous::nominal(plant.spec());
    let base = plant.trim_load(load, &exo).unwrap();
    let outputs = |igv: f64, m_f: f64| {
        let p = plant.trim(igv, m_f, &exo).unwrap().point;
        [
            p.p_ic_pa / 1e5,
            p.p_oc_pa / 1e5,
            p.p_ot_pa / 1e5,
            p.compressor.t_oc_k,
            p.heat_soak.t_ot_k,
            p.shaft.p_e_w / 1e6,
        ]
    };
    let (da, df) = (0.1, 0.005);
    let (a, f) = (base.igv_deg, base.m_f_kg_s);
    let (ap, am) = (outputs(a + da, f), outputs(a - da, f));
    let (fp, fm) = (outputs(a, f + df), outputs(a, f - df));
    let mut gains = [[0.0; 6]; 2];
    for i in 0..6 {
        gains[0][i] = (ap[i] - am[i]) / (2.0 * da);
        gains[1][i] = (fp[i] - fm[i]) / (2.0 * df);
    }
    gains
}

#[test]
fn static_gains_match_section_3_5_and_are_load_dependent() {
    let plant = Plant::new(PlantSpec::nominal()).unwrap();
    let full = static_gains(&plant, 1.0);
    // §3.5 at 100 % load: sign and order of magnitude (within a factor 2).
    let published = [
        [-1.9e-4, 0.090, 3.2e-4, 1.46, -4.8, -0.034],
        [2.4e-4, 1.18, 4.6e-3, 18.2, 163.0, 19.7],
    ];
    for (got_row, want_row) in full.iter().zip(published) {
        for (g, w) in got_row.iter().zip(want_row) {
            let ratio = g / w;
            assert!(ratio > 0.5 && ratio < 2.0, "gain {g} vs published {w}");
        }
    }
    let low = static_gains(&plant, 0.4);
    let mut n_nonlinear = 0;
    for j in 0..2 {
        for i in 0..6 {
            let change = (full[j][i] - low[j][i]).abs() / full[j][i].abs().max(low[j][i].abs());
            if change > 0.2 {
                n_nonlinear += 1;
            }
        }
    }
    assert!(
        n_nonlinear >= 3,
        "only {n_nonlinear} gains change by more than 20 %"
    );
}
