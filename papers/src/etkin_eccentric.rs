//! Etkin's articulated satellite at finite eccentricity: the Floquet multipliers of its pitch
//! plane linearised about the local vertical in a Kepler orbit of eccentricity e, and the
//! amplitude of the pitch the orbit forces, from the generated `EtkinSatelliteEccentric` (the
//! orbit exact, the coefficients periodic in the true anomaly) and the runtime's Floquet
//! analysis and shooting.

use std::path::Path;

use anyhow::{Context, Result};
use lagrange_models::EtkinSatelliteEccentric;
use lagrange_runtime::{floquet_of, floquet_tolerances, periodic_response_of};
use plotters::prelude::*;
use rayon::prelude::*;

use crate::etkin::table_i;
use lagrange_study::{plot_error, write_svg_and_png, Figure};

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
    let parameters = crate::etkin::Satellite {
        e,
        ..table_i(b_over_a, r)
    };
    Ok(lagrange_runtime::with_parameters_of(&parameters)?)
}

/// The multipliers' and the forced pitch's summary at one eccentricity.
///
/// # Errors
///
/// When the Floquet analysis or the shooting fails.
pub fn point(b_over_a: f64, r: f64, e: f64) -> Result<EccentricPoint> {
    let model = satellite(b_over_a, r, e)?;
    let analysis = floquet_of(&model, &floquet_tolerances())
        .with_context(|| format!("Floquet analysis at e = {e}"))?;
    let samples: Vec<f64> = (0..128)
        .map(|k| std::f64::consts::TAU * k as f64 / 128.0)
        .collect();
    let response = periodic_response_of(&model, &samples, &floquet_tolerances())
        .with_context(|| format!("forced response at e = {e}"))?;
    let theta_amplitude = response
        .iter()
        .map(|state| state[0].abs())
        .fold(0.0, f64::max);
    Ok(EccentricPoint {
        e,
        max_multiplier: analysis.largest_modulus,
        theta_amplitude,
    })
}

/// The sweep over `eccentricities`, in parallel.
///
/// # Errors
///
/// The first point that fails.
pub fn sweep(b_over_a: f64, r: f64, eccentricities: &[f64]) -> Result<Vec<EccentricPoint>> {
    eccentricities
        .par_iter()
        .map(|&e| point(b_over_a, r, e))
        .collect()
}

/// `e,max_multiplier,theta_amplitude` rows.
pub fn csv(points: &[EccentricPoint]) -> String {
    let mut out = String::from("e,max_multiplier,theta_amplitude\n");
    for point in points {
        out.push_str(&format!(
            "{},{:.12},{:.12}\n",
            point.e, point.max_multiplier, point.theta_amplitude
        ));
    }
    out
}

/// A plotted quantity: its label and how to read it off a point.
type Series = (&'static str, fn(&EccentricPoint) -> f64);

/// The two panels against e.
struct EccentricFigure<'a>(&'a [EccentricPoint]);

impl Figure for EccentricFigure<'_> {
    fn draw<DB: DrawingBackend>(
        &self,
        root: DrawingArea<DB, plotters::coord::Shift>,
        text: bool,
    ) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let points = self.0;
        root.fill(&WHITE).map_err(plot_error)?;
        let panels = root.split_evenly((1, 2));
        let e_last = points
            .iter()
            .map(|point| point.e)
            .fold(0.0, f64::max)
            .max(1e-9);
        let series: [Series; 2] = [
            ("largest Floquet multiplier", |point| point.max_multiplier),
            ("forced pitch amplitude |θ|, rad", |point| {
                point.theta_amplitude
            }),
        ];
        for (panel, (label, value)) in panels.iter().zip(series) {
            let low = points.iter().map(value).fold(f64::INFINITY, f64::min);
            let high = points.iter().map(value).fold(f64::NEG_INFINITY, f64::max);
            let pad = 0.05 * (high - low).max(1e-12);
            let mut builder = ChartBuilder::on(panel);
            builder.margin(20);
            if text {
                builder
                    .caption(label, ("sans-serif", 18))
                    .x_label_area_size(40)
                    .y_label_area_size(60);
            }
            let mut chart = builder
                .build_cartesian_2d(0.0..e_last, (low - pad)..(high + pad))
                .map_err(plot_error)?;
            let mut mesh = chart.configure_mesh();
            if text {
                mesh.x_desc("eccentricity e");
            } else {
                mesh.x_labels(0).y_labels(0);
            }
            mesh.draw().map_err(plot_error)?;
            chart
                .draw_series(LineSeries::new(
                    points.iter().map(|point| (point.e, value(point))),
                    BLUE.stroke_width(2),
                ))
                .map_err(plot_error)?;
        }
        root.present().map_err(plot_error)?;
        Ok(())
    }
}

/// Writes `etkin_eccentric.svg` and `etkin_eccentric.png` (no text: the bitmap backend needs a
/// font the workspace does not ship) into `out`.
///
/// # Errors
///
/// When a file cannot be written.
pub fn plot(points: &[EccentricPoint], out: &Path) -> Result<()> {
    write_svg_and_png(
        &EccentricFigure(points),
        out,
        "etkin_eccentric",
        (1000, 420),
    )
}
