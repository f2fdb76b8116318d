//! How the pipeline reports progress without printing: an observer that the caller supplies (the
//! command line draws progress bars with it; tests and library users pass [`Silent`]).

/// Receives the progress of a run. Implementations must be cheap and thread-safe: stages tick from
/// rayon workers.
pub trait Progress: Sync {
    /// A stage of `total` steps begins; the returned ticker counts them and ends the stage when
    /// dropped.
    fn stage(&self, name: &str, total: u64) -> Box<dyn Ticker + '_>;

    /// A one-line note of a finished step.
    fn note(&self, message: &str);
}

/// Counts the steps of one stage.
pub trait Ticker: Sync {
    /// One more step done.
    fn tick(&self);
}

/// Progress that goes nowhere.
#[derive(Debug, Clone, Copy, Default)]
pub struct Silent;

struct NoTicks;

impl Ticker for NoTicks {
    fn tick(&self) {}
}

impl Progress for Silent {
    fn stage(&self, _name: &str, _total: u64) -> Box<dyn Ticker + '_> {
        Box::new(NoTicks)
    }

    fn note(&self, _message: &str) {}
}
