//! `sweep_throughput [--points N]`: eigen-analysis throughput of the generated paper models, in
//! parallel (rayon): a parameter sweep of Bainum's station (the reduced 3-DOF system's 6×6 state
//! matrix per point, over damping constants c, k1 and k3) and repeated passes over Etkin's Table I
//! grid (b/a × r). Prints one JSON object; `cargo xtask bench --paper-models` runs it beside a
//! NumPy loop over the same matrices from lambdified SymPy output.

use anyhow::Result;
use lagrange_models::StationCableCounterweight;
use lagrange_reports::etkin::table_i;
use lagrange_reports::Case;
use lagrange_runtime::linear::state_space;
use lagrange_runtime::locus::spectral_abscissa;
use lagrange_runtime::modal::eigenvalues;
use lagrange_runtime::nalgebra::{Matrix3, SMatrix};
use rayon::prelude::*;
use std::time::Instant;

/// The paper's nonsymmetric nominal station with the given damping constants.
fn station(c: f64, k1: f64, k3: f64) -> StationCableCounterweight {
    StationCableCounterweight { c1: c, c2: c, k1, k2: k1, k3, ..Case::Nonsymmetric.nominal() }
}

/// The slowest decay rate −max Re λ of a second-order system's roots; NaN when they fail.
fn slowest_decay((mass, damping, stiffness): (Matrix3<f64>, Matrix3<f64>, Matrix3<f64>)) -> f64 {
    match state_space::<3, 6, 0>(&mass, &damping, &stiffness, &SMatrix::<f64, 3, 0>::zeros())
        .and_then(|(a, _)| eigenvalues(&a))
    {
        Ok(roots) => -spectral_abscissa(&roots),
        Err(_) => f64::NAN,
    }
}

/// The slowest decay rate of the reduced system (τ units) at one point of the station's grid.
fn station_point(index: usize, side: usize) -> f64 {
    let (i, j, k) = (index % side, (index / side) % side, index / (side * side));
    let fraction = |step: usize| step as f64 / (side.max(2) - 1) as f64;
    let model = station(20_000.0 * fraction(i), 1000.0 + 39_000.0 * fraction(j), 5.0 + 295.0 * fraction(k));
    slowest_decay(model.reduced_linear())
}

/// Table I's satellite (reference §9) at one grid point; the slowest decay rate per radian of ν.
fn etkin_point(b_over_a: f64, r: f64) -> f64 {
    slowest_decay(table_i(b_over_a, r).analysed_linear())
}

/// The command line.
#[derive(clap::Parser)]
#[command(name = "sweep_throughput", about = "Eigen-analysis throughput of the paper models")]
struct Arguments {
    /// Points of the station's sweep (rounded to a cube of at least 2³).
    #[arg(long, default_value_t = 1_000_000)]
    points: usize,
}

fn main() -> Result<()> {
    let Arguments { points } = clap::Parser::parse();
    let side = (points as f64).cbrt().round().max(2.0) as usize;
    let station_points = side * side * side;
    let started = Instant::now();
    let rates: Vec<f64> = (0..station_points).into_par_iter().map(|index| station_point(index, side)).collect();
    let station_seconds = started.elapsed().as_secs_f64();
    let failed = rates.iter().filter(|rate| !rate.is_finite()).count();

    let ratios = [1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 4.5, 5.0, 6.0, 8.0, 11.0];
    let dampings = [0.0, 0.05, 0.1, 0.15, 0.2, 0.4, 0.6, 0.8, 1.0];
    let grid: Vec<(f64, f64)> = ratios.iter().flat_map(|&b| dampings.iter().map(move |&r| (b, r))).collect();
    let passes = 1000;
    let started = Instant::now();
    let etkin_rates: Vec<f64> = (0..passes * grid.len())
        .into_par_iter()
        .map(|index| etkin_point(grid[index % grid.len()].0, grid[index % grid.len()].1))
        .collect();
    let etkin_seconds = started.elapsed().as_secs_f64();
    println!(
        "{{\"threads\": {}, \"bainum\": {{\"points\": {station_points}, \"seconds\": {station_seconds}, \"points_per_second\": {}, \"failed\": {failed}}}, \"etkin\": {{\"points\": {}, \"grid\": {}, \"seconds\": {etkin_seconds}, \"points_per_second\": {}, \"failed\": {}}}}}",
        rayon::current_num_threads(),
        station_points as f64 / station_seconds,
        etkin_rates.len(),
        grid.len(),
        etkin_rates.len() as f64 / etkin_seconds,
        etkin_rates.iter().filter(|rate| !rate.is_finite()).count()
    );
    Ok(())
}
