//! The drawing primitives both chart writers use: the font, clipped and drawable ranges, and
//! plotters' errors as text (also the building blocks of the papers' own figures).

use anyhow::anyhow;
use plotters::prelude::*;

/// The font PNG text is drawn with (SVG text is left to the viewer): DejaVu Sans, whose licence
/// is beside it in `fonts/`.
const FONT: &[u8] = include_bytes!("../fonts/DejaVuSans.ttf");

/// Registers the font plots draw their text in (plotters looks fonts up by family name, and this
/// workspace ships no system font configuration); idempotent.
pub fn register_font() {
    static REGISTERED: std::sync::Once = std::sync::Once::new();
    REGISTERED.call_once(|| {
        // A font that does not load only loses the PNG's text.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// The runs of a curve broken where a value is missing or its key changes, and clipped at `top`:
/// a run that crosses `top` ends (or starts) on it, at the linearly interpolated place, and an
/// infinite value counts as above `top`.
pub fn clipped_segments(points: &[(f64, Option<f64>, usize)], top: f64) -> Vec<Vec<(f64, f64)>> {
    let mut segments = Vec::new();
    let mut current: Vec<(f64, f64)> = Vec::new();
    let mut previous: Option<(f64, f64, usize)> = None;
    for &(x, value, key) in points {
        let here = value.map(|y| (x, y, key));
        match (previous, here) {
            (Some((x0, y0, key0)), Some((x1, y1, key1))) if key0 == key1 && (y0 > top) != (y1 > top) => {
                // Where the straight line between the two points crosses `top`; at an infinite
                // value the crossing is taken at the finite point.
                let crossing = if y0.is_finite() && y1.is_finite() {
                    x0 + (x1 - x0) * (top - y0) / (y1 - y0)
                } else if y0.is_finite() {
                    x0
                } else {
                    x1
                };
                current.push((crossing, top));
                if y1 > top {
                    segments.push(std::mem::take(&mut current));
                } else {
                    current.push((x1, y1));
                }
            }
            (Some((_, _, key0)), Some((x1, y1, key1))) if key0 != key1 => {
                if !current.is_empty() {
                    segments.push(std::mem::take(&mut current));
                }
                if y1 <= top {
                    current.push((x1, y1));
                }
            }
            (_, Some((x1, y1, _))) if y1 <= top => current.push((x1, y1)),
            _ => {
                if !current.is_empty() {
                    segments.push(std::mem::take(&mut current));
                }
            }
        }
        previous = here;
    }
    if !current.is_empty() {
        segments.push(current);
    }
    segments.retain(|segment| !segment.is_empty());
    segments
}

/// plotters' errors borrow nothing but are generic over the backend; they become text here.
pub fn plot_error<E: std::error::Error + Send + Sync>(error: DrawingAreaErrorKind<E>) -> anyhow::Error {
    anyhow!("cannot draw the plot: {error}")
}

/// An axis range within a quarter of the largest float: a chart with an infinite span would lay
/// its mesh forever (points beyond the range are clipped).
pub(crate) fn drawable((low, high): (f64, f64)) -> (f64, f64) {
    let limit = f64::MAX / 4.0;
    (low.clamp(-limit, limit), high.clamp(-limit, limit))
}
