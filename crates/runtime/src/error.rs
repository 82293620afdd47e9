//! The runtime's error type.

use std::fmt;

/// A numeric failure. Runtime functions return it instead of panicking, and instead of a result
/// that is NaN or infinite.
#[derive(Clone, Debug, PartialEq)]
pub enum Error {
    /// A matrix that has to be inverted (a mass matrix, `M₀`, a dynamic stiffness) is singular.
    ///
    /// The test is invariant to diagonal scaling: the matrix is equilibrated (by powers of two)
    /// before its pivots are judged, so changing the unit of a coordinate or of an equation
    /// does not make a regular matrix singular.
    SingularMatrix,
    /// An input or an intermediate result is NaN or infinite (a result that overflows counts).
    NonFinite {
        /// What is not finite, such as "the mass matrix" or "the solution".
        what: &'static str,
    },
    /// An integration met a right-hand side that is NaN or infinite (or a state that overflows)
    /// near time `t`, at the initial point or for every step size it tried.
    NonFiniteDerivative {
        /// The time reached.
        t: f64,
    },
    /// An eigenvalue computation did not converge.
    NoConvergence,
    /// The integrator gave up at time `t`: its step size fell below the resolution of the time,
    /// or it needed more steps than its budget.
    StepSizeTooSmall {
        /// The time reached.
        t: f64,
    },
    /// An argument is out of its domain; the text says which and why.
    InvalidArgument(String),
    /// A constraint repeats the others where it is evaluated (its row of `C` is a combination
    /// of theirs), so its multiplier is not determined: the constraint Jacobian is singular.
    RedundantConstraint {
        /// The constraint's name.
        constraint: String,
        /// The configuration, `name = value, …`.
        configuration: String,
    },
    /// Newton's method found no configuration satisfying the holonomic constraints (or no
    /// equilibrium) near the start: the mechanism cannot be assembled there.
    NotAssemblable {
        /// The largest constraint (or force) residual reached.
        residual: f64,
        /// The configuration reached, `name = value, …`.
        configuration: String,
    },
    /// A point to linearise about is not an equilibrium or steady motion on the constraints.
    NotSteady {
        /// What fails there.
        what: String,
        /// The configuration, `name = value, …`.
        configuration: String,
    },
    /// A name (of a parameter, a coordinate, an input, a model) that the model does not have.
    UnknownName {
        /// What kind of name: "parameter", "model", …
        kind: &'static str,
        /// The name asked for.
        name: String,
        /// The model asked.
        model: &'static str,
        /// The names it has.
        known: Vec<&'static str>,
    },
    /// The model has no constant-coefficient linearisation to analyse.
    NotLinearized {
        /// The model.
        model: &'static str,
        /// Why not.
        why: &'static str,
    },
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::SingularMatrix => write!(f, "matrix is singular"),
            Error::NonFinite { what } => write!(f, "{what} is NaN or infinite"),
            Error::NonFiniteDerivative { t } => write!(f, "the right-hand side is NaN or infinite near t = {t}"),
            Error::NoConvergence => write!(f, "eigenvalue iteration did not converge"),
            Error::StepSizeTooSmall { t } => write!(f, "step size fell below its minimum at t = {t}"),
            Error::InvalidArgument(why) => write!(f, "invalid argument: {why}"),
            Error::RedundantConstraint { constraint, configuration } => write!(
                f,
                "the constraint `{constraint}` is redundant with the ones before it at {configuration}: the constraint Jacobian is singular there"
            ),
            Error::NotAssemblable { residual, configuration } => write!(
                f,
                "no configuration satisfies the constraints near {configuration} (residual {residual:e}): the mechanism cannot be assembled there"
            ),
            Error::NotSteady { what, configuration } => write!(f, "cannot linearise at {configuration}: {what}"),
            Error::UnknownName { kind, name, model, known } => {
                write!(f, "`{model}` has no {kind} `{name}`")?;
                if let Some(close) = closest(name, known) {
                    write!(f, " (did you mean `{close}`?)")?;
                }
                write!(f, "; its {kind}s are: {}", if known.is_empty() { "none".to_string() } else { known.join(", ") })
            }
            Error::NotLinearized { model, why } => write!(f, "`{model}` cannot be analysed linearly: {why}"),
        }
    }
}

impl std::error::Error for Error {}

/// The name in `known` nearest to `name` by edit distance, if it is close (a typo).
fn closest<'a>(name: &str, known: &[&'a str]) -> Option<&'a str> {
    let distance = |left: &str, right: &str| -> usize {
        let right: Vec<char> = right.chars().collect();
        let mut row: Vec<usize> = (0..=right.len()).collect();
        for (i, left_char) in left.chars().enumerate() {
            let mut diagonal = row[0];
            row[0] = i + 1;
            for (j, &right_char) in right.iter().enumerate() {
                let substitution = diagonal + usize::from(left_char != right_char);
                diagonal = row[j + 1];
                row[j + 1] = substitution.min(row[j] + 1).min(row[j + 1] + 1);
            }
        }
        row[right.len()]
    };
    known
        .iter()
        .map(|&candidate| (distance(name, candidate), candidate))
        .filter(|&(distance, candidate)| distance <= (candidate.chars().count().max(name.chars().count()) / 3).max(1))
        .min_by_key(|&(distance, _)| distance)
        .map(|(_, candidate)| candidate)
}
