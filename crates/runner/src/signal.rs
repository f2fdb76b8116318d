//! The eight measured signals of the benchmark, in the paper's order: the inputs u1 = alpha (IGV
//! angle) and u2 = M_f (fuel flow), then the outputs y1..y6 = p_ic, p_oc, p_ot, T_oc, T_ot, P_e.

/// One of the eight measured signals.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Signal {
    /// IGV angle, deg (input u1).
    Alpha,
    /// Fuel mass flow, kg/s (input u2).
    MF,
    /// Compressor-inlet pressure, Pa (output y1).
    PIc,
    /// Compressor-outlet pressure, Pa (output y2).
    POc,
    /// Turbine-outlet pressure, Pa (output y3).
    POt,
    /// Compressor-outlet temperature, K (output y4).
    TOc,
    /// Turbine-outlet temperature, K (output y5).
    TOt,
    /// Electrical power, W (output y6).
    Pe,
}

/// Where a signal sits in the model's data.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Channel {
    /// Input column `idx` of u.
    Input(usize),
    /// Output column `idx` of y.
    Output(usize),
}

impl Signal {
    /// All signals in the paper's order (Table 2 columns).
    pub const ALL: [Signal; 8] = [
        Signal::Alpha,
        Signal::MF,
        Signal::PIc,
        Signal::POc,
        Signal::POt,
        Signal::TOc,
        Signal::TOt,
        Signal::Pe,
    ];

    /// The six outputs (Table 1 columns).
    pub const OUTPUTS: [Signal; 6] = [
        Signal::PIc,
        Signal::POc,
        Signal::POt,
        Signal::TOc,
        Signal::TOt,
        Signal::Pe,
    ];

    /// Scenario and JSON name (`alpha`, `m_f`, `p_ic`, ...).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Signal::Alpha => "alpha",
            Signal::MF => "m_f",
            Signal::PIc => "p_ic",
            Signal::POc => "p_oc",
            Signal::POt => "p_ot",
            Signal::TOc => "t_oc",
            Signal::TOt => "t_ot",
            Signal::Pe => "p_e",
        }
    }

    /// Label for tables and figures (`α`, `M_f`, `p_ic`, ...).
    #[must_use]
    pub fn label(self) -> &'static str {
        match self {
            Signal::Alpha => "α",
            Signal::MF => "M_f",
            Signal::PIc => "p_ic",
            Signal::POc => "p_oc",
            Signal::POt => "p_ot",
            Signal::TOc => "T_oc",
            Signal::TOt => "T_ot",
            Signal::Pe => "P_e",
        }
    }

    /// SI unit of the raw signal.
    #[must_use]
    pub fn unit(self) -> &'static str {
        match self {
            Signal::Alpha => "deg",
            Signal::MF => "kg/s",
            Signal::PIc | Signal::POc | Signal::POt => "Pa",
            Signal::TOc | Signal::TOt => "K",
            Signal::Pe => "W",
        }
    }

    /// The signal's column in the input-output data.
    #[must_use]
    pub fn channel(self) -> Channel {
        match self {
            Signal::Alpha => Channel::Input(0),
            Signal::MF => Channel::Input(1),
            Signal::PIc => Channel::Output(0),
            Signal::POc => Channel::Output(1),
            Signal::POt => Channel::Output(2),
            Signal::TOc => Channel::Output(3),
            Signal::TOt => Channel::Output(4),
            Signal::Pe => Channel::Output(5),
        }
    }

    /// Whether the signal is a plant input (an actuator).
    #[must_use]
    pub fn is_input(self) -> bool {
        matches!(self.channel(), Channel::Input(_))
    }

    /// Parses a scenario name.
    #[must_use]
    pub fn from_name(name: &str) -> Option<Signal> {
        Signal::ALL.into_iter().find(|signal| signal.name() == name)
    }

    /// The accepted names, for error messages.
    #[must_use]
    pub fn names() -> String {
        Signal::ALL.map(Signal::name).join(", ")
    }
}
