//! `cargo xtask bench --multibody`'s own side of A04 (the IFToMM benchmark library's Bricard
//! mechanism, released from rest, 10 s, 1000 output steps): each constraint formulation, the
//! fastest of five runs timed, its work and P3's position written for the peer script to
//! compare with SymPy's. `multibody_a04 OUT_DIRECTORY`; prints `key value` lines.

mod bench_runs;

use bench_runs::timed;
use lagrange_models::BricardMechanism;
use lagrange_runtime::integrate::ConstraintFormulation;
use lagrange_runtime::integrate::{Method, SimulationRequest, Tolerances};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::path::PathBuf::from(std::env::args().nth(1).ok_or("usage: multibody_a04 OUT_DIRECTORY")?);
    std::fs::create_dir_all(&out)?;
    let mechanism = BricardMechanism { m: 1.0, l: 1.0, c: 0.1, g: 9.81 };
    for (formulation, constraints) in [
        ("multipliers", ConstraintFormulation::Multipliers),
        ("augmented", ConstraintFormulation::augmented_lagrangian()),
    ] {
        let request = SimulationRequest {
            // At rest, every joint at its drawn angle.
            initial: vec![0.0; 10],
            inputs: Vec::new(),
            input_table: None,
            start: 0.0,
            end: 10.0,
            output_step: 0.01,
            tolerances: Tolerances { relative: 1e-10, absolute: 1e-12 },
            method: Method::Explicit,
            stop_when: None,
            constraints,
        };
        let key = format!("a04_{formulation}");
        let Some(simulation) = timed(&key, formulation, &mechanism, &request) else { continue };
        println!("{key}_redundant {}", simulation.redundant_constraints.join(","));
        let energy = |i: usize| simulation.kinetic_energy[i] + simulation.potential_energy[i];
        let drift = (0..simulation.times.len()).map(|i| (energy(i) - energy(0)).abs()).fold(0.0, f64::max);
        println!("{key}_energy_drift {drift}");
        let mut csv = String::from("t,x,y,z\n");
        for (t, p3) in simulation.times.iter().zip(&simulation.outputs) {
            csv += &format!("{t},{},{},{}\n", p3[0], p3[1], p3[2]);
        }
        std::fs::write(out.join(format!("{key}.csv")), csv)?;
    }
    Ok(())
}
