//! A progress bar over simulated time, for long simulations: the integrator reports each
//! accepted step's time through a callback (`|t| bar.observe(t)`), and the bar moves.

use std::io::IsTerminal;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// Whether a long simulation shows its progress.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Progress {
    /// No output at all.
    Hidden,
    /// An indicatif bar on stderr over simulated time, labelled with the string.
    /// It is hidden when stderr is not a terminal, and cleared when the integration ends.
    Bar(String),
}

/// The resolution of the progress bar.
const PROGRESS_TICKS: u64 = 10_000;

/// A progress bar over simulated time, from `t0` to `t1`, moved by the integrator's progress
/// callback (`cargo lagrange simulate` moves it from `Model::simulate`'s progress).
///
/// ```
/// use lagrange_study::progress::{Progress, TimeProgress};
/// let mut bar = TimeProgress::new(Progress::Hidden, 0.0, 10.0);
/// bar.observe(2.5);
/// bar.finish();
/// ```
pub struct TimeProgress {
    bar: ProgressBar,
    t0: f64,
    span: f64,
    /// The bar's position, so that it is redrawn only when that changes.
    tick: u64,
}

impl TimeProgress {
    /// The bar `progress` asks for, hidden when stderr is not a terminal or the span is empty.
    pub fn new(progress: Progress, t0: f64, t1: f64) -> TimeProgress {
        let span = t1 - t0;
        let bar = match progress {
            Progress::Bar(label) if span > 0.0 && std::io::stderr().is_terminal() => {
                let bar = ProgressBar::with_draw_target(Some(PROGRESS_TICKS), ProgressDrawTarget::stderr());
                if let Ok(style) = ProgressStyle::with_template(
                    "{prefix} {bar:40} {percent:>3}% t = {msg} [{elapsed_precise}, eta {eta}]",
                ) {
                    bar.set_style(style);
                }
                bar.set_prefix(label);
                bar
            }
            _ => ProgressBar::hidden(),
        };
        TimeProgress { bar, t0, span, tick: 0 }
    }

    /// Moves the bar to simulated time `t`.
    pub fn observe(&mut self, t: f64) {
        if self.bar.is_hidden() {
            return;
        }
        let next = ((t - self.t0) / self.span * PROGRESS_TICKS as f64) as u64;
        if next != self.tick {
            self.tick = next;
            self.bar.set_position(next);
            self.bar.set_message(format!("{t:.6e}"));
        }
    }

    /// Clears the bar.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}
