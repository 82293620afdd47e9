//! Constrained systems: `M q̈ = f + Cᵀ λ` with velocity constraints `C q̇ + c = 0` (holonomic
//! rows `∂Φ/∂q` first, then rolling ones) and their acceleration form `C q̈ = γ`.
//!
//! Generated code gives the constraint rows and the Jacobians as functions of the state; this
//! module does the numerics that depend on where the system is:
//!
//! - [`constrained_accelerations`]: `q̈` and the multipliers `λ`, from `[M −Cᵀ; C 0]` over the
//!   constraint rows that do not repeat others (redundant ones are dropped, not refused);
//! - [`partition`]: which coordinates and rates are dependent (declared, or chosen by pivoting);
//! - [`assemble`] and [`consistent_rates`]: the dependent coordinates by Newton's method, the
//!   dependent rates from the constraint rows;
//! - [`reduced_equations`] and [`reduced_rhs`]: the minimal equations `M_r v̇ = f_r` in the
//!   independent speeds `v` (Kane's form: `q̇ = B v + b`, `M_r = Bᵀ M B`);
//! - [`constrained_equilibrium`] and [`linearize_constrained`]: equilibria, and `A`, `B` in the
//!   independent coordinates and speeds about an equilibrium or steady motion;
//! - [`simulate_constrained`]: the multiplier form integrated with Baumgarte stabilisation or
//!   projection, reporting the drift.

use crate::integrate::{check_output_times, trajectory, Integrator, StepLimits, Tolerances};
use crate::linear;
use crate::modal::{eigenvalues_dynamic, modal_analysis_dynamic, Mode};
use crate::traits::Constrained;
use crate::Error;
use nalgebra::{Complex, DMatrix, DVector, SMatrix, SVector};

/// A configuration as text for error messages: `theta = 0.1, x = 2`.
pub(crate) fn configuration<const NQ: usize>(names: &[&str; NQ], q: &SVector<f64, NQ>) -> String {
    names.iter().zip(q.iter()).map(|(name, value)| format!("{name} = {value}")).collect::<Vec<_>>().join(", ")
}

/// The largest magnitude of the entries, 0 for none.
pub(crate) fn largest<'a>(values: impl IntoIterator<Item = &'a f64>) -> f64 {
    values.into_iter().fold(0.0, |largest: f64, value| largest.max(value.abs()))
}

/// How far (in unit-length rows) a constraint row must stand from the span of the rows before
/// it to count as independent where the equations of motion are solved. A redundant
/// mechanism's repeating rows stand off only by its drift from the constraints (the
/// integration's tolerance), and enforcing them would divide that drift by itself; a row this
/// close to the others is dropped instead.
const DYNAMIC_INDEPENDENCE: f64 = 1e-6;

/// The same for a partition or a linearisation, which need the rows well apart.
const STATIC_INDEPENDENCE: f64 = 1e-9;

/// The constraint rows that are not numerically combinations of the rows kept before them, in
/// order (Gram–Schmidt on rows scaled to unit length, a row kept when at least `tolerance` of
/// it stands outside the span of the kept ones).
fn independent_rows(rows: &DMatrix<f64>, tolerance: f64) -> Vec<usize> {
    let mut basis: Vec<DVector<f64>> = Vec::new();
    let mut kept = Vec::new();
    for (index, row) in rows.row_iter().enumerate() {
        let row: DVector<f64> = row.transpose();
        let norm = row.norm();
        if norm == 0.0 {
            continue;
        }
        let mut rest = row / norm;
        for _ in 0..2 {
            for direction in &basis {
                let along = direction.dot(&rest);
                rest -= direction * along;
            }
        }
        let remaining = rest.norm();
        if remaining >= tolerance {
            basis.push(rest / remaining);
            kept.push(index);
        }
    }
    kept
}

/// The first constraint row (in order) that is numerically a combination of the rows before
/// it.
fn redundant_row(rows: &DMatrix<f64>) -> Option<usize> {
    let kept = independent_rows(rows, STATIC_INDEPENDENCE);
    (0..rows.nrows()).find(|index| !kept.contains(index))
}

/// The error for constraint rows that are singular where they are evaluated: the first
/// redundant constraint by name, with the configuration.
fn singular_constraints<const NQ: usize, const NC: usize, const NU: usize, S: Constrained<NQ, NC, NU>>(
    rows: &DMatrix<f64>,
    q: &SVector<f64, NQ>,
) -> Error {
    let constraint = redundant_row(rows)
        .map_or_else(|| "(the constraints together)".to_string(), |index| S::CONSTRAINTS[index].to_string());
    Error::RedundantConstraint { constraint, configuration: configuration(&S::COORDINATE_NAMES, q) }
}

/// The constraints whose rows repeat the ones before them at `q` (as the equations of motion
/// are solved there, [`constrained_accelerations`]), by name; empty when the rows are
/// independent.
pub(crate) fn redundant_constraints<const NQ: usize, const NC: usize, const NU: usize, S: Constrained<NQ, NC, NU>>(
    system: &S,
    t: f64,
    q: &SVector<f64, NQ>,
) -> Vec<&'static str> {
    let kept = independent_rows(&dynamic(&system.constraint_rows(t, q).0), DYNAMIC_INDEPENDENCE);
    (0..NC).filter(|index| !kept.contains(index)).map(|index| S::CONSTRAINTS[index]).collect()
}

/// Solves a square system by LU with full pivoting, or `None` when it is singular to working
/// precision (its residual is not small against the system's scale).
fn solve_checked(matrix: &DMatrix<f64>, rhs: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let solution = matrix.clone().full_piv_lu().solve(rhs)?;
    if !solution.iter().all(|value| value.is_finite()) {
        return None;
    }
    let scale = largest(matrix.iter()) * largest(solution.iter()) + largest(rhs.iter());
    let residual = largest((matrix * &solution - rhs).iter());
    (residual <= 1e-9 * scale.max(f64::MIN_POSITIVE)).then_some(solution)
}

/// `[M −Cᵀ; C 0]`.
fn saddle_matrix<const NQ: usize, const NC: usize>(
    mass: &SMatrix<f64, NQ, NQ>,
    rows: &SMatrix<f64, NC, NQ>,
) -> DMatrix<f64> {
    let mut matrix = DMatrix::zeros(NQ + NC, NQ + NC);
    matrix.view_mut((0, 0), (NQ, NQ)).copy_from(mass);
    matrix.view_mut((0, NQ), (NQ, NC)).copy_from(&(-rows.transpose()));
    matrix.view_mut((NQ, 0), (NC, NQ)).copy_from(rows);
    matrix
}

/// Solves `[M −Cᵀ; C 0] [q̈; λ] = rhs` (every column of `rhs`: the first `NQ` rows for the
/// dynamics, the next `NC` for the constraints) with the constraint rows that repeat others
/// dropped ([`DYNAMIC_INDEPENDENCE`]): an overconstrained mechanism, or one at a singular
/// configuration, still has determined accelerations, and the dropped rows' multipliers are
/// zero (the kept rows carry the whole reaction). `None` when the system is singular even so
/// (`M` singular on the motions the constraints allow).
fn solve_saddle<const NQ: usize, const NC: usize>(
    mass: &SMatrix<f64, NQ, NQ>,
    rows: &SMatrix<f64, NC, NQ>,
    rhs: &DMatrix<f64>,
) -> Option<DMatrix<f64>> {
    let kept = independent_rows(&dynamic(rows), DYNAMIC_INDEPENDENCE);
    if kept.len() == NC {
        return solve_checked(&saddle_matrix(mass, rows), rhs);
    }
    let n = NQ + kept.len();
    // Row or column `i` of the reduced system is row or column `full[i]` of the full one.
    let full: Vec<usize> = (0..NQ).chain(kept.iter().map(|row| NQ + row)).collect();
    let matrix = saddle_matrix(mass, rows);
    let reduced = DMatrix::from_fn(n, n, |i, j| matrix[(full[i], full[j])]);
    let reduced_rhs = DMatrix::from_fn(n, rhs.ncols(), |i, j| rhs[(full[i], j)]);
    let solution = solve_checked(&reduced, &reduced_rhs)?;
    let mut expanded = DMatrix::zeros(NQ + NC, rhs.ncols());
    for (i, &row) in full.iter().enumerate() {
        expanded.row_mut(row).copy_from(&solution.row(i));
    }
    Some(expanded)
}

/// The correction of least norm `Δ` with `rows Δ = residual` (Gauss–Newton's step onto the
/// constraints), over the rows that do not repeat others; `None` when those are singular.
fn least_norm_correction(rows: &DMatrix<f64>, residual: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let kept = independent_rows(rows, DYNAMIC_INDEPENDENCE);
    if kept.is_empty() {
        return Some(DMatrix::zeros(rows.ncols(), residual.ncols()));
    }
    let rows = rows.select_rows(&kept);
    let residual = residual.select_rows(&kept);
    let weights = solve_checked(&(&rows * rows.transpose()), &residual)?;
    Some(rows.transpose() * weights)
}

fn dynamic<const R: usize, const C: usize>(matrix: &SMatrix<f64, R, C>) -> DMatrix<f64> {
    DMatrix::from_column_slice(R, C, matrix.as_slice())
}

/// The accelerations and multipliers of `M q̈ = f + Cᵀ λ`, `C q̈ = γ`, solved together (`M`
/// may be singular where the constraints fix the motion).
///
/// A constraint whose row repeats the ones before it there (an overconstrained mechanism, as
/// Bricard's, or any mechanism at a singular configuration) is dropped from the solve: the
/// accelerations stay determined by the others, and its multiplier is zero, the kept rows
/// carrying the whole reaction.
///
/// # Errors
///
/// [`Error::NonFinite`] if the state, `M`, `f`, `C` or `γ` is NaN or infinite, and
/// [`Error::RedundantConstraint`] if the system is singular even so: a mass matrix singular on
/// the motions the constraints allow.
pub fn constrained_accelerations<const NQ: usize, const NC: usize, const NU: usize, S: Constrained<NQ, NC, NU>>(
    system: &S,
    t: f64,
    q: &SVector<f64, NQ>,
    q_dot: &SVector<f64, NQ>,
    u: &SVector<f64, NU>,
) -> Result<(SVector<f64, NQ>, SVector<f64, NC>), Error> {
    accelerations_with(system, t, q, q_dot, u, &SVector::zeros())
}

/// The Jacobians `(∂ẋ/∂x, ∂ẋ/∂u)` of a constrained model's right-hand side over the full state
/// `x = (q, q̇)`, `ẋ = (q̇, q̈)` with `q̈` from [`constrained_accelerations`] (no stabilisation),
/// exact. Differentiating `M q̈ − Cᵀλ = f` and `C q̈ = γ` by a state entry `x_k` gives the
/// saddle-point system of the accelerations once more,
///
/// `[M −Cᵀ; C 0] [∂q̈/∂x_k; ∂λ/∂x_k] = [−∂r/∂x_k + (∂Cᵀ/∂x_k) λ; ∂γ/∂x_k − (∂C/∂x_k) q̈]`,
///
/// with `r = M q̈ − f` at the solved `q̈` (`residual`, as generated), `∂Cᵀ/∂q_k` from
/// [`Constrained::constraint_hessians`] (zero for the rates and inputs) and `∂γ/∂x` from
/// [`Constrained::constrained_jacobians`]; all columns are solved with one factorisation. The
/// constraints do not depend on the inputs, so `∂γ/∂u = 0`.
///
/// # Errors
///
/// As [`constrained_accelerations`]; [`Error::InvalidArgument`] if `NX ≠ 2 NQ`, and
/// [`Error::NonFinite`] where a Jacobian is NaN or infinite.
pub fn constrained_state_jacobians<
    const NQ: usize,
    const NC: usize,
    const NU: usize,
    const NX: usize,
    S: Constrained<NQ, NC, NU>,
>(
    system: &S,
    t: f64,
    x: &SVector<f64, NX>,
    u: &SVector<f64, NU>,
    residual: impl FnOnce(
        &SVector<f64, NQ>,
        &SVector<f64, NQ>,
        &SVector<f64, NQ>,
    ) -> crate::traits::ResidualJacobians<NQ, NU>,
) -> Result<(SMatrix<f64, NX, NX>, SMatrix<f64, NX, NU>), Error> {
    let (q, q_dot) = linear::split_state::<NQ, NX, NU>(t, x, u)?;
    let (q_ddot, multipliers) = constrained_accelerations(system, t, &q, &q_dot, u)?;
    let mass = system.mass_matrix(t, &q, u);
    let (rows, _) = system.constraint_rows(t, &q);
    let jacobians = system.constrained_jacobians(t, &q, &q_dot, u);
    let hessians = system.constraint_hessians(t, &q);
    let (by_coordinates, by_rates, by_inputs) = residual(&q, &q_dot, &q_ddot);
    let mut rhs = DMatrix::zeros(NQ + NC, NX + NU);
    for k in 0..NQ {
        for i in 0..NQ {
            let weighted: f64 =
                hessians.iter().zip(multipliers.iter()).map(|(hessian, lambda)| lambda * hessian[(i, k)]).sum();
            rhs[(i, k)] = weighted - by_coordinates[(i, k)];
            rhs[(i, NQ + k)] = -by_rates[(i, k)];
        }
        for (j, hessian) in hessians.iter().enumerate() {
            let curvature: f64 = (0..NQ).map(|i| hessian[(i, k)] * q_ddot[i]).sum();
            rhs[(NQ + j, k)] = jacobians.acceleration_by_coordinates[(j, k)] - curvature;
            rhs[(NQ + j, NQ + k)] = jacobians.acceleration_by_rates[(j, k)];
        }
    }
    for k in 0..NU {
        for i in 0..NQ {
            rhs[(i, NX + k)] = -by_inputs[(i, k)];
        }
    }
    linear::check_finite(rhs.iter(), "the Jacobians of the constrained equations")?;
    let solution =
        solve_saddle(&mass, &rows, &rhs).ok_or_else(|| singular_constraints::<NQ, NC, NU, S>(&dynamic(&rows), &q))?;
    let by_state = SMatrix::<f64, NQ, NX>::from_fn(|i, k| solution[(i, k)]);
    let by_input = SMatrix::<f64, NQ, NU>::from_fn(|i, k| solution[(i, NX + k)]);
    linear::state_jacobians(&by_state, &by_input)
}

/// `M`, `f`, `C` and `γ` at a state.
struct Equations<const NQ: usize, const NC: usize> {
    mass: SMatrix<f64, NQ, NQ>,
    forcing: SVector<f64, NQ>,
    rows: SMatrix<f64, NC, NQ>,
    gamma: SVector<f64, NC>,
}

/// The equations of motion and the constraints' acceleration form at a state, every entry
/// checked finite.
fn equations_at<const NQ: usize, const NC: usize, const NU: usize, S: Constrained<NQ, NC, NU>>(
    system: &S,
    t: f64,
    q: &SVector<f64, NQ>,
    q_dot: &SVector<f64, NQ>,
    u: &SVector<f64, NU>,
) -> Result<Equations<NQ, NC>, Error> {
    linear::check_finite(q.iter(), "the coordinates")?;
    linear::check_finite(q_dot.iter(), "the rates")?;
    let (mass, forcing) = system.mass_matrix_and_forcing(t, q, q_dot, u);
    let (rows, _) = system.constraint_rows(t, q);
    let gamma = system.constraint_acceleration(t, q, q_dot);
    linear::check_finite(mass.iter(), "the mass matrix")?;
    linear::check_finite(forcing.iter(), "the forcing")?;
    linear::check_finite(rows.iter(), "the constraint rows")?;
    linear::check_finite(gamma.iter(), "the constraint accelerations")?;
    Ok(Equations { mass, forcing, rows, gamma })
}

/// As [`constrained_accelerations`], with `γ + correction` on the right of `C q̈` (Baumgarte).
fn accelerations_with<const NQ: usize, const NC: usize, const NU: usize, S: Constrained<NQ, NC, NU>>(
    system: &S,
    t: f64,
    q: &SVector<f64, NQ>,
    q_dot: &SVector<f64, NQ>,
    u: &SVector<f64, NU>,
    correction: &SVector<f64, NC>,
) -> Result<(SVector<f64, NQ>, SVector<f64, NC>), Error> {
    let Equations { mass, forcing, rows, gamma } = equations_at(system, t, q, q_dot, u)?;
    let gamma = gamma + correction;
    let mut rhs = DMatrix::zeros(NQ + NC, 1);
    rhs.view_mut((0, 0), (NQ, 1)).copy_from(&forcing);
    rhs.view_mut((NQ, 0), (NC, 1)).copy_from(&gamma);
    let solution =
        solve_saddle(&mass, &rows, &rhs).ok_or_else(|| singular_constraints::<NQ, NC, NU, S>(&dynamic(&rows), q))?;
    let q_ddot = SVector::<f64, NQ>::from_iterator(solution.iter().take(NQ).copied());
    let multipliers = SVector::<f64, NC>::from_iterator(solution.iter().skip(NQ).copied());
    Ok((q_ddot, multipliers))
}

/// The augmented Lagrangian iterations stop after this many, converged or not: where the rows
/// lose rank the directions they no longer constrain converge slowly or not at all, and the
/// penalty's matrix, not the iteration, then sets the motion there.
const AUGMENTED_ITERATIONS: usize = 30;

/// `M + Cᵀ α C` factorised, `α` the rows' penalties (a diagonal).
struct Penalized {
    factor: nalgebra::Cholesky<f64, nalgebra::Dyn>,
    rows: DMatrix<f64>,
    penalties: DVector<f64>,
}

/// The penalties of [`crate::integrate::ConstraintFormulation::AugmentedLagrangian`] at a configuration:
/// `penalty` times the largest diagonal entry of `M` over each row's squared length there (the
/// largest row's for a row that vanishes), so that every row starts equally stiff against the
/// inertia. Fixed for a run: a row that vanishes later (a singular configuration) then loses its
/// stiffness with its length, instead of being scaled up in a direction it no longer defines.
pub fn augmented_lagrangian_penalties<const NQ: usize, const NC: usize>(
    mass: &SMatrix<f64, NQ, NQ>,
    rows: &SMatrix<f64, NC, NQ>,
    penalty: f64,
) -> SVector<f64, NC> {
    let diagonal = (0..NQ).fold(0.0f64, |largest, k| largest.max(mass[(k, k)].abs()));
    let inertia = if diagonal > 0.0 && diagonal.is_finite() { diagonal } else { 1.0 };
    let norms = SVector::<f64, NC>::from_fn(|j, _| rows.row(j).norm_squared());
    let widest = largest(norms.iter());
    SVector::from_fn(|j, _| {
        let norm = if norms[j] > 0.0 && norms[j].is_finite() {
            norms[j]
        } else if widest > 0.0 && widest.is_finite() {
            widest
        } else {
            1.0
        };
        penalty * inertia / norm
    })
}

impl Penalized {
    /// `None` when `M + Cᵀ α C` is not positive definite (`M` singular on the motions the
    /// constraints allow, or not symmetric positive).
    fn new<const NQ: usize, const NC: usize>(
        mass: &SMatrix<f64, NQ, NQ>,
        rows: &SMatrix<f64, NC, NQ>,
        penalties: &SVector<f64, NC>,
    ) -> Option<Penalized> {
        let rows = dynamic(rows);
        let penalties = DVector::from_column_slice(penalties.as_slice());
        let weighted = DMatrix::from_fn(NC, NQ, |j, k| rows[(j, k)] * penalties[j]);
        let matrix = dynamic(mass) + rows.tr_mul(&weighted);
        let factor = matrix.cholesky()?;
        Some(Penalized { factor, rows, penalties })
    }

    /// The `x` of `M x = f + Cᵀλ`, `C x = b` (`f`, `b` unscaled), by the augmented Lagrangian
    /// iterations from `λ = 0`, with the multipliers `λ` that balance the returned `x` exactly.
    fn solve(&self, forcing: &DVector<f64>, targets: &DVector<f64>) -> (DVector<f64>, DVector<f64>) {
        let base = forcing + self.rows.tr_mul(&targets.component_mul(&self.penalties));
        let mut multipliers = DVector::zeros(self.rows.nrows());
        let mut x = self.factor.solve(&base);
        for _ in 0..AUGMENTED_ITERATIONS {
            multipliers -= (&self.rows * &x - targets).component_mul(&self.penalties);
            let next = self.factor.solve(&(&base + self.rows.tr_mul(&multipliers)));
            let change = largest((&next - &x).iter());
            x = next;
            if change <= 4.0 * f64::EPSILON * largest(x.iter()) {
                break;
            }
        }
        // The multipliers that balance the last `x`: `M x = f + Cᵀλ`.
        multipliers -= (&self.rows * &x - targets).component_mul(&self.penalties);
        (x, multipliers)
    }
}

fn check_penalties<'a>(penalties: impl IntoIterator<Item = &'a f64>) -> Result<(), Error> {
    match penalties.into_iter().find(|penalty| !(penalty.is_finite() && **penalty > 0.0)) {
        None => Ok(()),
        Some(penalty) => Err(Error::InvalidArgument(format!(
            "the augmented Lagrangian's penalties must be positive and finite, not {penalty}"
        ))),
    }
}

/// The accelerations and multipliers of `M q̈ = f + Cᵀ λ`, `C q̈ = γ` by the augmented
/// Lagrangian ([`crate::integrate::ConstraintFormulation::AugmentedLagrangian`]): equal to
/// [`constrained_accelerations`] where the constraint rows are independent (to the rounding of
/// `M + Cᵀ α C`, about the penalty times that of `M`: 1e-12 at the default), and defined where they are not — at a
/// singular configuration the directions the rows no longer constrain move as `M` and the
/// penalty say, without dividing by the vanishing rows.
///
/// # Errors
///
/// [`Error::InvalidArgument`] for a penalty that is not positive and finite,
/// [`Error::NonFinite`] as [`constrained_accelerations`], and
/// [`Error::RedundantConstraint`] when `M + α CᵀC` is not positive definite (a mass matrix
/// singular on the motions the constraints allow).
pub fn augmented_lagrangian_accelerations<
    const NQ: usize,
    const NC: usize,
    const NU: usize,
    S: Constrained<NQ, NC, NU>,
>(
    system: &S,
    t: f64,
    q: &SVector<f64, NQ>,
    q_dot: &SVector<f64, NQ>,
    u: &SVector<f64, NU>,
    penalties: &SVector<f64, NC>,
) -> Result<(SVector<f64, NQ>, SVector<f64, NC>), Error> {
    check_penalties(penalties.iter())?;
    let Equations { mass, forcing, rows, gamma } = equations_at(system, t, q, q_dot, u)?;
    let penalized = Penalized::new(&mass, &rows, penalties)
        .ok_or_else(|| singular_constraints::<NQ, NC, NU, S>(&dynamic(&rows), q))?;
    let (q_ddot, multipliers) =
        penalized.solve(&DVector::from_column_slice(forcing.as_slice()), &DVector::from_column_slice(gamma.as_slice()));
    Ok((SVector::from_column_slice(q_ddot.as_slice()), SVector::from_column_slice(multipliers.as_slice())))
}

/// Projects `(q, q̇)` onto the constraints mass-orthogonally, the corrections solved by the
/// augmented Lagrangian as its accelerations are ([`augmented_lagrangian_accelerations`]):
/// Gauss–Newton steps `Δq` of least `ΔqᵀMΔq` with `C Δq = −Φ` while `|Φ|` falls, then the
/// correction of `q̇` of least kinetic energy onto `C q̇ + c = 0`. Where the rows lose rank the
/// correction leaves alone the directions they no longer fix, so a state near a singular
/// configuration is not moved across to another branch.
///
/// # Errors
///
/// As [`augmented_lagrangian_accelerations`].
pub fn augmented_lagrangian_projection<
    const NQ: usize,
    const NC: usize,
    const NU: usize,
    S: Constrained<NQ, NC, NU>,
>(
    system: &S,
    t: f64,
    q: &SVector<f64, NQ>,
    q_dot: &SVector<f64, NQ>,
    u: &SVector<f64, NU>,
    penalties: &SVector<f64, NC>,
) -> Result<(SVector<f64, NQ>, SVector<f64, NQ>), Error> {
    check_penalties(penalties.iter())?;
    let holonomic = S::HOLONOMIC.min(NC);
    let penalized_at = |q: &SVector<f64, NQ>| {
        let mass = system.mass_matrix(t, q, u);
        let (rows, _) = system.constraint_rows(t, q);
        linear::check_finite(mass.iter(), "the mass matrix")?;
        linear::check_finite(rows.iter(), "the constraint rows")?;
        Penalized::new(&mass, &rows, penalties).ok_or_else(|| singular_constraints::<NQ, NC, NU, S>(&dynamic(&rows), q))
    };
    let mut q = *q;
    if holonomic > 0 {
        let mut residual = largest(system.holonomic_residuals(t, &q).iter().take(holonomic));
        for _ in 0..20 {
            if residual <= 1e-14 * (1.0 + largest(q.iter())) {
                break;
            }
            let residuals = system.holonomic_residuals(t, &q);
            // The rolling rows are held still (`C Δq = 0` there) while the holonomic ones close.
            let targets = DVector::from_fn(NC, |j, _| if j < holonomic { -residuals[j] } else { 0.0 });
            let (step, _) = penalized_at(&q)?.solve(&DVector::zeros(NQ), &targets);
            let next = q + SVector::<f64, NQ>::from_column_slice(step.as_slice());
            let next_residual = largest(system.holonomic_residuals(t, &next).iter().take(holonomic));
            if next_residual.is_nan() || next_residual >= residual {
                break;
            }
            (q, residual) = (next, next_residual);
        }
    }
    let (_, bias) = system.constraint_rows(t, &q);
    let momentum = system.mass_matrix(t, &q, u) * q_dot;
    let (q_dot, _) = penalized_at(&q)?
        .solve(&DVector::from_column_slice(momentum.as_slice()), &DVector::from_column_slice((-bias).as_slice()));
    Ok((q, SVector::from_column_slice(q_dot.as_slice())))
}

/// Which coordinates and rates the constraints determine, and which stay independent.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Partition {
    /// The coordinates the holonomic constraints determine, one per holonomic constraint.
    pub dependent_coordinates: Vec<usize>,
    /// The rates the rolling constraints determine, one per rolling constraint.
    pub dependent_rates: Vec<usize>,
    /// The other coordinates, ascending: the configuration's independent coordinates.
    pub independent_coordinates: Vec<usize>,
    /// The rates of neither kind, ascending: the independent speeds.
    pub independent_speeds: Vec<usize>,
}

impl Partition {
    fn new<const NQ: usize>(dependent_coordinates: Vec<usize>, dependent_rates: Vec<usize>) -> Partition {
        let independent_coordinates = (0..NQ).filter(|i| !dependent_coordinates.contains(i)).collect();
        let independent_speeds =
            (0..NQ).filter(|i| !dependent_coordinates.contains(i) && !dependent_rates.contains(i)).collect();
        Partition { dependent_coordinates, dependent_rates, independent_coordinates, independent_speeds }
    }

    /// Checks that the partition fits a system of `NQ` coordinates, `holonomic` holonomic and
    /// `rolling` rolling constraints: one dependent coordinate per holonomic constraint, one
    /// dependent rate per rolling one, all distinct and in range, and the independent lists
    /// their complements (its fields are public, so it may be built by hand).
    fn check<const NQ: usize>(&self, holonomic: usize, rolling: usize) -> Result<(), Error> {
        let dependent = self.dependent();
        let mut seen = [false; NQ];
        let distinct = dependent.iter().all(|&index| index < NQ && !std::mem::replace(&mut seen[index], true));
        let expected = Partition::new::<NQ>(self.dependent_coordinates.clone(), self.dependent_rates.clone());
        if !distinct
            || self.dependent_coordinates.len() != holonomic
            || self.dependent_rates.len() != rolling
            || expected.independent_coordinates != self.independent_coordinates
            || expected.independent_speeds != self.independent_speeds
        {
            return Err(Error::InvalidArgument(format!(
                "the partition {self:?} does not fit {NQ} coordinates with {holonomic} holonomic and {rolling} rolling constraints: it needs one distinct dependent coordinate per holonomic constraint, one dependent rate per rolling one, and the others independent"
            )));
        }
        Ok(())
    }

    /// Every dependent rate: the dependent coordinates' and the rolling constraints'.
    fn dependent(&self) -> Vec<usize> {
        self.dependent_coordinates.iter().chain(&self.dependent_rates).copied().collect()
    }

    /// The names of the reduced state: the independent coordinates, then the independent
    /// speeds as `q.dot()`.
    pub fn state_names(&self, coordinates: &[&str]) -> Vec<String> {
        self.independent_coordinates
            .iter()
            .map(|&i| coordinates[i].to_string())
            .chain(self.independent_speeds.iter().map(|&i| format!("{}.dot()", coordinates[i])))
            .collect()
    }
}

fn columns(matrix: &DMatrix<f64>, rows: std::ops::Range<usize>, columns: &[usize]) -> DMatrix<f64> {
    DMatrix::from_fn(rows.len(), columns.len(), |row, column| matrix[(rows.start + row, columns[column])])
}

/// The dependent coordinates and rates at `q`: the model's declared ones, else chosen by
/// Gaussian elimination with complete pivoting on the constraint rows (holonomic rows first,
/// each pivot's column becoming dependent), which picks the best-conditioned choice there.
///
/// # Errors
///
/// [`Error::RedundantConstraint`] if the rows are singular at `q` (a redundant constraint,
/// named, or the declared dependent coordinates or rates that the constraints cannot
/// determine there), and [`Error::NonFinite`] if `C` is NaN or infinite.
pub fn partition<const NQ: usize, const NC: usize, const NU: usize, S: Constrained<NQ, NC, NU>>(
    system: &S,
    t: f64,
    q: &SVector<f64, NQ>,
) -> Result<Partition, Error> {
    let (rows, _) = system.constraint_rows(t, q);
    linear::check_finite(rows.iter(), "the constraint rows")?;
    let rows = dynamic(&rows);
    let holonomic = S::HOLONOMIC.min(NC);
    let singular = || singular_constraints::<NQ, NC, NU, S>(&rows, q);
    if !S::DEPENDENT_COORDINATES.is_empty() || !S::DEPENDENT_RATES.is_empty() {
        let chosen = Partition::new::<NQ>(S::DEPENDENT_COORDINATES.to_vec(), S::DEPENDENT_RATES.to_vec());
        chosen.check::<NQ>(holonomic, NC - holonomic)?;
        let square = columns(&rows, 0..NC, &chosen.dependent());
        let block = columns(&rows, 0..holonomic, &chosen.dependent_coordinates);
        if square.nrows() != square.ncols()
            || solve_checked(&square, &DMatrix::identity(NC, NC)).is_none()
            || solve_checked(&block, &DMatrix::identity(holonomic, holonomic)).is_none()
        {
            if redundant_row(&rows).is_some() {
                return Err(singular());
            }
            return Err(Error::InvalidArgument(format!(
                "the declared dependent coordinates and rates cannot be solved from the constraints at {}",
                configuration(&S::COORDINATE_NAMES, q)
            )));
        }
        return Ok(chosen);
    }
    let mut work = rows.clone();
    let mut pivot_rows: Vec<usize> = Vec::new();
    let mut pivot_columns: Vec<usize> = Vec::new();
    // Rows scaled to unit largest entry, so the pivots compare across constraints' units.
    for mut row in work.row_iter_mut() {
        let scale = largest(row.iter());
        if scale > 0.0 {
            row /= scale;
        }
    }
    for step in 0..NC {
        let candidates = if step < holonomic { 0..holonomic } else { holonomic..NC };
        let mut best: Option<(usize, usize, f64)> = None;
        for row in candidates.filter(|row| !pivot_rows.contains(row)) {
            for column in (0..NQ).filter(|column| !pivot_columns.contains(column)) {
                let value = work[(row, column)].abs();
                if best.is_none_or(|(_, _, largest)| value > largest) {
                    best = Some((row, column, value));
                }
            }
        }
        let Some((row, column, value)) = best.filter(|best| best.2 > 1e-9) else {
            return Err(singular());
        };
        let _ = value;
        for other in 0..NC {
            if other != row && !pivot_rows.contains(&other) {
                let factor = work[(other, column)] / work[(row, column)];
                let pivot_row = work.row(row).clone_owned();
                let mut target = work.row_mut(other);
                target -= pivot_row * factor;
            }
        }
        pivot_rows.push(row);
        pivot_columns.push(column);
    }
    let (mut coordinates, mut rates) = (pivot_columns[..holonomic].to_vec(), pivot_columns[holonomic..].to_vec());
    coordinates.sort_unstable();
    rates.sort_unstable();
    Ok(Partition::new::<NQ>(coordinates, rates))
}

/// The configuration with its dependent coordinates solved from the holonomic constraints by
/// Newton's method, starting from their values in `q`; the independent ones are kept.
///
/// # Errors
///
/// [`Error::NotAssemblable`] if Newton's method does not bring `Φ` to zero (no configuration
/// with these independent coordinates, or a start too far away), with the residual and the
/// configuration reached; [`Error::RedundantConstraint`] if the Jacobian is singular.
pub fn assemble<const NQ: usize, const NC: usize, const NU: usize, S: Constrained<NQ, NC, NU>>(
    system: &S,
    t: f64,
    q: &SVector<f64, NQ>,
    partition: &Partition,
) -> Result<SVector<f64, NQ>, Error> {
    partition.check::<NQ>(S::HOLONOMIC.min(NC), NC - S::HOLONOMIC.min(NC))?;
    let holonomic = S::HOLONOMIC.min(NC);
    let mut q = *q;
    linear::check_finite(q.iter(), "the coordinates")?;
    if holonomic == 0 {
        return Ok(q);
    }
    let residual_of = |q: &SVector<f64, NQ>| -> DVector<f64> {
        DVector::from_iterator(holonomic, system.holonomic_residuals(t, q).iter().take(holonomic).copied())
    };
    let scale = 1.0 + largest(q.iter());
    let mut residual = residual_of(&q);
    for _ in 0..100 {
        let size = largest(residual.iter());
        if size <= 1e-13 * scale {
            return Ok(q);
        }
        let (rows, _) = system.constraint_rows(t, &q);
        let jacobian = columns(&dynamic(&rows), 0..holonomic, &partition.dependent_coordinates);
        let Some(step) = solve_checked(&jacobian, &DMatrix::from_column_slice(holonomic, 1, residual.as_slice()))
        else {
            return Err(singular_constraints::<NQ, NC, NU, S>(&dynamic(&rows), &q));
        };
        // Halve the step until the residual falls: a full step can overshoot far from the root.
        let mut fraction = 1.0;
        loop {
            let mut trial = q;
            for (k, &coordinate) in partition.dependent_coordinates.iter().enumerate() {
                trial[coordinate] -= fraction * step[k];
            }
            let trial_residual = residual_of(&trial);
            if trial_residual.iter().all(|value| value.is_finite()) && largest(trial_residual.iter()) < size {
                q = trial;
                residual = trial_residual;
                break;
            }
            fraction /= 2.0;
            if fraction < 1e-6 {
                return Err(Error::NotAssemblable {
                    residual: size,
                    configuration: configuration(&S::COORDINATE_NAMES, &q),
                });
            }
        }
    }
    let size = largest(residual.iter());
    if size <= 1e-10 * scale {
        Ok(q)
    } else {
        Err(Error::NotAssemblable { residual: size, configuration: configuration(&S::COORDINATE_NAMES, &q) })
    }
}

/// The rates with the dependent ones solved from `C q̇ + c = 0`; the independent speeds are
/// kept.
///
/// # Errors
///
/// [`Error::RedundantConstraint`] if the dependent rates cannot be solved at `q`.
pub fn consistent_rates<const NQ: usize, const NC: usize, const NU: usize, S: Constrained<NQ, NC, NU>>(
    system: &S,
    t: f64,
    q: &SVector<f64, NQ>,
    q_dot: &SVector<f64, NQ>,
    partition: &Partition,
) -> Result<SVector<f64, NQ>, Error> {
    partition.check::<NQ>(S::HOLONOMIC.min(NC), NC - S::HOLONOMIC.min(NC))?;
    let (rows, bias) = system.constraint_rows(t, q);
    let rows_dynamic = dynamic(&rows);
    let dependent = partition.dependent();
    let mut rhs = -bias;
    for &speed in &partition.independent_speeds {
        rhs -= rows.column(speed) * q_dot[speed];
    }
    let solution =
        solve_checked(&columns(&rows_dynamic, 0..NC, &dependent), &DMatrix::from_column_slice(NC, 1, rhs.as_slice()))
            .ok_or_else(|| singular_constraints::<NQ, NC, NU, S>(&rows_dynamic, q))?;
    let mut rates = *q_dot;
    for (k, &rate) in dependent.iter().enumerate() {
        rates[rate] = solution[k];
    }
    Ok(rates)
}

/// `q̇ = B v + b` over the independent speeds `v`: `B` (`NQ × nv`) and `b`.
fn speed_map<const NQ: usize, const NC: usize, const NU: usize, S: Constrained<NQ, NC, NU>>(
    system: &S,
    t: f64,
    q: &SVector<f64, NQ>,
    partition: &Partition,
) -> Result<(DMatrix<f64>, DVector<f64>), Error> {
    partition.check::<NQ>(S::HOLONOMIC.min(NC), NC - S::HOLONOMIC.min(NC))?;
    let (rows, bias) = system.constraint_rows(t, q);
    let rows = dynamic(&rows);
    let (dependent, speeds) = (partition.dependent(), &partition.independent_speeds);
    let mut rhs = DMatrix::zeros(NC, speeds.len() + 1);
    for (k, &speed) in speeds.iter().enumerate() {
        rhs.set_column(k, &(-rows.column(speed)));
    }
    rhs.set_column(speeds.len(), &DVector::from_column_slice(&(-bias).as_slice()[..NC]));
    let solution = solve_checked(&columns(&rows, 0..NC, &dependent), &rhs)
        .ok_or_else(|| singular_constraints::<NQ, NC, NU, S>(&rows, q))?;
    let mut map = DMatrix::zeros(NQ, speeds.len());
    let mut offset = DVector::zeros(NQ);
    for (k, &speed) in speeds.iter().enumerate() {
        map[(speed, k)] = 1.0;
    }
    for (row, &rate) in dependent.iter().enumerate() {
        for k in 0..speeds.len() {
            map[(rate, k)] = solution[(row, k)];
        }
        offset[rate] = solution[(row, speeds.len())];
    }
    Ok((map, offset))
}

/// The minimal equations `M_r v̇ = f_r` in the independent speeds `v` at a consistent state
/// (Kane's form): with `q̇ = B v + b` and `q̈ = B v̇ + a₀` (`a₀` the accelerations at `v̇ = 0`),
/// `M_r = Bᵀ M B` and `f_r = Bᵀ (f − M a₀)`; the multipliers drop out since `C B = 0`.
///
/// # Errors
///
/// As [`consistent_rates`], and [`Error::NonFinite`] for a NaN or infinite `M`, `f` or `γ`.
pub fn reduced_equations<const NQ: usize, const NC: usize, const NU: usize, S: Constrained<NQ, NC, NU>>(
    system: &S,
    t: f64,
    q: &SVector<f64, NQ>,
    q_dot: &SVector<f64, NQ>,
    u: &SVector<f64, NU>,
    partition: &Partition,
) -> Result<(DMatrix<f64>, DVector<f64>), Error> {
    let (map, _) = speed_map(system, t, q, partition)?;
    let (mass, forcing) = system.mass_matrix_and_forcing(t, q, q_dot, u);
    let gamma = system.constraint_acceleration(t, q, q_dot);
    linear::check_finite(mass.iter(), "the mass matrix")?;
    linear::check_finite(forcing.iter(), "the forcing")?;
    linear::check_finite(gamma.iter(), "the constraint accelerations")?;
    let (rows, _) = system.constraint_rows(t, q);
    let rows = dynamic(&rows);
    let dependent = partition.dependent();
    let at_rest =
        solve_checked(&columns(&rows, 0..NC, &dependent), &DMatrix::from_column_slice(NC, 1, gamma.as_slice()))
            .ok_or_else(|| singular_constraints::<NQ, NC, NU, S>(&rows, q))?;
    let mut accelerations_at_rest = DVector::zeros(NQ);
    for (row, &rate) in dependent.iter().enumerate() {
        accelerations_at_rest[rate] = at_rest[row];
    }
    let (mass, forcing) = (dynamic(&mass), DVector::from_column_slice(forcing.as_slice()));
    let reduced_mass = map.transpose() * &mass * &map;
    let reduced_forcing = map.transpose() * (forcing - &mass * accelerations_at_rest);
    Ok((reduced_mass, reduced_forcing))
}

/// The right-hand side of the minimal first-order system in the state
/// `y = (q_I, v)` of [`Partition::state_names`]: the dependent coordinates by Newton's method
/// from `guess` (updated, so that a caller stepping along a trajectory passes the last
/// configuration), the dependent rates from the constraints, and `v̇` from
/// [`reduced_equations`].
///
/// # Errors
///
/// [`Error::InvalidArgument`] if `y` has the wrong length, and as [`assemble`],
/// [`reduced_equations`] and [`linear`] solves ([`Error::SingularMatrix`] for a singular `M_r`).
pub fn reduced_rhs<const NQ: usize, const NC: usize, const NU: usize, S: Constrained<NQ, NC, NU>>(
    system: &S,
    t: f64,
    y: &DVector<f64>,
    u: &SVector<f64, NU>,
    partition: &Partition,
    guess: &mut SVector<f64, NQ>,
) -> Result<DVector<f64>, Error> {
    partition.check::<NQ>(S::HOLONOMIC.min(NC), NC - S::HOLONOMIC.min(NC))?;
    let (coordinates, speeds) = (&partition.independent_coordinates, &partition.independent_speeds);
    if y.len() != coordinates.len() + speeds.len() {
        return Err(Error::InvalidArgument(format!(
            "the reduced state has {} entries, not {}",
            coordinates.len() + speeds.len(),
            y.len()
        )));
    }
    linear::check_finite(y.iter(), "the reduced state")?;
    let mut q = *guess;
    for (k, &coordinate) in coordinates.iter().enumerate() {
        q[coordinate] = y[k];
    }
    let q = assemble(system, t, &q, partition)?;
    *guess = q;
    let mut q_dot = SVector::<f64, NQ>::zeros();
    for (k, &speed) in speeds.iter().enumerate() {
        q_dot[speed] = y[coordinates.len() + k];
    }
    let q_dot = consistent_rates(system, t, &q, &q_dot, partition)?;
    let (mass, forcing) = reduced_equations(system, t, &q, &q_dot, u, partition)?;
    let speed_rates = mass
        .lu()
        .solve(&forcing)
        .filter(|rates| rates.iter().all(|value| value.is_finite()))
        .ok_or(Error::SingularMatrix)?;
    let mut y_dot = DVector::zeros(y.len());
    for (k, &coordinate) in coordinates.iter().enumerate() {
        y_dot[k] = q_dot[coordinate];
    }
    y_dot.rows_mut(coordinates.len(), speeds.len()).copy_from(&speed_rates);
    Ok(y_dot)
}

/// An equilibrium at rest near `q`: `f(q, 0, u) + Cᵀ λ = 0` with `Φ(q) = 0`, by Gauss–Newton
/// from `q` (least squares, so that rolling constraints, which leave positions free, are
/// allowed). Returns the configuration and the multipliers, the constraint forces holding it.
///
/// # Errors
///
/// [`Error::NotAssemblable`] if the iteration does not converge (its residual and the
/// configuration reached are given), and [`Error::NonFinite`] for NaN or infinite values.
pub fn constrained_equilibrium<const NQ: usize, const NC: usize, const NU: usize, S: Constrained<NQ, NC, NU>>(
    system: &S,
    t: f64,
    q: &SVector<f64, NQ>,
    u: &SVector<f64, NU>,
) -> Result<(SVector<f64, NQ>, SVector<f64, NC>), Error> {
    let holonomic = S::HOLONOMIC.min(NC);
    let rest = SVector::<f64, NQ>::zeros();
    let mut q = *q;
    let mut multipliers = SVector::<f64, NC>::zeros();
    linear::check_finite(q.iter(), "the coordinates")?;
    let residual_of = |q: &SVector<f64, NQ>, multipliers: &SVector<f64, NC>| -> DVector<f64> {
        let (_, forcing) = system.mass_matrix_and_forcing(t, q, &rest, u);
        let (rows, _) = system.constraint_rows(t, q);
        let balance = forcing + rows.transpose() * multipliers;
        let residuals = system.holonomic_residuals(t, q);
        DVector::from_iterator(NQ + holonomic, balance.iter().copied().chain(residuals.iter().take(holonomic).copied()))
    };
    let mut residual = residual_of(&q, &multipliers);
    let force_scale = {
        let (mass, forcing) = system.mass_matrix_and_forcing(t, &q, &rest, u);
        largest(forcing.iter()) + largest(mass.iter()) * 1e-300
    };
    let tolerance = |q: &SVector<f64, NQ>| 1e-12 * (1.0 + force_scale + largest(q.iter()));
    for _ in 0..200 {
        linear::check_finite(residual.iter(), "the equilibrium residual")?;
        let size = largest(residual.iter());
        if size <= tolerance(&q) {
            return Ok((q, multipliers));
        }
        let jacobians = system.constrained_jacobians(t, &q, &rest, u);
        let hessians = system.constraint_hessians(t, &q);
        let (rows, _) = system.constraint_rows(t, &q);
        let mut stiffness = jacobians.forcing_by_coordinates;
        for (weight, hessian) in multipliers.iter().zip(hessians.iter()) {
            stiffness += hessian * *weight;
        }
        let mut jacobian = DMatrix::zeros(NQ + holonomic, NQ + NC);
        jacobian.view_mut((0, 0), (NQ, NQ)).copy_from(&stiffness);
        jacobian.view_mut((0, NQ), (NQ, NC)).copy_from(&rows.transpose());
        jacobian.view_mut((NQ, 0), (holonomic, NQ)).copy_from(&rows.rows(0, holonomic));
        let step = jacobian.svd(true, true).solve(&residual, 1e-12).map_err(|_| Error::NoConvergence)?;
        let mut fraction = 1.0;
        loop {
            let trial_q = q - SVector::<f64, NQ>::from_iterator(step.iter().take(NQ).map(|value| value * fraction));
            let trial_multipliers =
                multipliers - SVector::<f64, NC>::from_iterator(step.iter().skip(NQ).map(|value| value * fraction));
            let trial = residual_of(&trial_q, &trial_multipliers);
            if trial.iter().all(|value| value.is_finite()) && largest(trial.iter()) < size {
                q = trial_q;
                multipliers = trial_multipliers;
                residual = trial;
                break;
            }
            fraction /= 2.0;
            if fraction < 1e-8 {
                return Err(Error::NotAssemblable {
                    residual: size,
                    configuration: configuration(&S::COORDINATE_NAMES, &q),
                });
            }
        }
    }
    Err(Error::NotAssemblable {
        residual: largest(residual.iter()),
        configuration: configuration(&S::COORDINATE_NAMES, &q),
    })
}

/// A constrained system linearised about an equilibrium or steady motion, in its independent
/// coordinates and speeds: `δẏ = A δy + B δu`, `y` as [`Partition::state_names`].
#[derive(Clone, Debug, PartialEq)]
pub struct ConstrainedLinearization {
    /// The dependent and independent coordinates and speeds used.
    pub partition: Partition,
    /// The names of the reduced state.
    pub state_names: Vec<String>,
    /// `A`.
    pub state_matrix: DMatrix<f64>,
    /// `B`.
    pub input_matrix: DMatrix<f64>,
    /// The multipliers at the point, by constraint: the constraint forces of the steady state.
    pub multipliers: Vec<f64>,
    /// `Sᵀ M S`, `S = ∂q̇/∂v` the rates per independent speed at the point (Kane's generalized
    /// mass in the speeds): the mass of [`ConstrainedLinearization::second_order`].
    pub reduced_mass: DMatrix<f64>,
}

/// A constrained linearisation in Kane's second-order form, over the independent speeds `v`
/// and coordinates `q_I` of its partition: `M δv̇ + C δv + K δq_I = B δu`, with the kinematics
/// `δq̇_I` the coordinate rows of `A` (`δq̇_I = δv` for a holonomic system whose speeds are its
/// independent coordinates' rates: then `M δq̈ + C δq̇ + K δq = B δu`). `M = Sᵀ M S`, and `C`,
/// `K`, `B` are `M` times the speed rows of `A` and `B`, so that they are what eliminating the
/// multipliers with `Sᵀ` (Kane's equations) gives. With rolling constraints there may be more
/// coordinates than speeds: `K` is speeds × coordinates.
#[derive(Clone, Debug, PartialEq)]
pub struct ConstrainedSecondOrder {
    /// `M`, speeds × speeds, symmetric.
    pub mass: DMatrix<f64>,
    /// `C`, speeds × speeds.
    pub damping: DMatrix<f64>,
    /// `K`, speeds × coordinates.
    pub stiffness: DMatrix<f64>,
    /// `B`, speeds × inputs.
    pub input: DMatrix<f64>,
}

impl ConstrainedLinearization {
    /// The linearisation in Kane's second-order form, `M δv̇ + C δv + K δq_I = B δu`.
    ///
    /// ```
    /// # use lagrange_runtime::nalgebra::DMatrix;
    /// # use lagrange_runtime::constrained::{ConstrainedLinearization, Partition};
    /// // δq̇ = δv, δv̇ = −4 δq − 0.5 δv + 2 δu with the generalized mass 3.
    /// let partition = Partition {
    ///     dependent_coordinates: vec![],
    ///     dependent_rates: vec![],
    ///     independent_coordinates: vec![0],
    ///     independent_speeds: vec![0],
    /// };
    /// let linear = ConstrainedLinearization {
    ///     partition,
    ///     state_names: vec!["q".into(), "v".into()],
    ///     state_matrix: DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -4.0, -0.5]),
    ///     input_matrix: DMatrix::from_row_slice(2, 1, &[0.0, 2.0]),
    ///     multipliers: vec![],
    ///     reduced_mass: DMatrix::from_element(1, 1, 3.0),
    /// };
    /// let form = linear.second_order();
    /// assert_eq!((form.damping[(0, 0)], form.stiffness[(0, 0)], form.input[(0, 0)]), (1.5, 12.0, 6.0));
    /// ```
    pub fn second_order(&self) -> ConstrainedSecondOrder {
        let (coordinates, speeds) =
            (self.partition.independent_coordinates.len(), self.reduced_mass.nrows().min(self.state_matrix.nrows()));
        let speed_rows = self.state_matrix.rows(coordinates, speeds);
        let mass = &self.reduced_mass;
        ConstrainedSecondOrder {
            mass: mass.clone(),
            damping: -(mass * speed_rows.columns(coordinates, speeds)),
            stiffness: -(mass * speed_rows.columns(0, coordinates)),
            input: mass * self.input_matrix.rows(coordinates, speeds),
        }
    }

    /// The modes of `A`.
    ///
    /// # Errors
    ///
    /// As [`modal_analysis_dynamic`].
    pub fn modes(&self) -> Result<Vec<Mode>, Error> {
        modal_analysis_dynamic(&self.state_matrix)
    }

    /// `A` without the states that no derivative depends on (a zero column: a cyclic
    /// coordinate such as a rolling disc's contact point or spin angle), removed one after
    /// another, with the names of the states kept. Each removed state is a zero eigenvalue of
    /// `A`; the others are the eigenvalues of what is kept. A column counts as zero when its
    /// entries are rounding, below `10⁻¹²` of `A`'s largest (a bicycle's yaw angle, once its
    /// contact point has gone, enters the lean and steer rows at about `10⁻¹⁴`).
    pub fn essential_state_matrix(&self) -> (DMatrix<f64>, Vec<String>) {
        let (mut a, mut names) = (self.state_matrix.clone(), self.state_names.clone());
        let rounding = 1e-12 * largest(a.iter());
        while let Some(column) =
            (0..a.ncols()).find(|&column| a.column(column).iter().all(|value| value.abs() <= rounding))
        {
            a = a.remove_row(column).remove_column(column);
            names.remove(column);
        }
        (a, names)
    }

    /// The eigenvalues of `A` other than zero, sorted by real part, then imaginary part: those
    /// of [`ConstrainedLinearization::essential_state_matrix`] above `10⁻⁶` of its largest entry
    /// (a zero eigenvalue of multiplicity k comes out of the Schur iteration at about `ε^{1/k}`
    /// times `A`, so a root passing through zero is resolved only to about that).
    ///
    /// # Errors
    ///
    /// As [`eigenvalues_dynamic`].
    pub fn nonzero_eigenvalues(&self) -> Result<Vec<Complex<f64>>, Error> {
        let (a, _) = self.essential_state_matrix();
        if a.is_empty() {
            return Ok(Vec::new());
        }
        let scale = largest(a.iter()).max(f64::MIN_POSITIVE);
        let mut values: Vec<Complex<f64>> =
            eigenvalues_dynamic(&a)?.into_iter().filter(|value| value.norm() > 1e-6 * scale).collect();
        values.sort_by(crate::modal::compare_eigenvalues);
        Ok(values)
    }
}

/// Linearises the constrained equations about `(q₀, q̇₀, u₀)`, an equilibrium or a steady
/// motion (`q̈₀ = 0` with the constraints satisfied), in the independent coordinates `q_I` and
/// speeds `v` of `partition` (or of [`partition`] at `q₀`), as SymPy's `Linearizer` does:
/// `δq = P δq_I` on the holonomic constraints' tangent, `δq̇ = V_q δq_I + V_v δv` from
/// `∂h/∂q δq + C δq̇ = 0`, and `δq̈` from
/// `[M −Cᵀ; C 0] [δq̈; δλ] = [(∂f/∂q + Σ λⱼ ∂Cⱼᵀ/∂q) δq + ∂f/∂q̇ δq̇ + ∂f/∂u δu; ∂γ/∂q δq + ∂γ/∂q̇ δq̇]`.
///
/// # Errors
///
/// [`Error::NotSteady`] if the constraints do not hold at the point or its accelerations are
/// not zero (with the configuration), and as [`constrained_accelerations`] and [`partition`].
pub fn linearize_constrained<const NQ: usize, const NC: usize, const NU: usize, S: Constrained<NQ, NC, NU>>(
    system: &S,
    t: f64,
    q: &SVector<f64, NQ>,
    q_dot: &SVector<f64, NQ>,
    u: &SVector<f64, NU>,
    partition: Option<&Partition>,
) -> Result<ConstrainedLinearization, Error> {
    linear::check_finite(u.iter(), "the input")?;
    let holonomic = S::HOLONOMIC.min(NC);
    let here = || configuration(&S::COORDINATE_NAMES, q);
    let position_scale = 1.0 + largest(q.iter());
    let residuals = system.holonomic_residuals(t, q);
    let (rows, bias) = system.constraint_rows(t, q);
    let velocity = rows * q_dot + bias;
    let velocity_scale = largest(q_dot.iter()) * largest(rows.iter()) + largest(bias.iter());
    if largest(residuals.iter().take(holonomic)) > 1e-8 * position_scale
        || largest(velocity.iter()) > 1e-8 * velocity_scale.max(1e-300) + 1e-12
    {
        return Err(Error::NotSteady { what: "the constraints do not hold there".to_string(), configuration: here() });
    }
    let (q_ddot, multipliers) = constrained_accelerations(system, t, q, q_dot, u)?;
    let (mass, forcing) = system.mass_matrix_and_forcing(t, q, q_dot, u);
    let acceleration_scale = (largest(forcing.iter()) + largest((rows.transpose() * multipliers).iter()))
        / largest(mass.diagonal().iter()).max(f64::MIN_POSITIVE);
    if largest(q_ddot.iter()) > 1e-8 * acceleration_scale + 1e-12 {
        return Err(Error::NotSteady {
            what: format!(
                "the accelerations are not zero there (largest {:e}): not an equilibrium or steady motion",
                largest(q_ddot.iter())
            ),
            configuration: here(),
        });
    }
    let partition = match partition {
        Some(partition) => partition.clone(),
        None => self::partition(system, t, q)?,
    };
    partition.check::<NQ>(holonomic, NC - holonomic)?;
    let rows_dynamic = dynamic(&rows);
    let (coordinates, speeds, dependent) =
        (&partition.independent_coordinates, &partition.independent_speeds, partition.dependent());
    let (n_coordinates, n_speeds) = (coordinates.len(), speeds.len());
    let singular = || singular_constraints::<NQ, NC, NU, S>(&rows_dynamic, q);
    // δq = P δq_I.
    let mut position_map = DMatrix::zeros(NQ, n_coordinates);
    for (k, &coordinate) in coordinates.iter().enumerate() {
        position_map[(coordinate, k)] = 1.0;
    }
    if holonomic > 0 {
        let block = columns(&rows_dynamic, 0..holonomic, &partition.dependent_coordinates);
        let rhs = -columns(&rows_dynamic, 0..holonomic, coordinates);
        let solved = solve_checked(&block, &rhs).ok_or_else(singular)?;
        for (row, &coordinate) in partition.dependent_coordinates.iter().enumerate() {
            for k in 0..n_coordinates {
                position_map[(coordinate, k)] = solved[(row, k)];
            }
        }
    }
    let jacobians = system.constrained_jacobians(t, q, q_dot, u);
    // δq̇ = V_q δq_I + V_v δv: C_D δq̇_D = −C_J δv − ∂h/∂q P δq_I.
    let velocity_by_coordinates = dynamic(&jacobians.velocity_by_coordinates) * &position_map;
    let mut rhs = DMatrix::zeros(NC, n_coordinates + n_speeds);
    rhs.view_mut((0, 0), (NC, n_coordinates)).copy_from(&(-&velocity_by_coordinates));
    rhs.view_mut((0, n_coordinates), (NC, n_speeds)).copy_from(&(-columns(&rows_dynamic, 0..NC, speeds)));
    let solved = solve_checked(&columns(&rows_dynamic, 0..NC, &dependent), &rhs).ok_or_else(singular)?;
    let mut rate_map = DMatrix::zeros(NQ, n_coordinates + n_speeds);
    for (k, &speed) in speeds.iter().enumerate() {
        rate_map[(speed, n_coordinates + k)] = 1.0;
    }
    for (row, &rate) in dependent.iter().enumerate() {
        rate_map.row_mut(rate).copy_from(&solved.row(row));
    }
    // δq over the whole reduced state (zero for the speeds' columns).
    let mut coordinate_map = DMatrix::zeros(NQ, n_coordinates + n_speeds);
    coordinate_map.view_mut((0, 0), (NQ, n_coordinates)).copy_from(&position_map);
    let mut stiffness = jacobians.forcing_by_coordinates;
    for (weight, hessian) in multipliers.iter().zip(system.constraint_hessians(t, q).iter()) {
        stiffness += hessian * *weight;
    }
    let (n_state, n_input) = (n_coordinates + n_speeds, NU);
    let mut right = DMatrix::zeros(NQ + NC, n_state + n_input);
    let dynamics = dynamic(&stiffness) * &coordinate_map + dynamic(&jacobians.forcing_by_rates) * &rate_map;
    let kinematics = dynamic(&jacobians.acceleration_by_coordinates) * &coordinate_map
        + dynamic(&jacobians.acceleration_by_rates) * &rate_map;
    right.view_mut((0, 0), (NQ, n_state)).copy_from(&dynamics);
    right.view_mut((NQ, 0), (NC, n_state)).copy_from(&kinematics);
    right.view_mut((0, n_state), (NQ, n_input)).copy_from(&dynamic(&jacobians.forcing_by_inputs));
    linear::check_finite(right.iter(), "the Jacobians")?;
    let solved = solve_checked(&saddle_matrix(&mass, &rows), &right).ok_or_else(singular)?;
    let mut state_matrix = DMatrix::zeros(n_state, n_state);
    let mut input_matrix = DMatrix::zeros(n_state, n_input);
    for (k, &coordinate) in coordinates.iter().enumerate() {
        state_matrix.row_mut(k).copy_from(&rate_map.row(coordinate));
    }
    for (k, &speed) in speeds.iter().enumerate() {
        state_matrix.row_mut(n_coordinates + k).copy_from(&solved.view((speed, 0), (1, n_state)));
        input_matrix.row_mut(n_coordinates + k).copy_from(&solved.view((speed, n_state), (1, n_input)));
    }
    linear::check_finite(state_matrix.iter(), "the state matrix")?;
    let speed_columns = rate_map.columns(n_coordinates, n_speeds);
    let reduced_mass = speed_columns.transpose() * dynamic(&mass) * speed_columns;
    Ok(ConstrainedLinearization {
        state_names: partition.state_names(&S::COORDINATE_NAMES),
        partition,
        state_matrix,
        input_matrix,
        multipliers: multipliers.iter().copied().collect(),
        reduced_mass,
    })
}

/// How [`simulate_constrained`] keeps a trajectory on the constraints, which integrating
/// `C q̈ = γ` alone lets drift.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Stabilization {
    /// None: the drift grows with the integration error.
    None,
    /// Baumgarte's: `C q̈ = γ − 2α h − β² Φ`, which makes the drift decay like a damped
    /// oscillator (`α`, `β` in 1/s; `α = β` is critically damped).
    Baumgarte {
        /// The damping of the drift.
        alpha: f64,
        /// The stiffness of the drift.
        beta: f64,
    },
    /// After every step that leaves the constraints by more than the absolute tolerance, the
    /// state is projected back: `q` onto `Φ = 0` (least-norm Gauss–Newton) and `q̇` onto
    /// `C q̇ + c = 0` (least-norm). The recorded states are the steps' continuous output.
    Projection,
}

/// A constrained trajectory at the requested times, with its drift from the constraints.
#[derive(Clone, Debug, PartialEq)]
pub struct ConstrainedTrajectory<const NQ: usize> {
    /// The output times.
    pub times: Vec<f64>,
    /// The coordinates at each time.
    pub coordinates: Vec<SVector<f64, NQ>>,
    /// The rates at each time.
    pub rates: Vec<SVector<f64, NQ>>,
    /// The largest `|Φ|` of the returned states.
    pub position_drift: f64,
    /// The largest `|C q̇ + c|` of the returned states.
    pub velocity_drift: f64,
    /// The multipliers λ of `M q̈ = f + Cᵀ λ` at each returned state (without the
    /// stabilisation's correction), one per constraint in the order of
    /// [`Constrained::CONSTRAINTS`].
    pub multipliers: Vec<Vec<f64>>,
}

/// Projects `(q, q̇)` onto the constraints: least-norm Gauss–Newton on `Φ(q) = 0`, then the
/// least-norm correction of `q̇` onto `C q̇ + c = 0`.
pub(crate) fn project<const NQ: usize, const NC: usize, const NU: usize, S: Constrained<NQ, NC, NU>>(
    system: &S,
    t: f64,
    q: &SVector<f64, NQ>,
    q_dot: &SVector<f64, NQ>,
) -> Result<(SVector<f64, NQ>, SVector<f64, NQ>), Error> {
    let holonomic = S::HOLONOMIC.min(NC);
    let mut q = *q;
    for _ in 0..20 {
        let residual = system.holonomic_residuals(t, &q);
        if largest(residual.iter().take(holonomic)) <= 1e-14 * (1.0 + largest(q.iter())) || holonomic == 0 {
            break;
        }
        let (rows, _) = system.constraint_rows(t, &q);
        let rows = dynamic(&rows).rows(0, holonomic).clone_owned();
        let correction = least_norm_correction(
            &rows,
            &DMatrix::from_iterator(holonomic, 1, residual.iter().take(holonomic).copied()),
        )
        .ok_or_else(|| singular_constraints::<NQ, NC, NU, S>(&rows, &q))?;
        q -= SVector::<f64, NQ>::from_iterator(correction.iter().copied());
    }
    let (rows, bias) = system.constraint_rows(t, &q);
    let residual = rows * q_dot + bias;
    let rows_dynamic = dynamic(&rows);
    let correction = least_norm_correction(&rows_dynamic, &DMatrix::from_column_slice(NC, 1, residual.as_slice()))
        .ok_or_else(|| singular_constraints::<NQ, NC, NU, S>(&rows_dynamic, &q))?;
    let q_dot = q_dot - SVector::<f64, NQ>::from_iterator(correction.iter().copied());
    Ok((q, q_dot))
}

/// Integrates the constrained equations (`M q̈ = f + Cᵀ λ`, `C q̈ = γ`, solved together) under a
/// constant input from `(q₀, q̇₀)` at `times[0]`, returning the state at each of `times` and the
/// drift from the constraints. `NX` must be `2 NQ` (the integrated state is `(q, q̇)`).
///
/// # Errors
///
/// [`Error::InvalidArgument`] if `NX ≠ 2 NQ`, `times` is empty or decreases, or a Baumgarte
/// constant is negative or not finite; and as [`trajectory`] and [`constrained_accelerations`].
#[allow(clippy::too_many_arguments)]
pub fn simulate_constrained<
    const NQ: usize,
    const NC: usize,
    const NU: usize,
    const NX: usize,
    S: Constrained<NQ, NC, NU>,
>(
    system: &S,
    u: &SVector<f64, NU>,
    times: &[f64],
    q0: &SVector<f64, NQ>,
    q_dot0: &SVector<f64, NQ>,
    tolerances: &Tolerances,
    stabilization: Stabilization,
) -> Result<ConstrainedTrajectory<NQ>, Error> {
    if NX != 2 * NQ {
        return Err(Error::InvalidArgument(format!(
            "the state of a second-order system is (q, q̇): NX = {NX} must be 2 NQ = {}",
            2 * NQ
        )));
    }
    if let Stabilization::Baumgarte { alpha, beta } = stabilization {
        if !(alpha.is_finite() && beta.is_finite() && alpha >= 0.0 && beta >= 0.0) {
            return Err(Error::InvalidArgument(format!(
                "Baumgarte's constants must be finite and non-negative, not α = {alpha}, β = {beta}"
            )));
        }
    }
    linear::check_finite(u.iter(), "the input")?;
    let holonomic = S::HOLONOMIC.min(NC);
    let rhs = |t: f64, x: &SVector<f64, NX>| -> Result<SVector<f64, NX>, Error> {
        let q = SVector::<f64, NQ>::from_iterator(x.iter().take(NQ).copied());
        let q_dot = SVector::<f64, NQ>::from_iterator(x.iter().skip(NQ).copied());
        let correction = match stabilization {
            Stabilization::Baumgarte { alpha, beta } => {
                let (rows, bias) = system.constraint_rows(t, &q);
                let mut correction = (rows * q_dot + bias) * (-2.0 * alpha);
                let residuals = system.holonomic_residuals(t, &q);
                for j in 0..holonomic {
                    correction[j] -= beta * beta * residuals[j];
                }
                correction
            }
            _ => SVector::zeros(),
        };
        let (q_ddot, _) = accelerations_with(system, t, &q, &q_dot, u, &correction)?;
        Ok(SVector::<f64, NX>::from_iterator(q_dot.iter().chain(q_ddot.iter()).copied()))
    };
    let pack = |q: &SVector<f64, NQ>, q_dot: &SVector<f64, NQ>| {
        SVector::<f64, NX>::from_iterator(q.iter().chain(q_dot.iter()).copied())
    };
    let unpack = |x: &SVector<f64, NX>| {
        (
            SVector::<f64, NQ>::from_iterator(x.iter().take(NQ).copied()),
            SVector::<f64, NQ>::from_iterator(x.iter().skip(NQ).copied()),
        )
    };
    let states: Vec<SVector<f64, NX>> = if stabilization == Stabilization::Projection {
        let t0 = check_output_times(times)?;
        let end = times.last().copied().unwrap_or(t0);
        let mut integrator = Integrator::new(&rhs, t0, pack(q0, q_dot0), end, tolerances, &StepLimits::default())?;
        let mut states = vec![pack(q0, q_dot0)];
        let mut next = 1;
        while next < times.len() && integrator.step()? {
            let t = integrator.time();
            while next < times.len() && times[next] <= t {
                // A repeated time repeats the state (its step may lie before a projection).
                let state = if times[next] == times[next - 1] {
                    states[next - 1]
                } else {
                    integrator.interpolate(times[next])?
                };
                states.push(state);
                next += 1;
            }
            let (q, q_dot) = unpack(integrator.state());
            let (rows, bias) = system.constraint_rows(t, &q);
            let drift = largest(system.holonomic_residuals(t, &q).iter().take(holonomic))
                .max(largest((rows * q_dot + bias).iter()));
            if drift > tolerances.absolute {
                let (q, q_dot) = project(system, t, &q, &q_dot)?;
                integrator.set_state(pack(&q, &q_dot))?;
            }
        }
        while states.len() < times.len() {
            // Times equal to the first.
            states.push(states[states.len() - 1]);
        }
        states
    } else {
        trajectory(&rhs, pack(q0, q_dot0), times, tolerances, &StepLimits::default(), |_| {})?.states
    };
    let mut trajectory = ConstrainedTrajectory {
        times: times.to_vec(),
        coordinates: Vec::new(),
        rates: Vec::new(),
        position_drift: 0.0,
        velocity_drift: 0.0,
        multipliers: Vec::with_capacity(times.len()),
    };
    for (state, &time) in states.iter().zip(times) {
        let (q, q_dot) = unpack(state);
        let (_, multipliers) = constrained_accelerations(system, time, &q, &q_dot, u)?;
        trajectory.multipliers.push(multipliers.iter().copied().collect());
        let (rows, bias) = system.constraint_rows(time, &q);
        trajectory.position_drift =
            trajectory.position_drift.max(largest(system.holonomic_residuals(time, &q).iter().take(holonomic)));
        trajectory.velocity_drift = trajectory.velocity_drift.max(largest((rows * q_dot + bias).iter()));
        trajectory.coordinates.push(q);
        trajectory.rates.push(q_dot);
    }
    Ok(trajectory)
}
