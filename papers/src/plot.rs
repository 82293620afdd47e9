//! SVG plots of the damping-design study, one file per case with one panel per swept parameter.
//!
//! plotters is used without default features and with the font the study crate ships
//! (`lagrange_study::register_font`): the SVG backend writes text as SVG `<text>` elements that
//! the viewer renders with its own fonts, and the bitmap backend draws it with that font, so no
//! system font is needed.

use std::path::Path;

use anyhow::{anyhow, Result};
use lagrange_study::{clipped_segments, plot_error};
use plotters::prelude::*;

use crate::{Case, Study};

/// The font family asked of the SVG viewer.
const FONT: &str = "sans-serif";

/// Plots the studies of one case into an SVG file at `path`.
///
/// # Errors
///
/// When the case has no study or the file cannot be written.
pub fn plot_studies(studies: &[Study], case: Case, figure: &str, path: &Path) -> Result<()> {
    let studies: Vec<&Study> = studies.iter().filter(|study| study.case == case).collect();
    if studies.is_empty() {
        return Err(anyhow!("no study of the {} case to plot", case.name()));
    }
    let columns = 2;
    let rows = studies.len().div_ceil(columns);
    let size = (1200, 40 + 430 * rows as u32);
    lagrange_study::register_font();
    let root = SVGBackend::new(path, size).into_drawing_area();
    root.fill(&WHITE).map_err(plot_error)?;
    let title = format!(
        "Least-damped time constant, {} case (cf. the paper's {figure})",
        case.name()
    );
    let root = root.titled(&title, (FONT, 24)).map_err(plot_error)?;
    for (panel, study) in root.split_evenly((rows, columns)).iter().zip(&studies) {
        plot_study(panel, study)?;
    }
    root.present().map_err(plot_error)?;
    Ok(())
}

/// The y axis reaches at most this many times the nominal design's time constant, so that the
/// blow-up near zero damping does not flatten the rest of the curve.
const Y_CAP_OVER_NOMINAL: f64 = 4.0;

/// One panel: the time constant against the swept value, broken where some mode does not decay
/// (those values are marked on the axis in red) and clipped at the top of the axis, with the
/// nominal value as a dashed line.
fn plot_study<DB: DrawingBackend>(
    panel: &DrawingArea<DB, plotters::coord::Shift>,
    study: &Study,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let low = study.points.first().map_or(0.0, |point| point.value);
    let high = study.points.last().map_or(1.0, |point| point.value);
    let largest = study
        .points
        .iter()
        .filter_map(|point| point.least_damped_time_constant_s)
        .fold(0.0_f64, f64::max);
    let at_nominal = study.at_nominal().unwrap_or(largest);
    let top = (1.1 * largest).min(Y_CAP_OVER_NOMINAL * at_nominal);
    let top = if top > 0.0 { top } else { 1.0 };
    let clipped = if largest > top {
        format!(", clipped at {top:.0} s")
    } else {
        String::new()
    };
    let mut chart = ChartBuilder::on(panel)
        .caption(
            format!(
                "{} (nominal {}{clipped})",
                study.parameter.label, study.nominal
            ),
            (FONT, 18),
        )
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(low..high, 0.0..top)
        .map_err(plot_error)?;
    chart
        .configure_mesh()
        .x_desc(study.parameter.label)
        .y_desc("least-damped time to 1/e, s")
        .label_style((FONT, 13))
        .draw()
        .map_err(plot_error)?;
    chart
        .draw_series(DashedLineSeries::new(
            [(study.nominal, 0.0), (study.nominal, top)],
            6,
            4,
            RGBColor(220, 110, 0).stroke_width(2),
        ))
        .map_err(plot_error)?;
    let points: Vec<(f64, Option<f64>, usize)> = study
        .points
        .iter()
        .map(|point| (point.value, point.least_damped_time_constant_s, 0))
        .collect();
    for segment in clipped_segments(&points, top) {
        chart
            .draw_series(LineSeries::new(segment, BLUE.stroke_width(2)))
            .map_err(plot_error)?;
    }
    let unstable = study.points.iter().filter(|point| !point.stable());
    chart
        .draw_series(unstable.map(|point| Cross::new((point.value, 0.0), 4, RED.stroke_width(2))))
        .map_err(plot_error)?;
    Ok(())
}
