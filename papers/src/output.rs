//! The report's two renderings: human-readable tables for stdout, and `bainum.json`.

use std::fmt::Write as _;
use std::iter::once;

use lagrange_study::{complex_pair, complex_text, parameters_json, significant, OrderedObject, TextTable};
use serde_json::{json, Value};

use crate::{paper_numbers, printed_coefficients, printed_group_definition, Case, CaseAnalysis, Study};

/// The file names the report writes into its output directory.
pub mod files {
    /// The machine-readable report.
    pub const JSON: &str = "bainum.json";
    /// The damping-design study, long format.
    pub const STUDY_CSV: &str = "damping_study.csv";
    /// The symmetric case's study plot (the paper's Fig. 4).
    pub const SYMMETRIC_PLOT: &str = "damping_symmetric.svg";
    /// The nonsymmetric case's study plot (the paper's Fig. 5).
    pub const NONSYMMETRIC_PLOT: &str = "damping_nonsymmetric.svg";
}

/// The top level of `bainum.json`.
#[derive(serde::Serialize)]
struct ReportJson {
    report: &'static str,
    source: &'static str,
    units: Value,
    parameters: OrderedObject,
    equilibrium: OrderedObject,
    groups: OrderedObject,
    coefficients: OrderedObject,
    cases: OrderedObject,
    damping_study: Value,
}

/// The analyses of the cases, in the order of [`Case::ALL`].
pub type Analyses = [(Case, CaseAnalysis)];

/// `bainum.json`: equilibrium, groups and coefficients (derived against printed), and per case
/// the roots, time constants, full eigenvalues, characteristic polynomial and Routh–Hurwitz test,
/// and the damping study's summary.
///
/// # Errors
///
/// When serialisation fails (it does not for these types).
pub fn report_json(source: &'static str, analyses: &Analyses, studies: &[Study]) -> serde_json::Result<String> {
    let parameters = analyses
        .iter()
        .map(|(case, analysis)| (case.name().to_owned(), parameters_json(&analysis.parameters)))
        .collect();
    let equilibrium = analyses
        .iter()
        .map(|(case, analysis)| {
            let mut value = json!(analysis.equilibrium);
            if *case == Case::Nonsymmetric {
                value["paper"] = json!({
                    "mu_omega_s_squared": paper_numbers::MU_OMEGA_S_SQUARED,
                    "tension": paper_numbers::TENSION,
                    "separation": paper_numbers::SEPARATION,
                });
            }
            (case.name().to_owned(), value)
        })
        .collect();
    let groups = analyses
        .first()
        .map(|(_, first)| {
            first
                .groups
                .iter()
                .enumerate()
                .map(|(index, group)| {
                    let mut value =
                        json!({ "derived": group.expression, "printed": printed_group_definition(group.name) });
                    for (case, analysis) in analyses {
                        value[format!("value_{}", case.name())] = json!(analysis.groups.get(index).map(|g| g.value));
                    }
                    (group.name.to_owned(), value)
                })
                .collect()
        })
        .unwrap_or_default();
    let coefficients = printed_coefficients()
        .iter()
        .enumerate()
        .map(|(index, printed)| {
            let derived = analyses.first().map(|(_, first)| first.coefficients[index].expression);
            let mut value = json!({
                "derived": derived,
                "printed": printed.printed,
                "printed_is_correct": printed.correct,
                "note": printed.note,
            });
            for (case, analysis) in analyses {
                value[format!("value_{}", case.name())] = json!(analysis.coefficients[index].value);
            }
            (printed.name.to_owned(), value)
        })
        .collect();
    let cases = analyses.iter().map(|(case, analysis)| (case.name().to_owned(), case_json(analysis))).collect();
    let damping_study = json!({
        "csv": files::STUDY_CSV,
        "plots": { "symmetric": files::SYMMETRIC_PLOT, "nonsymmetric": files::NONSYMMETRIC_PLOT },
        "studies": studies.iter().map(|study| {
            let optimum = study.minimum();
            json!({
                "case": study.key.name(),
                "parameter": study.parameter.name,
                "label": study.parameter.label,
                "nominal": study.nominal,
                "least_damped_time_constant_s_at_nominal": study.at_nominal(),
                "range": [study.points.first().map(|p| p.value), study.points.last().map(|p| p.value)],
                "points": study.points.len(),
                "unstable_points": study.points.iter().filter(|point| !point.defined()).count(),
                "optimum_value": optimum.map(|(value, _)| value),
                "optimum_least_damped_time_constant_s": optimum.map(|(_, time)| time),
                "optimal_range": study.near_minimum(crate::OPTIMUM_TOLERANCE).map(|(low, high)| [low, high]),
                "optimal_range_tolerance": crate::OPTIMUM_TOLERANCE,
            })
        }).collect::<Vec<_>>(),
    });
    let report = ReportJson {
        report: "bainum",
        source,
        units: json!({
            "mass": "slug", "length": "ft", "force": "lb", "time": "s", "angle": "rad",
            "tau": "nondimensional time tau = s*t; a root lambda_tau is lambda/s",
        }),
        parameters: OrderedObject(parameters),
        equilibrium: OrderedObject(equilibrium),
        groups: OrderedObject(groups),
        coefficients: OrderedObject(coefficients),
        cases: OrderedObject(cases),
        damping_study,
    };
    serde_json::to_string_pretty(&report)
}

/// One case of `bainum.json`'s `cases`.
fn case_json(analysis: &CaseAnalysis) -> Value {
    let rh = &analysis.routh_hurwitz;
    json!({
        "time_scale_s": analysis.seconds_per_tau,
        "reduced_coordinates": analysis.reduced_coordinates,
        "roots_tau": analysis.reduced_roots_tau.iter().map(complex_pair).collect::<Vec<_>>(),
        "roots_per_second": analysis.reduced_roots_tau.iter().map(|root| complex_pair(&(root / analysis.seconds_per_tau))).collect::<Vec<_>>(),
        "modes": analysis.modes,
        "least_damped_time_constant_s": analysis.least_damped_time_constant_s,
        "full_eigenvalues_tau": analysis.full_eigenvalues_tau.iter().map(complex_pair).collect::<Vec<_>>(),
        "characteristic_polynomial": {
            "normalisation": "a1*det(M*lambda^2 + C*lambda + K) of the reduced system, tau units",
            "ascending": analysis.characteristic_polynomial.iter().map(|c| c.value).collect::<Vec<_>>(),
            "expressions": analysis.characteristic_polynomial.iter().map(|c| c.expression).collect::<Vec<_>>(),
        },
        "routh_hurwitz": {
            "coefficients_descending": rh.coefficients,
            "hurwitz_determinants": rh.hurwitz_determinants,
            "all_coefficients_positive": rh.all_coefficients_positive,
            "stable": rh.stable,
            "unstable_root_count": rh.unstable_root_count,
            "verdict": rh.verdict(),
        },
        "consistency": analysis.consistency,
    })
}

/// An optional time in seconds.
fn seconds(time: Option<f64>) -> String {
    time.map_or_else(|| "—".to_owned(), |time| significant(time, 5))
}

/// The human-readable report for stdout.
pub fn text_report(source: &str, analyses: &Analyses, studies: &[Study]) -> String {
    let mut out = String::new();
    // Writing to a String cannot fail, so the results of `writeln!` are ignored throughout.
    let _ = writeln!(out, "Bainum station–cable–counterweight: linear stability and damping design");
    let _ = writeln!(out, "model: {source}");
    let _ = writeln!(out, "units: slug, ft, lb, s, rad; τ = s·t\n");
    equilibrium_table(&mut out, analyses);
    coefficient_table(&mut out, analyses);
    for (case, analysis) in analyses {
        case_tables(&mut out, *case, analysis);
    }
    study_table(&mut out, studies);
    out
}

/// A table indented under its title, with a left-aligned label column headed `label` and one
/// right-aligned column per case.
fn case_columns(title: &str, label: &str, analyses: &Analyses) -> TextTable {
    let table = TextTable::new().title(title).indent(2).left(label);
    analyses.iter().fold(table, |table, (case, _)| table.right(case.name()))
}

/// The equilibrium of each case, with the paper's printed numbers.
fn equilibrium_table(out: &mut String, analyses: &Analyses) {
    let title = "Equilibrium (Eq. 47, denominator bracketed)";
    let mut table = case_columns(title, "", analyses).right("paper (nonsym.)");
    // Label, the value of a case, and the paper's printed value.
    type Row = (&'static str, fn(&CaseAnalysis) -> f64, Option<f64>);
    let rows: [Row; 6] = [
        ("μ, slug", |a| a.equilibrium.reduced_mass, None),
        ("μ(ω+s)² (least k), lb/ft", |a| a.equilibrium.mu_omega_s_squared, Some(paper_numbers::MU_OMEGA_S_SQUARED)),
        ("l_eq, ft", |a| a.equilibrium.l_eq, None),
        ("L = l_eq + ρ1 + ρ2, ft", |a| a.equilibrium.separation, Some(paper_numbers::SEPARATION)),
        ("tension k(l_eq − l0), lb", |a| a.equilibrium.tension, Some(paper_numbers::TENSION)),
        ("station acceleration, g", |a| a.equilibrium.station_acceleration_g, Some(1.0)),
    ];
    for (label, value_of, paper) in rows {
        let values = analyses.iter().map(|(_, analysis)| significant(value_of(analysis), 6));
        let paper = paper.map_or_else(|| "—".to_owned(), |value| format!("{value}"));
        table.row(once(label.to_owned()).chain(values).chain([paper]));
    }
    let _ = writeln!(out, "{table}");
}

/// The coefficients: values per case, the derived expression, and the paper's printed one.
fn coefficient_table(out: &mut String, analyses: &Analyses) {
    let title = "Coefficients a1 … a18 (derived vs the paper's printed Appendix)";
    let mut table = case_columns(title, "a", analyses).left("derived").left("paper").left("as printed");
    for (index, printed) in printed_coefficients().iter().enumerate() {
        let values = analyses.iter().map(|(_, analysis)| significant(analysis.coefficients[index].value, 6));
        let derived = analyses.first().map_or("", |(_, first)| first.coefficients[index].expression);
        let mark = if printed.correct { "same" } else { "WRONG" };
        let rest = [derived, mark, printed.printed].map(str::to_owned);
        table.row(once(printed.name.to_owned()).chain(values).chain(rest));
    }
    let _ = write!(out, "{table}");
    for printed in printed_coefficients().iter().filter(|printed| !printed.note.is_empty()) {
        let _ = writeln!(out, "  {}: {}", printed.name, printed.note);
    }
    let _ = writeln!(out);
}

/// The roots, modes, full eigenvalues, characteristic polynomial and Routh–Hurwitz test of one
/// case.
fn case_tables(out: &mut String, case: Case, analysis: &CaseAnalysis) {
    let title = format!(
        "{} case: reduced system in ({}), τ = s·t, 1 τ = {} s",
        case.name(),
        analysis.reduced_coordinates.join(", "),
        significant(analysis.seconds_per_tau, 6)
    );
    let mut modes = TextTable::new()
        .title(title)
        .indent(2)
        .left("root λ_τ")
        .right("|λ|, rad/s")
        .right("ζ")
        .right("time to 1/e, s")
        .right("period, s");
    for mode in &analysis.modes {
        let root = if mode.eigenvalue_tau.im == 0.0 {
            significant(mode.eigenvalue_tau.re, 6)
        } else {
            format!("{} ± {}i", significant(mode.eigenvalue_tau.re, 6), significant(mode.eigenvalue_tau.im, 6))
        };
        modes.row([
            root,
            significant(mode.natural_frequency_rad_s, 5),
            significant(mode.damping_ratio, 4),
            seconds(mode.time_constant_s),
            seconds(mode.period_s),
        ]);
    }
    let _ = write!(out, "{modes}");
    let _ = writeln!(out, "  least-damped time constant: {} s", seconds(analysis.least_damped_time_constant_s));
    let full: Vec<String> = analysis.full_eigenvalues_tau.iter().map(|value| complex_text(value, 6)).collect();
    let _ = writeln!(out, "  full 4-DOF eigenvalues (τ units): {}", full.join(", "));
    let polynomial: Vec<String> = analysis.characteristic_polynomial.iter().map(|c| significant(c.value, 6)).collect();
    let _ = writeln!(out, "  a1·det(Mλ² + Cλ + K), λ⁰ … λ⁶: {}", polynomial.join(", "));
    let determinants: Vec<String> =
        analysis.routh_hurwitz.hurwitz_determinants.iter().map(|d| significant(*d, 6)).collect();
    let _ = writeln!(out, "  Hurwitz determinants Δ1 … Δ6: {}", determinants.join(", "));
    let _ = writeln!(out, "  Routh–Hurwitz: {}", analysis.routh_hurwitz.verdict());
    let c = &analysis.consistency;
    let _ = writeln!(
        out,
        "  cross-checks (relative): reduced vs full {:.1e}, reduced vs polynomial {:.1e}, nondimensional vs full {:.1e}, \
         polynomial vs matrices {:.1e}; zero roots |λ| ≤ {:.1e}{}",
        c.reduced_roots_vs_full_eigenvalues,
        c.reduced_roots_vs_polynomial_roots,
        c.nondimensional_vs_full_eigenvalues,
        c.polynomial_vs_reduced_matrices,
        c.zero_roots_magnitude,
        if c.consistent { "" } else { "  WARNING: inconsistent" }
    );
    let _ = writeln!(out);
}

/// The damping study's summary: the time constant at the nominal value and the optimum of each
/// sweep (a range where the curve is flat to within [`crate::OPTIMUM_TOLERANCE`]).
fn study_table(out: &mut String, studies: &[Study]) {
    let mut table = TextTable::new()
        .title("Damping design (least-damped time constant; the other constants nominal)")
        .indent(2)
        .left("case")
        .left("parameter")
        .right("nominal")
        .right("at nominal, s")
        .right("optimum")
        .right("at optimum, s")
        .right("unstable");
    for study in studies {
        let optimum = study.minimum();
        let optimum_text = match study.near_minimum(crate::OPTIMUM_TOLERANCE) {
            Some((low, high)) if low != high => {
                format!("{}–{}", significant(low, 4), significant(high, 4))
            }
            _ => optimum.map_or_else(|| "—".to_owned(), |(value, _)| significant(value, 5)),
        };
        let unstable = study.points.iter().filter(|point| !point.defined()).count();
        table.row([
            study.key.name().to_owned(),
            study.parameter.label.to_owned(),
            significant(study.nominal, 5),
            seconds(study.at_nominal()),
            optimum_text,
            seconds(optimum.map(|(_, time)| time)),
            unstable.to_string(),
        ]);
    }
    let _ = write!(out, "{table}");
}
