//! The plots of the damping-design study, one file per case with one panel per swept parameter,
//! as panels of the general figure (`lagrange_study::write_panels`).

use std::path::Path;

use anyhow::{anyhow, Result};
use lagrange_study::{colour, write_panels, Curve, Panel, Stroke};

use crate::{Case, Study};

/// The y axis reaches at most this many times the nominal design's time constant, so that the
/// blow-up near zero damping does not flatten the rest of the curve.
const Y_CAP_OVER_NOMINAL: f64 = 4.0;

/// Plots the studies of one case as SVG at `path` and PNG beside it.
///
/// # Errors
///
/// When the case has no study or the file cannot be written.
pub fn plot_studies(studies: &[Study], case: Case, figure: &str, path: &Path) -> Result<()> {
    let panels: Vec<Panel> = studies.iter().filter(|study| study.key == case).map(panel).collect();
    if panels.is_empty() {
        return Err(anyhow!("no study of the {} case to plot", case.name()));
    }
    let title = format!("Least-damped time constant, {} case (cf. the paper's {figure})", case.name());
    write_panels(path, &title, 2, (600, 430), &panels)
}

/// One panel: the time constant against the swept value, broken where some mode does not decay
/// (those values are marked on the axis with red crosses) and clipped at the top of the axis,
/// with the nominal value as a dashed line.
fn panel(study: &Study) -> Panel {
    let largest = study.points.iter().filter_map(|point| point.quantity).fold(0.0_f64, f64::max);
    let at_nominal = study.at_nominal().unwrap_or(largest);
    let top = (1.1 * largest).min(Y_CAP_OVER_NOMINAL * at_nominal);
    let top = if top > 0.0 { top } else { 1.0 };
    let clipped = if largest > top { format!(", clipped at {top:.0} s") } else { String::new() };
    let points = study.points.iter();
    let time_constant = points.map(|point| (point.value, point.quantity));
    let unstable = study.points.iter().filter(|point| !point.defined());
    let unstable = unstable.map(|point| (point.value, Some(0.0)));
    let curves = vec![
        Curve::new("", time_constant, colour(0)),
        Curve::new("", unstable, colour(1)).stroked(Stroke::Crosses),
        Curve { colour: colour(4), ..Curve::verticals("", &[study.nominal], (0.0, top)) },
    ];
    let title = format!("{} (nominal {}{clipped})", study.parameter.label, study.nominal);
    let mut panel = Panel::new(title, study.parameter.label, "least-damped time to 1/e, s", curves);
    let range = |point: Option<&crate::StudyPoint>, default| point.map_or(default, |p| p.value);
    panel.x_range = Some((range(study.points.first(), 0.0), range(study.points.last(), 1.0)));
    panel.y_range = Some((0.0, top));
    panel
}
