//! The runtime's error type.

use std::fmt;

/// A numeric failure. Runtime functions return it instead of panicking.
#[derive(Clone, Debug, PartialEq)]
pub enum Error {
    /// A matrix that has to be inverted (a mass matrix, `M₀`, a dynamic stiffness) is singular.
    SingularMatrix,
    /// An input or an intermediate result is NaN or infinite.
    NonFinite,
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
            Error::NonFinite => write!(f, "input or result is not finite"),
            Error::NoConvergence => write!(f, "eigenvalue iteration did not converge"),
            Error::StepSizeTooSmall { t } => write!(f, "step size fell below its minimum at t = {t}"),
            Error::InvalidArgument(why) => write!(f, "invalid argument: {why}"),
        }
    }
}

impl std::error::Error for Error {}
