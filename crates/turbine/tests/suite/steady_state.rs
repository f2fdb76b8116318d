//! Table 3.3, energy balance, cold-start trim and non-linearity of the static gains.

use turbine::{Exogenous, Plant, PlantSpec};

/// Table 3.3 rows: load, alpha, M_f, p_ic [bar], p_oc [bar], p_ot [bar], T_oc, T_ot, P_e [MW].
const TABLE_3_3: [[f64; 9]; 4] = [
    [1.0, 84.0, 2.785, 1.0033, 12.240, 1.0383, 633.6, 819.2, 41.89],
    [0.8, 69.6, 2.349, 1.0057, 10.433, 1.0321, 605.8, 819.1, 33.51],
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
            eprintln!("load {} signal {k}: {g:.5} vs {want} ({:.3} %)", row[0], 100.0 * rel);
            assert!(rel < 0.005, "load {} signal {k}: {g} vs {want}", row[0]);
        }
    }
}
