//! The paper's published values (Simani, Fantuzzi, Patton, Tables 1-2), printed beside ours.

/// The paper's Table 1 (mean squares of the fault-free residuals), outputs p_ic .. P_e.
pub const TABLE1_CLASSICAL: [f64; 6] = [13.29, 7.56, 15.34, 20.22, 21.57, 19.70];
/// The paper's Table 1, its robust ("dead-beat") observer.
pub const TABLE1_ROBUST: [f64; 6] = [1.04, 1.22, 0.67, 1.55, 1.58, 0.70];
/// The paper's Table 2 (minimal detectable faults, % of mean), signals α .. P_e.
pub const TABLE2_CLASSICAL: [f64; 8] = [4.0, 4.0, 5.0, 7.0, 5.0, 5.0, 2.5, 1.7];
/// The paper's Table 2, its robust ("dead-beat") observer.
pub const TABLE2_ROBUST: [f64; 8] = [0.8, 1.3, 0.08, 0.08, 0.8, 0.7, 0.05, 0.2];
