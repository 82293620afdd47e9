//! Progress of long xtask work: an indicatif bar on a terminal, plain lines on stderr otherwise
//! (CI logs), never on stdout, which may carry JSON.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;

/// A bar over a known number of steps.
pub struct Progress {
    bar: ProgressBar,
    plain: bool,
}

impl Progress {
    /// A bar of `steps` steps.
    pub fn new(steps: usize) -> Progress {
        let plain = !std::io::stderr().is_terminal();
        let bar = ProgressBar::with_draw_target(
            Some(steps as u64),
            if plain { ProgressDrawTarget::hidden() } else { ProgressDrawTarget::stderr() },
        );
        if let Ok(style) = ProgressStyle::with_template("{bar:30} {pos}/{len} {elapsed_precise} {msg}") {
            bar.set_style(style);
        }
        Progress { bar, plain }
    }

    /// Starts the next step, named `what`.
    pub fn step(&self, what: &str) {
        if self.bar.message().is_empty() {
            self.bar.set_message(what.to_string());
        } else {
            self.bar.inc(1);
            self.bar.set_message(what.to_string());
        }
        if self.plain {
            eprintln!("[{}/{}] {what}", self.bar.position() + 1, self.bar.length().unwrap_or(0));
        }
    }

    /// A line of its own, above the bar.
    pub fn note(&self, text: &str) {
        if self.plain {
            eprintln!("{text}");
        } else {
            self.bar.println(text);
        }
    }

    /// Ends the bar.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}
