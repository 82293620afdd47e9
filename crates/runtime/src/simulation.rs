//! Simulations in run-time sizes: what [`crate::Model::simulate`] offers tools that handle many
//! models alike (`cargo lagrange simulate`). The fixed-size [`Integrator`] does the work; this
//! module checks the request, records the state and the energies on a regular grid of times,
//! and, for a constrained model, starts from a consistent state and projects back onto the
//! constraints at every recorded time.

use nalgebra::SVector;

use crate::constrained::{largest, project};
use crate::{
    assemble, consistent_rates, partition, Constrained, Error, IntegrationStats, Integrator, Mechanical, StateSpace,
    StepLimits, Tolerances,
};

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
    /// The state at `start`, in the order of [`crate::Model::state_names`]: the coordinates,
    /// then their rates.
    pub initial: Vec<f64>,
    /// The inputs, held constant, in the order of [`crate::Model::input_names`].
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
    /// The state at each time, in the order of [`crate::Model::state_names`]. For a constrained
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

/// Simulates a generated model's nonlinear equations of motion (state `x = (q, q̇)`).
///
/// `progress(t)` is called after every accepted step.
///
/// # Errors
///
/// [`Error::InvalidArgument`] for a state or input of the wrong length (or `NX ≠ 2 NQ`),
/// [`Error::NonFinite`] for a state or input that is NaN or infinite, the errors of
/// [`output_grid`], and the integration's ([`crate::integrate`]).
pub fn simulate_mechanical<const NQ: usize, const NX: usize, const NU: usize, S>(
    system: &S,
    request: &SimulationRequest,
    progress: &mut dyn FnMut(f64),
) -> Result<Simulation, Error>
where
    S: Mechanical<NQ, NU> + StateSpace<NX, NU>,
{
    let (x0, u) = fixed_size_request::<NQ, NX, NU>(request)?;
    record(system, request, x0, &u, progress, |_, x| Ok(x))
}

/// Simulates a constrained model: the requested state is made consistent first (the dependent
/// coordinates solved from the holonomic constraints and the dependent rates from the velocity
/// constraints, the independent ones kept), and the state is projected back onto the
/// constraints at every recorded time, so that the drift does not accumulate beyond what one
/// output interval's integration leaves ([`Simulation::constraint_drift`]).
///
/// # Errors
///
/// As [`simulate_mechanical`], and as [`assemble`] and [`consistent_rates`] when the requested
/// configuration cannot be closed.
pub fn simulate_constrained_model<const NQ: usize, const NC: usize, const NU: usize, const NX: usize, S>(
    system: &S,
    request: &SimulationRequest,
    progress: &mut dyn FnMut(f64),
) -> Result<Simulation, Error>
where
    S: Constrained<NQ, NC, NU> + StateSpace<NX, NU>,
{
    let (x0, u) = fixed_size_request::<NQ, NX, NU>(request)?;
    let (q, q_dot) = split::<NQ, NX>(&x0);
    let t0 = request.start;
    let chosen = partition(system, t0, &q)?;
    let q = assemble(system, t0, &q, &chosen)?;
    let q_dot = consistent_rates(system, t0, &q, &q_dot, &chosen)?;
    let x0 = join::<NQ, NX>(&q, &q_dot);
    let holonomic = S::HOLONOMIC.min(NC);
    let (mut position, mut velocity) = (0.0f64, 0.0f64);
    let onto_constraints = |t: f64, x: SVector<f64, NX>| {
        let (q, q_dot) = split::<NQ, NX>(&x);
        let (rows, bias) = system.constraint_rows(t, &q);
        position = position.max(largest(system.holonomic_residuals(t, &q).iter().take(holonomic)));
        velocity = velocity.max(largest((rows * q_dot + bias).iter()));
        let (q, q_dot) = project(system, t, &q, &q_dot)?;
        Ok(join::<NQ, NX>(&q, &q_dot))
    };
    let mut simulation = record(system, request, x0, &u, progress, onto_constraints)?;
    simulation.constraint_drift = Some((position, velocity));
    Ok(simulation)
}

/// The request's state and inputs as fixed-size vectors, checked.
fn fixed_size_request<const NQ: usize, const NX: usize, const NU: usize>(
    request: &SimulationRequest,
) -> Result<(SVector<f64, NX>, SVector<f64, NU>), Error> {
    if NX != 2 * NQ {
        return Err(Error::InvalidArgument(format!(
            "the state of a second-order system is (q, q̇): NX = {NX} must be 2 NQ = {}",
            2 * NQ
        )));
    }
    if request.initial.len() != NX {
        return Err(Error::InvalidArgument(format!(
            "the initial state has {} entries, not {NX} (the coordinates, then their rates)",
            request.initial.len()
        )));
    }
    if request.inputs.len() != NU {
        return Err(Error::InvalidArgument(format!("{} inputs were given, not {NU}", request.inputs.len())));
    }
    crate::linear::check_finite(request.initial.iter(), "the initial state")?;
    crate::linear::check_finite(request.inputs.iter(), "the input")?;
    Ok((SVector::from_column_slice(&request.initial), SVector::from_column_slice(&request.inputs)))
}

/// `(q, q̇)` of a state `x = (q, q̇)`.
fn split<const NQ: usize, const NX: usize>(x: &SVector<f64, NX>) -> (SVector<f64, NQ>, SVector<f64, NQ>) {
    (SVector::from_iterator(x.iter().take(NQ).copied()), SVector::from_iterator(x.iter().skip(NQ).copied()))
}

/// The state `x = (q, q̇)`.
fn join<const NQ: usize, const NX: usize>(q: &SVector<f64, NQ>, q_dot: &SVector<f64, NQ>) -> SVector<f64, NX> {
    SVector::from_iterator(q.iter().chain(q_dot.iter()).copied())
}

/// Integrates from `x0` through the request's grid, passing the state reached at each recorded
/// time through `settle` (the identity, or a projection onto the constraints, from which the
/// integration goes on), and records the states and energies.
fn record<const NQ: usize, const NX: usize, const NU: usize, S>(
    system: &S,
    request: &SimulationRequest,
    x0: SVector<f64, NX>,
    u: &SVector<f64, NU>,
    progress: &mut dyn FnMut(f64),
    mut settle: impl FnMut(f64, SVector<f64, NX>) -> Result<SVector<f64, NX>, Error>,
) -> Result<Simulation, Error>
where
    S: Mechanical<NQ, NU> + StateSpace<NX, NU>,
{
    let times = output_grid(request.start, request.end, request.output_step)?;
    let limits = StepLimits { max_steps: MAX_STEPS_PER_INTERVAL.saturating_mul(times.len()), ..StepLimits::default() };
    let mut integrator = Integrator::new(
        |t: f64, x: &SVector<f64, NX>| system.rhs(t, x, u),
        times[0],
        x0,
        &request.tolerances,
        &limits,
    )?;
    let mut simulation = Simulation {
        times: Vec::with_capacity(times.len()),
        states: Vec::with_capacity(times.len()),
        kinetic_energy: Vec::with_capacity(times.len()),
        potential_energy: Vec::with_capacity(times.len()),
        constraint_drift: None,
        statistics: IntegrationStats::default(),
    };
    let mut push = |t: f64, x: &SVector<f64, NX>| {
        let (q, q_dot) = split::<NQ, NX>(x);
        simulation.times.push(t);
        simulation.states.push(x.iter().copied().collect());
        simulation.kinetic_energy.push(system.kinetic_energy(t, &q, &q_dot, u));
        simulation.potential_energy.push(system.potential_energy(t, &q, u));
    };
    push(times[0], &x0);
    for &time in &times[1..] {
        integrator.advance_to(time, |t, _| progress(t))?;
        let reached = *integrator.state();
        let settled = settle(time, reached)?;
        if settled != reached {
            integrator.set_state(settled)?;
        }
        push(time, &settled);
    }
    simulation.statistics = integrator.stats();
    Ok(simulation)
}
