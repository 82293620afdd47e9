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
    /// The integrator's step size fell below its minimum at time `t`.
    StepSizeTooSmall {
        /// The time reached.
        t: f64,
    },
    /// An argument is out of its domain; the text says which and why.
    InvalidArgument(String),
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
        }
    }
}

impl std::error::Error for Error {}
