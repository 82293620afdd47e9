//! `cargo xtask bench --multibody`'s own side of A05 (the IFToMM benchmark library's stiff
//! flyball governor, 10 s, 1000 output steps): each method, the fastest of five runs timed, its
//! work and the slider's height written for the peer script to compare with SymPy's.
//! `multibody_a05 OUT_DIRECTORY`; prints `key value` lines.

mod bench_runs;

use bench_runs::timed;
use lagrange_models::FlyballGovernor;
use lagrange_runtime::integrate::{Method, SimulationRequest, Tolerances};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::path::PathBuf::from(std::env::args().nth(1).ok_or("usage: multibody_a05 OUT_DIRECTORY")?);
    std::fs::create_dir_all(&out)?;
    let governor = FlyballGovernor::benchmark();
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
        let Some(simulation) = timed(&key, &method.to_string(), &governor, &request) else { continue };
        let mut csv = String::from("t,s\n");
        for (t, state) in simulation.times.iter().zip(&simulation.states) {
            csv += &format!("{t},{}\n", state[1]);
        }
        std::fs::write(out.join(format!("{key}.csv")), csv)?;
    }
    Ok(())
}
