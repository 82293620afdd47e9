//! Adaptive, error-controlled integration of `ẋ = F(t, x)`: the workspace's one integrator.
//!
//! One entry point per purpose:
//! - [`integrate`]: from a state to an end time, observing every accepted step;
//! - [`trajectory`]: the states at given times (a regular grid from [`output_grid`], say), with
//!   progress reported through a callback;
//! - [`Integrator`]: a run advanced by the caller, whose state may be reset between targets (a
//!   projection onto constraints);
//! - [`crate::model::Model::simulate`]: any generated model in run-time sizes, by name
//!   ([`SimulationRequest`], [`Simulation`]); a constrained model's stabilised multiplier form
//!   is [`crate::constrained::simulate_constrained`].
//!
//! The stepping is the `ode_solvers` crate's `Dopri5`: the explicit Runge–Kutta method of
//! Dormand and Prince of order 5(4) (MATLAB's `ode45`), with Hairer's PI step-size control, the
//! fifth-order solution propagated and the last stage of a step reused as the first of the next.
//! Its `Dop853` is not used: in `ode_solvers` 0.6 its 12th stage is evaluated at the start of the
//! step instead of the end, which is invisible for autonomous systems and wrong for any
//! right-hand side that depends on time.
//!
//! [`Integrator`] adds what that crate leaves to its caller, and every function here is a loop
//! over it: a right-hand side that can fail, validation of the inputs, states that stay finite,
//! output at exact times, a step budget, and statistics. A stage that is NaN or infinite (or
//! whose state has overflowed) is given to `Dopri5` as NaN, so that its error estimate is NaN
//! and it rejects the step and retries a fifth of it; the right-hand side is never asked about a
//! state that is not finite.

use std::cell::{Cell, RefCell};
use std::marker::PhantomData;

use nalgebra::SVector;
use ode_solvers::dop_shared::OutputType;
use ode_solvers::{Dopri5, System};

use crate::Error;

/// Hairer's defaults for the controller: the safety factor, β of the PI controller, and the
/// smallest and largest factors between two successive steps.
const SAFETY_FACTOR: f64 = 0.9;
const PI_BETA: f64 = 0.04;
const MIN_STEP_FACTOR: f64 = 0.2;
const MAX_STEP_FACTOR: f64 = 10.0;
/// `Dopri5` keeps every accepted state of a run, so a run is ended and restarted from where it
/// stopped after this many steps: memory stays bounded however long the integration.
const STEPS_PER_RUN: usize = 4096;
/// A step that ends within this many units of rounding of the target is the one `Dopri5` cut to
/// land there (it lands on `t + (target − t)`, which may differ from `target` by rounding).
const LANDING_UNITS: f64 = 4.0;

/// The error tolerances of an integration: a step is accepted when the root-mean-square over the
/// components of `errorᵢ / (absolute + relative · max(|xᵢ|, |x_newᵢ|))` is at most 1.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerances {
    /// The relative tolerance, a fraction of each component's magnitude.
    pub relative: f64,
    /// The absolute tolerance, in the units of the state.
    pub absolute: f64,
}

impl Tolerances {
    /// Tolerances with the given relative and absolute parts.
    pub fn new(relative: f64, absolute: f64) -> Tolerances {
        Tolerances { relative, absolute }
    }

    /// Checks that both parts are finite, the relative one non-negative and the absolute one
    /// positive (`Dopri5`'s error norm divides by it where a component is zero).
    fn validate(&self) -> Result<(), Error> {
        if !(self.relative.is_finite() && self.relative >= 0.0 && self.absolute.is_finite() && self.absolute > 0.0) {
            return Err(Error::InvalidArgument(format!(
                "tolerances must be finite, the relative one non-negative and the absolute one positive, got relative {} and absolute {}",
                self.relative, self.absolute
            )));
        }
        Ok(())
    }
}

impl Default for Tolerances {
    /// A relative tolerance of 1e-6 and an absolute one of 1e-9.
    fn default() -> Tolerances {
        Tolerances { relative: 1e-6, absolute: 1e-9 }
    }
}

/// Limits on the steps an integration takes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepLimits {
    /// The most steps, accepted and rejected together, before the integration gives up with
    /// [`Error::StepSizeTooSmall`] (the steps it needed were too small to cover the interval).
    pub max_steps: usize,
    /// The largest step size, or infinity for none.
    pub max_step: f64,
    /// The first step size, or `None` to choose it from the problem (Hairer's heuristic).
    pub initial_step: Option<f64>,
}

impl Default for StepLimits {
    /// A million steps, no maximum step, and an automatic first step.
    fn default() -> StepLimits {
        StepLimits { max_steps: 1_000_000, max_step: f64::INFINITY, initial_step: None }
    }
}

impl StepLimits {
    /// The default limits with a budget of [`MAX_STEPS_PER_INTERVAL`] steps per interval of a
    /// grid of `recorded_times` times: a long run may take its steps wherever it needs them.
    pub fn for_grid(recorded_times: usize) -> StepLimits {
        StepLimits { max_steps: MAX_STEPS_PER_INTERVAL.saturating_mul(recorded_times.max(1)), ..StepLimits::default() }
    }

    /// Checks that every limit is in its domain.
    fn validate(&self) -> Result<(), Error> {
        if self.max_steps == 0 {
            return Err(Error::InvalidArgument("max_steps must be positive".to_owned()));
        }
        if self.max_step.is_nan() || self.max_step <= 0.0 {
            return Err(Error::InvalidArgument(format!("max_step must be positive, got {}", self.max_step)));
        }
        if let Some(initial_step) = self.initial_step {
            if !(initial_step.is_finite() && initial_step > 0.0) {
                return Err(Error::InvalidArgument(format!(
                    "initial_step must be positive and finite, got {initial_step}"
                )));
            }
        }
        Ok(())
    }
}

/// The work an integration did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct IntegrationStats {
    /// The steps accepted.
    pub accepted_steps: usize,
    /// The steps rejected by the error control (or because a stage was not finite) and retried
    /// with a smaller step.
    pub rejected_steps: usize,
    /// The evaluations of the right-hand side.
    pub rhs_evaluations: usize,
}

/// Integrates `ẋ = rhs(t, x)` from `(t0, x0)` to `t_end` (forwards or backwards), landing
/// exactly on `t_end`, within `limits` ([`StepLimits::default`] for most uses).
///
/// `observe(t, x)` is called at `t0` and after every accepted step, the last call at exactly
/// `t_end`.
///
/// ```
/// use lagrange_runtime::integrate::{integrate, StepLimits, Tolerances};
/// use lagrange_runtime::nalgebra::SVector;
/// // ẋ = −x from x(0) = 1: x(1) = 1/e.
/// let mut last = SVector::<f64, 1>::zeros();
/// let tolerances = Tolerances::new(1e-10, 1e-12);
/// integrate(|_, x| Ok(-x), 0.0, SVector::from([1.0]), 1.0, &tolerances, &StepLimits::default(), |_, x| last = *x)
///     .unwrap();
/// assert!((last[0] - (-1.0f64).exp()).abs() < 1e-9);
/// ```
///
/// # Errors
///
/// [`Error::NonFinite`] if a time or `x0` is NaN or infinite; [`Error::NonFiniteDerivative`] if
/// the derivative at `x0` is, or if stages keep evaluating to NaN or infinity (or the new state
/// overflows) as the step shrinks to nothing; [`Error::InvalidArgument`] for invalid tolerances
/// or limits; [`Error::StepSizeTooSmall`] if the error control needs a step below the time's
/// resolution or more steps than the limit allows (a singularity, a finite-time blow-up, or a
/// very stiff system); and any error `rhs` returns. A stage that evaluates to NaN or infinity
/// does not by itself end the integration: the step is rejected and retried with a fifth of the
/// size, which steps around a right-hand side undefined only beyond the solution (the square
/// root of an overshoot, say). No accepted state is ever NaN or infinite.
pub fn integrate<const N: usize, F>(
    rhs: F,
    t0: f64,
    x0: SVector<f64, N>,
    t_end: f64,
    tolerances: &Tolerances,
    limits: &StepLimits,
    mut observe: impl FnMut(f64, &SVector<f64, N>),
) -> Result<IntegrationStats, Error>
where
    F: FnMut(f64, &SVector<f64, N>) -> Result<SVector<f64, N>, Error>,
{
    if !t_end.is_finite() {
        return Err(Error::NonFinite { what: "the end time" });
    }
    let mut integrator = Integrator::new(rhs, t0, x0, tolerances, limits)?;
    observe(t0, &x0);
    integrator.advance_to(t_end, observe)?;
    Ok(integrator.stats())
}

/// The states of an integration at its recorded times.
#[derive(Clone, Debug, PartialEq)]
pub struct Trajectory<const N: usize> {
    /// The recorded times, as requested.
    pub times: Vec<f64>,
    /// The state at each recorded time; the first is the initial state.
    pub states: Vec<SVector<f64, N>>,
    /// The integration's work.
    pub statistics: IntegrationStats,
}

/// Integrates `ẋ = rhs(t, x)` from `x0` at `times[0]` and records the state at each of `times`,
/// which must be non-decreasing (a grid from [`output_grid`], say). The integration runs segment
/// by segment, landing exactly on each recorded time, and carries its step size from one segment
/// to the next; `limits` bound the whole run, and `progress(t)` is called after every accepted
/// step (a progress bar's, or `|_| {}`).
///
/// `rhs` may fail with any error `E` that a runtime [`Error`] converts into; its first error
/// ends the integration and is returned unchanged.
///
/// ```
/// use lagrange_runtime::integrate::{output_grid, trajectory, StepLimits, Tolerances};
/// use lagrange_runtime::nalgebra::SVector;
/// use lagrange_runtime::Error;
/// // ẍ = −x from (1, 0): x = cos t, recorded every 0.5 up to 2.
/// let times = output_grid(0.0, 2.0, 0.5)?;
/// let tolerances = Tolerances::new(1e-10, 1e-12);
/// let run = trajectory(
///     |_, x: &SVector<f64, 2>| Ok::<_, Error>(SVector::from([x[1], -x[0]])),
///     SVector::from([1.0, 0.0]),
///     &times,
///     &tolerances,
///     &StepLimits::default(),
///     |_| {},
/// )?;
/// for (t, x) in run.times.iter().zip(&run.states) {
///     assert!((x[0] - t.cos()).abs() < 1e-8);
/// }
/// # Ok::<(), Error>(())
/// ```
///
/// # Errors
///
/// [`Error::InvalidArgument`] if `times` is empty or decreases somewhere, and otherwise as
/// [`integrate`].
pub fn trajectory<const N: usize, F, E>(
    rhs: F,
    x0: SVector<f64, N>,
    times: &[f64],
    tolerances: &Tolerances,
    limits: &StepLimits,
    mut progress: impl FnMut(f64),
) -> Result<Trajectory<N>, E>
where
    F: FnMut(f64, &SVector<f64, N>) -> Result<SVector<f64, N>, E>,
    E: From<Error>,
{
    let t0 = check_output_times(times)?;
    let mut integrator = Integrator::new(rhs, t0, x0, tolerances, limits)?;
    let mut states = Vec::with_capacity(times.len());
    states.push(x0);
    for &time in &times[1..] {
        integrator.advance_to(time, |t, _| progress(t))?;
        states.push(*integrator.state());
    }
    Ok(Trajectory { times: times.to_vec(), states, statistics: integrator.stats() })
}

/// Checks that output times are non-empty, finite and non-decreasing, and returns the first.
fn check_output_times(times: &[f64]) -> Result<f64, Error> {
    let Some(&t0) = times.first() else {
        return Err(Error::InvalidArgument("no output times: the first one is the initial time".to_owned()));
    };
    if !times.iter().all(|time| time.is_finite()) {
        return Err(Error::NonFinite { what: "an output time" });
    }
    if let Some(pair) = times.windows(2).find(|pair| pair[1] < pair[0]) {
        return Err(Error::InvalidArgument(format!(
            "output times must be non-decreasing, but {} follows {}",
            pair[1], pair[0]
        )));
    }
    Ok(t0)
}

/// The most recorded times [`output_grid`] accepts, so that a mistyped output step is an error
/// rather than an exhausted memory.
pub const MAX_OUTPUT_POINTS: usize = 10_000_000;

/// The step budget of a simulation per output interval, accepted and rejected steps together:
/// a run over `n` recorded times may take `n` times as many steps in all, wherever it needs
/// them.
pub const MAX_STEPS_PER_INTERVAL: usize = 1_000_000;

/// A remainder `end − (start + k·step)` below this fraction of `step` is rounding: the last
/// grid point is replaced by `end` instead of adding a sliver of an interval.
const GRID_SNAP: f64 = 1e-6;

/// `start`, `start + step`, `start + 2·step`, … below `end` (each computed by multiplication),
/// then `end`.
///
/// # Errors
///
/// [`Error::NonFinite`] when `start` or `end` is not finite, and [`Error::InvalidArgument`]
/// when `end < start`, `step` is not positive and finite, or there would be more than
/// [`MAX_OUTPUT_POINTS`] times.
pub fn output_grid(start: f64, end: f64, step: f64) -> Result<Vec<f64>, Error> {
    if !start.is_finite() {
        return Err(Error::NonFinite { what: "the initial time" });
    }
    if !end.is_finite() {
        return Err(Error::NonFinite { what: "the end time" });
    }
    if end < start {
        return Err(Error::InvalidArgument(format!("the end time {end} is before the start time {start}")));
    }
    if !(step.is_finite() && step > 0.0) {
        return Err(Error::InvalidArgument(format!("the output step {step} is not positive and finite")));
    }
    let intervals = ((end - start) / step).floor();
    if intervals >= MAX_OUTPUT_POINTS as f64 {
        return Err(Error::InvalidArgument(format!(
            "recording [{start}, {end}] every {step} takes more than {MAX_OUTPUT_POINTS} points"
        )));
    }
    let mut times: Vec<f64> = (0..=intervals as usize).map(|k| start + k as f64 * step).collect();
    let last = times.len() - 1;
    if last > 0 && end - times[last] <= GRID_SNAP * step {
        times[last] = end;
    } else if end > times[last] {
        times.push(end);
    }
    Ok(times)
}

/// A simulation to run: from a state, under constant inputs, recorded on a regular grid.
#[derive(Clone, Debug, PartialEq)]
pub struct SimulationRequest {
    /// The state at `start`, in the order of [`crate::model::Model::state_names`]: the coordinates,
    /// then their rates.
    pub initial: Vec<f64>,
    /// The inputs, held constant, in the order of [`crate::model::Model::input_names`].
    pub inputs: Vec<f64>,
    /// The initial time.
    pub start: f64,
    /// The end time.
    pub end: f64,
    /// The spacing of the recorded times ([`output_grid`]).
    pub output_step: f64,
    /// The integrator's tolerances.
    pub tolerances: Tolerances,
}

/// A simulated motion at its recorded times.
#[derive(Clone, Debug, PartialEq)]
pub struct Simulation {
    /// The recorded times, [`output_grid`] of the request.
    pub times: Vec<f64>,
    /// The state at each time, in the order of [`crate::model::Model::state_names`]. For a constrained
    /// model the first one is the requested state made consistent with the constraints.
    pub states: Vec<Vec<f64>>,
    /// The kinetic energy T at each time.
    pub kinetic_energy: Vec<f64>,
    /// The potential energy V at each time.
    pub potential_energy: Vec<f64>,
    /// For a constrained model, the largest `|Φ|` and `|C q̇ + c|` the integration reached over
    /// one output interval (before the state was projected back onto the constraints), which
    /// measures the integration's error; `None` for any other model.
    pub constraint_drift: Option<(f64, f64)>,
    /// The integration's work.
    pub statistics: IntegrationStats,
}

impl Simulation {
    /// `T + V` at each recorded time.
    pub fn total_energy(&self) -> Vec<f64> {
        self.kinetic_energy.iter().zip(&self.potential_energy).map(|(kinetic, potential)| kinetic + potential).collect()
    }
}

/// Whether every component is finite.
fn all_finite<const N: usize>(vector: &SVector<f64, N>) -> bool {
    vector.iter().all(|value| value.is_finite())
}

/// An integration in progress: `ẋ = rhs(t, x)` at a current point, advanced to one target time
/// after another by `Dopri5` runs, with the step size carried from each run to the next.
///
/// `rhs` may fail with any error `E` that a runtime [`Error`] converts into (the runtime's own
/// functions use `Error` itself); its first error ends the integration and is returned
/// unchanged, and `rhs` is not called again.
pub struct Integrator<const N: usize, F, E> {
    /// The right-hand side `F(t, x)`.
    rhs: F,
    /// The current time.
    t: f64,
    /// The current state.
    x: SVector<f64, N>,
    /// The derivative at the current point, which the next run's first stage reuses.
    derivative: SVector<f64, N>,
    /// The size of the next step to try, or `None` to let `Dopri5` choose the first.
    next_step: Option<f64>,
    /// The tolerances.
    tolerances: Tolerances,
    /// The step limits.
    limits: StepLimits,
    /// The work done so far.
    stats: IntegrationStats,
    _error: PhantomData<fn() -> E>,
}

impl<const N: usize, F, E> Integrator<N, F, E>
where
    F: FnMut(f64, &SVector<f64, N>) -> Result<SVector<f64, N>, E>,
    E: From<Error>,
{
    /// Checks the arguments and evaluates the derivative at the initial point.
    ///
    /// # Errors
    ///
    /// [`Error::InvalidArgument`] for tolerances or limits out of their domain,
    /// [`Error::NonFinite`] if `t0` or `x0` is NaN or infinite, [`Error::NonFiniteDerivative`] if
    /// the derivative there is, and any error of `rhs`.
    pub fn new(
        mut rhs: F,
        t0: f64,
        x0: SVector<f64, N>,
        tolerances: &Tolerances,
        limits: &StepLimits,
    ) -> Result<Self, E> {
        tolerances.validate()?;
        limits.validate()?;
        if !t0.is_finite() {
            return Err(Error::NonFinite { what: "the initial time" }.into());
        }
        if !all_finite(&x0) {
            return Err(Error::NonFinite { what: "the initial state" }.into());
        }
        let derivative = rhs(t0, &x0)?;
        if !all_finite(&derivative) {
            return Err(Error::NonFiniteDerivative { t: t0 }.into());
        }
        Ok(Integrator {
            rhs,
            t: t0,
            x: x0,
            derivative,
            next_step: limits.initial_step,
            tolerances: *tolerances,
            limits: *limits,
            stats: IntegrationStats { rhs_evaluations: 1, ..IntegrationStats::default() },
            _error: PhantomData,
        })
    }

    /// The current time.
    pub fn time(&self) -> f64 {
        self.t
    }

    /// The state at the current time.
    pub fn state(&self) -> &SVector<f64, N> {
        &self.x
    }

    /// The work done so far.
    pub fn stats(&self) -> IntegrationStats {
        self.stats
    }

    /// Replaces the current state (with a projection onto constraints, say), keeping the time,
    /// the step size the next run starts with, and the work done, which counts against the
    /// same step budget; the derivative is evaluated at the new state.
    ///
    /// # Errors
    ///
    /// [`Error::NonFinite`] if `x` is NaN or infinite, [`Error::NonFiniteDerivative`] if the
    /// derivative there is, and any error of `rhs`. After an error the state is unchanged.
    pub fn set_state(&mut self, x: SVector<f64, N>) -> Result<(), E> {
        if !all_finite(&x) {
            return Err(Error::NonFinite { what: "the state" }.into());
        }
        let derivative = (self.rhs)(self.t, &x)?;
        self.stats.rhs_evaluations += 1;
        if !all_finite(&derivative) {
            return Err(Error::NonFiniteDerivative { t: self.t }.into());
        }
        self.x = x;
        self.derivative = derivative;
        Ok(())
    }

    /// Integrates to exactly `target` (forwards or backwards), calling `observe(t, x)` after
    /// every accepted step, the last call at exactly `target`.
    ///
    /// # Errors
    ///
    /// [`Error::NonFinite`] if `target` is NaN or infinite, and as [`integrate`]. After an error
    /// the integrator stays at its last accepted step.
    pub fn advance_to(&mut self, target: f64, mut observe: impl FnMut(f64, &SVector<f64, N>)) -> Result<(), E> {
        if !target.is_finite() {
            return Err(Error::NonFinite { what: "the end time" }.into());
        }
        if N == 0 && self.t != target {
            // Nothing to integrate (and `Dopri5`'s mean over no components is NaN).
            self.t = target;
            observe(target, &self.x);
        }
        while self.t != target {
            let used = self.stats.accepted_steps + self.stats.rejected_steps;
            let budget = self.limits.max_steps.saturating_sub(used);
            if budget == 0 {
                return Err(Error::StepSizeTooSmall { t: self.t }.into());
            }
            let span = target - self.t;
            let max_step = self.limits.max_step.min(span.abs());
            let first_step = self.next_step.map_or(0.0, |step| step.min(max_step).copysign(span));
            let mut run = Run {
                rhs: RefCell::new(&mut self.rhs),
                failure: RefCell::new(None),
                calls: Cell::new(0),
                evaluations: Cell::new(0),
                non_finite: Cell::new(false),
                t: self.t,
                x: self.x,
                derivative: self.derivative,
                target,
                accepted: 0,
                last_step: 0.0,
                previous_step: 0.0,
                observe: &mut observe,
            };
            let outcome = Dopri5::from_param(
                &mut run,
                self.t,
                target,
                span.abs(),
                self.x,
                self.tolerances.relative,
                self.tolerances.absolute,
                SAFETY_FACTOR,
                PI_BETA,
                MIN_STEP_FACTOR,
                MAX_STEP_FACTOR,
                max_step,
                first_step,
                // `Dopri5` attempts one step more than this.
                u32::try_from(budget - 1).unwrap_or(u32::MAX),
                // No stiffness test: a stiff problem ends when the step budget runs out.
                u32::MAX,
                OutputType::Sparse,
            )
            .integrate();
            // Every attempt evaluates six stages; the first stage of a run (the derivative at
            // its start) and, with an automatic first step, the heuristic's two calls come first.
            let setup_calls = if first_step == 0.0 { 3 } else { 1 };
            let attempts = run.calls.get().saturating_sub(setup_calls) / 6;
            self.stats.accepted_steps += run.accepted;
            self.stats.rejected_steps += attempts.saturating_sub(run.accepted);
            self.stats.rhs_evaluations += run.evaluations.get();
            self.t = run.t;
            self.x = run.x;
            self.derivative = run.derivative;
            if let Some(failure) = run.failure.into_inner() {
                return Err(failure);
            }
            if outcome.is_err() {
                // Step-size underflow or the step budget.
                let t = self.t;
                return Err(if run.non_finite.get() {
                    Error::NonFiniteDerivative { t }
                } else {
                    Error::StepSizeTooSmall { t }
                }
                .into());
            }
            // A step cut short to land was smaller than the controller wanted, so the step
            // before it is kept when it is larger.
            let step = if self.t == target { run.last_step.max(run.previous_step) } else { run.last_step };
            if step > 0.0 {
                self.next_step = Some(step);
            }
        }
        Ok(())
    }
}

/// One `Dopri5` run, as its `System`: calls the fallible right-hand side, keeps its first
/// failure, hands NaN to `Dopri5` for a stage that is not finite, counts, and follows the
/// accepted steps.
struct Run<'a, const N: usize, F, E> {
    /// `System::system` takes `&self`, and the right-hand side is `FnMut`.
    rhs: RefCell<&'a mut F>,
    /// The first error of the right-hand side. Once it is set the right-hand side is no longer
    /// called: the stages are zero, so that `Dopri5` accepts a step soon and the run stops.
    failure: RefCell<Option<E>>,
    /// The calls `Dopri5` made of `system`.
    calls: Cell<usize>,
    /// The calls of the right-hand side.
    evaluations: Cell<usize>,
    /// Whether a stage since the last accepted step was not finite.
    non_finite: Cell<bool>,
    /// The time, state and derivative after the last accepted step (at first, the start).
    t: f64,
    x: SVector<f64, N>,
    derivative: SVector<f64, N>,
    /// Where the run ends.
    target: f64,
    /// The steps accepted in this run.
    accepted: usize,
    /// The sizes of the last two accepted steps.
    last_step: f64,
    previous_step: f64,
    observe: &'a mut dyn FnMut(f64, &SVector<f64, N>),
}

impl<const N: usize, F, E> System<f64, SVector<f64, N>> for &mut Run<'_, N, F, E>
where
    F: FnMut(f64, &SVector<f64, N>) -> Result<SVector<f64, N>, E>,
    E: From<Error>,
{
    fn system(&self, t: f64, x: &SVector<f64, N>, dx: &mut SVector<f64, N>) {
        self.calls.set(self.calls.get() + 1);
        if self.failure.borrow().is_some() {
            dx.fill(0.0);
            return;
        }
        if t == self.t && *x == self.x {
            // The current point, whose derivative is known (the first stage of every run).
            *dx = self.derivative;
            return;
        }
        if !(t.is_finite() && all_finite(x)) {
            self.non_finite.set(true);
            dx.fill(f64::NAN);
            return;
        }
        self.evaluations.set(self.evaluations.get() + 1);
        let result = (self.rhs.borrow_mut())(t, x);
        match result {
            Ok(derivative) if all_finite(&derivative) => *dx = derivative,
            Ok(_) => {
                self.non_finite.set(true);
                dx.fill(f64::NAN);
            }
            Err(error) => {
                *self.failure.borrow_mut() = Some(error);
                dx.fill(0.0);
            }
        }
    }

    /// Called after each accepted step; `true` ends the run.
    fn solout(&mut self, t: f64, x: &SVector<f64, N>, dx: &SVector<f64, N>) -> bool {
        if self.failure.borrow().is_some() {
            return true;
        }
        if !(all_finite(x) && all_finite(dx)) {
            // Not expected: a stage that is not finite makes the error estimate NaN.
            *self.failure.borrow_mut() = Some(Error::NonFiniteDerivative { t: self.t }.into());
            return true;
        }
        // The rounding of `t + (target − t)` is relative to the larger of the two.
        let scale = self.target.abs().max(self.t.abs());
        let landed = (self.target - t).abs() <= LANDING_UNITS * f64::EPSILON * scale;
        let t = if landed { self.target } else { t };
        self.previous_step = self.last_step;
        self.last_step = (t - self.t).abs();
        self.t = t;
        self.x = *x;
        self.derivative = *dx;
        self.accepted += 1;
        self.non_finite.set(false);
        (self.observe)(t, x);
        landed || self.accepted >= STEPS_PER_RUN
    }
}
