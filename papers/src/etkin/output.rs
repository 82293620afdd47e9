//! The report's renderings: the Table I-like text for stdout, and `etkin.json`.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::sync::OnceLock;

use lagrange_runtime::model::Named;
use lagrange_study::{complex_pair, fixed, json_number, parameters_json, TextTable};
use serde_json::{json, Map, Value};

use super::{
    Anchors, Convention, DampingSweep, Family, ModalQuantities, PointAnalysis, Resonances, ResponseSweep,
    ANCHOR_B_OVER_A, ANCHOR_R, CHECKS, CONSISTENCY_TOLERANCE, TABLE_I_B_OVER_A, TABLE_I_R,
};

/// The file names the report writes into its output directory.
pub mod files {
    /// The machine-readable report.
    pub const JSON: &str = "etkin.json";
    /// The modes of the Table I grid.
    pub const MODES_CSV: &str = "etkin_modes.csv";
    /// Orbits to half amplitude against r (the paper's Fig. 3.2).
    pub const HALF_AMPLITUDE_PLOT: &str = "etkin_orbits_to_half.svg";
    /// Periods against r (Fig. 3.3).
    pub const PERIOD_PLOT: &str = "etkin_period.svg";
    /// `|θ0/e|` against b/a (Fig. 3.4).
    pub const THETA_PLOT: &str = "etkin_theta_response.svg";
    /// `|α0/e|` against b/a (Fig. 3.5).
    pub const ALPHA_PLOT: &str = "etkin_alpha_response.svg";
}

/// What the paper prints (`paper_…`) and the reference's reading of the same statements
/// (`reference_…`, §11–§12), read from `papers/data/etkin_printed.json`, for comparison with the
/// report's numbers; never used to compute anything.
fn printed(name: &str) -> &'static [f64] {
    #[derive(serde::Deserialize)]
    struct Entry {
        values: Vec<f64>,
    }
    #[derive(serde::Deserialize)]
    struct Printed {
        numbers: BTreeMap<String, Entry>,
    }
    static PRINTED: OnceLock<Printed> = OnceLock::new();
    let printed = PRINTED.get_or_init(|| {
        let text = include_str!("../../data/etkin_printed.json");
        serde_json::from_str(text).expect("papers/data/etkin_printed.json is well-formed")
    });
    let entry = printed.numbers.get(name);
    &entry.unwrap_or_else(|| panic!("`{name}` is not in papers/data/etkin_printed.json")).values
}

/// One mode as JSON.
fn mode_json(mode: &ModalQuantities) -> Value {
    json!({
        "family": mode.family.name(),
        "kind": mode.kind.name(),
        "root": complex_pair(&mode.root),
        "sigma": mode.sigma,
        "omega": mode.omega,
        "period_orbits": json_number(mode.period_orbits),
        "damping_ratio": json_number(mode.damping_ratio),
        "orbits_to_half": json_number(mode.orbits_to_half),
    })
}

/// One grid point as JSON.
fn point_json(point: &PointAnalysis, names: &[&str]) -> Value {
    let coefficients = names.iter().zip(point.system.coefficients);
    let coefficients = coefficients.map(|(name, value)| (name.to_string(), json!(value)));
    let response = point.response.map(|response| {
        json!({
            "theta0_over_e": complex_pair(&response.theta),
            "alpha0_over_e": complex_pair(&response.alpha),
            "beta0_over_e": complex_pair(&response.beta),
            "abs_theta0_over_e": response.theta.norm(),
            "abs_alpha0_over_e": response.alpha.norm(),
        })
    });
    json!({
        "b_over_a": point.b_over_a,
        "r": point.r,
        "parameters": parameters_json(&point.parameters),
        "coefficients": coefficients.collect::<Map<_, _>>(),
        "factors": { "symmetric": point.system.factors.0, "antisymmetric": point.system.factors.1 },
        "roots": {
            "symmetric": point.symmetric_roots.iter().map(complex_pair).collect::<Vec<_>>(),
            "antisymmetric": point.antisymmetric_roots.iter().map(complex_pair).collect::<Vec<_>>(),
        },
        "modes": point.modes.iter().map(mode_json).collect::<Vec<_>>(),
        "response": response,
        "consistency": consistency_json(|check| point.consistency.distances[check], point.consistency.consistent),
    })
}

/// Everything the report computed, for [`report_json`].
pub struct Report<'a> {
    /// Where the model's equations come from.
    pub source: &'static str,
    /// The convention.
    pub convention: Convention,
    /// The model's coefficients (their names and expressions are reported).
    pub coefficients: Vec<Named>,
    /// The model's characteristic polynomial (its expressions are reported).
    pub characteristic_polynomial: Vec<Named>,
    /// The Table I grid.
    pub table: &'a [PointAnalysis],
    /// The damping sweeps.
    pub sweeps: &'a [DampingSweep],
    /// The response sweep.
    pub response: &'a ResponseSweep,
    /// The resonances.
    pub resonances: &'a Resonances,
    /// The anchors of §11–§12.
    pub anchors: &'a Anchors,
}

/// The largest distance of the cross-check `check` over the grid (`None` entries left out).
fn largest(table: &[PointAnalysis], check: usize) -> Option<f64> {
    table.iter().filter_map(|point| point.consistency.distances[check]).reduce(f64::max)
}

/// The cross-checks as a JSON object: each distance of [`CHECKS`] by its key, and whether all
/// are within the tolerance.
fn consistency_json(distance: impl Fn(usize) -> Option<f64>, consistent: bool) -> Value {
    let mut object: Map<String, Value> =
        CHECKS.iter().enumerate().map(|(check, (key, _))| (key.to_string(), json!(distance(check)))).collect();
    object.insert("consistent".into(), json!(consistent));
    Value::Object(object)
}

/// `etkin.json`: parameters, convention, and per Table I point the coefficients, factors, roots,
/// modes and response; the damping sweeps, the response sweep, the resonances and the anchors.
///
/// # Errors
///
/// When serialisation fails (it does not for these types).
pub fn report_json(report: &Report<'_>) -> serde_json::Result<String> {
    let names: Vec<&str> = report.coefficients.iter().map(|c| c.name).collect();
    let names = &names[..];
    let convention = report.convention;
    let sweeps: Vec<Value> = report
        .sweeps
        .iter()
        .map(|sweep| {
            let modes = |pick: fn(&super::SweepPoint) -> &ModalQuantities| {
                sweep.points.iter().map(|point| mode_json(pick(point))).collect::<Vec<_>>()
            };
            json!({
                "b_over_a": sweep.b_over_a,
                "r": sweep.points.iter().map(|point| point.r).collect::<Vec<_>>(),
                "least_damped_antisymmetric": modes(|point| &point.least_damped_antisymmetric),
                "least_damped_symmetric": modes(|point| &point.least_damped_symmetric),
            })
        })
        .collect();
    let curves: Vec<Value> = report
        .response
        .curves
        .iter()
        .map(|curve| {
            json!({
                "r": curve.r,
                "abs_theta0_over_e": curve.theta.iter().map(|value| json_number(*value)).collect::<Vec<_>>(),
                "abs_alpha0_over_e": curve.alpha.iter().map(|value| json_number(*value)).collect::<Vec<_>>(),
            })
        })
        .collect();
    let peak =
        |peak: &super::Peak| json!({ "b_over_a": peak.b_over_a, "amplitude": json_number(Some(peak.amplitude)) });
    let peaks: Vec<Value> = report
        .resonances
        .peaks
        .iter()
        .map(|peaks| {
            json!({
                "r": peaks.r,
                "theta": peaks.theta.iter().map(peak).collect::<Vec<_>>(),
                "alpha": peaks.alpha.iter().map(peak).collect::<Vec<_>>(),
            })
        })
        .collect();
    let anchors = report.anchors;
    let table = report.table;
    let all = table.iter().all(|point| point.consistency.consistent);
    let mut consistency = consistency_json(|check| largest(table, check), all);
    consistency["tolerance"] = json!(CONSISTENCY_TOLERANCE);
    let value = json!({
        "report": "etkin",
        "source": report.source,
        "convention": {
            "name": convention.name(),
            "i2": convention.i2_formula(),
            "orbits_to_half": convention.half_amplitude_formula(),
            "half_amplitude_constant": convention.half_amplitude_constant(),
        },
        "units": "lengths in units of a, masses in units of m_b; roots per radian of true anomaly nu; periods and times in orbits (2*pi radians of nu)",
        "parameters": {
            "recipe": "Table I (reference §9): a = 1, m_b = 1, ell = b/a, m_rod = 0.005*b/a, b_rod = m_rod*ell^2/3, b_b = 0.6, a_b = c_b = 0.6, n0 = 1, c = r*n0*b_b, e = 0 (forcing per unit e)",
            "b_over_a": TABLE_I_B_OVER_A,
            "r": TABLE_I_R,
        },
        "coefficients": {
            "names": names,
            "expressions": report.coefficients.iter().map(|c| (c.name.to_owned(), json!(c.expression))).collect::<Map<_, _>>(),
            "note": match convention {
                Convention::Consistent => "the model's coefficients",
                Convention::Paper => "the model's coefficients with i2 replaced as reference §10.1 says; M, C, K rebuilt in §5's form",
            },
        },
        "characteristic_polynomial_expressions": report.characteristic_polynomial.iter().map(|c| c.expression).collect::<Vec<_>>(),
        "forcing": "M q'' + C q' + K q = e (f_cos cos nu + f_sin sin nu); response q = Im(q0 e^{i nu}) with our +z signs (Etkin's amplitudes are the negatives)",
        "points": table.iter().map(|point| point_json(point, names)).collect::<Vec<_>>(),
        "damping_sweeps": sweeps,
        "response_sweep": { "b_over_a": report.response.b_over_a, "curves": curves },
        "resonances": {
            "free_hinge_r0": report.resonances.free_hinge,
            "free_hinge_condition": "the antisymmetric quartic at r = 0 has the root lambda = i (T0 - T2 + T4 = 0)",
            "locked": report.resonances.locked,
            "locked_condition": "hinges locked: K_theta_theta = M_theta_theta, i.e. 3*I4 = I",
            "peaks": peaks,
        },
        "anchors": {
            "b_over_a": ANCHOR_B_OVER_A,
            "r": ANCHOR_R,
            "least_damped_antisymmetric_orbits_to_half": anchors.least_damped_orbits_to_half,
            "amplitude_after_one_orbit": anchors.amplitude_after_one_orbit,
            "symmetric_period_range": [anchors.symmetric_period_range.0, anchors.symmetric_period_range.1],
            "symmetric_decays_faster_above_r": anchors.symmetric_faster_above_r,
            "abs_theta0_over_e": anchors.abs_theta0_over_e,
            "abs_alpha0_over_e": anchors.abs_alpha0_over_e,
        },
        "consistency": consistency,
    });
    serde_json::to_string_pretty(&value)
}

/// One mode's cells of the mode table: period, damping ratio, orbits to half amplitude.
fn mode_cells(mode: &ModalQuantities) -> [String; 3] {
    let half = fixed(mode.orbits_to_half, 4);
    match mode.period_orbits {
        Some(period) => [format!("{period:.4}"), format!("{:.4}", mode.damping_ratio.unwrap_or(0.0)), half],
        None => ["real".to_owned(), String::new(), half],
    }
}

/// The human-readable report for stdout.
pub fn text_report(report: &Report<'_>) -> String {
    let mut out = String::new();
    // Writing to a String cannot fail, so the results of `writeln!` are ignored throughout.
    let _ = writeln!(
        out,
        "Etkin's articulated gravity-oriented satellite: pitch-plane modes and response to orbit ellipticity"
    );
    let _ = writeln!(out, "model: {}", report.source);
    let _ = writeln!(
        out,
        "convention: {} (I2 = {}; orbits to 1/2 amplitude = {})",
        report.convention.name(),
        report.convention.i2_formula(),
        report.convention.half_amplitude_formula()
    );
    let _ = writeln!(
        out,
        "parameters: Table I (reference §9); roots per radian of true anomaly, periods and times in orbits\n"
    );
    coefficient_table(&mut out, report.table);
    mode_table(&mut out, report.table);
    consistency_line(&mut out, report.table);
    resonance_lines(&mut out, report.resonances);
    anchor_lines(&mut out, report.convention, report.anchors, report.resonances);
    out
}

/// The coefficients per b/a (they do not depend on r, apart from r itself).
fn coefficient_table(out: &mut String, table: &[PointAnalysis]) {
    let mut coefficients = TextTable::new().title("Coefficients divided by B_b").indent(2).right("b/a");
    for name in ["I", "I1", "I2", "I3", "I4"] {
        coefficients = coefficients.right(name);
    }
    for &b_over_a in &TABLE_I_B_OVER_A {
        if let Some(point) = table.iter().find(|point| point.b_over_a == b_over_a) {
            let values = point.system.coefficients[..5].iter();
            let values = values.map(|value| format!("{value:.6}"));
            coefficients.row(std::iter::once(format!("{b_over_a:.1}")).chain(values));
        }
    }
    let _ = writeln!(out, "{coefficients}");
}

/// The modes of the grid, one line per point, in the manner of Table I: the cells of the
/// symmetric modes, then of the antisymmetric ones, blank where a point has fewer modes.
fn mode_table(out: &mut String, table: &[PointAnalysis]) {
    let count = |point: &PointAnalysis, family: Family| point.modes.iter().filter(|mode| mode.family == family).count();
    let most = |family: Family, default: usize| table.iter().map(|point| count(point, family)).max().unwrap_or(default);
    let families =
        [(Family::Symmetric, most(Family::Symmetric, 1)), (Family::Antisymmetric, most(Family::Antisymmetric, 2))];
    let mut modes = TextTable::new()
        .title("Modes (cf. Table I): T = period, orbits; ζ = damping ratio; t½ = orbits to 1/2 amplitude")
        .indent(2)
        .right("b/a")
        .right("r")
        .group("", 2);
    for (family, cells) in families {
        modes = modes.group(family.name(), 3 * cells);
        for _ in 0..cells {
            modes = modes.right("T").right("ζ").right("t½");
        }
    }
    let mut previous = None;
    for point in table {
        if previous.is_some_and(|b_over_a| b_over_a != point.b_over_a) {
            modes.blank();
        }
        previous = Some(point.b_over_a);
        let mut cells = vec![format!("{:.1}", point.b_over_a), format!("{:.2}", point.r)];
        for (family, most) in families {
            let of_family = point.modes.iter().filter(|mode| mode.family == family);
            let mut family_cells: Vec<String> = of_family.flat_map(mode_cells).collect();
            family_cells.resize(3 * most, String::new());
            cells.extend(family_cells);
        }
        modes.row(cells);
    }
    let _ = writeln!(out, "{modes}");
}

/// The cross-checks, summed up over the grid.
fn consistency_line(out: &mut String, table: &[PointAnalysis]) {
    let text = |value: Option<f64>| value.map_or_else(|| "—".to_owned(), |value| format!("{value:.1e}"));
    let checks: Vec<String> = CHECKS
        .iter()
        .enumerate()
        .map(|(check, (_, label))| format!("{label} {}", text(largest(table, check))))
        .collect();
    let all = table.iter().all(|point| point.consistency.consistent);
    let warning = if all { "" } else { "  WARNING: inconsistent" };
    let _ = writeln!(out, "Cross-checks over the grid (largest relative distance): {}{warning}\n", checks.join(", "));
}

/// The locations list as text.
fn locations(values: &[f64]) -> String {
    if values.is_empty() {
        return "none in 1 ≤ b/a ≤ 11".to_owned();
    }
    values.iter().map(|value| format!("{value:.4}")).collect::<Vec<_>>().join(", ")
}

/// The resonance conditions and the response peaks.
fn resonance_lines(out: &mut String, resonances: &Resonances) {
    let _ = writeln!(out, "Resonances (a natural period of one orbit; reference §11)");
    let _ = writeln!(out, "  free hinge, r = 0 (quartic root λ = i): b/a = {}", locations(&resonances.free_hinge));
    let _ = writeln!(out, "  hinges locked (3 I4 = I):               b/a = {}", locations(&resonances.locked));
    let mut peak_table = TextTable::new()
        .title("  peaks of |θ0/e| and |α0/e| along b/a (b/a: amplitude per unit e):")
        .indent(4)
        .right("r")
        .left("|θ0/e|")
        .left("|α0/e|");
    let list = |peaks: &[super::Peak]| {
        peaks
            .iter()
            .map(|peak| {
                // Undamped, the search closes in on a pole of the response.
                let amplitude = if peak.amplitude < 1e6 {
                    fixed(Some(peak.amplitude), 2)
                } else {
                    format!("{:.1e}", peak.amplitude)
                };
                format!("{:.3}: {amplitude}", peak.b_over_a)
            })
            .collect::<Vec<_>>()
            .join(", ")
    };
    for peaks in &resonances.peaks {
        peak_table.row([peaks.r.to_string(), list(&peaks.theta), list(&peaks.alpha)]);
    }
    let _ = writeln!(out, "{peak_table}");
}

/// The statements of §11–§12, computed against printed.
fn anchor_lines(out: &mut String, convention: Convention, anchors: &Anchors, resonances: &Resonances) {
    let _ = writeln!(
        out,
        "Anchors at b/a = {ANCHOR_B_OVER_A}, r = {ANCHOR_R} (reference §11–§12; paper values in brackets)"
    );
    let reference_half = match convention {
        Convention::Paper => format!("{} with these conventions", printed("reference_orbits_to_half")[0]),
        Convention::Consistent => format!("{} with the paper's conventions", printed("reference_orbits_to_half")[0]),
    };
    let _ = writeln!(
        out,
        "  least-damped antisymmetric mode halves in {:.4} orbits [paper {}; reference {reference_half}]",
        anchors.least_damped_orbits_to_half,
        printed("paper_orbits_to_half")[0]
    );
    let _ = writeln!(
        out,
        "  its amplitude after one orbit: {:.3} [paper ≈ 1/8; reference {}]",
        anchors.amplitude_after_one_orbit,
        printed("reference_amplitude_after_one_orbit")[0]
    );
    let (low, high) = anchors.symmetric_period_range;
    let _ = writeln!(
        out,
        "  symmetric mode period over r = 0 … 1: {low:.3}–{high:.3} orbits [paper ≈ {}; reference {}–{}]",
        printed("paper_symmetric_period")[0],
        printed("reference_symmetric_period")[0],
        printed("reference_symmetric_period")[1]
    );
    let _ = writeln!(
        out,
        "  the symmetric mode decays faster than the least-damped antisymmetric one for r > {} [paper {}; reference {}]",
        fixed(anchors.symmetric_faster_above_r, 3),
        printed("paper_crossover_r")[0],
        printed("reference_crossover_r")[0]
    );
    let _ = writeln!(
        out,
        "  |θ0/e| = {:.3} [paper {}; reference {:.3} Table I convention, {:.3} consistent]",
        anchors.abs_theta0_over_e,
        printed("paper_abs_theta")[0],
        printed("reference_abs_theta")[0],
        printed("reference_abs_theta")[1]
    );
    let _ =
        writeln!(out, "  |α0/e| = {:.3} [reference {}]", anchors.abs_alpha0_over_e, printed("reference_abs_alpha")[0]);
    let near = |values: &[f64], target: f64| {
        values.iter().copied().min_by(|a, b| (a - target).abs().total_cmp(&(b - target).abs()))
    };
    let peak_near = |r: f64, target: f64| {
        resonances
            .peaks
            .iter()
            .find(|peaks| peaks.r == r)
            .and_then(|peaks| near(&peaks.theta.iter().map(|peak| peak.b_over_a).collect::<Vec<_>>(), target))
    };
    let _ = writeln!(
        out,
        "  resonances: free hinge b/a = {}, locked b/a = {}; |θ0/e| peaks at b/a = {} (r = 0.4), {} (r = 0.2), {} (r = 0.05) \
         [paper ≈ {} and {}; reference {} and {}]",
        fixed(near(&resonances.free_hinge, printed("reference_free_hinge")[0]), 3),
        fixed(near(&resonances.locked, printed("reference_locked")[0]), 3),
        fixed(peak_near(0.4, printed("reference_locked")[0]), 3),
        fixed(peak_near(0.2, printed("reference_free_hinge")[0]), 3),
        fixed(peak_near(0.05, printed("reference_free_hinge")[0]), 3),
        printed("paper_resonances")[0],
        printed("paper_resonances")[1],
        printed("reference_locked")[0],
        printed("reference_free_hinge")[0]
    );
}
