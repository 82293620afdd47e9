//! The study's tables: CSV for plotting and diffing, JSON with the same data and the shapes,
//! and the text summary.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::Result;
use lagrange_runtime::model::LinearSystem;
use lagrange_runtime::nalgebra::Complex;
use serde_json::{json, Map, Value};

use crate::{Analysed, BoundaryPoint, Point, Sweep, TextTable};

/// A number as CSV and JSON write it: shortest round-trip form.
fn number(value: f64) -> String {
    format!("{value}")
}

fn header(sweeps: &[Sweep], rest: &[&str]) -> String {
    let mut columns: Vec<&str> = sweeps.iter().map(|sweep| sweep.name.as_str()).collect();
    columns.extend_from_slice(rest);
    columns.join(",") + "\n"
}

fn leading(point: &Point) -> String {
    point.values.iter().map(|&value| number(value) + ",").collect()
}

/// `modes.csv`: one row per point and mode: the swept parameters, then `mode`, `eigenvalue_re`,
/// `eigenvalue_im`, `natural_frequency`, `damping_ratio`. Points where the analysis failed have
/// no rows (their errors are in `modes.json`).
pub fn modes_csv(sweeps: &[Sweep], points: &[Point]) -> String {
    let mut out = header(sweeps, &["mode", "eigenvalue_re", "eigenvalue_im", "natural_frequency", "damping_ratio"]);
    for point in points {
        let Ok(analysed) = &point.outcome else {
            continue;
        };
        for (index, shape) in analysed.modes.iter().enumerate() {
            let mode = &shape.mode;
            let _ = writeln!(
                out,
                "{}{},{},{},{},{}",
                leading(point),
                index + 1,
                number(mode.eigenvalue.re),
                number(mode.eigenvalue.im),
                number(mode.natural_frequency),
                number(mode.damping_ratio)
            );
        }
    }
    out
}

/// `mode_shapes.csv`: one row per point, mode and coordinate: the amplitude (largest 1) and the
/// phase in degrees.
pub fn mode_shapes_csv(sweeps: &[Sweep], points: &[Point]) -> String {
    let mut out = header(sweeps, &["mode", "coordinate", "amplitude", "phase_deg"]);
    for point in points {
        let Ok(analysed) = &point.outcome else {
            continue;
        };
        for (index, shape) in analysed.modes.iter().enumerate() {
            for (coordinate, value) in analysed.coordinates.iter().zip(&shape.shape) {
                let _ = writeln!(
                    out,
                    "{}{},{coordinate},{},{}",
                    leading(point),
                    index + 1,
                    number(value.norm()),
                    number(value.arg().to_degrees())
                );
            }
        }
    }
    out
}

/// `unknowns.csv`: the operating point's solved unknowns against the swept parameters.
pub fn unknowns_csv(sweeps: &[Sweep], points: &[Point]) -> String {
    let names: Vec<&str> = crate::unknown_names(points);
    let mut out = header(sweeps, &names);
    for point in points {
        let Ok(analysed) = &point.outcome else {
            continue;
        };
        let values: Vec<String> = analysed.unknowns.iter().map(|unknown| number(unknown.value)).collect();
        let _ = writeln!(out, "{}{}", leading(point), values.join(","));
    }
    out
}

/// `small_parameter_response.csv`: one row per point and coordinate of a model with a small
/// parameter: the steady response to its forcing per unit of it, `q = Re(q̂ e^{iν})`, as
/// `amplitude_re`, `amplitude_im`, `magnitude` and `phase_deg`; empty fields where there is
/// no steady response (a resonance).
pub fn small_parameter_response_csv(sweeps: &[Sweep], points: &[Point]) -> String {
    let mut out = header(sweeps, &["coordinate", "amplitude_re", "amplitude_im", "magnitude", "phase_deg"]);
    for point in points {
        let Ok(analysed) = &point.outcome else {
            continue;
        };
        let Some(response) = &analysed.small_parameter_response else {
            continue;
        };
        for (index, coordinate) in response.coordinates.iter().enumerate() {
            let value = response.amplitudes.as_ref().ok().and_then(|amplitudes| amplitudes.get(index));
            let fields = [
                value.map(|value| value.re),
                value.map(|value| value.im),
                value.map(|value| value.norm()),
                value.map(|value| value.arg().to_degrees()),
            ]
            .map(csv_field);
            let _ = writeln!(out, "{}{coordinate},{}", leading(point), fields.join(","));
        }
    }
    out
}

fn complex(value: Complex<f64>) -> Value {
    json!({ "re": value.re, "im": value.im })
}

fn analysed_json(analysed: &Analysed, coordinates: &[&str]) -> Value {
    let modes: Vec<Value> = analysed
        .modes
        .iter()
        .enumerate()
        .map(|(index, shape)| {
            let mode = &shape.mode;
            let amplitudes: Map<String, Value> = coordinates
                .iter()
                .zip(&shape.shape)
                .map(|(coordinate, value)| {
                    (coordinate.to_string(), json!({ "re": value.re, "im": value.im, "amplitude": value.norm(), "phase_deg": value.arg().to_degrees() }))
                })
                .collect();
            json!({
                "mode": index + 1,
                "eigenvalue_re": mode.eigenvalue.re,
                "eigenvalue_im": mode.eigenvalue.im,
                "natural_frequency": mode.natural_frequency,
                "damping_ratio": mode.damping_ratio,
                "oscillatory": mode.kind == lagrange_runtime::modal::ModeKind::Oscillatory,
                "shape": amplitudes,
            })
        })
        .collect();
    let unknowns: Map<String, Value> =
        analysed.unknowns.iter().map(|unknown| (unknown.name.to_string(), json!(unknown.value))).collect();
    let mut object = json!({
        "stable": analysed.stable,
        "modes": modes,
        "eigenvalues": analysed.eigenvalues.iter().copied().map(complex).collect::<Vec<_>>(),
        "unknowns": unknowns,
    });
    if let Some(response) = &analysed.small_parameter_response {
        object["small_parameter_response"] = match &response.amplitudes {
            Ok(amplitudes) => Value::Object(
                response
                    .coordinates
                    .iter()
                    .zip(amplitudes)
                    .map(|(coordinate, value)| {
                        (coordinate.to_string(), json!({ "re": value.re, "im": value.im, "magnitude": value.norm(), "phase_deg": value.arg().to_degrees() }))
                    })
                    .collect(),
            ),
            Err(error) => json!({ "error": error }),
        };
    }
    object
}

/// `modes.json`: the model, its parameters, the sweeps and, per point, the modes with their
/// shapes, the eigenvalues, the unknowns and the verdict (or the error).
pub fn modes_json(
    model: &str,
    parameters: &[(&str, f64)],
    sweeps: &[Sweep],
    points: &[Point],
    coordinates: &[&str],
) -> Result<String> {
    let parameters: Map<String, Value> =
        parameters.iter().map(|&(name, value)| (name.to_string(), json!(value))).collect();
    let sweeps_json: Vec<Value> =
        sweeps.iter().map(|sweep| json!({ "name": sweep.name, "values": sweep.values })).collect();
    let points: Vec<Value> = points
        .iter()
        .map(|point| {
            let mut entry = point_entry(sweeps, point);
            match &point.outcome {
                Ok(analysed) => {
                    if let (Value::Object(entry), Value::Object(analysed)) =
                        (&mut entry, analysed_json(analysed, coordinates))
                    {
                        entry.extend(analysed);
                    }
                }
                Err(error) => entry["error"] = json!(error),
            }
            entry
        })
        .collect();
    let document = json!({
        "model": model,
        "coordinates": coordinates,
        "parameters": parameters,
        "sweeps": sweeps_json,
        "points": points,
    });
    Ok(serde_json::to_string_pretty(&document)? + "\n")
}

/// A point's entry in a JSON result: its swept parameters by name, `{"parameters": {…}}`.
fn point_entry(sweeps: &[Sweep], point: &Point) -> Value {
    let values: Map<String, Value> =
        sweeps.iter().zip(&point.values).map(|(sweep, &value)| (sweep.name.clone(), json!(value))).collect();
    json!({ "parameters": values })
}

/// `matrices.json`: each point's linearisation, `A` and `B` over the modes' state, and `M`, `C`,
/// `K`, `B₀` where the model has a second-order form, as arrays of rows.
pub fn matrices_json(
    model: &str,
    sweeps: &[Sweep],
    points: &[Point],
    coordinates: &[&str],
    inputs: &[&str],
) -> Result<String> {
    let rows = |matrix: &lagrange_runtime::nalgebra::DMatrix<f64>| -> Value {
        Value::Array(matrix.row_iter().map(|row| json!(row.iter().copied().collect::<Vec<f64>>())).collect())
    };
    let points: Vec<Value> = points
        .iter()
        .map(|point| {
            let mut entry = point_entry(sweeps, point);
            match point.outcome.as_ref().map(|analysed| analysed.matrices.as_ref()) {
                Ok(Some(matrices)) => {
                    entry["A"] = rows(&matrices.state);
                    entry["B"] = rows(&matrices.input);
                    if let Some(form) = &matrices.second_order {
                        entry["M"] = rows(&form.mass);
                        entry["C"] = rows(&form.damping);
                        entry["K"] = rows(&form.stiffness);
                        entry["B0"] = rows(&form.input);
                    }
                }
                Ok(None) => entry["error"] = json!("no linearisation at this point"),
                Err(error) => entry["error"] = json!(error),
            }
            entry
        })
        .collect();
    let document = json!({
        "model": model,
        "coordinates": coordinates,
        "inputs": inputs,
        "state": "the coordinates, then their rates (a constrained model's: its independent coordinates, then speeds)",
        "points": points,
    });
    Ok(serde_json::to_string_pretty(&document)? + "\n")
}

/// `stability.csv`: the two-parameter grid with the largest real part and the verdict.
pub fn stability_csv(first: &Sweep, second: &Sweep, points: &[Point]) -> String {
    let mut out = format!("{},{},largest_real_part,stable\n", first.name, second.name);
    for point in points {
        let Ok(analysed) = &point.outcome else {
            continue;
        };
        let largest = lagrange_runtime::locus::spectral_abscissa(&analysed.eigenvalues);
        let _ = writeln!(out, "{}{},{}", leading(point), number(largest), analysed.stable);
    }
    out
}

/// `boundary.csv`: the bisected points where stability changes: both parameters, which one
/// was bisected, and whether the lower side of it is the stable one.
pub fn boundary_csv(first: &Sweep, second: &Sweep, boundary: &[BoundaryPoint]) -> String {
    let mut out = format!("{},{},bisected,stable_below\n", first.name, second.name);
    for point in boundary {
        let bisected = if point.along == 0 { &first.name } else { &second.name };
        let _ = writeln!(out, "{},{},{bisected},{}", number(point.first), number(point.second), point.stable_below);
    }
    out
}

/// `boundary.csv` of a one-parameter sweep: where stability changes, bisected, and whether the
/// lower side is the stable one.
pub fn boundary_along_csv(sweep: &Sweep, boundary: &[BoundaryPoint]) -> String {
    let mut out = format!("{},stable_below\n", sweep.name);
    for point in boundary {
        let _ = writeln!(out, "{},{}", number(point.first), point.stable_below);
    }
    out
}

/// The frequency response of every input–output pair (outputs: the coordinates).
pub struct FrequencyResponse {
    /// The input and output names of each pair.
    pub pairs: Vec<(String, String)>,
    /// Per frequency, the response of each pair; `None` where the dynamic stiffness is singular
    /// (at an undamped resonance).
    pub rows: Vec<(f64, Option<Vec<Complex<f64>>>)>,
}

/// `H(iω)` of `system` at each of `frequencies`.
pub fn frequency_response(system: &LinearSystem, frequencies: &[f64]) -> FrequencyResponse {
    let mut pairs = Vec::new();
    for input in &system.inputs {
        for output in &system.coordinates {
            pairs.push((input.to_string(), output.to_string()));
        }
    }
    let rows = frequencies
        .iter()
        .map(|&omega| {
            let values = system.frequency_response(omega).ok().map(|h| {
                let mut values = Vec::new();
                for input in 0..system.inputs.len() {
                    for output in 0..system.coordinates.len() {
                        values.push(h[(output, input)]);
                    }
                }
                values
            });
            (omega, values)
        })
        .collect();
    FrequencyResponse { pairs, rows }
}

/// `frequency_response.csv`: per frequency and pair, magnitude (and in dB) and phase (degrees,
/// unwrapped along the frequencies).
pub fn frequency_response_csv(response: &FrequencyResponse) -> String {
    let mut out = String::from("angular_frequency,input,output,magnitude,magnitude_db,phase_deg\n");
    let phases = unwrapped_phases(response);
    for (row, (omega, values)) in response.rows.iter().enumerate() {
        let Some(values) = values else { continue };
        for (pair, value) in values.iter().enumerate() {
            let (input, output) = &response.pairs[pair];
            let _ = writeln!(
                out,
                "{},{input},{output},{},{},{}",
                number(*omega),
                number(value.norm()),
                number(20.0 * value.norm().log10()),
                number(phases[pair][row].unwrap_or(f64::NAN))
            );
        }
    }
    out
}

/// Each pair's phase in degrees along the frequencies, unwrapped (no jumps of 360°).
pub fn unwrapped_phases(response: &FrequencyResponse) -> Vec<Vec<Option<f64>>> {
    (0..response.pairs.len())
        .map(|pair| {
            let mut previous: Option<f64> = None;
            response
                .rows
                .iter()
                .map(|(_, values)| {
                    let value = values.as_ref()?[pair];
                    let mut phase = value.arg().to_degrees();
                    if let Some(last) = previous {
                        phase += 360.0 * ((last - phase) / 360.0).round();
                    }
                    previous = Some(phase);
                    Some(phase)
                })
                .collect()
        })
        .collect()
}

/// The text printed at the end: the modes at the given parameters, and the files written.
#[allow(clippy::too_many_arguments)]
pub fn summary(
    model: &str,
    parameters: &[(&str, f64)],
    nominal: &Analysed,
    coordinates: &[&str],
    points: usize,
    failed: usize,
    out: &Path,
    files: &[String],
) -> String {
    let mut text = String::new();
    let shown: Vec<String> = parameters.iter().map(|(name, value)| format!("{name} = {value}")).collect();
    let mut modes = TextTable::new()
        .title(format!("{model} at {}", shown.join(", ")))
        .right("mode")
        .right("eigenvalue")
        .right("ω_n")
        .right("ζ")
        .left("largest in");
    for (index, shape) in nominal.modes.iter().enumerate() {
        let mode = &shape.mode;
        let largest = shape
            .shape
            .iter()
            .position(|value| *value == Complex::new(1.0, 0.0))
            .and_then(|index| coordinates.get(index))
            .copied()
            .unwrap_or("");
        modes.row([
            (index + 1).to_string(),
            format!("{:.6e} {:+.6e}i", mode.eigenvalue.re, mode.eigenvalue.im),
            format!("{:.6e}", mode.natural_frequency),
            format!("{:.6}", mode.damping_ratio),
            largest.to_owned(),
        ]);
    }
    let _ = write!(text, "{modes}");
    for unknown in &nominal.unknowns {
        let _ = writeln!(text, "{} = {}", unknown.name, unknown.value);
    }
    match nominal.small_parameter_response.as_ref().map(|response| (&response.coordinates, &response.amplitudes)) {
        Some((coordinates, Ok(amplitudes))) => {
            let shown: Vec<String> = coordinates
                .iter()
                .zip(amplitudes)
                .map(|(coordinate, value)| {
                    format!(
                        "{coordinate} {} at {}°",
                        significant(value.norm(), 6),
                        significant(value.arg().to_degrees(), 4)
                    )
                })
                .collect();
            let _ = writeln!(text, "steady response per unit small parameter: {}", shown.join(", "));
        }
        Some((_, Err(error))) => {
            let _ = writeln!(text, "no steady response to the small parameter: {error}");
        }
        None => {}
    }
    let _ = writeln!(
        text,
        "{}",
        if nominal.stable { "stable (no eigenvalue with a positive real part)" } else { "UNSTABLE" }
    );
    if failed > 0 {
        let _ = writeln!(text, "{failed} of {points} points could not be analysed (their errors are in modes.json)");
    }
    let _ = write!(
        text,
        "{points} point{} written to {}: {}",
        if points == 1 { "" } else { "s" },
        out.display(),
        files.join(", ")
    );
    text
}

/// A CSV field of an optional number: its shortest round-trip form (`inf` when infinite), empty
/// when absent.
pub fn csv_field(value: Option<f64>) -> String {
    value.map(number).unwrap_or_default()
}

/// A curve as CSV: the `header` line, then `x,y` per point.
pub fn curve_csv(header: &str, curve: &[(f64, f64)]) -> String {
    let mut out = format!("{header}\n");
    for (x, y) in curve {
        let _ = writeln!(out, "{x},{y}");
    }
    out
}

/// `value` with about `digits` significant digits, fixed-point unless its magnitude is below
/// 1e-4 or at least 1e8 (then in exponent form); zero and non-finite values as `{}` writes them.
pub fn significant(value: f64, digits: i32) -> String {
    if value == 0.0 || !value.is_finite() {
        return format!("{value}");
    }
    let magnitude = value.abs().log10().floor() as i32;
    if !(-4..=7).contains(&magnitude) {
        return format!("{value:.*e}", (digits - 1).max(0) as usize);
    }
    format!("{value:.*}", (digits - 1 - magnitude).max(0) as usize)
}

/// A complex number as `re ± im i`, each part to `digits` significant digits ([`significant`]).
pub fn complex_text(value: &Complex<f64>, digits: i32) -> String {
    let sign = if value.im < 0.0 { '−' } else { '+' };
    let (re, im) = (significant(value.re, digits), significant(value.im.abs(), digits));
    format!("{re} {sign} {im}i")
}

/// `value` with `decimals` decimals, `inf` or `-inf` when infinite, `—` when absent.
pub fn fixed(value: Option<f64>, decimals: usize) -> String {
    match value {
        // Rust prints infinities as `inf` and `-inf` whatever the precision; said here because
        // the reports rely on it (an undamped mode's time to half amplitude).
        Some(value) if value.is_infinite() => format!("{value}"),
        Some(value) => format!("{value:.decimals$}"),
        None => "—".to_owned(),
    }
}

/// A JSON number, the string `"inf"` or `"-inf"` for an infinite one, `null` for none or NaN
/// (JSON has neither infinities nor NaN).
pub fn json_number(value: Option<f64>) -> Value {
    match value {
        Some(value) if value.is_finite() => json!(value),
        Some(value) if value > 0.0 => json!("inf"),
        Some(value) if value < 0.0 => json!("-inf"),
        _ => Value::Null,
    }
}

/// A complex number as the JSON pair `[re, im]` (for reports' own JSON).
pub fn complex_pair(value: &Complex<f64>) -> Value {
    json!([value.re, value.im])
}

/// Serialises a complex number as the pair `[re, im]`, as [`complex_pair`] writes it (for
/// `#[serde(serialize_with = "lagrange_study::serialize_complex_pair")]`).
///
/// # Errors
///
/// The serializer's.
pub fn serialize_complex_pair<S: serde::Serializer>(value: &Complex<f64>, serializer: S) -> Result<S::Ok, S::Error> {
    serde::Serialize::serialize(&[value.re, value.im], serializer)
}

/// A JSON object whose keys keep the order they are given in (`a1, a2, …, a10`, not the sorted
/// `a1, a10, a2` of a `serde_json` map).
#[derive(Clone, Debug, PartialEq)]
pub struct OrderedObject(pub Vec<(String, Value)>);

impl serde::Serialize for OrderedObject {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut map = serializer.serialize_map(Some(self.0.len()))?;
        for (key, value) in &self.0 {
            map.serialize_entry(key, value)?;
        }
        map.end()
    }
}

/// A model's parameters as a JSON object by name (sorted by name, as `serde_json` sorts keys).
pub fn parameters_json<M: lagrange_runtime::model::Model>(model: &M) -> Value {
    let values = M::parameter_names().iter().zip(model.parameter_values());
    let object = values.map(|(name, value)| (name.to_string(), json!(value)));
    Value::Object(object.collect())
}

/// Creates `directory` and its parents if missing, the error naming the directory.
///
/// # Errors
///
/// When it cannot be created.
pub fn create_directory(directory: &Path) -> anyhow::Result<()> {
    use anyhow::Context;
    std::fs::create_dir_all(directory).with_context(|| format!("cannot create `{}`", directory.display()))
}

/// Writes `contents` to `path`, the error naming the file.
///
/// # Errors
///
/// When the file cannot be written.
pub fn write_file(path: &std::path::Path, contents: impl AsRef<[u8]>) -> anyhow::Result<()> {
    use anyhow::Context;
    std::fs::write(path, contents).with_context(|| format!("cannot write `{}`", path.display()))
}
