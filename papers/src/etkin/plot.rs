//! The plots, SVG and PNG: the analogues of the paper's Figs. 3.2–3.5, as panels of the general
//! figure (`lagrange_study::write_panels`).

use std::path::Path;

use anyhow::Result;
use lagrange_study::{colour, write_panels, Curve, Panel, Stroke};
use plotters::style::{RGBColor, BLACK};

use super::{Convention, DampingSweep, ModalQuantities, Resonances, ResponseCurve, ResponseSweep, ANCHOR_B_OVER_A};

/// The damping parameters whose response curves are drawn (all of Table I's are in the JSON;
/// `r = 0` is left out, whose curve is infinite at the free-hinge resonances).
pub const RESPONSE_PLOT_R: [f64; 6] = [0.05, 0.1, 0.2, 0.4, 0.6, 1.0];

/// The orbits-to-half-amplitude axis ends here; longer times (towards `r = 0`) are clipped.
const HALF_AMPLITUDE_TOP: f64 = 4.0;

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
pub fn plot_damping(sweeps: &[DampingSweep], quantity: ModePlot, convention: Convention, path: &Path) -> Result<()> {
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
                    [point.least_damped_antisymmetric.period_orbits, point.least_damped_symmetric.period_orbits]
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
    let mut curves: Vec<Curve> = sweeps
        .iter()
        .enumerate()
        .map(|(index, sweep)| {
            // The period curve is broken where another mode becomes the least damped (its period
            // jumps there); the time to half amplitude is continuous across such a switch.
            let points = sweep.points.iter().map(|point| {
                let key = match quantity {
                    ModePlot::Period => point.least_damped_branch,
                    ModePlot::OrbitsToHalf => 0,
                };
                (point.r, value(&point.least_damped_antisymmetric), key)
            });
            Curve { points: points.collect(), ..Curve::new(format!("b/a = {}", sweep.b_over_a), [], colour(index)) }
        })
        .collect();
    if let Some(sweep) = sweeps.iter().find(|sweep| sweep.b_over_a == ANCHOR_B_OVER_A) {
        let points = sweep.points.iter();
        let points = points.map(|point| (point.r, value(&point.least_damped_symmetric)));
        let label = format!("b/a = {}, symmetric mode", sweep.b_over_a);
        curves.push(Curve::new(label, points, BLACK).stroked(Stroke::Dashed));
    }
    let x_label = "hinge damping r = c/(n0 B_b)";
    let mut panel = Panel::new("", x_label, y_label, curves);
    (panel.x_range, panel.y_range) = (Some((0.0, 1.0)), Some((0.0, top)));
    let title = format!("{title}, {} convention", convention.name());
    write_panels(path, &title, 1, (1000, 660), &[panel])
}

/// Plots `|θ0/e|` or `|α0/e|` against `b/a` for the damping parameters of [`RESPONSE_PLOT_R`],
/// on a logarithmic axis, with the resonance conditions as dashed vertical lines.
///
/// # Errors
///
/// When the file cannot be written.
pub fn plot_response<'a>(
    sweep: &'a ResponseSweep,
    resonances: &Resonances,
    amplitude: ResponsePlot,
    convention: Convention,
    path: &Path,
) -> Result<()> {
    let (title, y_label) = match amplitude {
        ResponsePlot::Theta => ("Body pitch amplitude |θ0/e| (cf. the paper's Fig. 3.4)", "|θ0/e|"),
        ResponsePlot::Alpha => ("Stabilizer amplitude |α0/e| (cf. the paper's Fig. 3.5)", "|α0/e|"),
    };
    let amplitudes = |curve: &'a ResponseCurve| match amplitude {
        ResponsePlot::Theta => &curve.theta,
        ResponsePlot::Alpha => &curve.alpha,
    };
    let plotted = sweep.curves.iter().filter(|curve| RESPONSE_PLOT_R.contains(&curve.r));
    let plotted: Vec<f64> =
        plotted.flat_map(amplitudes).flatten().copied().filter(|value| value.is_finite() && *value > 0.0).collect();
    // Whole decades around the curves.
    let decade = |value: f64, round: fn(f64) -> f64| 10f64.powf(round(value.log10()));
    let bottom = decade(plotted.iter().copied().fold(1.0, f64::min), f64::floor);
    let top = decade(plotted.iter().copied().fold(10.0, f64::max), f64::ceil);
    let mut curves = vec![
        Curve {
            colour: RGBColor(120, 120, 120),
            ..Curve::verticals("resonance, free hinge, r = 0", &resonances.free_hinge, (bottom, top))
        },
        Curve::verticals("resonance, hinges locked", &resonances.locked, (bottom, top)),
    ];
    for (index, &r) in RESPONSE_PLOT_R.iter().enumerate() {
        if let Some(curve) = sweep.curves.iter().find(|curve| curve.r == r) {
            let points = sweep.b_over_a.iter().copied().zip(amplitudes(curve).iter().copied());
            curves.push(Curve::new(format!("r = {r}"), points, colour(index)));
        }
    }
    let y_label = format!("{y_label} (per unit eccentricity)");
    let mut panel = Panel::new("", "b/a", y_label, curves);
    let low = sweep.b_over_a.first().copied().unwrap_or(1.0);
    let high = sweep.b_over_a.last().copied().unwrap_or(11.0);
    (panel.x_range, panel.y_range, panel.log_y) = (Some((low, high)), Some((bottom, top)), true);
    let title = format!("{title}, {} convention", convention.name());
    write_panels(path, &title, 1, (1100, 660), &[panel])
}
