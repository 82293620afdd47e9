//! Adaptive, error-controlled integration of nonlinear ODE right-hand sides `y' = f(t, y)`,
//! such as the state-space equations of a generated model.
//!
//! The stepping is done by the `ode_solvers` crate's `Dopri5`: the explicit Runge–Kutta
//! method of Dormand and Prince of order 5(4) (MATLAB's `ode45`), with Hairer's step-size
//! control (a PI controller). Its `Dop853` (order 8) is not used: in `ode_solvers` 0.6 its 12th
//! stage is evaluated at the start of the step instead of the end, which is invisible for
//! autonomous systems and wrong for any right-hand side that depends on time.
//! This crate adds what that crate leaves to its caller: a right-hand side that can fail,
//! validation of the inputs, a check that every state stays finite, output at exact times, and
//! an indicatif progress bar over simulated time.
//!
//! It depends on nalgebra, `ode_solvers` and indicatif only: never on a computer-algebra
//! system or on `lagrange-codegen`.
//!
//! Exponential decay `y' = −y`, recorded every 0.5 s:
//!
//! ```
//! use lagrange_simulate::nalgebra::SVector;
//! use lagrange_simulate::{integrate, Progress, Tolerances};
//!
//! let decay = |_t: f64, y: &SVector<f64, 1>| Ok::<_, std::convert::Infallible>(-y);
//! let tolerances = Tolerances { relative: 1e-10, absolute: 1e-12 };
//! let trajectory =
//!     integrate(decay, 0.0, 2.0, SVector::from([1.0]), 0.5, tolerances, Progress::Hidden).unwrap();
//! assert_eq!(trajectory.times, [0.0, 0.5, 1.0, 1.5, 2.0]);
//! let y_end = trajectory.states.last().unwrap()[0];
//! assert!((y_end - (-2.0f64).exp()).abs() < 1e-9);
//! ```
//!
//! A right-hand side that returns `Err` stops the integration with [`SimulateError::Rhs`]:
//!
//! ```
//! use lagrange_simulate::nalgebra::SVector;
//! use lagrange_simulate::{integrate, Progress, SimulateError, Tolerances};
//!
//! let rhs = |t: f64, y: &SVector<f64, 1>| if t < 1.0 { Ok(-y) } else { Err("left the table") };
//! let tolerances = Tolerances { relative: 1e-8, absolute: 1e-10 };
//! let result = integrate(rhs, 0.0, 2.0, SVector::from([1.0]), 0.1, tolerances, Progress::Hidden);
//! assert!(matches!(result, Err(SimulateError::Rhs { time, .. }) if time >= 1.0));
//! ```
#![warn(missing_docs)]

pub use nalgebra;

use std::cell::{Cell, RefCell};
use std::fmt;
use std::io::IsTerminal;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use nalgebra::SVector;
use ode_solvers::dop_shared::OutputType;
use ode_solvers::{Dopri5, System};

#[cfg(test)]
mod tests;

/// The error tolerances of the step-size control.
///
/// A step is accepted when its estimated local error in each component `i` is below
/// `absolute + relative · |yᵢ|` (in Hairer's root-mean-square norm).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerances {
    /// The relative tolerance, positive.
    pub relative: f64,
    /// The absolute tolerance, positive.
    pub absolute: f64,
}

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
    pub statistics: Statistics,
}

/// The work an integration took.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Statistics {
    /// Calls of the right-hand side.
    pub evaluations: usize,
    /// Steps accepted by the error control.
    pub accepted_steps: usize,
    /// Steps rejected by the error control (as Hairer counts them: not those before the first
    /// accepted step of each output interval).
    pub rejected_steps: usize,
}

/// Why [`integrate`] failed.
#[derive(Clone, Debug, PartialEq)]
pub enum SimulateError {
    /// The right-hand side returned `Err`, or a NaN or infinite derivative, when called at
    /// `time`.
    Rhs {
        /// The time argument of the failing call (a stage time, so possibly inside a step).
        time: f64,
        /// The error's `Display` text, or which derivative was not finite.
        message: String,
    },
    /// The solver gave up (step size underflow, too many steps, stiffness) or produced a NaN or
    /// infinite state; the text says which, and where.
    Solver(String),
    /// An argument is out of its domain; the text says which and why.
    InvalidInput(String),
}

impl fmt::Display for SimulateError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SimulateError::Rhs { time, message } => {
                write!(f, "right-hand side failed at t = {time}: {message}")
            }
            SimulateError::Solver(why) => write!(f, "ODE solver failed: {why}"),
            SimulateError::InvalidInput(why) => write!(f, "invalid input: {why}"),
        }
    }
}

impl std::error::Error for SimulateError {}

/// The most output points [`integrate`] accepts, so that a mistyped `output_step` is an error
/// rather than an exhausted memory.
pub const MAX_OUTPUT_POINTS: usize = 10_000_000;

/// The most steps the solver may take within one output interval.
const MAX_STEPS_PER_INTERVAL: u32 = 1_000_000;

/// A remainder `t1 − (t0 + k·output_step)` below this fraction of `output_step` is rounding:
/// the grid point is replaced by `t1` instead of adding a sliver of an interval.
const GRID_SNAP: f64 = 1e-6;

/// The resolution of the progress bar.
const PROGRESS_TICKS: u64 = 10_000;

/// Integrates y' = rhs(t, y) from t0 to t1, recording the state every `output_step` (and at t1).
///
/// The solver is `ode_solvers::Dopri5` (Dormand–Prince 5(4), adaptive).
/// It steps exactly onto each output time, so the recorded states carry no interpolation error,
/// and each recorded time is `t0 + k·output_step`, computed by multiplication.
/// The step size is carried from one output interval to the next.
///
/// `rhs` is called at the stages of each step, including rejected ones, so its time argument is
/// not monotonic; it is never called again after it has failed.
///
/// # Errors
///
/// - [`SimulateError::InvalidInput`] when `t0` or `t1` is not finite, `t1 < t0`, `output_step`
///   or a tolerance is not positive and finite, `y0` is not finite, or there would be more than
///   [`MAX_OUTPUT_POINTS`] output points.
/// - [`SimulateError::Rhs`] for the first call of `rhs` that returned `Err` or a derivative that
///   is not finite.
/// - [`SimulateError::Solver`] when the solver produced a state that is not finite, its step size
///   underflowed, it needed more than a million steps in one output interval, or it detected
///   stiffness.
pub fn integrate<const N: usize, F, E>(
    rhs: F,
    t0: f64,
    t1: f64,
    y0: SVector<f64, N>,
    output_step: f64,
    tolerances: Tolerances,
    progress: Progress,
) -> Result<Trajectory<N>, SimulateError>
where
    F: FnMut(f64, &SVector<f64, N>) -> Result<SVector<f64, N>, E>,
    E: fmt::Display,
{
    validate(t0, t1, &y0, output_step, tolerances)?;
    let grid = output_times(t0, t1, output_step)?;
    let bar = progress_bar(progress, t1 - t0);
    let mut adapter = Adapter {
        rhs: RefCell::new(rhs),
        failure: RefCell::new(None),
        evaluations: Cell::new(0),
        time: t0,
        state: y0,
        last_step: 0.0,
        previous_step: 0.0,
        t0,
        span: t1 - t0,
        bar,
        tick: 0,
    };
    let result = run(&mut adapter, &grid, y0, tolerances);
    adapter.bar.finish_and_clear();
    result
}

/// Integrates over each interval of `grid` in turn.
fn run<const N: usize, F, E>(
    adapter: &mut Adapter<F, N>,
    grid: &[f64],
    y0: SVector<f64, N>,
    tolerances: Tolerances,
) -> Result<Trajectory<N>, SimulateError>
where
    F: FnMut(f64, &SVector<f64, N>) -> Result<SVector<f64, N>, E>,
    E: fmt::Display,
{
    let mut states = Vec::with_capacity(grid.len());
    states.push(y0);
    let mut statistics = Statistics::default();
    // Zero lets the solver choose the first step; after that the last full step is carried on.
    let mut step_hint = 0.0;
    for interval in grid.windows(2) {
        let (start, end) = (interval[0], interval[1]);
        let length = end - start;
        let state = *states.last().unwrap_or(&y0);
        adapter.time = start;
        adapter.state = state;
        adapter.last_step = 0.0;
        adapter.previous_step = 0.0;
        let outcome = {
            let mut stepper = Dopri5::from_param(
                &mut *adapter,
                start,
                end,
                length,
                state,
                tolerances.relative,
                tolerances.absolute,
                0.9,  // safety factor (Hairer's default, as the next three)
                0.04, // β of the PI controller
                0.2,  // smallest step-size factor
                10.0, // largest step-size factor
                length,
                f64::min(step_hint, length),
                MAX_STEPS_PER_INTERVAL,
                1000, // test for stiffness every 1000 steps
                OutputType::Sparse,
            );
            stepper.integrate()
        };
        if let Some(failure) = adapter.failure.take() {
            return Err(failure);
        }
        let stats = outcome.map_err(|error| SimulateError::Solver(error.to_string()))?;
        statistics.accepted_steps += stats.accepted_steps as usize;
        statistics.rejected_steps += stats.rejected_steps as usize;
        let reached = adapter.time;
        if (reached - end).abs() > GRID_SNAP * length {
            return Err(SimulateError::Solver(format!(
                "the solver stopped at t = {reached} before the output time {end}"
            )));
        }
        states.push(adapter.state);
        step_hint = adapter.last_step.max(adapter.previous_step);
    }
    statistics.evaluations = adapter.evaluations.get();
    Ok(Trajectory {
        times: grid.to_vec(),
        states,
        statistics,
    })
}

/// Checks the arguments of [`integrate`].
fn validate<const N: usize>(
    t0: f64,
    t1: f64,
    y0: &SVector<f64, N>,
    output_step: f64,
    tolerances: Tolerances,
) -> Result<(), SimulateError> {
    let invalid = |why: String| Err(SimulateError::InvalidInput(why));
    if !t0.is_finite() || !t1.is_finite() {
        return invalid(format!("the time span [{t0}, {t1}] is not finite"));
    }
    if t1 < t0 {
        return invalid(format!("the end time {t1} is before the start time {t0}"));
    }
    if !(output_step.is_finite() && output_step > 0.0) {
        return invalid(format!(
            "the output step {output_step} is not positive and finite"
        ));
    }
    let Tolerances { relative, absolute } = tolerances;
    if !(relative.is_finite() && relative > 0.0 && absolute.is_finite() && absolute > 0.0) {
        return invalid(format!(
            "the tolerances (relative {relative}, absolute {absolute}) are not positive and finite"
        ));
    }
    if let Some(index) = y0.iter().position(|value| !value.is_finite()) {
        return invalid(format!(
            "component {index} of the initial state is {}",
            y0[index]
        ));
    }
    Ok(())
}

/// `t0`, `t0 + output_step`, … below `t1`, then `t1`.
fn output_times(t0: f64, t1: f64, output_step: f64) -> Result<Vec<f64>, SimulateError> {
    let intervals = ((t1 - t0) / output_step).floor();
    if intervals >= MAX_OUTPUT_POINTS as f64 {
        return Err(SimulateError::InvalidInput(format!(
            "recording [{t0}, {t1}] every {output_step} takes more than {MAX_OUTPUT_POINTS} points"
        )));
    }
    let intervals = intervals as usize;
    let mut times: Vec<f64> = (0..=intervals)
        .map(|k| t0 + k as f64 * output_step)
        .collect();
    let last = times.len() - 1;
    if last > 0 && t1 - times[last] <= GRID_SNAP * output_step {
        times[last] = t1;
    } else if t1 > times[last] {
        times.push(t1);
    }
    Ok(times)
}

/// The bar `progress` asks for, hidden when stderr is not a terminal.
fn progress_bar(progress: Progress, span: f64) -> ProgressBar {
    let label = match progress {
        Progress::Bar(label) if span > 0.0 && std::io::stderr().is_terminal() => label,
        _ => return ProgressBar::hidden(),
    };
    let bar = ProgressBar::with_draw_target(Some(PROGRESS_TICKS), ProgressDrawTarget::stderr());
    if let Ok(style) = ProgressStyle::with_template(
        "{prefix} {bar:40} {percent:>3}% t = {msg} [{elapsed_precise}, eta {eta}]",
    ) {
        bar.set_style(style);
    }
    bar.set_prefix(label);
    bar
}

/// The `ode_solvers` system: calls the fallible `rhs`, records its first failure, counts calls,
/// and watches the accepted steps.
struct Adapter<F, const N: usize> {
    /// `System::system` takes `&self`, and `rhs` is `FnMut`.
    rhs: RefCell<F>,
    /// The first failure. Once it is set `rhs` is no longer called: derivatives are zero, so the
    /// solver finishes its step, and the next accepted step stops it.
    failure: RefCell<Option<SimulateError>>,
    evaluations: Cell<usize>,
    /// The time and state after the last accepted step.
    time: f64,
    state: SVector<f64, N>,
    /// The sizes of the last two accepted steps.
    last_step: f64,
    previous_step: f64,
    t0: f64,
    span: f64,
    bar: ProgressBar,
    /// The bar's position, so that it is redrawn only when that changes.
    tick: u64,
}

impl<F, const N: usize> Adapter<F, N> {
    fn fail(&self, error: SimulateError) {
        let mut failure = self.failure.borrow_mut();
        if failure.is_none() {
            *failure = Some(error);
        }
    }
}

impl<F, E, const N: usize> System<f64, SVector<f64, N>> for &mut Adapter<F, N>
where
    F: FnMut(f64, &SVector<f64, N>) -> Result<SVector<f64, N>, E>,
    E: fmt::Display,
{
    fn system(&self, t: f64, y: &SVector<f64, N>, dy: &mut SVector<f64, N>) {
        dy.fill(0.0);
        if self.failure.borrow().is_some() {
            return;
        }
        if let Some(index) = y.iter().position(|value| !value.is_finite()) {
            self.fail(SimulateError::Solver(format!(
                "the solver produced a non-finite state (component {index} is {}) at t = {t}",
                y[index]
            )));
            return;
        }
        self.evaluations.set(self.evaluations.get() + 1);
        let result = (self.rhs.borrow_mut())(t, y);
        match result {
            Ok(derivative) => match derivative.iter().position(|value| !value.is_finite()) {
                None => *dy = derivative,
                Some(index) => self.fail(SimulateError::Rhs {
                    time: t,
                    message: format!(
                        "component {index} of the derivative is {} at the state {:?}",
                        derivative[index],
                        y.as_slice()
                    ),
                }),
            },
            Err(error) => self.fail(SimulateError::Rhs {
                time: t,
                message: error.to_string(),
            }),
        }
    }

    /// Called after each accepted step; `true` stops the solver.
    fn solout(&mut self, t: f64, y: &SVector<f64, N>, _dy: &SVector<f64, N>) -> bool {
        self.previous_step = self.last_step;
        self.last_step = t - self.time;
        self.time = t;
        self.state = *y;
        if let Some(index) = y.iter().position(|value| !value.is_finite()) {
            self.fail(SimulateError::Solver(format!(
                "the solver produced a non-finite state (component {index} is {}) at t = {t}",
                y[index]
            )));
        }
        let fraction = ((t - self.t0) / self.span).clamp(0.0, 1.0);
        let tick = (fraction * PROGRESS_TICKS as f64) as u64;
        if tick != self.tick && !self.bar.is_hidden() {
            self.tick = tick;
            self.bar.set_position(tick);
            self.bar.set_message(format!("{t:.6e}"));
        }
        self.failure.borrow().is_some()
    }
}
