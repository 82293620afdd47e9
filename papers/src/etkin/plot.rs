//! SVG plots: the analogues of the paper's Figs. 3.2–3.5.
//!
//! As for the Bainum report, plotters runs without default features: text is written as SVG
//! `<text>` elements that the viewer renders with its own fonts, so no font is needed here.

use std::path::Path;

use anyhow::Result;
use plotters::prelude::*;

use lagrange_study::{clipped_segments, plot_error};

use super::{
    Convention, DampingSweep, ModalQuantities, Resonances, ResponseSweep, ANCHOR_B_OVER_A,
};

/// The font family asked of the SVG viewer.
const FONT: &str = "sans-serif";

/// Colours of successive curves.
const PALETTE: [RGBColor; 9] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(23, 190, 207),
];

/// The damping parameters whose response curves are drawn (all of Table I's are in the JSON;
/// `r = 0` is left out, whose curve is infinite at the free-hinge resonances).
pub const RESPONSE_PLOT_R: [f64; 6] = [0.05, 0.1, 0.2, 0.4, 0.6, 1.0];

/// The orbits-to-half-amplitude axis ends here; longer times (towards `r = 0`) are clipped.
const HALF_AMPLITUDE_TOP: f64 = 4.0;

/// The colour of the symmetric mode's curves.
const SYMMETRIC_COLOUR: RGBColor = RGBColor(0, 0, 0);

/// Which quantity of a mode a damping plot shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ModePlot {
    /// Orbits to half amplitude (the paper's Fig. 3.2).
    OrbitsToHalf,
    /// Period in orbits (Fig. 3.3).
    Period,
}

/// Which amplitude a response plot shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ResponsePlot {
    /// `|θ0/e|`, the body (Fig. 3.4).
    Theta,
    /// `|α0/e|`, the rods (Fig. 3.5).
    Alpha,
}

/// One quantity of a mode, if defined.
type ModeValue = fn(&ModalQuantities) -> Option<f64>;

/// Plots the least-damped antisymmetric mode against `r` for each swept `b/a`, and the
/// symmetric mode at `b/a = 5` dashed, as SVG at `path` and PNG beside it.
///
/// # Errors
///
/// When the file cannot be written.
pub fn plot_damping(
    sweeps: &[DampingSweep],
    quantity: ModePlot,
    convention: Convention,
    path: &Path,
) -> Result<()> {
    let (title, y_label, value, top): (&str, &str, ModeValue, f64) = match quantity {
        ModePlot::OrbitsToHalf => (
            "Orbits to half amplitude, least-damped antisymmetric mode (cf. the paper's Fig. 3.2)",
            "orbits to 1/2 amplitude",
            |mode| mode.orbits_to_half,
            HALF_AMPLITUDE_TOP,
        ),
        ModePlot::Period => {
            let longest = sweeps
                .iter()
                .flat_map(|sweep| &sweep.points)
                .flat_map(|point| {
                    [
                        point.least_damped_antisymmetric.period_orbits,
                        point.least_damped_symmetric.period_orbits,
                    ]
                })
                .flatten()
                .fold(0.1_f64, f64::max);
            (
                "Period of the least-damped antisymmetric mode (cf. the paper's Fig. 3.3)",
                "period, orbits",
                |mode| mode.period_orbits,
                1.1 * longest,
            )
        }
    };
    lagrange_study::register_font();
    // The same drawing as SVG at `path` and as PNG beside it.
    let png = path.with_extension("png");
    macro_rules! draw {
        ($root:expr) => {{
            let root = $root;
            root.fill(&WHITE).map_err(plot_error)?;
            let root = root
                .titled(
                    &format!("{title}, {} convention", convention.name()),
                    (FONT, 20),
                )
                .map_err(plot_error)?;
            let mut chart = ChartBuilder::on(&root)
                .margin(16)
                .x_label_area_size(45)
                .y_label_area_size(70)
                .build_cartesian_2d(0.0..1.0, 0.0..top)
                .map_err(plot_error)?;
            chart
                .configure_mesh()
                .x_desc("hinge damping r = c/(n0 B_b)")
                .y_desc(y_label)
                .label_style((FONT, 14))
                .draw()
                .map_err(plot_error)?;
            for (index, sweep) in sweeps.iter().enumerate() {
                let colour = PALETTE[index % PALETTE.len()];
                // The period curve is broken where another mode becomes the least damped (its period
                // jumps there); the time to half amplitude is continuous across such a switch.
                let points: Vec<(f64, Option<f64>, usize)> = sweep
                    .points
                    .iter()
                    .map(|point| {
                        let key = if quantity == ModePlot::Period {
                            point.least_damped_branch
                        } else {
                            0
                        };
                        (point.r, value(&point.least_damped_antisymmetric), key)
                    })
                    .collect();
                draw_broken(
                    &mut chart,
                    &points,
                    top,
                    colour,
                    &format!("b/a = {}", sweep.b_over_a),
                    false,
                )?;
            }
            if let Some(sweep) = sweeps
                .iter()
                .find(|sweep| sweep.b_over_a == ANCHOR_B_OVER_A)
            {
                let points: Vec<(f64, Option<f64>, usize)> = sweep
                    .points
                    .iter()
                    .map(|point| (point.r, value(&point.least_damped_symmetric), 0))
                    .collect();
                let label = format!("b/a = {}, symmetric mode", sweep.b_over_a);
                draw_broken(&mut chart, &points, top, SYMMETRIC_COLOUR, &label, true)?;
            }
            draw_legend(&mut chart)?;
            root.present().map_err(plot_error)?;
        }};
    }
    draw!(SVGBackend::new(path, (1000, 700)).into_drawing_area());
    draw!(BitMapBackend::new(&png, (1000, 700)).into_drawing_area());
    Ok(())
}

/// Plots `|θ0/e|` or `|α0/e|` against `b/a` for the damping parameters of [`RESPONSE_PLOT_R`],
/// on a logarithmic axis, with the resonance conditions as dashed vertical lines.
///
/// # Errors
///
/// When the file cannot be written.
pub fn plot_response(
    sweep: &ResponseSweep,
    resonances: &Resonances,
    amplitude: ResponsePlot,
    convention: Convention,
    path: &Path,
) -> Result<()> {
    let (title, y_label) = match amplitude {
        ResponsePlot::Theta => (
            "Body pitch amplitude |θ0/e| (cf. the paper's Fig. 3.4)",
            "|θ0/e|",
        ),
        ResponsePlot::Alpha => (
            "Stabilizer amplitude |α0/e| (cf. the paper's Fig. 3.5)",
            "|α0/e|",
        ),
    };
    let low = sweep.b_over_a.first().copied().unwrap_or(1.0);
    let high = sweep.b_over_a.last().copied().unwrap_or(11.0);
    lagrange_study::register_font();
    // The same drawing as SVG at `path` and as PNG beside it.
    let png = path.with_extension("png");
    macro_rules! draw {
        ($root:expr) => {{
            let root = $root;
            root.fill(&WHITE).map_err(plot_error)?;
            let root = root
                .titled(
                    &format!("{title}, {} convention", convention.name()),
                    (FONT, 20),
                )
                .map_err(plot_error)?;
            let plotted: Vec<f64> = sweep
                .curves
                .iter()
                .filter(|curve| RESPONSE_PLOT_R.contains(&curve.r))
                .flat_map(|curve| match amplitude {
                    ResponsePlot::Theta => &curve.theta,
                    ResponsePlot::Alpha => &curve.alpha,
                })
                .flatten()
                .copied()
                .filter(|value| value.is_finite() && *value > 0.0)
                .collect();
            // Whole decades around the curves.
            let decade = |value: f64, round: fn(f64) -> f64| 10f64.powf(round(value.log10()));
            let bottom = decade(plotted.iter().copied().fold(1.0, f64::min), f64::floor);
            let top = decade(plotted.iter().copied().fold(10.0, f64::max), f64::ceil);
            let mut chart = ChartBuilder::on(&root)
                .margin(16)
                .x_label_area_size(45)
                .y_label_area_size(70)
                .build_cartesian_2d(low..high, (bottom..top).log_scale())
                .map_err(plot_error)?;
            chart
                .configure_mesh()
                .x_desc("b/a")
                .y_desc(format!("{y_label} (per unit eccentricity)"))
                .label_style((FONT, 14))
                .draw()
                .map_err(plot_error)?;
            let marks = [
                (&resonances.free_hinge, "free hinge, r = 0"),
                (&resonances.locked, "hinges locked"),
            ];
            for (mark_index, (locations, label)) in marks.iter().enumerate() {
                let colour = if mark_index == 0 {
                    RGBColor(120, 120, 120)
                } else {
                    RGBColor(0, 0, 0)
                };
                for (index, &x) in locations.iter().enumerate() {
                    let series = chart
                        .draw_series(DashedLineSeries::new(
                            [(x, bottom), (x, top)],
                            4,
                            4,
                            colour.stroke_width(1),
                        ))
                        .map_err(plot_error)?;
                    if index == 0 {
                        series
                            .label(format!("resonance, {label}"))
                            .legend(move |(x, y)| {
                                PathElement::new([(x, y), (x + 20, y)], colour.stroke_width(1))
                            });
                    }
                }
            }
            for (index, &r) in RESPONSE_PLOT_R.iter().enumerate() {
                let Some(curve) = sweep.curves.iter().find(|curve| curve.r == r) else {
                    continue;
                };
                let values = match amplitude {
                    ResponsePlot::Theta => &curve.theta,
                    ResponsePlot::Alpha => &curve.alpha,
                };
                let points: Vec<(f64, Option<f64>, usize)> = sweep
                    .b_over_a
                    .iter()
                    .zip(values)
                    .map(|(&x, &value)| (x, value, 0))
                    .collect();
                draw_broken(
                    &mut chart,
                    &points,
                    top,
                    PALETTE[index % PALETTE.len()],
                    &format!("r = {r}"),
                    false,
                )?;
            }
            draw_legend(&mut chart)?;
            root.present().map_err(plot_error)?;
        }};
    }
    draw!(SVGBackend::new(path, (1100, 700)).into_drawing_area());
    draw!(BitMapBackend::new(&png, (1100, 700)).into_drawing_area());
    Ok(())
}

/// Draws a curve broken where a value is missing or its key changes, and clipped at `top`: a
/// run that crosses `top` ends (or starts) on it, at the linearly interpolated place, and an
/// infinite value counts as above `top`. The first run is labelled for the legend.
fn draw_broken<'a, DB: DrawingBackend + 'a, X, Y>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
    points: &[(f64, Option<f64>, usize)],
    top: f64,
    colour: RGBColor,
    label: &str,
    dashed: bool,
) -> Result<()>
where
    DB::ErrorType: 'static,
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    let style = colour.stroke_width(2);
    let mut labelled = false;
    for segment in clipped_segments(points, top) {
        let series = if dashed {
            chart
                .draw_series(DashedLineSeries::new(segment, 8, 5, style))
                .map_err(plot_error)?
        } else {
            chart
                .draw_series(LineSeries::new(segment, style))
                .map_err(plot_error)?
        };
        if !labelled {
            labelled = true;
            series
                .label(label.to_owned())
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], style));
        }
    }
    Ok(())
}

/// The legend, top right.
fn draw_legend<'a, DB: DrawingBackend + 'a, X, Y>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
) -> Result<()>
where
    DB::ErrorType: 'static,
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font((FONT, 14))
        .draw()
        .map_err(plot_error)
}
