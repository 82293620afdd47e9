//! Adaptive, error-controlled integration of `ẋ = F(t, x)` by the Dormand–Prince 5(4) method,
//! for plain closures and for [`StateSpace`] systems.
//!
//! The fifth-order solution is propagated (local extrapolation) and the embedded fourth-order
//! solution gives the error estimate. The step size follows the standard controller
//! `h ← h · clamp(0.9 · err^{-1/5}, 0.2, 10)`, with no growth right after a rejected step. The
//! last stage of an accepted step is the first of the next ("first same as last"), so an
//! accepted step costs six evaluations of the right-hand side. States live in `SVector`s on the
//! stack: stepping allocates nothing.

use nalgebra::SVector;

use crate::{Error, StateSpace};

/// The safety factor of the step-size controller.
const SAFETY_FACTOR: f64 = 0.9;
/// The largest factor by which the step may grow after an accepted step.
const MAX_GROWTH: f64 = 10.0;
/// The smallest factor by which the step may shrink after a rejected step.
const MAX_SHRINK: f64 = 0.2;
/// The factor by which the step shrinks when a stage evaluates to NaN or infinity.
const NON_FINITE_SHRINK: f64 = 0.25;
/// A step is stretched to land on the end of the interval when it would otherwise stop short
/// by less than this fraction of itself, so that no sliver of a step is left.
const LANDING_STRETCH: f64 = 0.01;
/// The step size may not fall below this many units of rounding of the current time.
const TIME_RESOLUTION_UNITS: f64 = 16.0;

/// The Dormand–Prince nodes `cᵢ`.
const NODES: [f64; 7] = [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];
/// The Dormand–Prince coupling coefficients `aᵢⱼ` of stages 2 to 6 (the seventh stage's row is
/// the fifth-order weights).
const COUPLING: [[f64; 5]; 5] = [
    [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0],
    [19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0, 0.0],
    [9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0],
];
/// The fifth-order weights `bᵢ` of stages 1 to 6 (the seventh stage's weight is zero).
const FIFTH_ORDER_WEIGHTS: [f64; 6] = [35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0];
/// The differences `bᵢ − b̂ᵢ` between the fifth- and fourth-order weights of stages 1 to 7,
/// which give the local error estimate.
const ERROR_WEIGHTS: [f64; 7] =
    [71.0 / 57600.0, 0.0, -71.0 / 16695.0, 71.0 / 1920.0, -17253.0 / 339200.0, 22.0 / 525.0, -1.0 / 40.0];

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

    /// Checks that both parts are finite and non-negative and that at least one is positive.
    fn validate(&self) -> Result<(), Error> {
        let valid = |value: f64| value.is_finite() && value >= 0.0;
        if !valid(self.relative) || !valid(self.absolute) {
            return Err(Error::InvalidArgument(format!(
                "tolerances must be finite and non-negative, got relative {} and absolute {}",
                self.relative, self.absolute
            )));
        }
        if self.relative == 0.0 && self.absolute == 0.0 {
            return Err(Error::InvalidArgument("the relative and absolute tolerances are both zero".to_owned()));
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
    /// The smallest step size the error control may choose; it gives up with
    /// [`Error::StepSizeTooSmall`] below it. Whatever this is, the step never falls below a
    /// few units of rounding of the current time.
    pub min_step: f64,
    /// The largest step size, or infinity for none.
    pub max_step: f64,
    /// The first step size, or `None` to choose it from the problem (Hairer's heuristic).
    pub initial_step: Option<f64>,
}

impl Default for StepLimits {
    /// A million steps, no minimum step but the time resolution, no maximum step, and an
    /// automatic first step.
    fn default() -> StepLimits {
        StepLimits { max_steps: 1_000_000, min_step: 0.0, max_step: f64::INFINITY, initial_step: None }
    }
}

impl StepLimits {
    /// Checks that every limit is in its domain.
    fn validate(&self) -> Result<(), Error> {
        if self.max_steps == 0 {
            return Err(Error::InvalidArgument("max_steps must be positive".to_owned()));
        }
        if !(self.min_step.is_finite() && self.min_step >= 0.0) {
            return Err(Error::InvalidArgument(format!(
                "min_step must be finite and non-negative, got {}",
                self.min_step
            )));
        }
        if self.max_step.is_nan() || self.max_step <= 0.0 || self.max_step < self.min_step {
            return Err(Error::InvalidArgument(format!(
                "max_step must be positive and at least min_step, got {}",
                self.max_step
            )));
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
/// exactly on `t_end`, with the default [`StepLimits`].
///
/// `observe(t, x)` is called at `t0` and after every accepted step, the last call at exactly
/// `t_end`.
///
/// # Errors
///
/// [`Error::NonFinite`] if a time or `x0` is NaN or infinite; [`Error::NonFiniteDerivative`] if
/// the derivative at `x0` is, or if stages keep evaluating to NaN or infinity (or the new state
/// overflows) as the step shrinks to its minimum; [`Error::InvalidArgument`] for invalid
/// tolerances; [`Error::StepSizeTooSmall`] if the error control needs a step below the minimum or
/// more steps than the limit allows (a singularity, a finite-time blow-up, or a very stiff
/// system); and any error `rhs` returns. A stage that evaluates to NaN or infinity does not by
/// itself end the integration: the step is retried with a quarter of the size, which steps
/// around a right-hand side undefined only beyond the solution (the square root of an
/// overshoot, say). No accepted state is ever NaN or infinite.
pub fn integrate<const N: usize, F>(
    rhs: F,
    t0: f64,
    x0: SVector<f64, N>,
    t_end: f64,
    tolerances: &Tolerances,
    observe: impl FnMut(f64, &SVector<f64, N>),
) -> Result<IntegrationStats, Error>
where
    F: FnMut(f64, &SVector<f64, N>) -> Result<SVector<f64, N>, Error>,
{
    integrate_with_limits(rhs, t0, x0, t_end, tolerances, &StepLimits::default(), observe)
}

/// [`integrate`] with explicit step limits.
///
/// # Errors
///
/// As [`integrate`], and [`Error::InvalidArgument`] for limits out of their domain.
pub fn integrate_with_limits<const N: usize, F>(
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
    let mut stepper = Stepper::new(rhs, t0, x0, tolerances, limits)?;
    observe(t0, &x0);
    stepper.advance_to(t_end, &mut observe)?;
    Ok(stepper.stats)
}

/// Integrates `ẋ = rhs(t, x)` from `x0` at `times[0]` and returns the state at each of `times`,
/// which must be non-decreasing. The integration runs segment by segment, landing exactly on
/// each requested time, and carries its step size from one segment to the next.
///
/// # Errors
///
/// [`Error::InvalidArgument`] if `times` is empty or decreases somewhere, and otherwise as
/// [`integrate_with_limits`].
pub fn integrate_at<const N: usize, F>(
    rhs: F,
    x0: SVector<f64, N>,
    times: &[f64],
    tolerances: &Tolerances,
    limits: &StepLimits,
) -> Result<Vec<SVector<f64, N>>, Error>
where
    F: FnMut(f64, &SVector<f64, N>) -> Result<SVector<f64, N>, Error>,
{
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
    let mut stepper = Stepper::new(rhs, t0, x0, tolerances, limits)?;
    let mut states = Vec::with_capacity(times.len());
    states.push(x0);
    for &time in &times[1..] {
        stepper.advance_to(time, &mut |_, _| {})?;
        states.push(stepper.x);
    }
    Ok(states)
}

/// Simulates a [`StateSpace`] system under a constant input `u` from `(t0, x0)` to `t_end`, and
/// returns the times and states of the initial point and of every accepted step, the last at
/// exactly `t_end`.
///
/// # Errors
///
/// As [`integrate`], and [`Error::NonFinite`] if an entry of `u` is NaN or infinite.
pub fn simulate<const NX: usize, const NU: usize>(
    system: &impl StateSpace<NX, NU>,
    u: &SVector<f64, NU>,
    t0: f64,
    x0: SVector<f64, NX>,
    t_end: f64,
    tolerances: &Tolerances,
) -> Result<(Vec<f64>, Vec<SVector<f64, NX>>), Error> {
    if !u.iter().all(|value| value.is_finite()) {
        return Err(Error::NonFinite { what: "the input" });
    }
    let mut times = Vec::new();
    let mut states = Vec::new();
    integrate(
        |t, x| system.rhs(t, x, u),
        t0,
        x0,
        t_end,
        tolerances,
        |t, x| {
            times.push(t);
            states.push(*x);
        },
    )?;
    Ok((times, states))
}

/// Simulates a [`StateSpace`] system under a constant input `u` from `x0` at `times[0]`, and
/// returns the state at each of `times` (non-decreasing), integrating segment by segment.
///
/// # Errors
///
/// As [`integrate_at`], and [`Error::NonFinite`] if an entry of `u` is NaN or infinite.
pub fn simulate_at<const NX: usize, const NU: usize>(
    system: &impl StateSpace<NX, NU>,
    u: &SVector<f64, NU>,
    x0: SVector<f64, NX>,
    times: &[f64],
    tolerances: &Tolerances,
) -> Result<Vec<SVector<f64, NX>>, Error> {
    if !u.iter().all(|value| value.is_finite()) {
        return Err(Error::NonFinite { what: "the input" });
    }
    integrate_at(|t, x| system.rhs(t, x, u), x0, times, tolerances, &StepLimits::default())
}

/// The factor `clamp(0.9 · error^{-1/5}, 0.2, growth_limit)` by which the controller scales the
/// step after a step with error norm `error`; a zero error gives the full growth, and a NaN
/// error the full shrink.
fn step_factor(error: f64, growth_limit: f64) -> f64 {
    if error == 0.0 {
        growth_limit
    } else if error.is_nan() {
        MAX_SHRINK
    } else {
        (SAFETY_FACTOR * error.powf(-0.2)).clamp(MAX_SHRINK, growth_limit)
    }
}

/// Whether every component is finite.
fn all_finite<const N: usize>(vector: &SVector<f64, N>) -> bool {
    vector.iter().all(|value| value.is_finite())
}

/// The state of an integration between calls: the current point, its derivative (the first
/// stage of the next step), and the step size the controller proposes next.
struct Stepper<const N: usize, F> {
    /// The right-hand side `F(t, x)`.
    rhs: F,
    /// The current time.
    t: f64,
    /// The current state.
    x: SVector<f64, N>,
    /// The derivative at the current point.
    derivative: SVector<f64, N>,
    /// The size of the next step to try, or `None` before the first step.
    proposed_step: Option<f64>,
    /// The tolerances.
    tolerances: Tolerances,
    /// The step limits.
    limits: StepLimits,
    /// The work done so far.
    stats: IntegrationStats,
}

/// The outcome of one attempted step.
enum Attempt<const N: usize> {
    /// The step is within tolerance: the new state, the derivative there, and the error norm.
    Accepted { x: SVector<f64, N>, derivative: SVector<f64, N>, error: f64 },
    /// The step exceeds the tolerance, with this error norm.
    Rejected { error: f64 },
    /// A stage or the new state is not finite.
    NonFinite,
}

impl<const N: usize, F> Stepper<N, F>
where
    F: FnMut(f64, &SVector<f64, N>) -> Result<SVector<f64, N>, Error>,
{
    /// Checks the arguments and evaluates the derivative at the initial point.
    fn new(
        mut rhs: F,
        t0: f64,
        x0: SVector<f64, N>,
        tolerances: &Tolerances,
        limits: &StepLimits,
    ) -> Result<Self, Error> {
        tolerances.validate()?;
        limits.validate()?;
        if !t0.is_finite() {
            return Err(Error::NonFinite { what: "the initial time" });
        }
        if !all_finite(&x0) {
            return Err(Error::NonFinite { what: "the initial state" });
        }
        let derivative = rhs(t0, &x0)?;
        if !all_finite(&derivative) {
            return Err(Error::NonFiniteDerivative { t: t0 });
        }
        let stats = IntegrationStats { rhs_evaluations: 1, ..IntegrationStats::default() };
        Ok(Stepper {
            rhs,
            t: t0,
            x: x0,
            derivative,
            proposed_step: limits.initial_step,
            tolerances: *tolerances,
            limits: *limits,
            stats,
        })
    }

    /// The weighted root-mean-square norm of `error` against the tolerance scale of the states
    /// `x` and `x_new`; infinite when a component with zero scale has a nonzero error.
    fn error_norm(&self, error: &SVector<f64, N>, x: &SVector<f64, N>, x_new: &SVector<f64, N>) -> f64 {
        if N == 0 {
            return 0.0;
        }
        let mut sum = 0.0;
        for index in 0..N {
            let scale = self.tolerances.absolute + self.tolerances.relative * x[index].abs().max(x_new[index].abs());
            let component = if scale > 0.0 {
                error[index] / scale
            } else if error[index] == 0.0 {
                0.0
            } else {
                f64::INFINITY
            };
            sum += component * component;
        }
        (sum / N as f64).sqrt()
    }

    /// Hairer's heuristic for the first step size toward a target `direction` × `span` away:
    /// a step that changes the state by about 1 % of its tolerance scale, bounded by the
    /// estimated second derivative so that the first step's error is near the tolerance.
    fn initial_step(&mut self, span: f64, direction: f64) -> Result<f64, Error> {
        let scale = self.x.map(|value| self.tolerances.absolute + self.tolerances.relative * value.abs());
        let scaled_norm = |vector: &SVector<f64, N>| -> f64 {
            if N == 0 {
                return 0.0;
            }
            let sum: f64 =
                (0..N).map(|index| if scale[index] > 0.0 { (vector[index] / scale[index]).powi(2) } else { 0.0 }).sum();
            (sum / N as f64).sqrt()
        };
        let state_norm = scaled_norm(&self.x);
        let derivative_norm = scaled_norm(&self.derivative);
        let first_guess =
            if state_norm < 1e-5 || derivative_norm < 1e-5 { 1e-6 } else { 0.01 * state_norm / derivative_norm };
        let first_guess = first_guess.min(span);
        let trial_state = self.x + self.derivative * (direction * first_guess);
        if !all_finite(&trial_state) {
            return Ok(first_guess);
        }
        let trial_derivative = (self.rhs)(self.t + direction * first_guess, &trial_state)?;
        self.stats.rhs_evaluations += 1;
        if !all_finite(&trial_derivative) {
            return Ok(first_guess);
        }
        let second_derivative_norm = scaled_norm(&(trial_derivative - self.derivative)) / first_guess;
        let largest = derivative_norm.max(second_derivative_norm);
        let second_guess =
            if largest <= 1e-15 { (first_guess * 1e-3).max(1e-6) } else { (0.01 / largest).powf(1.0 / 5.0) };
        Ok((100.0 * first_guess).min(second_guess).min(span))
    }

    /// Attempts one Dormand–Prince step of signed size `step`, ending at `t_new`.
    fn attempt(&mut self, step: f64, t_new: f64) -> Result<Attempt<N>, Error> {
        let mut stages = [SVector::<f64, N>::zeros(); 7];
        stages[0] = self.derivative;
        for stage in 1..6 {
            let mut increment = SVector::<f64, N>::zeros();
            for (previous, coefficient) in COUPLING[stage - 1].iter().enumerate().take(stage) {
                increment += stages[previous] * *coefficient;
            }
            let stage_state = self.x + increment * step;
            if !all_finite(&stage_state) {
                // The right-hand side is not asked about a state that has overflowed.
                return Ok(Attempt::NonFinite);
            }
            let stage_time = if stage == 5 { t_new } else { self.t + NODES[stage] * step };
            let value = (self.rhs)(stage_time, &stage_state)?;
            self.stats.rhs_evaluations += 1;
            if !all_finite(&value) {
                return Ok(Attempt::NonFinite);
            }
            stages[stage] = value;
        }
        let mut increment = SVector::<f64, N>::zeros();
        for (stage, weight) in FIFTH_ORDER_WEIGHTS.iter().enumerate() {
            increment += stages[stage] * *weight;
        }
        let x_new = self.x + increment * step;
        if !all_finite(&x_new) {
            return Ok(Attempt::NonFinite);
        }
        let derivative = (self.rhs)(t_new, &x_new)?;
        self.stats.rhs_evaluations += 1;
        if !all_finite(&derivative) {
            return Ok(Attempt::NonFinite);
        }
        stages[6] = derivative;
        let mut error = SVector::<f64, N>::zeros();
        for (stage, weight) in ERROR_WEIGHTS.iter().enumerate() {
            error += stages[stage] * *weight;
        }
        error *= step;
        let error = self.error_norm(&error, &self.x, &x_new);
        if error <= 1.0 {
            Ok(Attempt::Accepted { x: x_new, derivative, error })
        } else {
            Ok(Attempt::Rejected { error })
        }
    }

    /// Integrates to exactly `t_target`, calling `observe` after every accepted step.
    fn advance_to(&mut self, t_target: f64, observe: &mut impl FnMut(f64, &SVector<f64, N>)) -> Result<(), Error> {
        if !t_target.is_finite() {
            return Err(Error::NonFinite { what: "the end time" });
        }
        let direction = if t_target >= self.t { 1.0 } else { -1.0 };
        let mut last_rejected = false;
        // Whether the last attempt met a stage or a state that is not finite, so that running
        // out of steps then is reported as that.
        let mut last_non_finite = false;
        while self.t != t_target {
            let remaining = (t_target - self.t).abs();
            let resolution = TIME_RESOLUTION_UNITS * f64::EPSILON * self.t.abs().max(t_target.abs());
            let minimum_step = self.limits.min_step.max(resolution);
            let proposed = match self.proposed_step {
                Some(step) => step,
                None => self.initial_step(remaining, direction)?,
            };
            let proposed = proposed.min(self.limits.max_step);
            // A step that reaches, or nearly reaches, the target is cut or stretched to land on it
            // exactly; only the step the error control chose is held to the minimum.
            let landing = proposed * (1.0 + LANDING_STRETCH) >= remaining;
            let step = if landing { remaining } else { proposed };
            if !landing && proposed < minimum_step {
                return Err(Error::StepSizeTooSmall { t: self.t });
            }
            if self.stats.accepted_steps + self.stats.rejected_steps >= self.limits.max_steps {
                return Err(if last_non_finite {
                    Error::NonFiniteDerivative { t: self.t }
                } else {
                    Error::StepSizeTooSmall { t: self.t }
                });
            }
            let t_new = if landing { t_target } else { self.t + direction * step };
            match self.attempt(direction * step, t_new)? {
                Attempt::Accepted { x, derivative, error } => {
                    self.stats.accepted_steps += 1;
                    self.t = t_new;
                    self.x = x;
                    self.derivative = derivative;
                    let factor = step_factor(error, if last_rejected { 1.0 } else { MAX_GROWTH });
                    // A step cut short to land was smaller than the controller wanted, so the
                    // controller's own proposal is kept when it is larger.
                    let next = if landing { (step * factor).max(proposed) } else { step * factor };
                    self.proposed_step = Some(next);
                    last_rejected = false;
                    last_non_finite = false;
                    observe(self.t, &self.x);
                }
                Attempt::Rejected { error } => {
                    self.stats.rejected_steps += 1;
                    let factor = step_factor(error, 1.0);
                    self.proposed_step = Some(step * factor);
                    last_rejected = true;
                    last_non_finite = false;
                    if step * factor < minimum_step {
                        return Err(Error::StepSizeTooSmall { t: self.t });
                    }
                }
                Attempt::NonFinite => {
                    self.stats.rejected_steps += 1;
                    self.proposed_step = Some(step * NON_FINITE_SHRINK);
                    last_rejected = true;
                    last_non_finite = true;
                    if step * NON_FINITE_SHRINK < minimum_step {
                        return Err(Error::NonFiniteDerivative { t: self.t });
                    }
                }
            }
        }
        Ok(())
    }
}
