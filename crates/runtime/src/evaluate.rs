//! A generated model evaluated at any state, in run-time sizes: what a tool outside Rust calls
//! through a C or Python boundary (an FMU, a Python package), where the fixed-size traits'
//! `SVector`s cannot reach. Every generated model implements [`Evaluate`]; each call checks the
//! lengths of what it is given and returns an [`Error`] rather than panicking.
//!
//! ```text
//! let model = SpringMassDamper { m: 2.0, k: 8.0, c: 0.0 };
//! // ẋ = (v, (F − k x)/m) at x = 1, v = 0, F = 2.
//! assert_eq!(model.state_derivative(0.0, &[1.0, 0.0], &[2.0])?, vec![0.0, -3.0]);
//! let (a, b) = model.state_jacobians(0.0, &[1.0, 0.0], &[2.0])?; // a[(1, 0)] = −k/m, b[(1, 0)] = 1/m
//! ```

use nalgebra::{DMatrix, SVector};

use crate::model::Model;
use crate::traits::{Constrained, Mechanical, StateSpace};
use crate::Error;

/// What a model's state shows besides itself: the energies, the model's `outputs { … }` and,
/// for a constrained model, its multipliers (`M q̈ = f + Cᵀ λ`).
#[derive(Clone, Debug, PartialEq)]
pub struct Observation {
    /// The kinetic energy `T`.
    pub kinetic_energy: f64,
    /// The potential energy `V`.
    pub potential_energy: f64,
    /// The model's outputs, in the order of [`Model::output_names`].
    pub outputs: Vec<f64>,
    /// The multipliers, in the order of [`Model::multiplier_names`]; empty for an
    /// unconstrained model.
    pub multipliers: Vec<f64>,
}

/// A generated model evaluated at any time, state `x = (q, q̇)` and input `u`, in run-time
/// sizes. `cargo lagrange generate` implements it for every model.
pub trait Evaluate: Model {
    /// `ẋ = (q̇, q̈)`: the right-hand side of [`StateSpace::rhs`] (a constrained model's
    /// accelerations are its constrained ones).
    ///
    /// # Errors
    ///
    /// [`Error::InvalidArgument`] for a state or input of the wrong length, and the errors of
    /// [`StateSpace::rhs`] (a non-finite value, a singular mass matrix).
    fn state_derivative(&self, t: f64, x: &[f64], u: &[f64]) -> Result<Vec<f64>, Error> {
        let mut rate = vec![0.0; x.len()];
        self.state_derivative_into(t, x, u, &mut rate)?;
        Ok(rate)
    }

    /// [`Evaluate::state_derivative`] written into `rate` (as long as `x`), allocating nothing:
    /// the loop of an evaluation over many states.
    ///
    /// # Errors
    ///
    /// As [`Evaluate::state_derivative`], and `rate` of another length than the state.
    fn state_derivative_into(&self, t: f64, x: &[f64], u: &[f64], rate: &mut [f64]) -> Result<(), Error>;

    /// The exact Jacobians `(∂ẋ/∂x, ∂ẋ/∂u)` of [`Evaluate::state_derivative`]
    /// ([`StateSpace::jacobians`]).
    ///
    /// # Errors
    ///
    /// As [`Evaluate::state_derivative`].
    fn state_jacobians(&self, t: f64, x: &[f64], u: &[f64]) -> Result<(DMatrix<f64>, DMatrix<f64>), Error>;

    /// The mass matrix `M(q)` at time `t` and input `u`.
    ///
    /// # Errors
    ///
    /// [`Error::InvalidArgument`] for coordinates or inputs of the wrong length.
    fn mass_matrix_at(&self, t: f64, q: &[f64], u: &[f64]) -> Result<DMatrix<f64>, Error>;

    /// A constrained model's partition at the state `x` (the constraints' dependent
    /// coordinates and rates chosen there, [`crate::constrained::partition`]); `None` for an
    /// unconstrained model.
    fn partition_at(&self, t: f64, x: &[f64]) -> Option<Result<crate::constrained::Partition, Error>> {
        let _ = (t, x);
        None
    }

    /// A constrained model's consistent state from `x`: its independent coordinates and speeds
    /// under `partition` kept, the dependent coordinates solved from the holonomic constraints
    /// by Newton's method from their values in `x`, then the dependent rates from the velocity
    /// constraints. `x` itself for an unconstrained model.
    ///
    /// # Errors
    ///
    /// A state of the wrong length, and the errors of [`crate::constrained::assemble`] and
    /// [`crate::constrained::consistent_rates`].
    fn consistent_state(
        &self,
        t: f64,
        x: &[f64],
        partition: &crate::constrained::Partition,
    ) -> Result<Vec<f64>, Error> {
        let _ = (t, partition);
        Ok(x.to_vec())
    }

    /// The energies, outputs and multipliers at a state.
    ///
    /// # Errors
    ///
    /// [`Error::InvalidArgument`] for a state or input of the wrong length; for a constrained
    /// model, the errors of solving for the multipliers.
    fn observe(&self, t: f64, x: &[f64], u: &[f64]) -> Result<Observation, Error>;
}

/// `values` as a fixed-size vector, or an error naming `what` and the length expected.
pub(crate) fn fixed<const N: usize>(values: &[f64], what: &str) -> Result<SVector<f64, N>, Error> {
    if values.len() != N {
        return Err(Error::InvalidArgument(format!("{what} has {} entries, not {N}", values.len())));
    }
    Ok(SVector::from_column_slice(values))
}

/// [`Evaluate::state_derivative_into`] of a generated model.
///
/// # Errors
///
/// As [`Evaluate::state_derivative_into`].
pub fn state_derivative_into<const NX: usize, const NU: usize, S: StateSpace<NX, NU>>(
    system: &S,
    t: f64,
    x: &[f64],
    u: &[f64],
    out: &mut [f64],
) -> Result<(), Error> {
    if out.len() != NX {
        return Err(Error::InvalidArgument(format!(
            "the state derivative has room for {} entries, not {NX}",
            out.len()
        )));
    }
    let rate = system.rhs(t, &fixed::<NX>(x, "the state")?, &fixed::<NU>(u, "the input")?)?;
    out.copy_from_slice(rate.as_slice());
    Ok(())
}

/// [`Evaluate::state_jacobians`] of a generated model.
///
/// # Errors
///
/// As [`Evaluate::state_jacobians`].
pub fn state_jacobians<const NX: usize, const NU: usize, S: StateSpace<NX, NU>>(
    system: &S,
    t: f64,
    x: &[f64],
    u: &[f64],
) -> Result<(DMatrix<f64>, DMatrix<f64>), Error> {
    let (by_state, by_input) = system.jacobians(t, &fixed::<NX>(x, "the state")?, &fixed::<NU>(u, "the input")?)?;
    Ok((
        DMatrix::from_column_slice(NX, NX, by_state.as_slice()),
        DMatrix::from_column_slice(NX, NU, by_input.as_slice()),
    ))
}

/// [`Evaluate::mass_matrix_at`] of a generated model.
///
/// # Errors
///
/// As [`Evaluate::mass_matrix_at`].
pub fn mass_matrix<const NQ: usize, const NU: usize, S: Mechanical<NQ, NU>>(
    system: &S,
    t: f64,
    q: &[f64],
    u: &[f64],
) -> Result<DMatrix<f64>, Error> {
    let mass = system.mass_matrix(t, &fixed::<NQ>(q, "the coordinates")?, &fixed::<NU>(u, "the input")?);
    Ok(DMatrix::from_column_slice(NQ, NQ, mass.as_slice()))
}

/// `(q, q̇)` of a run-time-sized state, checked.
fn coordinates_and_rates<const NQ: usize>(x: &[f64]) -> Result<(SVector<f64, NQ>, SVector<f64, NQ>), Error> {
    if x.len() != 2 * NQ {
        return Err(Error::InvalidArgument(format!(
            "the state has {} entries, not {} (the coordinates, then their rates)",
            x.len(),
            2 * NQ
        )));
    }
    Ok((SVector::from_column_slice(&x[..NQ]), SVector::from_column_slice(&x[NQ..])))
}

/// [`Evaluate::observe`] of an unconstrained generated model.
///
/// # Errors
///
/// As [`Evaluate::observe`].
pub fn observe<const NQ: usize, const NU: usize, S: Mechanical<NQ, NU>>(
    system: &S,
    t: f64,
    x: &[f64],
    u: &[f64],
) -> Result<Observation, Error> {
    let (q, q_dot) = coordinates_and_rates::<NQ>(x)?;
    let u = fixed::<NU>(u, "the input")?;
    let mut outputs = vec![0.0; S::OUTPUTS.len()];
    system.outputs(t, &q, &q_dot, &u, &mut outputs);
    Ok(Observation {
        kinetic_energy: system.kinetic_energy(t, &q, &q_dot, &u),
        potential_energy: system.potential_energy(t, &q, &u),
        outputs,
        multipliers: Vec::new(),
    })
}

/// [`Evaluate::observe`] of a constrained generated model: [`observe`] with its multipliers.
///
/// # Errors
///
/// As [`Evaluate::observe`].
pub fn observe_constrained<const NQ: usize, const NC: usize, const NU: usize, S: Constrained<NQ, NC, NU>>(
    system: &S,
    t: f64,
    x: &[f64],
    u: &[f64],
) -> Result<Observation, Error> {
    let mut observation = observe(system, t, x, u)?;
    let (q, q_dot) = coordinates_and_rates::<NQ>(x)?;
    let u = fixed::<NU>(u, "the input")?;
    let (_, multipliers) = crate::constrained::constrained_accelerations(system, t, &q, &q_dot, &u)?;
    observation.multipliers = multipliers.iter().copied().collect();
    Ok(observation)
}

/// [`Evaluate::partition_at`] of a constrained generated model.
pub fn partition_at<const NQ: usize, const NC: usize, const NU: usize, S: Constrained<NQ, NC, NU>>(
    system: &S,
    t: f64,
    x: &[f64],
) -> Option<Result<crate::constrained::Partition, Error>> {
    Some(coordinates_and_rates::<NQ>(x).and_then(|(q, _)| crate::constrained::partition(system, t, &q)))
}

/// [`Evaluate::consistent_state`] of a constrained generated model.
///
/// # Errors
///
/// As [`Evaluate::consistent_state`].
pub fn consistent_state<const NQ: usize, const NC: usize, const NU: usize, S: Constrained<NQ, NC, NU>>(
    system: &S,
    t: f64,
    x: &[f64],
    partition: &crate::constrained::Partition,
) -> Result<Vec<f64>, Error> {
    let (q, q_dot) = coordinates_and_rates::<NQ>(x)?;
    let q = crate::constrained::assemble(system, t, &q, partition)?;
    let q_dot = crate::constrained::consistent_rates(system, t, &q, &q_dot, partition)?;
    Ok(q.iter().chain(q_dot.iter()).copied().collect())
}
