//! The study's plots, each written as PNG and SVG from one description.

use std::path::Path;

use anyhow::{anyhow, Result};
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::draw::{drawable, register_font};
use crate::figure::{colour, write_panels, Curve, Panel, Stroke};
use crate::output::{unwrapped_phases, FrequencyResponse};
use crate::{BoundaryPoint, Point, Sweep};

const SIZE: (u32, u32) = (900, 600);

/// A named curve; a `None` y breaks the line.
type Series = (String, Vec<(f64, Option<f64>)>);

/// One chart of named series, as a [`Panel`] of [`Curve`]s in the palette's colours: dots
/// where values may jump between neighbours (`markers`), lines otherwise.
fn chart(x_label: &str, y_label: &str, series: Vec<Series>, markers: bool, log_x: bool) -> Panel {
    let stroke = if markers { Stroke::Dots } else { Stroke::Line };
    let curves = series
        .into_iter()
        .enumerate()
        .map(|(index, (name, points))| Curve::new(name, points, colour(index)).stroked(stroke))
        .collect();
    Panel { log_x, ..Panel::new("", x_label, y_label, curves) }
}

/// Writes `panels`, stacked, as `stem.svg` and `stem.png` in `out` under `title`, and adds the
/// file names to `files`.
fn save_charts(out: &Path, stem: &str, title: &str, panels: &[Panel], files: &mut Vec<String>) -> Result<()> {
    // Stacked charts share the width and take three quarters of the height each.
    let size = if panels.len() > 1 { (SIZE.0, SIZE.1 * 3 / 4) } else { SIZE };
    write_panels(&out.join(format!("{stem}.svg")), title, 1, size, panels)?;
    files.push(format!("{stem}.png"));
    files.push(format!("{stem}.svg"));
    Ok(())
}

fn plotting<E: std::fmt::Debug>(error: E) -> anyhow::Error {
    anyhow!("drawing a plot: {error:?}")
}

/// A line chart of named curves as `stem.png` and `stem.svg` in `out`, for reports built on the
/// studies (a paper's figure); the file names are added to `files`.
///
/// # Errors
///
/// Failing to draw or write.
pub fn line_chart(
    out: &Path,
    stem: &str,
    title: &str,
    x_label: &str,
    y_label: &str,
    curves: &[(String, Vec<(f64, f64)>)],
    files: &mut Vec<String>,
) -> Result<()> {
    let series = curves
        .iter()
        .map(|(name, points)| (name.clone(), points.iter().map(|&(x, y)| (x, Some(y))).collect()))
        .collect();
    let chart = chart(x_label, y_label, series, false, false);
    save_charts(out, stem, title, &[chart], files)
}

/// The plots of a one-parameter sweep: natural frequency and damping ratio of each mode, the
/// root locus, and the solved unknowns.
pub fn sweep_plots(
    out: &Path,
    model: &str,
    sweep: &Sweep,
    points: &[Point],
    has_unknowns: bool,
    files: &mut Vec<String>,
) -> Result<()> {
    let modes = points
        .iter()
        .filter_map(|point| point.outcome.as_ref().ok())
        .map(|analysed| analysed.modes.len())
        .max()
        .unwrap_or(0);
    let per_mode = |value: &dyn Fn(&lagrange_runtime::modal::Mode) -> f64| -> Vec<Series> {
        (0..modes)
            .map(|index| {
                let points = points
                    .iter()
                    .map(|point| {
                        (
                            point.values[0],
                            point
                                .outcome
                                .as_ref()
                                .ok()
                                .and_then(|analysed| analysed.modes.get(index))
                                .map(|shape| value(&shape.mode)),
                        )
                    })
                    .collect();
                (format!("mode {}", index + 1), points)
            })
            .collect()
    };
    let per_mode_chart = |y_label: &str, series| chart(&sweep.name, y_label, series, true, false);
    save_charts(
        out,
        "frequency",
        &format!("{model}: natural frequencies"),
        &[per_mode_chart("ω_n, rad per unit time", per_mode(&|mode| mode.natural_frequency))],
        files,
    )?;
    save_charts(
        out,
        "damping",
        &format!("{model}: damping ratios"),
        &[per_mode_chart("ζ", per_mode(&|mode| mode.damping_ratio))],
        files,
    )?;

    // The root locus: every eigenvalue's branch, followed from point to point.
    let eigenvalues: Vec<Vec<lagrange_runtime::nalgebra::Complex<f64>>> = points
        .iter()
        .filter_map(|point| point.outcome.as_ref().ok())
        .map(|analysed| analysed.eigenvalues.clone())
        .collect();
    let branches = lagrange_runtime::locus::track_branches(&eigenvalues).unwrap_or_default();
    let series = branches
        .iter()
        .enumerate()
        .map(|(index, branch)| {
            (format!("branch {}", index + 1), branch.iter().map(|value| (value.re, Some(value.im))).collect())
        })
        .collect();
    let title = format!(
        "{model}: root locus over {} = {} … {}",
        sweep.name,
        sweep.values[0],
        sweep.values[sweep.values.len() - 1]
    );
    let locus = chart("Re λ", "Im λ", series, true, false);
    save_charts(out, "root_locus", &title, &[locus], files)?;

    if has_unknowns {
        let names: Vec<&str> = crate::unknown_names(points);
        let series = names
            .iter()
            .enumerate()
            .map(|(index, name)| {
                let values = points
                    .iter()
                    .map(|point| {
                        (
                            point.values[0],
                            point
                                .outcome
                                .as_ref()
                                .ok()
                                .and_then(|analysed| analysed.unknowns.get(index))
                                .map(|unknown| unknown.value),
                        )
                    })
                    .collect();
                (name.to_string(), values)
            })
            .collect();
        let unknowns = chart(&sweep.name, &names.join(", "), series, false, false);
        let title = format!("{model}: the operating point's unknowns");
        save_charts(out, "unknowns", &title, &[unknowns], files)?;
    }
    Ok(())
}

/// The magnitude of each coordinate's steady response to a small parameter's forcing, per
/// unit of it, against the swept parameter (a gap at a resonance).
pub fn small_parameter_response(
    out: &Path,
    model: &str,
    sweep: &Sweep,
    points: &[Point],
    files: &mut Vec<String>,
) -> Result<()> {
    let responses: Vec<Option<&crate::SmallParameterResponse>> =
        points.iter().map(|point| point.outcome.as_ref().ok()?.small_parameter_response.as_ref()).collect();
    let coordinates =
        responses.iter().flatten().map(|response| response.coordinates.clone()).next().unwrap_or_default();
    let series = coordinates
        .iter()
        .enumerate()
        .map(|(index, coordinate)| {
            let values = points
                .iter()
                .zip(&responses)
                .map(|(point, response)| {
                    let amplitude =
                        response.and_then(|response| response.amplitudes.as_ref().ok()?.get(index).copied());
                    (point.values[0], amplitude.map(|value| value.norm()))
                })
                .collect();
            (format!("|{coordinate}|"), values)
        })
        .collect();
    let response = chart(&sweep.name, "amplitude per unit small parameter", series, false, false);
    let title = format!("{model}: steady response per unit small parameter");
    save_charts(out, "small_parameter_response", &title, &[response], files)
}

/// The Bode plot: magnitude in dB and phase in degrees of every input–output pair.
pub fn bode(out: &Path, model: &str, response: &FrequencyResponse, files: &mut Vec<String>) -> Result<()> {
    let phases = unwrapped_phases(response);
    let label = |(input, output): &(String, String)| format!("{output} / {input}");
    let magnitude = response
        .pairs
        .iter()
        .enumerate()
        .map(|(pair, names)| {
            let points = response
                .rows
                .iter()
                .map(|(omega, values)| (*omega, values.as_ref().map(|values| 20.0 * values[pair].norm().log10())))
                .collect();
            (label(names), points)
        })
        .collect();
    let phase = response
        .pairs
        .iter()
        .enumerate()
        .map(|(pair, names)| {
            (
                label(names),
                response.rows.iter().zip(&phases[pair]).map(|((omega, _), phase)| (*omega, *phase)).collect(),
            )
        })
        .collect();
    let frequency = "ω, rad per unit time";
    let charts = [
        chart(frequency, "magnitude, dB", magnitude, false, true),
        chart(frequency, "phase, degrees", phase, false, true),
    ];
    save_charts(out, "frequency_response", &format!("{model}: frequency response"), &charts, files)
}

/// The two-parameter stability chart: the grid's verdicts and the bisected boundary.
pub fn stability_chart(
    out: &Path,
    model: &str,
    first: &Sweep,
    second: &Sweep,
    points: &[Point],
    boundary: &[BoundaryPoint],
    files: &mut Vec<String>,
) -> Result<()> {
    register_font();
    let png = out.join("stability.png");
    {
        let root = BitMapBackend::new(&png, SIZE).into_drawing_area();
        draw_stability(&root, model, first, second, points, boundary)?;
        root.present().map_err(plotting)?;
    }
    let svg = out.join("stability.svg");
    {
        let root = SVGBackend::new(&svg, SIZE).into_drawing_area();
        draw_stability(&root, model, first, second, points, boundary)?;
        root.present().map_err(plotting)?;
    }
    files.push("stability.png".into());
    files.push("stability.svg".into());
    Ok(())
}

/// The range of a stability chart's axis: its values with a margin of 4 % (5 % of the value, or
/// 1, when they do not span anything), within what plotters can draw.
fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut low, mut high) = (f64::INFINITY, f64::NEG_INFINITY);
    for value in values.filter(|value| value.is_finite()) {
        low = low.min(value);
        high = high.max(value);
    }
    if !low.is_finite() {
        return (0.0, 1.0);
    }
    // Each side scaled before subtracting, so that ends near ±f64::MAX give a finite width.
    if 0.5 * high - 0.5 * low <= 0.5e-12 * low.abs().max(high.abs()).max(1e-300) {
        let pad = if low == 0.0 { 1.0 } else { 0.05 * low.abs() };
        return drawable((low - pad, high + pad));
    }
    let pad = 0.04 * high - 0.04 * low;
    drawable((low - pad, high + pad))
}

fn draw_stability<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    model: &str,
    first: &Sweep,
    second: &Sweep,
    points: &[Point],
    boundary: &[BoundaryPoint],
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(plotting)?;
    let (x_low, x_high) = range(first.values.iter().copied());
    let (y_low, y_high) = range(second.values.iter().copied());
    let mut context = ChartBuilder::on(root)
        .caption(format!("{model}: stability (blue stable, red unstable, black boundary)"), ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(70)
        .build_cartesian_2d(x_low..x_high, y_low..y_high)
        .map_err(plotting)?;
    context
        .configure_mesh()
        .x_desc(first.name.as_str())
        .y_desc(second.name.as_str())
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(plotting)?;
    let half = |values: &[f64]| {
        if values.len() > 1 {
            0.5 * (values[values.len() - 1] - values[0]).abs() / (values.len() - 1) as f64
        } else {
            0.5
        }
    };
    let (dx, dy) = (half(&first.values), half(&second.values));
    let stable = RGBColor(150, 190, 235);
    let unstable = RGBColor(235, 150, 150);
    let failed = RGBColor(200, 200, 200);
    context
        .draw_series(points.iter().map(|point| {
            let (a, b) = (point.values[0], point.values[1]);
            let color = match &point.outcome {
                Ok(analysed) if analysed.stable => stable,
                Ok(_) => unstable,
                Err(_) => failed,
            };
            Rectangle::new([(a - dx, b - dy), (a + dx, b + dy)], color.filled())
        }))
        .map_err(plotting)?;
    context
        .draw_series(boundary.iter().map(|point| Circle::new((point.first, point.second), 3, BLACK.filled())))
        .map_err(plotting)?;
    Ok(())
}
