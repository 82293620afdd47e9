//! Bainum et al.'s Figs. 2 and 3: the equilibrium cable length `l_eq` against the cable
//! stiffness k and against the spin rate s, and the stiffness that holds the nominal length
//! against s. The lengths are the generated model's solved unknown, through the general study
//! (`lagrange_study::run`, which also writes the modes over each sweep); the paper's closed form,
//! Eq. (47), is [`paper_length`], for the comparison.

use std::path::Path;

use anyhow::{Context, Result};
use lagrange_models::StationCableCounterweight;
use lagrange_runtime::model::Model;
use lagrange_study::{
    assignments, curve_csv, line_chart, parameter_for_unknown, run, unknown_value, write_file, StudyArgs,
};

use crate::{reduced_mass, Case, Station};

/// Eq. (47) of the paper, `l_eq = [k l₀ + μ(ρ₁ + ρ₂)(ω + s)²] / [k − μ(ω + s)²]` with
/// `μ = m₁m₂/(m₁ + m₂)` (the scan prints the denominator's bracket as `/k − μ(ω + s)²`; with the
/// bracket the nominal case gives the paper's 254 ft and its tension of about 24,000 lb).
///
/// It is the oracle's equilibrium length ([`crate::Reference::equilibrium_length`]).
pub fn paper_length(parameters: &Station) -> f64 {
    crate::Reference { parameters: *parameters }.equilibrium_length()
}

/// The figures' curves.
pub struct EquilibriumFigures {
    /// Fig. 2: `(k, l_eq)` at the nominal spin.
    pub length_against_stiffness: Vec<(f64, f64)>,
    /// Fig. 2: `(s, l_eq)` at the nominal stiffness.
    pub length_against_spin: Vec<(f64, f64)>,
    /// Fig. 3: `(s, k)` holding the nominal `l_eq`.
    pub stiffness_against_spin: Vec<(f64, f64)>,
    /// The nominal length Fig. 3 holds.
    pub nominal_length: f64,
}

/// Computes Figs. 2 and 3 for the nonsymmetric nominal case, with `points` per curve, writing
/// each sweep's study under `out/fig2_stiffness/` and `out/fig2_spin/` and the figures (CSV, PNG,
/// SVG) into `out`.
///
/// # Errors
///
/// A failing study, bisection or write.
pub fn figures(out: &Path, points: usize) -> Result<EquilibriumFigures> {
    let nominal = Case::Nonsymmetric.nominal();
    let model = nominal;
    let study = |name: &str, sweep: String, folder: &str| -> Result<lagrange_study::Study> {
        let arguments = StudyArgs {
            model: "StationCableCounterweight".into(),
            set: assignments(&model, &[name]),
            parameters: None,
            vary: vec![sweep],
            frequencies: None,
            shard: None,
            out: out.join(folder),
        };
        run::<StationCableCounterweight>(&arguments).with_context(|| format!("the study over {name}"))
    };
    // The paper's k axis runs from just above the limit μ(ω + s)² ≈ 86 lb/ft, where l_eq grows
    // fast: geometric spacing.
    let length_against_stiffness =
        study("k", format!("k=100:5000:{points}:log"), "fig2_stiffness")?.unknown_along("l_eq")?;
    // Spin from against the orbit (s = −ω: l_eq = l₀) to twice the nominal.
    let spins = format!("s={}:{}:{points}", -nominal.omega, 2.0 * nominal.s);
    let length_against_spin = study("s", spins, "fig2_spin")?.unknown_along("l_eq")?;

    let nominal_length = unknown_value(&model, "l_eq")?;
    // Fig. 3: for each spin the stiffness whose equilibrium is the nominal length, by bisection
    // between the limit μ(ω + s)², where l_eq → ∞, and a stiffness where l_eq is near l₀.
    let spins: Vec<f64> = (0..points).map(|index| 2.0 * nominal.s * (index + 1) as f64 / points as f64).collect();
    let stiffness_against_spin = spins
        .iter()
        .map(|&s| {
            let mut model = model;
            model.set_parameter("s", s)?;
            let limit = reduced_mass(&nominal) * (nominal.omega + s).powi(2);
            let bracket = ("k", limit * (1.0 + 1e-9), 1e4 * limit.max(1.0));
            let target = ("l_eq", nominal_length);
            let k = parameter_for_unknown(&model, bracket, target, 1e-9 * limit.max(1.0))?;
            Ok((s, k))
        })
        .collect::<Result<Vec<_>>>()?;

    let mut files = Vec::new();
    let degrees = |curve: &[(f64, f64)]| curve.iter().map(|&(s, y)| (s.to_degrees(), y)).collect::<Vec<_>>();
    line_chart(
        out,
        "fig2_length_against_stiffness",
        "Bainum Fig. 2: equilibrium cable length against stiffness",
        "k, lb/ft",
        "l_eq, ft",
        &[("l_eq".into(), length_against_stiffness.clone())],
        &mut files,
    )?;
    line_chart(
        out,
        "fig2_length_against_spin",
        "Bainum Fig. 2: equilibrium cable length against spin rate",
        "s, deg/s",
        "l_eq, ft",
        &[("l_eq".into(), degrees(&length_against_spin))],
        &mut files,
    )?;
    let title = format!("Bainum Fig. 3: the stiffness that holds l_eq = {nominal_length:.1} ft against spin rate");
    line_chart(
        out,
        "fig3_stiffness_against_spin",
        &title,
        "s, deg/s",
        "k, lb/ft",
        &[("k".into(), degrees(&stiffness_against_spin))],
        &mut files,
    )?;
    for (name, header, curve) in [
        ("fig2_length_against_stiffness.csv", "k,l_eq", &length_against_stiffness),
        ("fig2_length_against_spin.csv", "s,l_eq", &length_against_spin),
        ("fig3_stiffness_against_spin.csv", "s,k", &stiffness_against_spin),
    ] {
        write_file(&out.join(name), curve_csv(header, curve))?;
    }
    Ok(EquilibriumFigures { length_against_stiffness, length_against_spin, stiffness_against_spin, nominal_length })
}
