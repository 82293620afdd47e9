//! What the `multibody_a0*` examples share: a simulation timed as `cargo xtask bench` reads it.

use std::time::Instant;

use lagrange_runtime::integrate::{Simulation, SimulationRequest};
use lagrange_runtime::model::Model;

/// Runs `request` five times and prints, as `key value` lines under `key`, the fastest run's
/// wall time and the integrator's work (steps, right-hand sides, Jacobians); a failed run prints
/// `{key}_failed` and `{key}_note` (the error, after `what`) and gives `None`.
pub fn timed(key: &str, what: &str, model: &impl Model, request: &SimulationRequest) -> Option<Simulation> {
    let mut best = f64::INFINITY;
    let mut last = None;
    for _ in 0..5 {
        let started = Instant::now();
        match model.simulate(request, &mut |_| {}) {
            Ok(simulation) => last = Some(simulation),
            Err(error) => {
                println!("{key}_failed 1");
                println!("{key}_note {what}: {error}");
                return None;
            }
        }
        best = best.min(started.elapsed().as_secs_f64());
    }
    let simulation = last?;
    println!("{key}_seconds {best}");
    println!("{key}_steps {}", simulation.statistics.accepted_steps);
    println!("{key}_rhs {}", simulation.statistics.rhs_evaluations);
    println!("{key}_jacobians {}", simulation.statistics.jacobian_evaluations);
    Some(simulation)
}
