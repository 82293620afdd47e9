//! The pitch stability chart of a rigid satellite in an elliptic orbit: the largest Floquet
//! multiplier of the pitch linearised about θ = 0 (the orbit's forcing left out) over the
//! inertia ratio K = (A − C)/B and the eccentricity e, from the generated
//! `EllipticPitchSatellite` and the runtime's Floquet analysis.

use std::path::Path;

use anyhow::{Context, Result};
use indicatif::ProgressBar;
use lagrange_models::EllipticPitchSatellite;
use lagrange_runtime::{floquet_of, floquet_tolerances, FloquetStability};
use plotters::prelude::*;
use rayon::prelude::*;

use lagrange_study::{plot_error, write_svg_and_png, Figure};

/// One point of the chart.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChartPoint {
    /// The inertia ratio K.
    pub k: f64,
    /// The eccentricity.
    pub e: f64,
    /// The largest multiplier modulus.
    pub max_multiplier: f64,
    /// Whether no multiplier lies outside the unit circle (beyond the analysis' tolerance).
    pub stable: bool,
}

/// The grid `0, step, …, last`, by index (no accumulated rounding).
pub fn grid(step: f64, last: f64) -> Vec<f64> {
    let count = (last / step).round() as usize;
    (0..=count).map(|index| index as f64 * step).collect()
}

/// The chart over `ks × es`, in parallel; `progress` counts points.
///
/// # Errors
///
/// The first point whose Floquet analysis fails.
pub fn chart(ks: &[f64], es: &[f64], progress: &ProgressBar) -> Result<Vec<ChartPoint>> {
    progress.set_length((ks.len() * es.len()) as u64);
    let points: Vec<(f64, f64)> = ks
        .iter()
        .flat_map(|&k| es.iter().map(move |&e| (k, e)))
        .collect();
    points
        .par_iter()
        .map(|&(k, e)| {
            let analysis = floquet_of(
                &EllipticPitchSatellite { k, e, n: 1.0 },
                &floquet_tolerances(),
            )
            .with_context(|| format!("Floquet analysis at K = {k}, e = {e}"))?;
            progress.inc(1);
            Ok(ChartPoint {
                k,
                e,
                max_multiplier: analysis.largest_modulus,
                stable: analysis.stability != FloquetStability::Unstable,
            })
        })
        .collect()
}

/// `K,e,max_multiplier,stable` rows.
pub fn csv(points: &[ChartPoint]) -> String {
    let mut out = String::from("K,e,max_multiplier,stable\n");
    for point in points {
        out.push_str(&format!(
            "{},{},{:.12},{}\n",
            point.k, point.e, point.max_multiplier, point.stable
        ));
    }
    out
}

/// The chart: stable points white, unstable ones shaded by log₁₀ of the largest multiplier.
/// The chart, with its grid steps in K and e.
struct StabilityFigure<'a>(&'a [ChartPoint], (f64, f64));

impl Figure for StabilityFigure<'_> {
    fn draw<DB: DrawingBackend>(
        &self,
        root: DrawingArea<DB, plotters::coord::Shift>,
        text: bool,
    ) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let (points, step) = (self.0, self.1);
        root.fill(&WHITE).map_err(plot_error)?;
        let k_last = points.iter().map(|point| point.k).fold(0.0, f64::max);
        let e_last = points.iter().map(|point| point.e).fold(0.0, f64::max);
        let mut builder = ChartBuilder::on(&root);
        builder.margin(20);
        if text {
            builder
                .caption(
                    "Pitch stability in an elliptic orbit: largest Floquet multiplier",
                    ("sans-serif", 22),
                )
                .x_label_area_size(45)
                .y_label_area_size(55);
        }
        let mut chart = builder
            .build_cartesian_2d(0.0..k_last + step.0, 0.0..e_last + step.1)
            .map_err(plot_error)?;
        let shade = |multiplier: f64| {
            // White when stable; from light to deep red over log₁₀ ρ in (0, 1].
            let strength = (multiplier.max(1.0).log10() / 1.0).clamp(0.0, 1.0);
            let fade = (235.0 * (1.0 - strength)) as u8;
            RGBColor(
                200u8.saturating_add((55.0 * (1.0 - strength)) as u8),
                fade / 2 + 20,
                fade / 2 + 20,
            )
        };
        chart
            .draw_series(points.iter().map(|point| {
                let colour = if point.stable {
                    WHITE
                } else {
                    shade(point.max_multiplier)
                };
                Rectangle::new(
                    [(point.k, point.e), (point.k + step.0, point.e + step.1)],
                    colour.filled(),
                )
            }))
            .map_err(plot_error)?;
        // A frame, ticks every 0.1 in K and e (they carry no labels in the PNG), and where the
        // tongues of parametric resonance start at e = 0, 3K = m²/4.
        let (k_end, e_end) = (k_last + step.0, e_last + step.1);
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(0.0, 0.0), (k_end, e_end)],
                BLACK.stroke_width(1),
            )))
            .map_err(plot_error)?;
        let ticks = |end: f64| {
            (1..)
                .map(|index| index as f64 * 0.1)
                .take_while(move |value| *value < end - 1e-9)
        };
        chart
            .draw_series(
                ticks(k_end)
                    .map(|k| PathElement::new(vec![(k, 0.0), (k, 0.012 * e_end)], BLACK))
                    .chain(
                        ticks(e_end)
                            .map(|e| PathElement::new(vec![(0.0, e), (0.012 * k_end, e)], BLACK)),
                    ),
            )
            .map_err(plot_error)?;
        let starts = (1..)
            .map(|m: i32| f64::from(m * m) / 12.0)
            .take_while(|k| *k <= k_end);
        chart
            .draw_series(starts.map(|k| TriangleMarker::new((k, 0.0), 7, BLUE.filled())))
            .map_err(plot_error)?;
        let mut mesh = chart.configure_mesh();
        mesh.disable_mesh();
        if text {
            mesh.x_desc("K = (A − C)/B")
                .y_desc("eccentricity e")
                .label_style(("sans-serif", 16));
        } else {
            mesh.x_labels(0).y_labels(0);
        }
        mesh.draw().map_err(plot_error)?;
        root.present().map_err(plot_error)?;
        Ok(())
    }
}

/// Writes the chart as `pitch_stability.svg` and `pitch_stability.png` into `out`. The PNG has
/// no text: plotters' bitmap backend rasterises text with a font it must be given, and the
/// toolkit ships none (the SVG leaves fonts to the viewer and is labelled).
///
/// # Errors
///
/// When a file cannot be written.
pub fn plot(points: &[ChartPoint], step: (f64, f64), out: &Path) -> Result<()> {
    write_svg_and_png(
        &StabilityFigure(points, step),
        out,
        "pitch_stability",
        (900, 560),
    )
}
