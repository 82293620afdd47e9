//! `robe_kane_station --out DIR [--gravity paper|potential] [--orbits N]`: a spinning, slightly
//! deformed space station (two 50 t modules 100 m apart, 1 rpm, 400 km circular orbit) as a
//! Robe–Kane elastic satellite, integrated for N orbits (3 by default).
//!
//! Writes `robe_kane_station.csv` (all 18 states and the Jacobi integral every 2 s) and two SVG
//! plots, of the attitude ψ(t) and of the deformation p(t), θ(t), into DIR, and prints a summary.
//! Run it as `cargo xtask report robe-kane-station --out DIR`.

use std::path::PathBuf;

use anyhow::Result;
use lagrange_models::{RobeKanePaperGravity, RobeKanePotentialGravity};
use lagrange_reports::robe_kane::station::{run_station, StationRun};
use lagrange_reports::robe_kane::{Gravity, RobeKaneParameters};
use lagrange_study::progress::Progress;

/// The command line.
#[derive(clap::Parser)]
#[command(name = "robe_kane_station", about = "A spinning station as a Robe–Kane satellite")]
struct Arguments {
    /// The directory the files are written into (created if missing).
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// The gravity of the model.
    #[arg(long, value_enum, default_value = "paper")]
    gravity: Gravity,
    /// The orbits integrated.
    #[arg(long, default_value_t = StationRun::DEFAULT.orbits, value_parser = positive)]
    orbits: f64,
}

/// A positive, finite number.
fn positive(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(value) if value > 0.0 && value.is_finite() => Ok(value),
        _ => Err("needs a positive number".to_owned()),
    }
}

fn main() -> Result<()> {
    let Arguments { out, gravity, orbits } = clap::Parser::parse();
    let run = StationRun { orbits, ..StationRun::DEFAULT };
    let progress = Progress::Bar("station".to_owned());
    let summary = match gravity {
        Gravity::Paper => run_station(RobeKaneParameters::model::<RobeKanePaperGravity>, &run, &out, progress),
        Gravity::Potential => run_station(RobeKaneParameters::model::<RobeKanePotentialGravity>, &run, &out, progress),
    }?;
    print!("gravity: {}\n{summary}", gravity.name());
    Ok(())
}
