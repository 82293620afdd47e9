//! Adaptive, error-controlled integration of `ẋ = F(t, x)`: the workspace's one integrator.
//!
//! One entry point per purpose:
//! - [`integrate`]: from a state to an end time, observing every accepted step;
//! - [`trajectory`]: the states at given times (a regular grid from [`output_grid`], say), with
//!   progress reported through a callback;
//! - [`Integrator`]: a run advanced by the caller step by step or to a target time, with dense
//!   output anywhere in the last step and a state that may be reset (a projection onto
//!   constraints);
//! - [`crate::model::Model::simulate`]: any generated model in run-time sizes, by name
//!   ([`SimulationRequest`], [`Simulation`]); a constrained model's stabilised multiplier form
//!   is [`crate::constrained::simulate_constrained`].
//!
//! The methods are the `differential-equations` crate's ([`Method`]): Verner's explicit
//! Runge–Kutta pair of order 6(5) and the implicit Radau IIA method of order 5 (Hairer and
//! Wanner's RADAU5) for stiff systems, which solves its stages with the Jacobian `∂F/∂x`, given
//! exactly ([`Integrator::with_jacobian`]; every generated model's
//! [`crate::traits::StateSpace::jacobians`]) or by differences. By default an integration
//! starts explicitly and changes to Radau IIA where its steps turn out stability-limited. (That
//! crate's Dormand–Prince methods are not used: in its 0.7 their continuous output is wrong.)
//!
//! The runtime drives that crate's steppers one step at a time and adds what it leaves to its
//! caller: a right-hand side that can fail, validation of the inputs, states that stay finite,
//! a step budget, exact landing on the end time, the choice of method, and statistics. Recorded
//! times are read from each step's continuous (dense) output, so where the states are recorded
//! never changes the steps taken. A step that meets a stage that is NaN or infinite (or whose
//! state has overflowed) is rejected and retried with a fifth of its size from the last
//! accepted step; the right-hand side is never asked about a state that is not finite.

use std::cell::{Cell, RefCell};
use std::marker::PhantomData;

use differential_equations::error::Error as MethodError;
use differential_equations::interpolate::Interpolation;
use differential_equations::linalg::Matrix;
use differential_equations::methods::{Adaptive, ExplicitRungeKutta, ImplicitRungeKutta, Ordinary, Radau};
use differential_equations::ode::{OrdinaryNumericalMethod, ODE};
use differential_equations::status::Status;
use nalgebra::{SMatrix, SVector};

use crate::Error;

/// A step that ends within this many units of rounding of the end time is the one cut to land
/// there (it lands on `t + (end − t)`, which may differ from `end` by rounding).
const LANDING_UNITS: f64 = 4.0;

/// The method that steps an integration.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Method {
    /// [`Method::Explicit`] while the problem is not stiff, and [`Method::Radau`] from where the
    /// explicit steps are held at their stability boundary: every
    /// [`STIFFNESS_CHECK_INTERVAL`] steps the spectral radius ρ of the Jacobian is estimated
    /// (by power iteration), and when `h·ρ` has exceeded [`STIFFNESS_THRESHOLD`] at two checks
    /// in a row the run changes method. What a non-stiff run costs, and what a stiff one needs.
    #[default]
    Automatic,
    /// Verner's explicit Runge–Kutta pair of order 6(5) (the "efficient" RKV65e, 9 stages with
    /// the last reused as the next step's first, and a fifth-order continuous extension with
    /// one more stage): cheap per step and accurate between steps, but a stiff model takes as
    /// many steps as its fastest mode demands.
    Explicit,
    /// The implicit Radau IIA method of order 5 (Hairer and Wanner's RADAU5: 3 stages,
    /// L-stable, simplified Newton iterations with the Jacobian, reused while they converge):
    /// for stiff models, whose step is then set by the accuracy of the slow motion. Not for
    /// long oscillatory motion: measured on the pendulum released horizontally, this
    /// implementation drifts far beyond its tolerance (energy 1.5e-3 in 200 s at a relative
    /// tolerance of 1e-10), where the explicit method keeps it.
    Radau,
}

/// [`Method::Automatic`] checks for stiffness every this many explicit steps.
pub const STIFFNESS_CHECK_INTERVAL: usize = 25;

/// [`Method::Automatic`] calls an explicit step of size `h` stability-limited when `h·ρ(J)`
/// exceeds this: three quarters of the radius of the RKV65e stability region, which crosses the
/// negative real axis at −4.85 and is at least 4 from the origin in every direction more than
/// 6° into the left half-plane (where the controller holds a stability-limited step).
pub const STIFFNESS_THRESHOLD: f64 = 3.0;

impl Method {
    /// The method's name on a command line: `automatic`, `explicit` or `radau`.
    pub fn name(self) -> &'static str {
        match self {
            Method::Automatic => "automatic",
            Method::Explicit => "explicit",
            Method::Radau => "radau",
        }
    }

    /// Every method.
    pub const ALL: [Method; 3] = [Method::Automatic, Method::Explicit, Method::Radau];
}

impl std::str::FromStr for Method {
    type Err = Error;

    /// A method by [`Method::name`].
    fn from_str(name: &str) -> Result<Method, Error> {
        match name {
            "automatic" => Ok(Method::Automatic),
            "explicit" => Ok(Method::Explicit),
            "radau" => Ok(Method::Radau),
            _ => Err(Error::InvalidArgument(format!(
                "no integration method `{name}`: choose automatic, explicit or radau"
            ))),
        }
    }
}

impl std::fmt::Display for Method {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// How a constrained simulation solves its equations of motion and keeps to the constraints.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum ConstraintFormulation {
    /// The multipliers from the saddle point `[M −Cᵀ; C 0]` ([`crate::constrained::constrained_accelerations`], as
    /// the generated `rhs`), and the least-norm projection onto the constraints after a step
    /// that drifted from them. Exact; but at a singular configuration, where the constraint
    /// rows lose rank and two branches of motion cross, the projection's step follows the drift
    /// onto the other branch.
    #[default]
    Multipliers,
    /// Bayo's augmented Lagrangian (Bayo and Avello, "Singularity-free augmented Lagrangian
    /// algorithms for constrained multibody dynamics", Nonlinear Dynamics 5, 1994): the
    /// accelerations from `(M + α CᵀC) q̈ = f + Cᵀλ + α Cᵀγ`, iterated on `λ` until `C q̈ = γ`
    /// ([`crate::constrained::augmented_lagrangian_accelerations`]), and mass-orthogonal projections solved the same
    /// way ([`crate::constrained::augmented_lagrangian_projection`]). The matrix stays positive definite where the
    /// rows lose rank, so a mechanism passes through singular configurations on the branch its
    /// inertia carries it along, and redundant constraints need no special treatment. `penalty`
    /// is `α` relative to the largest diagonal entry of `M`, the rows scaled to unit length
    /// ([`ConstraintFormulation::DEFAULT_PENALTY`]).
    AugmentedLagrangian {
        /// `α` over the largest diagonal entry of `M`.
        penalty: f64,
    },
}

impl ConstraintFormulation {
    /// The augmented Lagrangian's default relative penalty. Where a row keeps `s` of its
    /// starting length against the others (a regular configuration: `s ~ 1`), an iteration
    /// removes a factor `1 + penalty·s²` of the violation, so 1e4 converges in four; within
    /// `s² < 1/penalty` of a singular configuration (1 % here) the row is held by the penalty,
    /// softly, and the motion passes on the branch its inertia carries it along. Measured on
    /// the IFToMM benchmark A02 (the N-four-bar through 26 singular passes in 20 s, at a
    /// relative tolerance of 1e-10): point B0 within 6e-6, 2e-7 and 2e-6 m of its closed form
    /// at penalties 1e3, 1e4 and 1e5; at 1e6 and above the rows stay stiff too close to the
    /// singularity, the steps shrink and B0 errs by 1e-4 m and more.
    pub const DEFAULT_PENALTY: f64 = 1e4;

    /// The augmented Lagrangian with [`ConstraintFormulation::DEFAULT_PENALTY`].
    pub const fn augmented_lagrangian() -> ConstraintFormulation {
        ConstraintFormulation::AugmentedLagrangian { penalty: ConstraintFormulation::DEFAULT_PENALTY }
    }
}

/// The formulation on a command line: `multipliers`, `augmented-lagrangian` (the default
/// penalty) or `augmented-lagrangian=PENALTY`.
///
/// ```
/// use lagrange_runtime::integrate::ConstraintFormulation;
/// let chosen: ConstraintFormulation = "augmented-lagrangian=1e3".parse().unwrap();
/// assert_eq!(chosen, ConstraintFormulation::AugmentedLagrangian { penalty: 1e3 });
/// assert_eq!(chosen.to_string().parse::<ConstraintFormulation>().unwrap(), chosen);
/// assert!("augmented-lagrangian=-1".parse::<ConstraintFormulation>().is_err());
/// ```
impl std::str::FromStr for ConstraintFormulation {
    type Err = Error;

    fn from_str(text: &str) -> Result<ConstraintFormulation, Error> {
        let unknown = || {
            Error::InvalidArgument(format!(
                "no constraint formulation `{text}`: choose multipliers, augmented-lagrangian or \
                 augmented-lagrangian=PENALTY (a positive number)"
            ))
        };
        match text.split_once('=') {
            None if text == "multipliers" => Ok(ConstraintFormulation::Multipliers),
            None if text == "augmented-lagrangian" => Ok(ConstraintFormulation::augmented_lagrangian()),
            Some(("augmented-lagrangian", penalty)) => match penalty.trim().parse::<f64>() {
                Ok(penalty) if penalty.is_finite() && penalty > 0.0 => {
                    Ok(ConstraintFormulation::AugmentedLagrangian { penalty })
                }
                _ => Err(unknown()),
            },
            _ => Err(unknown()),
        }
    }
}

impl std::fmt::Display for ConstraintFormulation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ConstraintFormulation::Multipliers => f.write_str("multipliers"),
            // `{}` prints the shortest text that parses back to the same number.
            ConstraintFormulation::AugmentedLagrangian { penalty } => write!(f, "augmented-lagrangian={penalty}"),
        }
    }
}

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
    /// positive (the error norm divides by it where a component is zero).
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
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct IntegrationStats {
    /// The steps accepted.
    pub accepted_steps: usize,
    /// The steps rejected by the error control (or because a stage was not finite) and retried
    /// with a smaller step.
    pub rejected_steps: usize,
    /// The evaluations of the right-hand side (including those that difference a Jacobian
    /// that was not given).
    pub rhs_evaluations: usize,
    /// The evaluations of the Jacobian `∂F/∂x` (by the implicit method only).
    pub jacobian_evaluations: usize,
    /// The LU factorisations of the implicit method's iteration matrices.
    pub factorizations: usize,
    /// Where an automatic integration changed to the implicit method ([`Method::Automatic`]),
    /// or `None` if it did not (or the method was chosen).
    pub stiff_from: Option<f64>,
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
    let mut integrator = Integrator::new(rhs, t0, x0, t_end, tolerances, limits)?;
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
/// which must be non-decreasing (a grid from [`output_grid`], say), by [`Method::Automatic`].
/// The steps are the error control's alone, up to the last time, and each recorded state is
/// read from the continuous output of the step that covers its time: recording more often
/// costs no steps. `limits` bound the whole run, and `progress(t)` is called after every
/// accepted step (a progress bar's, or `|_| {}`).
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
    let end = times.last().copied().unwrap_or(t0);
    let mut integrator = Integrator::new(rhs, t0, x0, end, tolerances, limits)?;
    let mut states = Vec::with_capacity(times.len());
    states.push(x0);
    for &time in &times[1..] {
        states.push(integrator.advance_to(time, |t, _| progress(t))?);
    }
    Ok(Trajectory { times: times.to_vec(), states, statistics: integrator.stats() })
}

/// Checks that output times are non-empty, finite and non-decreasing, and returns the first.
pub(crate) fn check_output_times(times: &[f64]) -> Result<f64, Error> {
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
    /// The inputs, held constant, in the order of [`crate::model::Model::input_names`]
    /// (unless `input_table` is given).
    pub inputs: Vec<f64>,
    /// Inputs over time instead, one column per input in the same order: the integration
    /// stops and starts again at each of the table's times, where the inputs (or their rates)
    /// jump.
    pub input_table: Option<crate::inputs::InputTable>,
    /// The initial time.
    pub start: f64,
    /// The end time.
    pub end: f64,
    /// The spacing of the recorded times ([`output_grid`]).
    pub output_step: f64,
    /// The integrator's tolerances.
    pub tolerances: Tolerances,
    /// The integrator's method.
    pub method: Method,
    /// A condition that ends the simulation where it crosses zero, if any.
    pub stop_when: Option<StopCondition>,
    /// How a constrained model's equations are solved and kept to the constraints (ignored
    /// for an unconstrained one).
    pub constraints: ConstraintFormulation,
}

/// The function of a [`StopCondition`]: its value at the time, the state, the outputs
/// ([`crate::traits::Mechanical::OUTPUTS`]) and the inputs, in the orders of the model's names.
pub type StopFunction = dyn Fn(f64, &[f64], &[f64], &[f64]) -> f64 + Send + Sync;

/// A condition that ends a simulation: where its function changes sign (or becomes zero) the
/// run stops, the crossing located by bisection on the continuous output of the step that
/// passed it, and the point there is the last recorded ([`Simulation::stopped_at`]). A zero at
/// the start does not count.
///
/// ```
/// use lagrange_runtime::integrate::StopCondition;
/// // Stop when the first state entry reaches 1.
/// let reaches_one = StopCondition::new("x = 1", |_t, state, _outputs, _inputs| state[0] - 1.0);
/// assert_eq!(reaches_one.description(), "x = 1");
/// assert_eq!(reaches_one.value(0.0, &[0.25], &[], &[]), -0.75);
/// ```
#[derive(Clone)]
pub struct StopCondition {
    description: String,
    function: std::sync::Arc<StopFunction>,
}

impl StopCondition {
    /// A condition described by `description` (for reports), whose value is `function(t,
    /// state, outputs, inputs)`.
    pub fn new(
        description: &str,
        function: impl Fn(f64, &[f64], &[f64], &[f64]) -> f64 + Send + Sync + 'static,
    ) -> StopCondition {
        StopCondition { description: description.to_owned(), function: std::sync::Arc::new(function) }
    }

    /// What the condition says.
    pub fn description(&self) -> &str {
        &self.description
    }

    /// Its value at a point.
    pub fn value(&self, t: f64, state: &[f64], outputs: &[f64], inputs: &[f64]) -> f64 {
        (self.function)(t, state, outputs, inputs)
    }
}

impl std::fmt::Debug for StopCondition {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("StopCondition").field("description", &self.description).finish_non_exhaustive()
    }
}

impl PartialEq for StopCondition {
    /// Conditions are equal when they are the same function (and description).
    fn eq(&self, other: &StopCondition) -> bool {
        self.description == other.description && std::sync::Arc::ptr_eq(&self.function, &other.function)
    }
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
    /// Where the request's [`StopCondition`] ended the run (the last recorded time), or `None`.
    pub stopped_at: Option<f64>,
    /// The names of the model's outputs ([`crate::traits::Mechanical::OUTPUTS`]), if it declares
    /// any.
    pub output_names: Vec<&'static str>,
    /// The outputs at each recorded time, in the order of `output_names`.
    pub outputs: Vec<Vec<f64>>,
    /// For a constrained model, the names of its constraints ([`crate::traits::Constrained::CONSTRAINTS`]);
    /// empty for any other model.
    pub multiplier_names: Vec<&'static str>,
    /// For a constrained model, the multipliers λ at each recorded time, one per constraint in
    /// the order of `multiplier_names`, with `M q̈ = f + Cᵀ λ`: `Cᵀ λ` is the generalised force
    /// the constraints apply (a joint's reaction, a rolling contact's friction); empty rows for
    /// any other model.
    pub multipliers: Vec<Vec<f64>>,
    /// For a constrained model, the constraints whose rows repeat the others' at the start (an
    /// overconstrained mechanism): the motion is still determined, but their multipliers are
    /// not; these rows are dropped from the equations of motion and their multipliers are zero,
    /// the kept rows carrying the whole reaction. Empty when every constraint is independent
    /// there.
    pub redundant_constraints: Vec<&'static str>,
}

impl IntegrationStats {
    /// The work of `self` and then `other`, one run after the other.
    pub fn then(self, other: IntegrationStats) -> IntegrationStats {
        IntegrationStats {
            accepted_steps: self.accepted_steps + other.accepted_steps,
            rejected_steps: self.rejected_steps + other.rejected_steps,
            rhs_evaluations: self.rhs_evaluations + other.rhs_evaluations,
            jacobian_evaluations: self.jacobian_evaluations + other.jacobian_evaluations,
            factorizations: self.factorizations + other.factorizations,
            stiff_from: self.stiff_from.or(other.stiff_from),
        }
    }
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

/// The Jacobian `∂F/∂x` of a right-hand side, as [`Integrator::with_jacobian`] takes it.
pub type JacobianFn<'a, const N: usize, E> = dyn FnMut(f64, &SVector<f64, N>) -> Result<SMatrix<f64, N, N>, E> + 'a;

/// An integration in progress: `ẋ = rhs(t, x)` from a start towards an end time, advanced by
/// the caller one step at a time ([`Integrator::step`]) or to a target time
/// ([`Integrator::advance_to`]), with the state anywhere in the last step from its continuous
/// output ([`Integrator::interpolate`]). No step passes the end time, and the last lands on
/// it exactly.
///
/// `rhs` may fail with any error `E` that a runtime [`Error`] converts into (the runtime's own
/// functions use `Error` itself); its first error ends the step that met it, which is then
/// not taken, and is returned unchanged.
///
/// ```
/// use lagrange_runtime::integrate::{Integrator, Method, StepLimits, Tolerances};
/// use lagrange_runtime::nalgebra::{SMatrix, SVector};
/// use lagrange_runtime::Error;
/// // A stiff linear system: x₁ relaxes to x₀ = e^{−t} at the rate 10⁶.
/// let rhs = |_t: f64, x: &SVector<f64, 2>| Ok::<_, Error>(SVector::from([-x[0], 1e6 * (x[0] - x[1])]));
/// let jacobian = |_t: f64, _x: &SVector<f64, 2>| Ok(SMatrix::<f64, 2, 2>::new(-1.0, 0.0, 1e6, -1e6));
/// let tolerances = Tolerances::new(1e-8, 1e-10);
/// let mut run = Integrator::new(rhs, 0.0, SVector::from([1.0, 1.0]), 10.0, &tolerances, &StepLimits::default())?
///     .with_method(Method::Radau)
///     .with_jacobian(jacobian);
/// let halfway = run.advance_to(5.0, |_, _| {})?;
/// assert!((halfway[0] - (-5.0f64).exp()).abs() < 1e-8);
/// run.advance_to(10.0, |_, _| {})?;
/// // Some 220 steps; an explicit method would need three million (its stability bound is
/// // h < 3.3e-6).
/// assert!(run.stats().accepted_steps < 500);
/// # Ok::<(), Error>(())
/// ```
pub struct Integrator<'a, const N: usize, F, E> {
    /// The right-hand side `F(t, x)`.
    rhs: F,
    /// Its Jacobian, or `None` to difference it.
    jacobian: Option<Box<JacobianFn<'a, N, E>>>,
    /// The method asked for.
    method: Method,
    /// The method stepping now, or `None` before the first step and after the state was reset.
    stepper: Option<Box<dyn Stepper<N>>>,
    /// Whether the stepper is the implicit one.
    implicit: bool,
    /// `+1` forwards, `−1` backwards: the methods integrate in `τ = direction · t`, forwards.
    direction: f64,
    /// The time and state after the last accepted step.
    t: f64,
    x: SVector<f64, N>,
    /// The time of the step before, where the continuous output of the last step starts.
    t_previous: f64,
    /// The end time, which no step passes.
    end: f64,
    /// The size of the next step to try, or `None` to let the method choose the first.
    next_step: Option<f64>,
    /// The explicit steps accepted, and the stiffness checks in a row that found the last
    /// step stability-limited ([`Method::Automatic`]).
    explicit_steps: usize,
    stiff_checks: usize,
    tolerances: Tolerances,
    limits: StepLimits,
    stats: IntegrationStats,
    _error: PhantomData<fn() -> E>,
}

impl<'a, const N: usize, F, E> Integrator<'a, N, F, E>
where
    F: FnMut(f64, &SVector<f64, N>) -> Result<SVector<f64, N>, E>,
    E: From<Error>,
{
    /// Checks the arguments and evaluates the derivative at the initial point; the run goes
    /// from `t0` to `end` (forwards or backwards) by [`Method::Automatic`], differencing the
    /// Jacobian where it needs one, until [`Integrator::with_method`] and
    /// [`Integrator::with_jacobian`] say otherwise.
    ///
    /// # Errors
    ///
    /// [`Error::InvalidArgument`] for tolerances or limits out of their domain,
    /// [`Error::NonFinite`] if `t0`, `end` or `x0` is NaN or infinite,
    /// [`Error::NonFiniteDerivative`] if the derivative there is, and any error of `rhs`.
    pub fn new(
        mut rhs: F,
        t0: f64,
        x0: SVector<f64, N>,
        end: f64,
        tolerances: &Tolerances,
        limits: &StepLimits,
    ) -> Result<Self, E> {
        tolerances.validate()?;
        limits.validate()?;
        if !t0.is_finite() {
            return Err(Error::NonFinite { what: "the initial time" }.into());
        }
        if !end.is_finite() {
            return Err(Error::NonFinite { what: "the end time" }.into());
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
            jacobian: None,
            method: Method::default(),
            stepper: None,
            implicit: false,
            direction: if end < t0 { -1.0 } else { 1.0 },
            t: t0,
            x: x0,
            t_previous: t0,
            end,
            next_step: limits.initial_step,
            explicit_steps: 0,
            stiff_checks: 0,
            tolerances: *tolerances,
            limits: *limits,
            stats: IntegrationStats { rhs_evaluations: 1, ..IntegrationStats::default() },
            _error: PhantomData,
        })
    }

    /// The run with `method` from its current point on.
    pub fn with_method(mut self, method: Method) -> Self {
        self.method = method;
        self.stepper = None;
        self
    }

    /// The run with the exact Jacobian `∂F/∂x` at `(t, x)`, which the implicit method uses
    /// instead of differencing `rhs` (one evaluation per component each time).
    pub fn with_jacobian(
        mut self,
        jacobian: impl FnMut(f64, &SVector<f64, N>) -> Result<SMatrix<f64, N, N>, E> + 'a,
    ) -> Self {
        self.jacobian = Some(Box::new(jacobian));
        self
    }

    /// The time of the last accepted step (at first, the start).
    pub fn time(&self) -> f64 {
        self.t
    }

    /// The state at [`Integrator::time`].
    pub fn state(&self) -> &SVector<f64, N> {
        &self.x
    }

    /// The end time, where the last step lands.
    pub fn end(&self) -> f64 {
        self.end
    }

    /// Whether the run has reached its end time.
    pub fn finished(&self) -> bool {
        self.t == self.end
    }

    /// The work done so far.
    pub fn stats(&self) -> IntegrationStats {
        self.stats
    }

    /// The size of the next step the method would try (for a run that goes on from here with
    /// [`StepLimits::initial_step`]), or `None` before the first step.
    pub fn next_step(&self) -> Option<f64> {
        self.stepper.as_ref().map(|stepper| stepper.step_size()).or(self.next_step)
    }

    /// Replaces the current state (with a projection onto constraints, say), keeping the time,
    /// the step size the next step starts with, and the work done, which counts against the
    /// same step budget; the method starts afresh from the new state (its continuous output
    /// then covers no interval until the next step).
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
        self.restart();
        self.x = x;
        self.t_previous = self.t;
        Ok(())
    }

    /// The state at `t`, between the last two accepted steps' times (the last step's
    /// continuous output, of the method's order), or exactly the state of either.
    ///
    /// # Errors
    ///
    /// [`Error::InvalidArgument`] if `t` is outside the last step.
    pub fn interpolate(&mut self, t: f64) -> Result<SVector<f64, N>, E> {
        if t == self.t {
            return Ok(self.x);
        }
        let (low, high) = if self.t_previous <= self.t { (self.t_previous, self.t) } else { (self.t, self.t_previous) };
        if !(low..=high).contains(&t) {
            return Err(Error::InvalidArgument(format!(
                "t = {t} is outside the last step, [{low}, {high}]: the state there is not known"
            ))
            .into());
        }
        let Some(stepper) = self.stepper.as_mut() else {
            // The state was reset at `t` and no step has been taken since.
            return Ok(self.x);
        };
        let (tau_low, tau_high) = (stepper.previous_time(), stepper.time());
        let tau = (self.direction * t).clamp(tau_low.min(tau_high), tau_high.max(tau_low));
        stepper.interpolate(tau).map_err(|error| method_error(error, t, false).into())
    }

    /// Takes one accepted step towards the end time (retrying rejected ones with smaller steps)
    /// and returns whether it took one: `false` once the end time is reached.
    ///
    /// # Errors
    ///
    /// As [`integrate`]. After an error the integrator stays at its last accepted step.
    pub fn step(&mut self) -> Result<bool, E> {
        if self.t == self.end {
            return Ok(false);
        }
        if N == 0 {
            // Nothing to integrate (and an error norm over no components is NaN).
            self.t_previous = self.t;
            self.t = self.end;
            return Ok(true);
        }
        let tau_end = self.direction * self.end;
        let mut non_finite = false;
        loop {
            let used = self.stats.accepted_steps + self.stats.rejected_steps;
            if used >= self.limits.max_steps {
                return Err(self.gave_up(non_finite));
            }
            if self.stepper.is_none() {
                self.start()?;
            }
            let Some(stepper) = self.stepper.as_mut() else { unreachable!("started above") };
            let tau = stepper.time();
            let remaining = tau_end - tau;
            let step = stepper.step_size();
            if !(step.is_finite() && step > 0.0) || step <= LANDING_UNITS * f64::EPSILON * tau.abs().max(tau_end.abs())
            {
                return Err(self.gave_up(non_finite));
            }
            let landing = step >= remaining;
            let attempted = if landing { remaining } else { step };
            if landing {
                stepper.set_step_size(remaining);
            }
            let mut problem = Problem::new(&mut self.rhs, self.jacobian.as_deref_mut(), self.direction);
            let outcome = stepper.step(&problem);
            self.stats.rhs_evaluations += problem.evaluations.get();
            self.stats.jacobian_evaluations += problem.jacobian_evaluations.get();
            let stage_not_finite = problem.non_finite.get();
            non_finite |= stage_not_finite;
            let failure = problem.failure.get_mut().take();
            drop(problem);
            if let Some(failure) = failure {
                // The step that met the failure is not taken: the method starts again from the
                // last accepted step if the caller goes on.
                self.restart();
                return Err(failure);
            }
            if stage_not_finite {
                // Whatever the method made of a NaN or infinite stage (an error norm that skips
                // NaN may accept it), the step is rejected: the method starts again from the
                // last accepted step with a fifth of the step.
                self.stats.rejected_steps += 1;
                self.next_step = Some(attempted * NON_FINITE_STEP_FACTOR);
                self.stepper = None;
                continue;
            }
            let Some(stepper) = self.stepper.as_mut() else { unreachable!("started above") };
            match outcome {
                Ok(work) => self.stats.factorizations += work.decompositions,
                Err(error) => {
                    let t = self.t;
                    self.restart();
                    return Err(method_error(error, t, non_finite).into());
                }
            }
            if matches!(stepper.status(), Status::RejectedStep) || stepper.time() == tau {
                self.stats.rejected_steps += 1;
                continue;
            }
            let x = *stepper.state();
            if !all_finite(&x) {
                // Not expected: a stage that is not finite makes the error estimate NaN.
                self.restart();
                return Err(Error::NonFiniteDerivative { t: self.t }.into());
            }
            self.stats.accepted_steps += 1;
            let reached = stepper.time();
            let landed =
                landing || (tau_end - reached).abs() <= LANDING_UNITS * f64::EPSILON * tau_end.abs().max(reached.abs());
            self.t_previous = self.t;
            self.t = if landed { self.end } else { self.direction * reached };
            self.x = x;
            self.next_step = Some(stepper.step_size());
            if self.method == Method::Automatic && !self.implicit {
                self.check_stiffness()?;
            }
            return Ok(true);
        }
    }

    /// Integrates until `target` is reached (forwards or backwards, up to the end time),
    /// calling `observe(t, x)` after every accepted step, and returns the state at exactly
    /// `target`: the continuous output of the step that covers it. The steps go on from the
    /// last one taken, which may lie beyond `target`: recording states at many targets costs
    /// no more steps than integrating to the last.
    ///
    /// # Errors
    ///
    /// [`Error::NonFinite`] if `target` is NaN or infinite, [`Error::InvalidArgument`] if it
    /// is beyond the end time or before the last step, and as [`integrate`]. After an error
    /// the integrator stays at its last accepted step.
    pub fn advance_to(
        &mut self,
        target: f64,
        mut observe: impl FnMut(f64, &SVector<f64, N>),
    ) -> Result<SVector<f64, N>, E> {
        if !target.is_finite() {
            return Err(Error::NonFinite { what: "the target time" }.into());
        }
        let direction = self.direction;
        let along = move |time: f64| direction * time;
        if along(target) > along(self.end) {
            return Err(Error::InvalidArgument(format!(
                "the target time {target} is beyond the end time {} of the integration",
                self.end
            ))
            .into());
        }
        if along(target) < along(self.t_previous) {
            return Err(Error::InvalidArgument(format!(
                "the target time {target} is before the last step, which started at {}",
                self.t_previous
            ))
            .into());
        }
        while along(self.t) < along(target) {
            self.step()?;
            observe(self.t, &self.x);
        }
        self.interpolate(target)
    }

    /// [`Method::Automatic`]'s test, after an accepted explicit step: every
    /// [`STIFFNESS_CHECK_INTERVAL`] steps, whether `h·ρ(J)` exceeds [`STIFFNESS_THRESHOLD`]; the
    /// second time in a row the implicit method takes over from the current point.
    fn check_stiffness(&mut self) -> Result<(), E> {
        self.explicit_steps += 1;
        if !self.explicit_steps.is_multiple_of(STIFFNESS_CHECK_INTERVAL) {
            return Ok(());
        }
        let step = (self.t - self.t_previous).abs();
        let problem = Problem::new(&mut self.rhs, self.jacobian.as_deref_mut(), self.direction);
        let jacobian = problem.jacobian_at(self.direction * self.t, &self.x);
        self.stats.rhs_evaluations += problem.evaluations.get();
        self.stats.jacobian_evaluations += problem.jacobian_evaluations.get();
        if let Some(failure) = problem.failure.into_inner() {
            return Err(failure);
        }
        let stiff = jacobian.is_some_and(|jacobian| step * spectral_radius(&jacobian) > STIFFNESS_THRESHOLD);
        self.stiff_checks = if stiff { self.stiff_checks + 1 } else { 0 };
        if self.stiff_checks >= 2 {
            self.stats.stiff_from = Some(self.t);
            self.restart();
            self.implicit = true;
        }
        Ok(())
    }

    /// Integrates until `event(t, x)` changes sign (or becomes zero), calling `observe(t, x)`
    /// after every accepted step, and returns where: the time located by bisection on the
    /// continuous output of the step that covers it (to the resolution of the time), and the
    /// state there. `None` if the end time is reached first. A zero of `event` at the current
    /// point does not count (a run may start on the surface); two crossings within one step
    /// cancel, so an event that must not be missed bounds the step ([`StepLimits::max_step`]).
    /// The integrator stays at the step that covers the crossing: [`Integrator::set_state`]
    /// there (an impact's new velocity, say) or go on.
    ///
    /// ```
    /// use lagrange_runtime::integrate::{Integrator, StepLimits, Tolerances};
    /// use lagrange_runtime::nalgebra::SVector;
    /// use lagrange_runtime::Error;
    /// // A ball thrown up at 10 m/s under g = 9.81 lands at t = 2·10/9.81.
    /// let fall = |_t: f64, x: &SVector<f64, 2>| Ok::<_, Error>(SVector::from([x[1], -9.81]));
    /// let tolerances = Tolerances::new(1e-10, 1e-12);
    /// let mut run = Integrator::new(fall, 0.0, SVector::from([0.0, 10.0]), 10.0, &tolerances, &StepLimits::default())?;
    /// let (t, x) = run.advance_until(|_t, x| x[0], |_, _| {})?.expect("it lands");
    /// assert!((t - 20.0 / 9.81).abs() < 1e-10, "{t}");
    /// assert!((x[1] + 10.0).abs() < 1e-9);
    /// # Ok::<(), Error>(())
    /// ```
    ///
    /// # Errors
    ///
    /// [`Error::NonFinite`] if `event` is NaN or infinite somewhere it is evaluated, and as
    /// [`integrate`].
    pub fn advance_until(
        &mut self,
        mut event: impl FnMut(f64, &SVector<f64, N>) -> f64,
        mut observe: impl FnMut(f64, &SVector<f64, N>),
    ) -> Result<Option<(f64, SVector<f64, N>)>, E> {
        let mut checked = |t: f64, x: &SVector<f64, N>| {
            let value = event(t, x);
            if value.is_finite() {
                Ok(value)
            } else {
                Err(E::from(Error::NonFinite { what: "the event function" }))
            }
        };
        let mut before = checked(self.t, &self.x)?;
        while self.step()? {
            observe(self.t, &self.x);
            let now = checked(self.t, &self.x)?;
            if before != 0.0 && (now == 0.0 || now.signum() != before.signum()) {
                return self.crossing_in_last_step(&mut checked, before).map(Some);
            }
            before = now;
        }
        Ok(None)
    }

    /// Where `event` crosses zero in the last step, given its value `before` (not zero) at the
    /// step's start and a value of the other sign (or zero) at its end: bisection on the
    /// step's continuous output, to the resolution of the time. `event` returns its value, or
    /// an error that ends the search.
    ///
    /// # Errors
    ///
    /// Those of `event`, and [`Error::InvalidArgument`] if no step has been taken since the
    /// start or the last [`Integrator::set_state`].
    pub fn crossing_in_last_step(
        &mut self,
        mut event: impl FnMut(f64, &SVector<f64, N>) -> Result<f64, E>,
        before: f64,
    ) -> Result<(f64, SVector<f64, N>), E> {
        let (mut low, mut high) = (self.t_previous, self.t);
        if low == high {
            return Err(Error::InvalidArgument("no step was taken: there is nothing to search".to_owned()).into());
        }
        if event(self.t, &self.x)? == 0.0 {
            return Ok((self.t, self.x));
        }
        for _ in 0..EVENT_BISECTIONS {
            let middle = 0.5 * (low + high);
            if middle == low || middle == high {
                break;
            }
            let state = self.interpolate(middle)?;
            let value = event(middle, &state)?;
            if value == 0.0 {
                return Ok((middle, state));
            } else if value.signum() == before.signum() {
                low = middle;
            } else {
                high = middle;
            }
        }
        Ok((high, self.interpolate(high)?))
    }

    /// Builds the stepper of the current method at the current point.
    fn start(&mut self) -> Result<(), E> {
        if self.method == Method::Radau {
            self.implicit = true;
        }
        let tau = self.direction * self.t;
        let tau_end = self.direction * self.end;
        let step = self.next_step.map(|step| step.min(self.limits.max_step).min(tau_end - tau));
        let limits = self.limits;
        // The two methods' builders have the same setters, but no trait in common.
        macro_rules! configured {
            ($method:expr, $absolute:expr) => {{
                let mut method = $method.atol($absolute).max_steps(usize::MAX).max_rejects(usize::MAX);
                if limits.max_step.is_finite() {
                    method = method.h_max(limits.max_step);
                }
                if let Some(step) = step {
                    method = method.h0(step);
                }
                Box::new(method)
            }};
        }
        let mut stepper: Box<dyn Stepper<N>> = if self.implicit {
            let (relative, absolute) = radau_tolerances(self.tolerances);
            // One tolerance per component: `differential-equations` 0.7 rescales a scalar one
            // once per component, N times over, which drives it towards 1e-3 whatever was asked
            // (eight states: 1e-8 became 6e-4, and A05's error stayed 4e-5 m from 1e-6 to 1e-10).
            configured!(
                ImplicitRungeKutta::<Ordinary, Radau, f64, SVector<f64, N>, 5, 3, 3>::radau5().rtol([relative; N]),
                [absolute; N]
            )
        } else {
            configured!(
                ExplicitRungeKutta::<Ordinary, Adaptive, f64, SVector<f64, N>, 6, 9, 10>::rkv655e()
                    .rtol(self.tolerances.relative),
                self.tolerances.absolute
            )
        };
        let mut problem = Problem::new(&mut self.rhs, self.jacobian.as_deref_mut(), self.direction);
        let outcome = stepper.init(&problem, tau, tau_end, &self.x);
        self.stats.rhs_evaluations += problem.evaluations.get();
        let non_finite = problem.non_finite.get();
        if let Some(failure) = problem.failure.get_mut().take() {
            return Err(failure);
        }
        if let Err(error) = outcome {
            return Err(method_error(error, self.t, non_finite).into());
        }
        self.stepper = Some(stepper);
        Ok(())
    }

    /// Forgets the stepper, so that the next step starts the method afresh from the current
    /// point with the step size reached.
    fn restart(&mut self) {
        if let Some(stepper) = &self.stepper {
            let step = stepper.step_size();
            if step.is_finite() && step > 0.0 {
                self.next_step = Some(step);
            }
        }
        self.stepper = None;
    }

    /// The error of a run whose steps became too small or too many: a right-hand side that was
    /// NaN or infinite since the last accepted step, or the step size itself.
    fn gave_up(&mut self, non_finite: bool) -> E {
        let t = self.t;
        self.restart();
        if non_finite { Error::NonFiniteDerivative { t } } else { Error::StepSizeTooSmall { t } }.into()
    }
}

/// Enough halvings of a step to reach the resolution of any time in it.
const EVENT_BISECTIONS: usize = 200;

/// The factor by which a step that met a stage that is not finite is shortened.
const NON_FINITE_STEP_FACTOR: f64 = 0.2;

/// The smallest relative tolerance given to RADAU5, which requires one above ten units of
/// rounding: its steps then keep `0.1 · (1e-14)^(2/3) ≈ 4.6e-11`.
const RADAU_SMALLEST_RELATIVE: f64 = 1e-14;

/// The tolerances to give RADAU5 so that its steps keep `tolerances`, as the explicit method's
/// do ([`Tolerances`]). Following Hairer and Wanner's code, it rescales a relative tolerance `r`
/// to `0.1 · r^(2/3)` (and the absolute one with it, keeping their ratio) before comparing its
/// error estimate with it, meaning its global error to come out near `r`; over a long
/// oscillation it does not (A01 of the IFToMM benchmarks, 2000 s asked at 1e-10: 1.3e-2 m, where
/// the explicit method is within 1.2e-7). Given the inverse, `(10 r)^(3/2)`, it keeps `r`;
/// below the image of [`RADAU_SMALLEST_RELATIVE`] it keeps that.
fn radau_tolerances(tolerances: Tolerances) -> (f64, f64) {
    let relative = (10.0 * tolerances.relative).powf(1.5).max(RADAU_SMALLEST_RELATIVE);
    let kept = 0.1 * relative.powf(2.0 / 3.0);
    (relative, tolerances.absolute * relative / kept)
}

/// A runtime error for a method's.
fn method_error(
    error: MethodError<f64, impl differential_equations::traits::State<f64>>,
    t: f64,
    non_finite: bool,
) -> Error {
    match error {
        MethodError::BadInput { msg } => Error::InvalidArgument(msg),
        MethodError::LinearAlgebra { .. } if !non_finite => Error::SingularMatrix,
        MethodError::OutOfBounds { t_interp, t_prev, t_curr } => {
            Error::InvalidArgument(format!("the time {t_interp} is outside the last step [{t_prev}, {t_curr}]"))
        }
        _ if non_finite => Error::NonFiniteDerivative { t },
        _ => Error::StepSizeTooSmall { t },
    }
}

/// An estimate of the spectral radius of `matrix`: the geometric mean growth of a vector under
/// its last 16 of 32 power iterations (which converges for a complex dominant pair too).
fn spectral_radius<const N: usize>(matrix: &SMatrix<f64, N, N>) -> f64 {
    // Unequal components, so that the start is not orthogonal to a dominant eigenvector of a
    // symmetric pattern.
    let mut vector = SVector::<f64, N>::from_fn(|i, _| 1.0 + i as f64 / N as f64);
    vector.normalize_mut();
    let mut log_growth = 0.0;
    for iteration in 0..32 {
        let next = matrix * vector;
        let norm = next.norm();
        if !(norm.is_finite() && norm > 0.0) {
            return if norm.is_finite() { 0.0 } else { f64::INFINITY };
        }
        if iteration >= 16 {
            log_growth += norm.ln();
        }
        vector = next / norm;
    }
    (log_growth / 16.0).exp()
}

/// One of the `differential-equations` crate's steppers, on the runtime's fixed-size states.
trait Stepper<const N: usize> {
    fn init(
        &mut self,
        problem: &dyn ODE<f64, SVector<f64, N>>,
        t0: f64,
        tf: f64,
        x0: &SVector<f64, N>,
    ) -> Result<(), MethodError<f64, SVector<f64, N>>>;
    fn step(
        &mut self,
        problem: &dyn ODE<f64, SVector<f64, N>>,
    ) -> Result<differential_equations::stats::Evals, MethodError<f64, SVector<f64, N>>>;
    fn time(&self) -> f64;
    fn previous_time(&self) -> f64;
    fn state(&self) -> &SVector<f64, N>;
    fn step_size(&self) -> f64;
    fn set_step_size(&mut self, step: f64);
    fn status(&self) -> &Status<f64, SVector<f64, N>>;
    fn interpolate(&mut self, t: f64) -> Result<SVector<f64, N>, MethodError<f64, SVector<f64, N>>>;
}

impl<const N: usize, S> Stepper<N> for S
where
    S: OrdinaryNumericalMethod<f64, SVector<f64, N>> + Interpolation<f64, SVector<f64, N>>,
{
    fn init(
        &mut self,
        problem: &dyn ODE<f64, SVector<f64, N>>,
        t0: f64,
        tf: f64,
        x0: &SVector<f64, N>,
    ) -> Result<(), MethodError<f64, SVector<f64, N>>> {
        OrdinaryNumericalMethod::init(self, problem, t0, tf, x0).map(|_| ())
    }
    fn step(
        &mut self,
        problem: &dyn ODE<f64, SVector<f64, N>>,
    ) -> Result<differential_equations::stats::Evals, MethodError<f64, SVector<f64, N>>> {
        OrdinaryNumericalMethod::step(self, problem)
    }
    fn time(&self) -> f64 {
        self.t()
    }
    fn previous_time(&self) -> f64 {
        self.t_prev()
    }
    fn state(&self) -> &SVector<f64, N> {
        self.y()
    }
    fn step_size(&self) -> f64 {
        self.h()
    }
    fn set_step_size(&mut self, step: f64) {
        self.set_h(step);
    }
    fn status(&self) -> &Status<f64, SVector<f64, N>> {
        OrdinaryNumericalMethod::status(self)
    }
    fn interpolate(&mut self, t: f64) -> Result<SVector<f64, N>, MethodError<f64, SVector<f64, N>>> {
        Interpolation::interpolate(self, t)
    }
}

/// The right-hand side as the methods see it, in `τ = direction · t`: calls the fallible
/// right-hand side, keeps its first failure, hands NaN to the method for a stage that is not
/// finite, and counts.
struct Problem<'p, 'a, const N: usize, F, E> {
    /// `ODE::diff` takes `&self`, and the right-hand side is `FnMut`.
    rhs: RefCell<&'p mut F>,
    jacobian: RefCell<Option<&'p mut JacobianFn<'a, N, E>>>,
    direction: f64,
    /// The first error of the right-hand side or the Jacobian. Once it is set neither is called
    /// again: the stages are zero, and the step is discarded.
    failure: RefCell<Option<E>>,
    evaluations: Cell<usize>,
    jacobian_evaluations: Cell<usize>,
    /// Whether a stage was not finite.
    non_finite: Cell<bool>,
}

impl<'p, 'a, const N: usize, F, E> Problem<'p, 'a, N, F, E>
where
    F: FnMut(f64, &SVector<f64, N>) -> Result<SVector<f64, N>, E>,
{
    fn new(rhs: &'p mut F, jacobian: Option<&'p mut JacobianFn<'a, N, E>>, direction: f64) -> Self {
        Problem {
            rhs: RefCell::new(rhs),
            jacobian: RefCell::new(jacobian),
            direction,
            failure: RefCell::new(None),
            evaluations: Cell::new(0),
            jacobian_evaluations: Cell::new(0),
            non_finite: Cell::new(false),
        }
    }

    /// `direction · F(direction · τ, x)`, or `None` (NaN stages, or a failure kept).
    fn derivative(&self, tau: f64, x: &SVector<f64, N>) -> Option<SVector<f64, N>> {
        if self.failure.borrow().is_some() {
            return None;
        }
        if !(tau.is_finite() && all_finite(x)) {
            self.non_finite.set(true);
            return None;
        }
        self.evaluations.set(self.evaluations.get() + 1);
        let result = (self.rhs.borrow_mut())(self.direction * tau, x);
        match result {
            Ok(derivative) if all_finite(&derivative) => Some(derivative * self.direction),
            Ok(_) => {
                self.non_finite.set(true);
                None
            }
            Err(error) => {
                *self.failure.borrow_mut() = Some(error);
                None
            }
        }
    }
}

impl<const N: usize, F, E> ODE<f64, SVector<f64, N>> for Problem<'_, '_, N, F, E>
where
    F: FnMut(f64, &SVector<f64, N>) -> Result<SVector<f64, N>, E>,
{
    fn diff(&self, tau: f64, x: &SVector<f64, N>, dx: &mut SVector<f64, N>) {
        match self.derivative(tau, x) {
            Some(derivative) => *dx = derivative,
            None if self.failure.borrow().is_some() => dx.fill(0.0),
            None => dx.fill(f64::NAN),
        }
    }

    fn jacobian(&self, tau: f64, x: &SVector<f64, N>, matrix: &mut Matrix<f64>) {
        let value = self.jacobian_at(tau, x);
        for row in 0..N {
            for column in 0..N {
                matrix[(row, column)] = value.map_or(f64::NAN, |value| value[(row, column)]);
            }
        }
    }
}

impl<const N: usize, F, E> Problem<'_, '_, N, F, E>
where
    F: FnMut(f64, &SVector<f64, N>) -> Result<SVector<f64, N>, E>,
{
    /// `∂(direction · F)/∂x` at `(direction · τ, x)`: the given Jacobian, or differences; `None`
    /// where it is not finite or a failure is kept.
    fn jacobian_at(&self, tau: f64, x: &SVector<f64, N>) -> Option<SMatrix<f64, N, N>> {
        if self.failure.borrow().is_some() {
            return None;
        }
        let exact = self.jacobian.borrow_mut().as_mut().map(|jacobian| {
            self.jacobian_evaluations.set(self.jacobian_evaluations.get() + 1);
            jacobian(self.direction * tau, x)
        });
        let value = match exact {
            Some(Ok(jacobian)) => Some(jacobian * self.direction),
            Some(Err(error)) => {
                self.failure.borrow_mut().get_or_insert(error);
                None
            }
            None => self.differenced_jacobian(tau, x),
        };
        let value = value.filter(|value| value.iter().all(|entry| entry.is_finite()));
        if value.is_none() && self.failure.borrow().is_none() {
            self.non_finite.set(true);
        }
        value
    }

    /// Forward differences of the right-hand side, each component displaced by
    /// `√ε · max(|xⱼ|, 1)` (the implicit method needs the Jacobian only to converge).
    fn differenced_jacobian(&self, tau: f64, x: &SVector<f64, N>) -> Option<SMatrix<f64, N, N>> {
        let at = self.derivative(tau, x)?;
        let mut jacobian = SMatrix::<f64, N, N>::zeros();
        for column in 0..N {
            let displacement = f64::EPSILON.sqrt() * x[column].abs().max(1.0);
            let mut displaced = *x;
            displaced[column] += displacement;
            let derivative = self.derivative(tau, &displaced)?;
            jacobian.set_column(column, &((derivative - at) / displacement));
        }
        Some(jacobian)
    }
}
