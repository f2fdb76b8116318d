//! Shared set-up of the integration tests.

use turbine::{
    Connection, Disturbances, Exogenous, FaultKind, IntegratorSettings, Plant, PlantSpec,
    Programme, SimState, SteadyState, Stepper, Trajectory, simulate_trajectory,
};

/// The nominal (§3.1) plant.
pub(crate) fn nominal_plant() -> Plant {
    Plant::new(PlantSpec::nominal()).unwrap()
}

/// Fault-free, disturbance-free trajectory at the fast setting.
pub(crate) fn fault_free(plant: &Plant, programme: &Programme) -> Trajectory {
    simulate_trajectory(
        plant,
        programme,
        &Disturbances::none(),
        &[],
        &IntegratorSettings::fast(),
    )
    .unwrap()
}

/// A stepper and its state at the base-load steady state.
pub(crate) fn at_base_load(
    plant: &Plant,
    settings: IntegratorSettings,
    connection: Connection,
) -> (Stepper<'_>, SimState, SteadyState) {
    let exo = Exogenous::nominal(plant.spec());
    let base = plant
        .trim(84.0, plant.calibration().m_f0_kg_s, &exo)
        .unwrap();
    let stepper = Stepper::new(plant, settings, connection).unwrap();
    (stepper, SimState::new(base.state), base)
}

/// Every fault kind.
pub(crate) const ALL_KINDS: [FaultKind; 4] = [
    FaultKind::Bias,
    FaultKind::Drift,
    FaultKind::Gain,
    FaultKind::StuckAt,
];
