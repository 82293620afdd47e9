//! Long simulations of nonlinear right-hand sides `y' = f(t, y)`, such as the state-space
//! equations of a generated model: states on a regular output grid, and an indicatif progress
//! bar over simulated time.
//!
//! The integration itself is [`lagrange_runtime::Integrator`] (the `ode_solvers` crate's
//! Dopri5, with its checks of inputs and states, exact output times and statistics); this crate
//! is only the grid and the bar, so the workspace has one integrator.
//!
//! It depends on `lagrange-runtime` and indicatif only: never on a computer-algebra system or on
//! `lagrange-codegen`.
//!
//! Exponential decay `y' = −y`, recorded every 0.5 s:
//!
//! ```
//! use lagrange_simulate::nalgebra::SVector;
//! use lagrange_simulate::{integrate, Error, Progress, Tolerances};
//!
//! let decay = |_t: f64, y: &SVector<f64, 1>| Ok::<_, Error>(-y);
//! let tolerances = Tolerances { relative: 1e-10, absolute: 1e-12 };
//! let trajectory =
//!     integrate(decay, 0.0, 2.0, SVector::from([1.0]), 0.5, tolerances, Progress::Hidden).unwrap();
//! assert_eq!(trajectory.times, [0.0, 0.5, 1.0, 1.5, 2.0]);
//! let y_end = trajectory.states.last().unwrap()[0];
//! assert!((y_end - (-2.0f64).exp()).abs() < 1e-9);
//! ```
//!
//! A right-hand side that returns `Err` stops the integration with that error, unchanged; its
//! type is any that the runtime's [`Error`] converts into (such as `anyhow::Error`):
//!
//! ```
//! use lagrange_simulate::nalgebra::SVector;
//! use lagrange_simulate::{integrate, Error, Progress, Tolerances};
//!
//! let rhs = |t: f64, y: &SVector<f64, 1>| {
//!     if t < 1.0 { Ok(-y) } else { Err(Error::InvalidArgument("left the table".to_owned())) }
//! };
//! let tolerances = Tolerances { relative: 1e-8, absolute: 1e-10 };
//! let result = integrate(rhs, 0.0, 2.0, SVector::from([1.0]), 0.1, tolerances, Progress::Hidden);
//! assert_eq!(result, Err(Error::InvalidArgument("left the table".to_owned())));
//! ```
#![warn(missing_docs)]

pub use lagrange_runtime::nalgebra;
pub use lagrange_runtime::{
    Error, IntegrationStats, Tolerances, MAX_OUTPUT_POINTS, MAX_STEPS_PER_INTERVAL,
};

use std::io::IsTerminal;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use lagrange_runtime::{output_grid, Integrator, StepLimits};
use nalgebra::SVector;

#[cfg(test)]
mod tests;

/// Whether [`integrate`] shows its progress.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Progress {
    /// No output at all.
    Hidden,
    /// An indicatif bar on stderr over simulated time, labelled with the string.
    /// It is hidden when stderr is not a terminal, and cleared when the integration ends.
    Bar(String),
}

/// The states of an integration at its output times.
#[derive(Clone, Debug, PartialEq)]
pub struct Trajectory<const N: usize> {
    /// `t0`, `t0 + output_step`, `t0 + 2·output_step`, …, and `t1` last, increasing.
    pub times: Vec<f64>,
    /// The state at each of `times`: `states[0]` is `y0`.
    pub states: Vec<SVector<f64, N>>,
    /// The work the integration took.
    pub statistics: IntegrationStats,
}

/// The resolution of the progress bar.
const PROGRESS_TICKS: u64 = 10_000;

/// Integrates y' = rhs(t, y) from t0 to t1, recording the state every `output_step` (and at t1).
///
/// The integrator steps exactly onto each output time, so the recorded states carry no
/// interpolation error, and each recorded time is `t0 + k·output_step`, computed by
/// multiplication. The step size is carried from one output interval to the next, and the step
/// budget is [`MAX_STEPS_PER_INTERVAL`] per output interval.
///
/// `rhs` is called at the stages of each step, including rejected ones, so its time argument is
/// not monotonic; it is never called again after it has failed.
///
/// # Errors
///
/// - [`Error::NonFinite`] when `t0` or `t1` is not finite, and [`Error::InvalidArgument`] when
///   `t1 < t0`, `output_step` is not positive and finite, or there would be more than
///   [`MAX_OUTPUT_POINTS`] output points; these before any call of `rhs`.
/// - The first error `rhs` returns, unchanged.
/// - Otherwise as [`lagrange_runtime::integrate`]: invalid tolerances or a non-finite `y0`, a
///   derivative that stays NaN or infinite however short the step, or a step size that
///   underflows or a budget that runs out.
pub fn integrate<const N: usize, F, E>(
    rhs: F,
    t0: f64,
    t1: f64,
    y0: SVector<f64, N>,
    output_step: f64,
    tolerances: Tolerances,
    progress: Progress,
) -> Result<Trajectory<N>, E>
where
    F: FnMut(f64, &SVector<f64, N>) -> Result<SVector<f64, N>, E>,
    E: From<Error>,
{
    let times = output_grid(t0, t1, output_step)?;
    let mut bar = TimeProgress::new(progress, t0, t1);
    let result = run(rhs, &times, y0, tolerances, &mut bar);
    bar.finish();
    result.map(|(states, statistics)| Trajectory {
        times,
        states,
        statistics,
    })
}

/// Integrates through `times`, moving `bar` with the accepted steps.
fn run<const N: usize, F, E>(
    rhs: F,
    times: &[f64],
    y0: SVector<f64, N>,
    tolerances: Tolerances,
    bar: &mut TimeProgress,
) -> Result<(Vec<SVector<f64, N>>, IntegrationStats), E>
where
    F: FnMut(f64, &SVector<f64, N>) -> Result<SVector<f64, N>, E>,
    E: From<Error>,
{
    let limits = StepLimits {
        max_steps: MAX_STEPS_PER_INTERVAL.saturating_mul(times.len().max(1)),
        ..StepLimits::default()
    };
    let mut integrator = Integrator::new(rhs, times[0], y0, &tolerances, &limits)?;
    let mut states = Vec::with_capacity(times.len());
    states.push(y0);
    for &time in &times[1..] {
        integrator.advance_to(time, |t, _| bar.observe(t))?;
        states.push(*integrator.state());
    }
    Ok((states, integrator.stats()))
}

/// A progress bar over simulated time, from `t0` to `t1`: what [`integrate`] shows, and what
/// any other long simulation can show (`cargo lagrange simulate` moves it from
/// `Model::simulate`'s progress).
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
                let bar = ProgressBar::with_draw_target(
                    Some(PROGRESS_TICKS),
                    ProgressDrawTarget::stderr(),
                );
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
        TimeProgress {
            bar,
            t0,
            span,
            tick: 0,
        }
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
