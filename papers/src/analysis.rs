//! The analysis of one case through any station [`Model`] (the generated one or the
//! [`crate::Reference`] oracle): equilibrium, roots, time constants, Routh–Hurwitz, and
//! cross-checks between the model's independent outputs.

use crate::numerics::{
    analysed_time_eigenvalues, analysis, coefficient_distance, least_damped_time_constant, root_distance,
    without_smallest,
};
use anyhow::{bail, ensure, Context, Result};
use lagrange_runtime::modal::{eigenvalues_dynamic, modes_from_eigenvalues};
use lagrange_runtime::model::{with_parameters_of, Model, Named, SecondOrderSystem};
use lagrange_runtime::nalgebra::Complex;
use lagrange_runtime::polynomial::{
    characteristic_polynomial_of_dynamic, polynomial_roots, routh_hurwitz, RouthHurwitz,
};

use crate::{printed_coefficients, reduced_mass, Station};

/// Standard gravity, ft/s².
pub const STANDARD_GRAVITY: f64 = 32.174;

/// Two sets of roots count as the same when they differ by less than this fraction of the
/// largest root.
pub const ROOT_TOLERANCE: f64 = 1e-7;

/// The steady spin of one case (serialised as in `bainum.json`).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Equilibrium {
    /// The reduced mass μ, slug.
    #[serde(rename = "mu")]
    pub reduced_mass: f64,
    /// `μ(ω+s)²`, lb/ft: the least cable stiffness for which an equilibrium exists.
    pub mu_omega_s_squared: f64,
    /// The cable length `l_eq`, ft.
    pub l_eq: f64,
    /// The distance between the two centres of mass, `L = l_eq + ρ1 + ρ2`, ft.
    pub separation: f64,
    /// The cable tension `k(l_eq − l0)`, lb.
    pub tension: f64,
    /// The station's centripetal acceleration `(ω+s)² L m2/(m1+m2)`, in units of standard gravity.
    pub station_acceleration_g: f64,
}

/// The equilibrium for these parameters, given the model's `l_eq`.
///
/// # Errors
///
/// When `l_eq` is not finite and positive: then `k ≤ μ(ω+s)²` and the cable cannot hold the spin.
pub fn equilibrium(parameters: &Station, l_eq: f64) -> Result<Equilibrium> {
    let reduced_mass = reduced_mass(parameters);
    let spin_squared = (parameters.omega + parameters.s).powi(2);
    let mu_omega_s_squared = reduced_mass * spin_squared;
    ensure!(
        l_eq.is_finite() && l_eq > 0.0,
        "no equilibrium: l_eq = {l_eq} ft; the cable stiffness k = {} lb/ft must exceed μ(ω+s)² = {mu_omega_s_squared:.4} lb/ft",
        parameters.k
    );
    let separation = l_eq + parameters.rho1 + parameters.rho2;
    let station_arm = separation * parameters.m2 / (parameters.m1 + parameters.m2);
    Ok(Equilibrium {
        reduced_mass,
        mu_omega_s_squared,
        l_eq,
        separation,
        tension: parameters.k * (l_eq - parameters.l0),
        station_acceleration_g: spin_squared * station_arm / STANDARD_GRAVITY,
    })
}

/// One mode of the reduced system (serialised as in `bainum.json`).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct ModeSummary {
    /// The root `λ_τ` (of a conjugate pair, the one with positive imaginary part).
    #[serde(rename = "lambda_tau", serialize_with = "lagrange_study::serialize_complex_pair")]
    pub eigenvalue_tau: Complex<f64>,
    /// `|λ|`, rad/s.
    pub natural_frequency_rad_s: f64,
    /// `−Re λ / |λ|`.
    pub damping_ratio: f64,
    /// The time to `1/e`, s; `None` if the mode does not decay.
    pub time_constant_s: Option<f64>,
    /// The period of oscillation, s; `None` for a real root.
    pub period_s: Option<f64>,
}

/// How well the model's independent outputs agree, as distances relative to the largest root
/// (or, for the polynomial, to its largest coefficient); serialised as in `bainum.json`.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Consistency {
    /// The reduced roots against the full 4-DOF eigenvalues without their two zero roots.
    pub reduced_roots_vs_full_eigenvalues: f64,
    /// The reduced roots against the roots of the model's characteristic polynomial.
    pub reduced_roots_vs_polynomial_roots: f64,
    /// The eigenvalues of the nondimensional 4-DOF matrices against the full state matrix's, both
    /// without their zero roots.
    pub nondimensional_vs_full_eigenvalues: f64,
    /// The model's characteristic polynomial against `a1·det(Mλ² + Cλ + K)` computed from its
    /// reduced matrices.
    pub polynomial_vs_reduced_matrices: f64,
    /// The largest of the two eigenvalues of the full system taken as its zero roots.
    pub zero_roots_magnitude: f64,
    /// Whether every distance is below [`ROOT_TOLERANCE`].
    pub consistent: bool,
}

/// Everything the report says about one case.
#[derive(Clone, Debug, PartialEq)]
pub struct CaseAnalysis {
    /// The parameters.
    pub parameters: Station,
    /// The steady spin.
    pub equilibrium: Equilibrium,
    /// Seconds per unit of τ.
    pub seconds_per_tau: f64,
    /// The nondimensional groups.
    pub groups: Vec<Named>,
    /// The coefficients `a1 … a18` with their derived expressions.
    pub coefficients: Vec<Named>,
    /// The names of the reduced coordinates.
    pub reduced_coordinates: Vec<&'static str>,
    /// The six roots of the reduced system, τ units, sorted by real part.
    pub reduced_roots_tau: Vec<Complex<f64>>,
    /// Its modes, sorted by natural frequency.
    pub modes: Vec<ModeSummary>,
    /// The time to `1/e` of the least-damped mode, s; `None` if some mode does not decay.
    pub least_damped_time_constant_s: Option<f64>,
    /// The eight eigenvalues of the full 4-DOF system, τ units.
    pub full_eigenvalues_tau: Vec<Complex<f64>>,
    /// The characteristic polynomial `a1·det(Mλ² + Cλ + K)`, ascending powers of λ, with the
    /// texts of its coefficients.
    pub characteristic_polynomial: Vec<Named>,
    /// The Routh–Hurwitz test of that polynomial.
    pub routh_hurwitz: RouthHurwitz,
    /// Cross-checks between the model's outputs.
    pub consistency: Consistency,
}

/// The model's steady spin, from its solved `l_eq`.
///
/// # Errors
///
/// As [`equilibrium`], and when the model solves no `l_eq`.
pub fn model_equilibrium<M: Model>(model: &M) -> Result<Equilibrium> {
    let unknowns = analysis(model).unknowns;
    let l_eq = unknowns.iter().find(|unknown| unknown.name == "l_eq");
    let l_eq = l_eq.context("the model solves no `l_eq`")?.value;
    equilibrium(&with_parameters_of::<Station, _>(model)?, l_eq)
}

/// The eigenvalues of a second-order system (`what` names it in errors).
fn roots(system: Option<SecondOrderSystem>, what: &str) -> Result<Vec<Complex<f64>>> {
    let system = system.with_context(|| format!("the model has no {what}"))?;
    let state_matrix = system.state_matrix().with_context(|| format!("{what} state matrix"))?;
    eigenvalues_dynamic(&state_matrix).with_context(|| format!("{what} roots"))
}

/// The reduced roots of a model, τ units.
///
/// # Errors
///
/// When the model has no reduced system or an eigenvalue computation fails.
pub fn reduced_roots_tau<M: Model>(model: &M) -> Result<Vec<Complex<f64>>> {
    roots(analysis(model).reduced, "reduced system")
}

/// The eight eigenvalues of the model's analysed (nondimensional) 4-DOF system, τ units.
///
/// # Errors
///
/// When the model has no analysed system or an eigenvalue computation fails.
pub fn analysed_roots_tau<M: Model>(model: &M) -> Result<Vec<Complex<f64>>> {
    roots(analysis(model).analysed, "analysed 4-DOF system")
}

/// The eight eigenvalues of the model's own (dimensional) linearisation, scaled to τ (two are
/// zero: the cyclic β and the first integral).
///
/// # Errors
///
/// When the linearisation or its eigenvalues fail.
pub fn full_eigenvalues_tau<M: Model>(model: &M) -> Result<Vec<Complex<f64>>> {
    analysed_time_eigenvalues(model).context("full 4-DOF eigenvalues")
}

/// The time to `1/e` of the least-damped mode of the model, s; `Ok(None)` when some mode does not
/// decay. This is the quantity the paper's damping design minimises.
///
/// # Errors
///
/// When there is no equilibrium, or an eigenvalue computation fails.
pub fn least_damped_time_constant_s<M: Model>(model: &M) -> Result<Option<f64>> {
    model_equilibrium(model)?;
    let roots = reduced_roots_tau(model)?;
    Ok(least_damped_time_constant(&roots)?.map(|tau| tau * analysis(model).time_scale))
}

/// The full analysis of one model.
///
/// # Errors
///
/// When there is no equilibrium, the coefficients are not named `a1 … a18` in order, or a
/// numeric step fails.
pub fn analyse<M: Model>(model: &M) -> Result<CaseAnalysis> {
    let equilibrium = model_equilibrium(model)?;
    let coefficients = analysis(model).coefficients;
    let names = coefficients.iter().map(|coefficient| coefficient.name);
    if !names.eq(printed_coefficients().iter().map(|printed| printed.name)) {
        bail!("the model's coefficients are not the paper's a1 … a18 in order: {coefficients:?}");
    }
    let seconds_per_tau = analysis(model).time_scale;
    let reduced_roots = reduced_roots_tau(model)?;
    let modes = modes_from_eigenvalues(&reduced_roots)
        .context("modes of the reduced system")?
        .iter()
        .map(|mode| ModeSummary {
            eigenvalue_tau: mode.eigenvalue,
            natural_frequency_rad_s: mode.natural_frequency / seconds_per_tau,
            damping_ratio: mode.damping_ratio,
            time_constant_s: mode.time_constant(1.0).map(|tau| tau * seconds_per_tau),
            period_s: mode.period(1.0).map(|tau| tau * seconds_per_tau),
        })
        .collect();
    let least_damped = least_damped_time_constant(&reduced_roots)?.map(|tau| tau * seconds_per_tau);

    let full_eigenvalues = full_eigenvalues_tau(model)?;
    let (without_zero_roots, zero_roots_magnitude) = without_smallest(&full_eigenvalues, 2)?;
    let (nondimensional_without_zero_roots, _) = without_smallest(&analysed_roots_tau(model)?, 2)?;

    let characteristic_polynomial = analysis(model).characteristic_polynomial;
    let polynomial: Vec<f64> = characteristic_polynomial.iter().map(|c| c.value).collect();
    let descending: Vec<f64> = polynomial.iter().rev().copied().collect();
    let routh_hurwitz = routh_hurwitz(&descending).context("Routh–Hurwitz test")?;
    let polynomial_roots = polynomial_roots(&polynomial).context("roots of the characteristic polynomial")?;
    // a1·det(M)·det(λI − A) of the reduced system, independently of the model's polynomial.
    let reduced = analysis(model).reduced.context("the model has no reduced system")?;
    let scale = coefficients[0].value * reduced.mass.determinant();
    let from_matrices = characteristic_polynomial_of_dynamic(&reduced.state_matrix()?)?;
    let from_matrices: Vec<f64> = from_matrices.iter().rev().map(|b| scale * b).collect();
    let polynomial_difference = coefficient_distance(&from_matrices, &polynomial);

    let distances = [
        root_distance(&reduced_roots, &without_zero_roots),
        root_distance(&reduced_roots, &polynomial_roots),
        root_distance(&nondimensional_without_zero_roots, &without_zero_roots),
        polynomial_difference,
    ];
    let consistency = Consistency {
        reduced_roots_vs_full_eigenvalues: distances[0],
        reduced_roots_vs_polynomial_roots: distances[1],
        nondimensional_vs_full_eigenvalues: distances[2],
        polynomial_vs_reduced_matrices: distances[3],
        zero_roots_magnitude,
        consistent: distances.iter().all(|&distance| distance < ROOT_TOLERANCE),
    };

    Ok(CaseAnalysis {
        parameters: with_parameters_of::<Station, _>(model)?,
        equilibrium,
        seconds_per_tau,
        groups: analysis(model).groups,
        coefficients,
        reduced_coordinates: reduced.coordinates,
        reduced_roots_tau: reduced_roots,
        modes,
        least_damped_time_constant_s: least_damped,
        full_eigenvalues_tau: full_eigenvalues,
        characteristic_polynomial,
        routh_hurwitz,
        consistency,
    })
}
