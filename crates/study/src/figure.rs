//! Figures of panels of curves, for reports built on the studies (a paper's figures): each panel
//! titled axes with named curves, broken where a value is missing and clipped at the top of a
//! given range, drawn as SVG and as PNG from one description.

use std::path::Path;

use anyhow::Result;
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::draw::{clipped_segments, drawable, plot_error, register_font};

/// Colours of successive curves (matplotlib's `tab10` without its grey).
pub const PALETTE: [RGBColor; 9] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
    RGBColor(188, 189, 34),
];

/// The `index`th colour of [`PALETTE`], cyclically.
pub fn colour(index: usize) -> RGBColor {
    PALETTE[index % PALETTE.len()]
}

/// How a curve is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stroke {
    /// A solid line.
    Line,
    /// A dashed line.
    Dashed,
    /// A cross at each point, no line.
    Crosses,
    /// A dot at each point, no line (values that may jump between neighbours).
    Dots,
}

/// A curve of a [`Panel`]: `(x, y, key)` points, broken where `y` is `None` or the key changes;
/// named in the legend unless its name is empty.
#[derive(Clone, Debug, PartialEq)]
pub struct Curve {
    /// The legend's entry.
    pub name: String,
    /// The points.
    pub points: Vec<(f64, Option<f64>, usize)>,
    /// How it is drawn.
    pub stroke: Stroke,
    /// Its colour.
    pub colour: RGBColor,
}

impl Curve {
    /// A solid curve through `points`, a `None` y breaking it.
    pub fn new(
        name: impl Into<String>,
        points: impl IntoIterator<Item = (f64, Option<f64>)>,
        colour: RGBColor,
    ) -> Curve {
        Curve {
            name: name.into(),
            points: points.into_iter().map(|(x, y)| (x, y, 0)).collect(),
            stroke: Stroke::Line,
            colour,
        }
    }

    /// This curve drawn with `stroke`.
    pub fn stroked(self, stroke: Stroke) -> Curve {
        Curve { stroke, ..self }
    }

    /// Dashed vertical lines at `xs` from `low` to `high`.
    pub fn verticals(name: impl Into<String>, xs: &[f64], (low, high): (f64, f64)) -> Curve {
        let points = xs.iter().enumerate();
        Curve {
            name: name.into(),
            points: points.flat_map(|(key, &x)| [(x, Some(low), key), (x, Some(high), key)]).collect(),
            stroke: Stroke::Dashed,
            colour: BLACK,
        }
    }
}

/// One panel of a figure.
#[derive(Clone, Debug, PartialEq)]
pub struct Panel {
    /// The caption.
    pub title: String,
    /// The x axis's label.
    pub x_label: String,
    /// The y axis's label.
    pub y_label: String,
    /// The x range; by default that of the points.
    pub x_range: Option<(f64, f64)>,
    /// The y range, the curves clipped at its top; by default that of the finite points with a
    /// margin of 5 %.
    pub y_range: Option<(f64, f64)>,
    /// A logarithmic x axis (over the positive x values).
    pub log_x: bool,
    /// A logarithmic y axis.
    pub log_y: bool,
    /// The curves.
    pub curves: Vec<Curve>,
}

impl Panel {
    /// A panel of `curves` on linear axes fitted to them.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
        curves: Vec<Curve>,
    ) -> Panel {
        Panel {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            x_range: None,
            y_range: None,
            log_x: false,
            log_y: false,
            curves,
        }
    }

    /// The extent of the curves' points: `(x_low, x_high)` and `(y_low, y_high)` over the finite
    /// y values, each a unit wide when the points do not span it.
    fn extent(&self) -> ((f64, f64), (f64, f64)) {
        let (mut x, mut y) = ((f64::INFINITY, f64::NEG_INFINITY), (f64::INFINITY, f64::NEG_INFINITY));
        for &(px, py, _) in self.curves.iter().flat_map(|curve| &curve.points) {
            if !self.log_x || px > 0.0 {
                x = (x.0.min(px), x.1.max(px));
            }
            if let Some(py) = py.filter(|py| py.is_finite()) {
                y = (y.0.min(py), y.1.max(py));
            }
        }
        let widen = |(low, high): (f64, f64)| {
            if low.is_finite() && high > low {
                (low, high)
            } else if low.is_finite() {
                (low - 0.5, high + 0.5)
            } else {
                (0.0, 1.0)
            }
        };
        // A logarithmic axis over no positive span shows two decades either side of 1.
        let x_range = if self.log_x && !(x.0.is_finite() && x.1 > x.0) { (1e-2, 1e2) } else { widen(x) };
        // Each side scaled before subtracting, so that a record near ±f64::MAX has a finite
        // margin.
        let (y_low, y_high) = drawable(widen(y));
        let margin = 0.05 * y_high - 0.05 * y_low;
        (drawable(x_range), drawable((y_low - margin, y_high + margin)))
    }
}

/// Writes `panels`, `columns` to a row and each `panel_size` pixels, under `title`, as SVG at
/// `path` and as PNG beside it (`path` with the extension `png`).
///
/// # Errors
///
/// When drawing fails or a file cannot be written.
pub fn write_panels(path: &Path, title: &str, columns: usize, panel_size: (u32, u32), panels: &[Panel]) -> Result<()> {
    register_font();
    let columns = columns.max(1);
    let rows = panels.len().div_ceil(columns).max(1);
    let size = (panel_size.0 * columns as u32, 40 + panel_size.1 * rows as u32);
    draw_panels(SVGBackend::new(path, size).into_drawing_area(), title, (rows, columns), panels)?;
    draw_panels(
        BitMapBackend::new(&path.with_extension("png"), size).into_drawing_area(),
        title,
        (rows, columns),
        panels,
    )
}

fn draw_panels<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    title: &str,
    grid: (usize, usize),
    panels: &[Panel],
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(plot_error)?;
    let root = root.titled(title, ("sans-serif", 20)).map_err(plot_error)?;
    for (area, panel) in root.split_evenly(grid).iter().zip(panels) {
        let (x_range, fitted) = panel.extent();
        let (x_low, x_high) = panel.x_range.unwrap_or(x_range);
        let (y_low, y_high) = panel.y_range.unwrap_or(fitted);
        let mut builder = ChartBuilder::on(area);
        builder.caption(&panel.title, ("sans-serif", 17)).margin(14).x_label_area_size(45).y_label_area_size(75);
        macro_rules! draw {
            ($chart:expr) => {{
                let mut chart = $chart.map_err(plot_error)?;
                chart
                    .configure_mesh()
                    .x_desc(panel.x_label.as_str())
                    .y_desc(panel.y_label.as_str())
                    .label_style(("sans-serif", 14))
                    .draw()
                    .map_err(plot_error)?;
                draw_curves(&mut chart, panel, y_high)?;
            }};
        }
        match (panel.log_x, panel.log_y) {
            (false, false) => draw!(builder.build_cartesian_2d(x_low..x_high, y_low..y_high)),
            (false, true) => {
                draw!(builder.build_cartesian_2d(x_low..x_high, (y_low..y_high).log_scale()))
            }
            (true, false) => {
                draw!(builder.build_cartesian_2d((x_low..x_high).log_scale(), y_low..y_high))
            }
            (true, true) => {
                draw!(builder.build_cartesian_2d((x_low..x_high).log_scale(), (y_low..y_high).log_scale()))
            }
        }
    }
    root.present().map_err(plot_error)?;
    Ok(())
}

fn draw_curves<'a, DB: DrawingBackend + 'a, X, Y>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
    panel: &Panel,
    top: f64,
) -> Result<()>
where
    DB::ErrorType: 'static,
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    for curve in &panel.curves {
        let style = curve.colour.stroke_width(2);
        let segments = match curve.stroke {
            Stroke::Crosses | Stroke::Dots => vec![curve
                .points
                .iter()
                .filter_map(|&(x, y, _)| Some((x, y?)).filter(|(_, y)| y.is_finite()))
                .collect()],
            Stroke::Line | Stroke::Dashed => clipped_segments(&curve.points, top),
        };
        for (index, segment) in segments.into_iter().enumerate() {
            let drawn = match curve.stroke {
                Stroke::Crosses => chart.draw_series(segment.into_iter().map(|point| Cross::new(point, 4, style))),
                Stroke::Dots => {
                    chart.draw_series(segment.into_iter().map(|point| Circle::new(point, 2, style.filled())))
                }
                Stroke::Dashed => chart.draw_series(DashedLineSeries::new(segment, 8, 5, style)),
                Stroke::Line => chart.draw_series(LineSeries::new(segment, style)),
            }
            .map_err(plot_error)?;
            if index == 0 && !curve.name.is_empty() {
                drawn.label(curve.name.as_str()).legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], style));
            }
        }
    }
    // A legend of more than a dozen entries would hide the chart.
    let named = panel.curves.iter().filter(|curve| !curve.name.is_empty()).count();
    if (1..=12).contains(&named) {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 13))
            .draw()
            .map_err(plot_error)?;
    }
    Ok(())
}
