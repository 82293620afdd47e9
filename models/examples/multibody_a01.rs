//! `cargo xtask bench --multibody`'s own side of A01 (the IFToMM benchmark library's simple
//! pendulum released horizontally, 2000 s, 4000 output steps): each formulation simulated by
//! each method, the fastest of five runs timed, its work and its trajectory written for the
//! peer script to compare with the closed form. `multibody_a01 OUT_DIRECTORY`; prints
//! `key value` lines.

mod bench_runs;

use bench_runs::timed;
use lagrange_models::{CartesianPendulum, SimplePendulum};
use lagrange_runtime::integrate::{Method, SimulationRequest, Tolerances};

fn request(initial: Vec<f64>, inputs: Vec<f64>, method: Method) -> SimulationRequest {
    SimulationRequest {
        initial,
        inputs,
        start: 0.0,
        end: 2000.0,
        output_step: 0.5,
        tolerances: Tolerances { relative: 1e-10, absolute: 1e-12 },
        method,
        input_table: None,
        stop_when: None,
        constraints: Default::default(),
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::path::PathBuf::from(std::env::args().nth(1).ok_or("usage: multibody_a01 OUT_DIRECTORY")?);
    std::fs::create_dir_all(&out)?;
    let (l, g) = (1.0, 9.81);
    let angle = SimplePendulum { m: 1.0, l, g, c: 0.0 };
    let natural = CartesianPendulum { m: 1.0, l, g };
    for method in [Method::Explicit, Method::Radau] {
        let runs = [
            (
                "angle",
                timed(
                    &format!("angle_{method}"),
                    "angle",
                    &angle,
                    &request(vec![std::f64::consts::FRAC_PI_2, 0.0], vec![0.0], method),
                ),
            ),
            (
                "natural",
                timed(
                    &format!("natural_{method}"),
                    "natural",
                    &natural,
                    &request(vec![1.0, 0.0, 0.0, 0.0], Vec::new(), method),
                ),
            ),
        ];
        for (formulation, simulation) in runs {
            let key = format!("{formulation}_{method}");
            let Some(simulation) = simulation else { continue };
            // The position of the mass, (x, y), at each recorded time.
            let mut csv = String::from("t,x,y\n");
            for (t, state) in simulation.times.iter().zip(&simulation.states) {
                let (x, y) = if formulation == "angle" {
                    (l * state[0].sin(), -l * state[0].cos())
                } else {
                    (state[0], state[1])
                };
                csv += &format!("{t},{x},{y}\n");
            }
            std::fs::write(out.join(format!("{key}.csv")), csv)?;
        }
    }
    Ok(())
}
