//! Etkin's articulated satellite at finite eccentricity: the Floquet multipliers of its pitch
//! plane linearised about the local vertical in a Kepler orbit of eccentricity e, and the
//! amplitude of the pitch the orbit forces, from the generated `EtkinSatelliteEccentric` (the
//! orbit exact, the coefficients periodic in the true anomaly) and the runtime's Floquet
//! analysis and shooting.

use std::path::Path;

use anyhow::{Context, Result};
use indicatif::ProgressBar;
use lagrange_models::EtkinSatelliteEccentric;
use lagrange_runtime::floquet::{floquet_of, floquet_tolerances, periodic_response_of};

use crate::etkin::table_i;
use lagrange_study::{colour, in_parallel, write_panels, Curve, Panel};

/// One eccentricity's results.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EccentricPoint {
    /// The eccentricity.
    pub e: f64,
    /// The largest Floquet multiplier modulus over one orbit.
    pub max_multiplier: f64,
    /// The largest |θ| of the periodic pitch response the orbit forces, rad.
    pub theta_amplitude: f64,
}

/// The satellite of Etkin's Table I at `(b/a, r)` in an orbit of eccentricity `e`.
///
/// # Errors
///
/// When the models' parameters differ by name (they do not).
pub fn satellite(b_over_a: f64, r: f64, e: f64) -> Result<EtkinSatelliteEccentric> {
    let parameters = crate::etkin::Satellite { e, ..table_i(b_over_a, r) };
    Ok(lagrange_runtime::model::with_parameters_of(&parameters)?)
}

/// The multipliers' and the forced pitch's summary at one eccentricity.
///
/// # Errors
///
/// When the Floquet analysis or the shooting fails.
pub fn point(b_over_a: f64, r: f64, e: f64) -> Result<EccentricPoint> {
    let model = satellite(b_over_a, r, e)?;
    let analysis = floquet_of(&model, &floquet_tolerances()).with_context(|| format!("Floquet analysis at e = {e}"))?;
    let samples: Vec<f64> = (0..128).map(|k| std::f64::consts::TAU * k as f64 / 128.0).collect();
    let response = periodic_response_of(&model, &samples, &floquet_tolerances())
        .with_context(|| format!("forced response at e = {e}"))?;
    let theta_amplitude = response.iter().map(|state| state[0].abs()).fold(0.0, f64::max);
    Ok(EccentricPoint { e, max_multiplier: analysis.largest_modulus, theta_amplitude })
}

/// The sweep over `eccentricities`, in parallel.
///
/// # Errors
///
/// The first point that fails.
pub fn sweep(b_over_a: f64, r: f64, eccentricities: &[f64]) -> Result<Vec<EccentricPoint>> {
    in_parallel(eccentricities, &ProgressBar::hidden(), |&e| point(b_over_a, r, e))
}

/// `e,max_multiplier,theta_amplitude` rows.
pub fn csv(points: &[EccentricPoint]) -> String {
    let mut out = String::from("e,max_multiplier,theta_amplitude\n");
    for point in points {
        out.push_str(&format!("{},{:.12},{:.12}\n", point.e, point.max_multiplier, point.theta_amplitude));
    }
    out
}

/// Writes `etkin_eccentric.svg` and `etkin_eccentric.png` into `out`: the largest multiplier
/// and the forced pitch amplitude against e.
///
/// # Errors
///
/// When a file cannot be written.
pub fn plot(points: &[EccentricPoint], out: &Path) -> Result<()> {
    let panel = |title: &str, value: fn(&EccentricPoint) -> f64| {
        let curve = Curve::new("", points.iter().map(|p| (p.e, Some(value(p)))), colour(0));
        Panel::new(title, "eccentricity e", "", vec![curve])
    };
    let panels = [
        panel("largest Floquet multiplier", |point| point.max_multiplier),
        panel("forced pitch amplitude |θ|, rad", |point| point.theta_amplitude),
    ];
    let title = "Etkin's satellite (b/a = 5, r = 0.4) in a Kepler orbit";
    write_panels(&out.join("etkin_eccentric.svg"), title, 2, (500, 400), &panels)
}
