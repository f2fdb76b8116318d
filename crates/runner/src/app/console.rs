//! Progress on the terminal: indicatif bars on stderr for the pipeline's [`Progress`] observer,
//! hidden when disabled or when stderr is not a terminal.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use crate::pipeline::{Progress, Ticker};

/// Progress bars and notes on stderr.
#[derive(Debug, Clone, Copy)]
pub struct Console {
    enabled: bool,
}

impl Console {
    /// Bars and notes if `enabled`, nothing otherwise.
    #[must_use]
    pub fn new(enabled: bool) -> Self {
        Self { enabled }
    }
}

struct Bar(ProgressBar);

impl Ticker for Bar {
    fn tick(&self) {
        self.0.inc(1);
    }
}

impl Drop for Bar {
    fn drop(&mut self) {
        self.0.finish_and_clear();
    }
}

impl Progress for Console {
    fn stage(&self, name: &str, total: u64) -> Box<dyn Ticker + '_> {
        if !self.enabled || total == 0 {
            return Box::new(Bar(ProgressBar::hidden()));
        }
        let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
        let style = ProgressStyle::with_template("{msg:<44} [{bar:30}] {pos}/{len} ({elapsed})")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> ");
        bar.set_style(style);
        bar.set_message(name.to_owned());
        Box::new(Bar(bar))
    }

    fn note(&self, message: &str) {
        if self.enabled {
            eprintln!("gtfdd: {message}");
        }
    }
}
