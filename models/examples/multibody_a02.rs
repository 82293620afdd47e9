//! `cargo xtask bench --multibody`'s own side of A02 (the IFToMM benchmark library's N-four-bar
//! mechanism at N = 4: 20 s through twenty flat, singular configurations, 400 output steps),
//! by each constraint formulation, the fastest of five runs timed, its work and point B0's
//! position and velocity written for the peer script to compare with the closed form.
//! `multibody_a02 OUT_DIRECTORY`; prints `key value` lines.

mod bench_runs;

use bench_runs::timed;
use lagrange_models::NFourBar;
use lagrange_runtime::integrate::ConstraintFormulation;
use lagrange_runtime::integrate::{Method, SimulationRequest, Tolerances};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::path::PathBuf::from(std::env::args().nth(1).ok_or("usage: multibody_a02 OUT_DIRECTORY")?);
    std::fs::create_dir_all(&out)?;
    let linkage = NFourBar { m: 1.0, l: 1.0, g: 9.81 };
    // Upright, every crank at −1 rad/s: B0 moves at 1 m/s along +x, as the benchmark starts.
    let mut initial = vec![std::f64::consts::FRAC_PI_2; 5];
    initial.extend([0.0; 4]);
    initial.extend([-1.0; 5]);
    initial.extend([0.0; 4]);
    for (formulation, constraints) in [
        ("multipliers", ConstraintFormulation::Multipliers),
        ("augmented", ConstraintFormulation::augmented_lagrangian()),
    ] {
        let request = SimulationRequest {
            initial: initial.clone(),
            inputs: Vec::new(),
            input_table: None,
            start: 0.0,
            end: 20.0,
            output_step: 0.05,
            tolerances: Tolerances { relative: 1e-10, absolute: 1e-12 },
            method: Method::Explicit,
            stop_when: None,
            constraints,
        };
        let key = format!("a02_{formulation}");
        let Some(simulation) = timed(&key, formulation, &linkage, &request) else { continue };
        // B0, crank 0's free end, and its velocity.
        let mut csv = String::from("t,x,y,vx,vy\n");
        for (t, state) in simulation.times.iter().zip(&simulation.states) {
            let (angle, rate) = (state[0], state[9]);
            let (x, y, vx, vy) = (angle.cos(), angle.sin(), -rate * angle.sin(), rate * angle.cos());
            csv += &format!("{t},{x},{y},{vx},{vy}\n");
        }
        std::fs::write(out.join(format!("{key}.csv")), csv)?;
    }
    Ok(())
}
