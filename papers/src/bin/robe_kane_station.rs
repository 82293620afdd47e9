//! `robe_kane_station --out DIR [--gravity paper|potential] [--orbits N]`: a spinning, slightly
//! deformed space station (two 50 t modules 100 m apart, 1 rpm, 400 km circular orbit) as a
//! Robe–Kane elastic satellite, integrated for N orbits (3 by default).
//!
//! Writes `robe_kane_station.csv` (all 18 states and the Jacobi integral every 2 s) and two SVG
//! plots, of the attitude ψ(t) and of the deformation p(t), θ(t), into DIR, and prints a summary.
//! Run it as `cargo xtask report robe-kane-station --out DIR`.

use std::path::PathBuf;

use anyhow::{bail, Result};
use lagrange_reports::robe_kane::output::model_for;
use lagrange_reports::robe_kane::station::{run_station, StationRun};
use lagrange_reports::robe_kane::Gravity;
use lagrange_simulate::Progress;

const USAGE: &str = "usage: robe_kane_station --out DIR [--gravity paper|potential] [--orbits N]";

fn main() -> Result<()> {
    let mut out = None;
    let mut gravity = Gravity::Paper;
    let mut run = StationRun::DEFAULT;
    let mut arguments = std::env::args().skip(1);
    while let Some(argument) = arguments.next() {
        match argument.as_str() {
            "--out" => match arguments.next() {
                Some(path) => out = Some(PathBuf::from(path)),
                None => bail!("`--out` needs a directory\n{USAGE}"),
            },
            "--gravity" => match arguments.next().as_deref().map(Gravity::from_name) {
                Some(Some(chosen)) => gravity = chosen,
                _ => bail!("`--gravity` needs `paper` or `potential`\n{USAGE}"),
            },
            "--orbits" => match arguments.next().map(|text| text.parse::<f64>()) {
                Some(Ok(orbits)) if orbits > 0.0 && orbits.is_finite() => run.orbits = orbits,
                _ => bail!("`--orbits` needs a positive number\n{USAGE}"),
            },
            other => bail!("unknown argument `{other}`\n{USAGE}"),
        }
    }
    let Some(out) = out else {
        bail!("`--out DIR` is required\n{USAGE}")
    };
    let model = model_for(gravity);
    let summary = run_station(
        model.as_ref(),
        &run,
        &out,
        Progress::Bar("station".to_owned()),
    )?;
    print!("gravity: {}\n{summary}", gravity.name());
    Ok(())
}
