//! The symbolic core of `lagrange`, on the Symbolica computer-algebra system. Pure functions:
//! a [`Model`] goes in, [`Equations`], [`Linear`] and the generated file's text come out.
//!
//! Only `xtask` (and tests run single-threaded) may use this crate: unlicensed Symbolica
//! allows one Symbolica thread per user, and its licence is for non-commercial use, so nothing
//! downstream may depend on it.

mod analysis;
mod cas;
mod constrained_linear;
mod constraints;
mod definitions;
mod emit;
mod lagrange;
mod linearize;
mod lock;
mod render;
mod shared;

pub use analysis::{analyze, cyclic_coordinates, symbolically_equal, FirstIntegral, LinearAnalysis, System};
pub use constrained_linear::{constrained_second_order, ConstrainedSecondOrder};
pub use emit::{emit, Emitted, OperationCount};
pub use lagrange::{
    derive_by_expansion, derive_equations, first_order_in, MAX_EXPANDED_ENERGY_TERMS, MAX_EXPANSION_PER_WRITTEN_NODE,
    STRUCTURAL_ABOVE,
};
pub use linearize::linearize;
pub use lock::{hold_symbolica_lock, lock_path};
pub use render::{
    analysis_latex, analysis_text, canonical_text, constrained_second_order_latex, constrained_second_order_text,
    equations_latex, equations_text, linear_latex, linear_text,
};
pub use shared::{derive_over_definitions, MAX_SHARED_QUANTITIES};

use lagrange_syntax::{Expr, Model, OperatingPoint};
use std::fmt;

/// Lagrange's equations `M(q, t) q̈ = f(q, q̇, t, u)`, entries in the model's symbols, with
/// definitions expanded.
///
/// Invariant: `mass_matrix` is square, symmetric and independent of the rates; `forcing` has
/// one entry per coordinate.
#[derive(Clone, Debug, PartialEq)]
pub struct Equations {
    /// `M = ∂²T/∂q̇∂q̇`.
    pub mass_matrix: Vec<Vec<Expr>>,
    /// `f = Q + ∂T/∂q − ∂V/∂q − ∂D/∂q̇ − (∂²T/∂q̇∂q) q̇ − ∂²T/∂q̇∂t`.
    pub forcing: Vec<Expr>,
    /// T, expanded.
    pub kinetic: Expr,
    /// V, expanded.
    pub potential: Expr,
    /// D, expanded.
    pub dissipation: Expr,
    /// The model's outputs, expanded, in its order.
    pub outputs: Vec<Expr>,
    /// With a power of applied forces, the generalized forces `Q_i + ∂P/∂q̇_i`, exact (empty
    /// otherwise).
    pub applied_forces: Vec<Expr>,
    /// With partial linearisation, the parts of `M` and `f` linear in the deformation
    /// (`mass_matrix` and `forcing` then hold the parts at zero deformation).
    pub first_order: Option<FirstOrder>,
    /// The kinematics of the generalized speeds, if the model declares them.
    pub speeds: Option<SpeedKinematics>,
    /// The constraints' rows and Jacobians, if the model has constraints.
    pub constraints: Option<ConstraintEquations>,
    /// The Jacobians of the residual `M q̈ − f` (of `M₀ q̈ − f₀` with partial linearisation),
    /// the accelerations given: what the run time combines into the Jacobians of `ẋ`.
    pub jacobians: ResidualJacobians,
    /// Empty when the definitions were expanded (the equations are then in the model's symbols
    /// alone). Derived over the definitions' DAG instead, the quantities computed once and
    /// named by [`lagrange_syntax::Symbol::Shared`] in every other field: the model's
    /// definitions first, in its order, then their derivatives, each in terms of those before it.
    pub shared: Vec<Expr>,
    /// Derived over the definitions, the generalized momenta `∂T/∂q̇_i` through
    /// [`Equations::shared`] (the steady momenta of cyclic coordinates are theirs at the
    /// operating point); empty when the definitions were expanded, where they are
    /// [`Equations::kinetic`]'s derivatives.
    pub momenta: Vec<Expr>,
}

/// The Jacobians of a residual `r(t, q, q̇, q̈, u) = M q̈ − f` by the coordinates, rates and
/// inputs, the accelerations held as the symbols [`lagrange_syntax::Symbol::Acceleration`]:
/// with `q̈` the solution of `r = 0`, `∂q̈/∂x = −M⁻¹ ∂r/∂x`, so `M⁻¹` never enters the symbolic
/// work. Rows are the residual's entries.
#[derive(Clone, Debug, PartialEq)]
pub struct ResidualJacobians {
    /// `∂r/∂q = ∂(M q̈)/∂q − ∂f/∂q`.
    pub by_coordinates: Vec<Vec<Expr>>,
    /// `∂r/∂q̇ = −∂f/∂q̇`.
    pub by_rates: Vec<Vec<Expr>>,
    /// `∂r/∂u = ∂(M q̈)/∂u − ∂f/∂u` (`M` depends on prescribed inputs in T).
    pub by_inputs: Vec<Vec<Expr>>,
}

/// A constrained model's `M q̈ = f + Cᵀ λ` with `C q̇ + c = 0` and `C q̈ = γ`, holonomic rows
/// first, and the Jacobians that linearise it about any point with `q̈ = 0`, all functions of
/// the state.
#[derive(Clone, Debug, PartialEq)]
pub struct ConstraintEquations {
    /// `Φ` of the holonomic constraints.
    pub holonomic: Vec<Expr>,
    /// `C`: `∂Φ/∂q` for holonomic rows, the rates' coefficients for rolling ones.
    pub matrix: Vec<Vec<Expr>>,
    /// `c`: `∂Φ/∂t`, or the rolling constraint at zero rates.
    pub bias: Vec<Expr>,
    /// `γ = −(∂h/∂q q̇ + ∂h/∂t)`, `h = C q̇ + c`.
    pub acceleration: Vec<Expr>,
    /// `∂h/∂q`.
    pub velocity_jacobian: Vec<Vec<Expr>>,
    /// `∂γ/∂q`.
    pub acceleration_by_coordinates: Vec<Vec<Expr>>,
    /// `∂γ/∂q̇`.
    pub acceleration_by_rates: Vec<Vec<Expr>>,
    /// `∂f/∂q`.
    pub forcing_by_coordinates: Vec<Vec<Expr>>,
    /// `∂f/∂q̇`.
    pub forcing_by_rates: Vec<Vec<Expr>>,
    /// `∂f/∂u`.
    pub forcing_by_inputs: Vec<Vec<Expr>>,
    /// Per constraint `j`, `∂Cⱼᵀ/∂q`: entry `(i, k)` is `∂C_ji/∂q_k`.
    pub hessians: Vec<Vec<Vec<Expr>>>,
}

/// `M₁` and `f₁` of a partially linearised model: `M = M₀ + M₁`, `f = f₀ + f₁`.
#[derive(Clone, Debug, PartialEq)]
pub struct FirstOrder {
    /// `M₁`, linear in the deformation coordinates.
    pub mass_matrix: Vec<Vec<Expr>>,
    /// `f₁`, linear in the deformation coordinates and their rates.
    pub forcing: Vec<Expr>,
    /// The Jacobians of `M₁ q̈ − f₁`.
    pub jacobians: ResidualJacobians,
}

/// Generalized speeds `u = W(q, t) q̇_r + Z(q, t)` over the coordinate rates `q̇_r` they replace,
/// and their rates `u̇ = W q̈_r + b(q, q̇, t)`.
#[derive(Clone, Debug, PartialEq)]
pub struct SpeedKinematics {
    /// The coordinates whose rates the speeds replace, ascending.
    pub replaced: Vec<usize>,
    /// `W`, one row per speed, one column per replaced rate.
    pub matrix: Vec<Vec<Expr>>,
    /// `Z`.
    pub offset: Vec<Expr>,
    /// `b = du/dt` at `q̈ = 0`.
    pub rate_at_rest: Vec<Expr>,
}

/// The linearisation `M₀ δq̈ + C₀ δq̇ + K₀ δq = B₀ δu` about the model's operating point, every
/// entry an exact expression in the parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct Linear {
    /// The operating point, definitions expanded; its unknowns stand as [`lagrange_syntax::Symbol::Unknown`].
    pub operating_point: OperatingPoint,
    /// The solved value of each unknown of the operating point, in the parameters. The
    /// matrices keep the unknowns as symbols.
    pub unknowns: Vec<Expr>,
    /// `M₀`.
    pub mass: Vec<Vec<Expr>>,
    /// `C₀ = −∂f/∂q̇` (damping and gyroscopic parts, as they come).
    pub damping: Vec<Vec<Expr>>,
    /// `K₀ = −∂f/∂q` (stiffness and circulatory parts).
    pub stiffness: Vec<Vec<Expr>>,
    /// `B₀ = ∂f/∂u`.
    pub input: Vec<Vec<Expr>>,
    /// With a small parameter ε: `∂f/∂ε` at the operating point and ε = 0, the forcing per unit
    /// ε (a function of time or of the independent variable); empty otherwise.
    pub forcing: Vec<Expr>,
    /// With periodic coefficients (a declared period): `f` at the operating point, which need
    /// not vanish there; it is the forcing `r(t)` of `M δq̈ + C δq̇ + K δq = B δu + r(t)` (an
    /// elliptic orbit's forcing of the pitch). Empty otherwise, where it must vanish.
    pub residual: Vec<Expr>,
}

/// Why a derivation failed: a property of the model that only the derivation can see.
#[derive(Clone, Debug, PartialEq)]
pub enum DerivationError {
    /// T is not quadratic in the rates, so `M` depends on them.
    NotQuadraticInRates {
        /// The entry of M, e.g. `M[0][1]`, and the rate it depends on.
        entry: String,
        /// The rate.
        rate: String,
    },
    /// `M` came out asymmetric (a bug in the derivation, checked anyway).
    AsymmetricMassMatrix {
        /// The entry pair.
        entry: String,
    },
    /// The operating point is not an equilibrium or steady motion: `q̈ ≠ 0` there.
    NotAnOperatingPoint {
        /// The coordinate whose equation has a residual.
        coordinate: String,
        /// The residual `f_i` at the operating point.
        residual: String,
    },
    /// `M₀` is singular at the operating point.
    SingularMassMatrix {
        /// The determinant, as computed.
        determinant: String,
    },
    /// `M₀` is not positive definite at the operating point, for positive parameter values.
    MassMatrixNotPositiveDefinite {
        /// The parameter values at which this was found.
        sample: String,
    },
    /// An unknown of the operating point cannot be solved from its coordinate's equation.
    UnknownNotSolvable {
        /// The unknown's name.
        unknown: String,
        /// The coordinate whose equation should determine it.
        coordinate: String,
        /// Why not.
        reason: String,
    },
    /// An entry of the nondimensional linear equations cannot be written in the declared groups.
    NotInGroups {
        /// The entry, e.g. `stiffness(l, l)`.
        entry: String,
        /// What remains of it after rewriting, and the symbols left over.
        remainder: String,
    },
    /// The analysis the model asks for does not apply (e.g. a coefficient of a missing entry).
    Analysis(String),
    /// The power of the applied forces is not linear in the rates: a force depends on them.
    PowerNotLinearInRates {
        /// The coordinate whose generalized force depends on a rate.
        coordinate: String,
        /// The rate.
        rate: String,
    },
    /// The linear matrices depend on time or the independent variable (periodic or
    /// time-varying coefficients), which the generated LTI functions cannot represent.
    TimeDependentLinearization {
        /// The first such entry, with its value.
        entry: String,
        /// `t` or the independent variable's name.
        variable: String,
    },
    /// An expression would expand to more terms than the derivation allows.
    TooLarge {
        /// What: the kinetic energy, an entry of the mass matrix, ….
        what: String,
        /// Its estimated size (saturating: `u128::MAX` is "more than 10^38").
        size: u128,
        /// The limit.
        limit: u128,
        /// What the size and the limit count.
        unit: SizeUnit,
    },
    /// An expression would make the derivation compute an exact number too large to handle.
    NumberTooLarge {
        /// What: the potential energy at the operating point, ….
        what: String,
        /// The estimated size of the number, in bits (saturating).
        bits: u128,
    },
    /// An expression nests too deeply once its definitions are substituted.
    TooDeep {
        /// What: the kinetic energy, ….
        what: String,
        /// Its depth (saturating).
        depth: u128,
    },
    /// A constraint is malformed or violated where it must hold.
    Constraint {
        /// The constraint's name.
        constraint: String,
        /// What is wrong.
        reason: String,
    },
    /// The computer-algebra system produced something this toolkit cannot represent.
    Unsupported(String),
}

/// What a [`DerivationError::TooLarge`] counts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SizeUnit {
    /// Terms of the expanded expression.
    Terms,
    /// Nodes of the expression tree.
    Nodes,
    /// Quantities of a derivation over the definitions' DAG.
    SharedQuantities,
}

impl fmt::Display for SizeUnit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            SizeUnit::Terms => "terms",
            SizeUnit::Nodes => "nodes",
            SizeUnit::SharedQuantities => "shared quantities",
        })
    }
}

/// A saturating count as text: `u128::MAX` stands for any count past it.
struct Count(u128);

impl fmt::Display for Count {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.0 == u128::MAX {
            f.write_str("more than 10^38")
        } else {
            write!(f, "{}", self.0)
        }
    }
}

impl fmt::Display for DerivationError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DerivationError::NotQuadraticInRates { entry, rate } => {
                write!(f, "the kinetic energy is not quadratic in the rates: mass-matrix entry {entry} depends on `{rate}`")
            }
            DerivationError::AsymmetricMassMatrix { entry } => write!(f, "the mass matrix is not symmetric at {entry}"),
            DerivationError::NotAnOperatingPoint { coordinate, residual } => write!(
                f,
                "the operating point is not an equilibrium or steady motion: the equation of `{coordinate}` has residual {residual} there (it must be 0)"
            ),
            DerivationError::SingularMassMatrix { determinant } => {
                write!(f, "the mass matrix is singular at the operating point (determinant {determinant})")
            }
            DerivationError::MassMatrixNotPositiveDefinite { sample } => {
                write!(f, "the mass matrix is not positive definite at the operating point (parameters {sample})")
            }
            DerivationError::UnknownNotSolvable { unknown, coordinate, reason } => {
                write!(f, "cannot solve the operating point's `{unknown}` from the equation of `{coordinate}`: {reason}")
            }
            DerivationError::NotInGroups { entry, remainder } => {
                write!(f, "the nondimensional entry {entry} cannot be written in the declared groups: it reduces to {remainder}")
            }
            DerivationError::PowerNotLinearInRates { coordinate, rate } => write!(
                f,
                "the power of the applied forces is not linear in the rates: the generalized force on `{coordinate}` depends on `{rate}` (velocity-dependent forces belong in the dissipation function or the forces)"
            ),
            DerivationError::Analysis(what) => write!(f, "{what}"),
            DerivationError::TimeDependentLinearization { entry, variable } => write!(
                f,
                "the linearisation depends on `{variable}`: {entry}; declare the period of periodic coefficients (`period = 2 * pi / w;`) for a Floquet analysis, linearise about a point where they are constant, or declare `operating_point {{ none }}` for the nonlinear equations alone"
            ),
            DerivationError::TooLarge { what, size, limit, unit: SizeUnit::SharedQuantities } => write!(
                f,
                "{what} would need {} shared quantities, more than the derivation's limit of {limit}",
                Count(*size)
            ),
            DerivationError::TooLarge { what, size, limit, unit } => write!(
                f,
                "{what} would expand to {} {unit}, more than the derivation's limit of {limit} {unit}; write powers of sums and products of many sums through `let` definitions or in factored form, and avoid deeply nested functions",
                Count(*size)
            ),
            DerivationError::NumberTooLarge { what, bits } => write!(
                f,
                "{what} holds exact numbers of up to {} bits (a large power of a number other than 0 or ±1), more than the derivation's limit of {} bits",
                Count(*bits),
                crate::lagrange::MAX_CONSTANT_BITS
            ),
            DerivationError::TooDeep { what, depth } => write!(
                f,
                "{what} nests {} deep with its definitions substituted, more than the derivation's limit of {} (a chain of definitions each wrapping the previous one)",
                Count(*depth),
                crate::lagrange::MAX_SUBSTITUTED_DEPTH
            ),
            DerivationError::Constraint { constraint, reason } => write!(f, "the constraint `{constraint}`: {reason}"),
            DerivationError::Unsupported(what) => write!(f, "unsupported in a derivation: {what}"),
        }
    }
}

impl std::error::Error for DerivationError {}

/// The generated file of a model, with its operation counts.
pub fn generate(model: &Model, source: &str) -> Result<Emitted, DerivationError> {
    let equations = derive_equations(model)?;
    if let Some(constraints) = &equations.constraints {
        // Constrained models are linearised at run time, in independent coordinates and
        // speeds chosen there, about points found there.
        constraints::check_operating_point(model, &equations)?;
        constraints::check_steady_point(model, &equations, constraints)?;
        // The kinetic energy is positive definite, constrained or not (a constrained solve
        // would hide an indefinite T wherever the constraints happen to make it solvable).
        linearize::check_mass_matrix_anywhere(model, &equations)?;
        return Ok(emit(model, source, &equations, None));
    }
    if model.formulation.without_operating_point {
        linearize::check_mass_matrix_anywhere(model, &equations)?;
        return Ok(emit(model, source, &equations, None));
    }
    let linear = linearize(model, &equations)?;
    if model.analysis.period.is_some() {
        // Periodic coefficients: the matrices are emitted as functions of time for a Floquet
        // analysis at run time; the constant-coefficient analysis does not apply.
        return Ok(emit::emit_periodic(model, source, &equations, &linear));
    }
    let analysis = analyze(model, &equations, &linear)?;
    Ok(emit(model, source, &equations, Some((&linear, &analysis))))
}

#[cfg(test)]
mod tests;
