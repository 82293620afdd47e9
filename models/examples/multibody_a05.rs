//! `cargo xtask bench --multibody`'s own side of A05 (the IFToMM benchmark library's stiff
//! flyball governor, 10 s, 1000 output steps): each method, the fastest of five runs timed, its
//! work and the slider's height written for the peer script to compare with SymPy's.
//! `multibody_a05 OUT_DIRECTORY`; prints `key value` lines.

use std::time::Instant;

use lagrange_models::FlyballGovernor;
use lagrange_runtime::integrate::{Method, Simulation, SimulationRequest, Tolerances};
use lagrange_runtime::model::Model;

/// The benchmark's governor: a shaft and two rods of 1 m × 0.01 m × 0.01 m and a slider cube
/// of 0.1 m, all of density 3000 kg/m³, balls of 5 kg, couplers of 8e5 N/m, 4e4 N s/m and
/// 0.5 m at rest.
pub fn benchmark_governor() -> FlyballGovernor {
    let (rod_mass, slider_mass) = (3000.0 * 1.0 * 0.01 * 0.01, 3000.0 * 0.1f64.powi(3));
    FlyballGovernor {
        mb: 5.0,
        mr: rod_mass,
        ms: slider_mass,
        l: 1.0,
        h: 1.0,
        a: 0.1,
        rod_across: rod_mass * (1.0 + 0.01f64.powi(2)) / 12.0,
        rod_along: rod_mass * 2.0 * 0.01f64.powi(2) / 12.0,
        slider_inertia: slider_mass * 2.0 * 0.1f64.powi(2) / 12.0,
        shaft_inertia: rod_mass * 2.0 * 0.01f64.powi(2) / 12.0,
        k: 8e5,
        c: 4e4,
        d0: 0.5,
        g: 9.81,
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::path::PathBuf::from(std::env::args().nth(1).ok_or("usage: multibody_a05 OUT_DIRECTORY")?);
    std::fs::create_dir_all(&out)?;
    let governor = benchmark_governor();
    let alpha = std::f64::consts::FRAC_PI_6;
    for method in [Method::Automatic, Method::Radau, Method::Explicit] {
        let request = SimulationRequest {
            // The slider at 0.5 m, the rods 30° below the horizontal (the couplers at their rest
            // length), the shaft turning at 2π rad/s.
            initial: vec![0.0, 0.5, alpha, alpha, 2.0 * std::f64::consts::PI, 0.0, 0.0, 0.0],
            inputs: Vec::new(),
            input_table: None,
            start: 0.0,
            end: 10.0,
            output_step: 0.01,
            tolerances: Tolerances { relative: 1e-8, absolute: 1e-10 },
            method,
            stop_when: None,
            constraints: Default::default(),
        };
        let key = format!("a05_{method}");
        let mut best = f64::INFINITY;
        let mut last: Option<Simulation> = None;
        for _ in 0..5 {
            let started = Instant::now();
            match governor.simulate(&request, &mut |_| {}) {
                Ok(simulation) => last = Some(simulation),
                Err(error) => {
                    println!("{key}_failed 1");
                    println!("{key}_note {method}: {error}");
                    break;
                }
            }
            best = best.min(started.elapsed().as_secs_f64());
        }
        let Some(simulation) = last else { continue };
        println!("{key}_seconds {best}");
        println!("{key}_steps {}", simulation.statistics.accepted_steps);
        println!("{key}_rhs {}", simulation.statistics.rhs_evaluations);
        println!("{key}_jacobians {}", simulation.statistics.jacobian_evaluations);
        let mut csv = String::from("t,s\n");
        for (t, state) in simulation.times.iter().zip(&simulation.states) {
            csv += &format!("{t},{}\n", state[1]);
        }
        std::fs::write(out.join(format!("{key}.csv")), csv)?;
    }
    Ok(())
}
