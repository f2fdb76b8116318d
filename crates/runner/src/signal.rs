//! Helpers over the plant's eight measured signals ([`turbine::Signal`], in the paper's order: the
//! inputs u1 = alpha, u2 = M_f, then the outputs y1..y6 = p_ic, p_oc, p_ot, T_oc, T_ot, P_e).

use turbine::N_INPUTS;
pub use turbine::Signal;

/// The six outputs (Table 1 columns).
pub const OUTPUTS: [Signal; 6] = [
    Signal::PIc,
    Signal::POc,
    Signal::POt,
    Signal::TOc,
    Signal::TOt,
    Signal::PE,
];

/// Label for tables and figures (`α`, `M_f`, `p_ic`, ..., `T_ot`, `P_e`).
#[must_use]
pub fn label(signal: Signal) -> &'static str {
    match signal {
        Signal::Alpha => "α",
        Signal::MFuel => "M_f",
        Signal::PIc => "p_ic",
        Signal::POc => "p_oc",
        Signal::POt => "p_ot",
        Signal::TOc => "T_oc",
        Signal::TOt => "T_ot",
        Signal::PE => "P_e",
    }
}

/// Whether the signal is a plant input (an actuator).
#[must_use]
pub fn is_input(signal: Signal) -> bool {
    signal.index() < N_INPUTS
}

/// Column of an output signal in the output data (`None` for an input).
#[must_use]
pub fn output_idx(signal: Signal) -> Option<usize> {
    signal.index().checked_sub(N_INPUTS)
}

/// The accepted names, for error messages.
#[must_use]
pub fn names() -> String {
    Signal::ALL.map(Signal::name).join(", ")
}

/// Serialises a list of [`Signal`]s as a list of channel names.
pub(crate) mod list_by_name {
    use serde::de::Error as _;
    use serde::ser::SerializeSeq as _;
    use serde::{Deserialize, Deserializer, Serializer};

    use super::Signal;

    /// Writes the channel names.
    pub(crate) fn serialize<S: Serializer>(signals: &[Signal], ser: S) -> Result<S::Ok, S::Error> {
        let mut seq = ser.serialize_seq(Some(signals.len()))?;
        for signal in signals {
            seq.serialize_element(signal.name())?;
        }
        seq.end()
    }

    /// Reads channel names.
    pub(crate) fn deserialize<'de, D: Deserializer<'de>>(de: D) -> Result<Vec<Signal>, D::Error> {
        Vec::<String>::deserialize(de)?
            .iter()
            .map(|name| {
                Signal::from_name(name).ok_or_else(|| {
                    D::Error::custom(format!(
                        "unknown signal `{name}` (known: {})",
                        super::names()
                    ))
                })
            })
            .collect()
    }
}
