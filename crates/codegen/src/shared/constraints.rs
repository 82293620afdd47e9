//! Constraints derived over the definitions: the same rows, acceleration form and Jacobians as
//! [`crate::constraints`], each a sweep over the tape instead of a derivative of the expanded
//! constraint.
//!
//! A holonomic row `∂Φ/∂q` and a rolling row `∂g/∂q̇` come from one reverse sweep each; a
//! rolling constraint's bias is `g` at rest (every quantity it names that holds a rate taken
//! with the rates zero, once), so the rows and biases name no rate and are functions of
//! `(t, q)` as the generated `constraint_rows` takes them. `h = C q̇ + c`, `γ = −dh/dt` at
//! `q̈ = 0` and every Jacobian are forward sweeps along the directions the residual's Jacobians
//! use, so what they share is differentiated once.

use super::{variable_of, with_shared_definitions, Tape, Value};
use crate::cas::{from_atom, Atom};
use crate::{ConstraintEquations, DerivationError};
use lagrange_syntax::{parameter_samples, shared_values, state_samples, ConstraintKind, Expr, Model, Sample, Symbol};

/// The forward directions of the derivation: one per coordinate, rate and input (a partial
/// derivative each), and the motion (`d/dt` at `q̈ = 0`).
pub(super) struct Directions<'a> {
    pub(super) coordinates: &'a [usize],
    pub(super) rates: &'a [usize],
    pub(super) inputs: &'a [usize],
    pub(super) motion: usize,
}

/// The constraint rows, their acceleration form and the linearisation's Jacobians, over the
/// definitions. `forcing` is `f`'s entries, interned.
pub(super) fn constraint_equations(
    tape: &mut Tape,
    model: &Model,
    forcing: &[Value],
    directions: &Directions,
) -> Result<Option<ConstraintEquations>, DerivationError> {
    let constraints = &model.formulation.constraints;
    if constraints.is_empty() {
        return Ok(None);
    }
    let count = model.coordinates.len();
    let coordinates: Vec<Symbol> = (0..count).map(Symbol::Coordinate).collect();
    let rates: Vec<Symbol> = (0..count).map(Symbol::Rate).collect();
    let time = tape.direction(vec![(Symbol::Time, Atom::num(1))]);
    let failure = |name: &str, reason: &str| DerivationError::Constraint {
        constraint: name.to_string(),
        reason: reason.to_string(),
    };

    let mut holonomic = Vec::new();
    let mut rows: Vec<Vec<Value>> = Vec::new();
    let mut biases: Vec<Value> = Vec::new();
    let mut values: Vec<Value> = Vec::new();
    for constraint in constraints {
        let value =
            tape.value(&with_shared_definitions(&constraint.value), &format!("the constraint `{}`", constraint.name))?;
        let (row, bias) = match constraint.kind {
            ConstraintKind::Holonomic => {
                let row = tape.gradient(&value, &coordinates)?;
                if row.iter().all(|entry| entry.atom.is_zero()) {
                    return Err(failure(&constraint.name, "it does not depend on the coordinates"));
                }
                holonomic.push(from_atom(&value.atom)?);
                (row, tape.derivative(&value, time)?)
            }
            ConstraintKind::Rolling => {
                // Linear in the rates (checked below), its coefficients hold none: taken at
                // rest they are the same functions, and name no rate.
                let row = tape.gradient(&value, &rates)?;
                let row: Vec<Value> = row.iter().map(|entry| tape.at_rest(entry)).collect::<Result<_, _>>()?;
                if row.iter().all(|entry| entry.atom.is_zero()) {
                    return Err(failure(
                        &constraint.name,
                        "it does not depend on the rates (a constraint on the coordinates alone belongs in `constraints`)",
                    ));
                }
                (row, tape.at_rest(&value)?)
            }
        };
        rows.push(row.into_iter().map(|entry| tape.interned(entry)).collect::<Result<_, _>>()?);
        biases.push(tape.interned(bias)?);
        values.push(value);
    }

    // h = C q̇ + c and γ = −(∂h/∂q q̇ + ∂h/∂t): the derivative along the motion, which holds
    // the rates fixed.
    let velocity: Vec<Value> = rows
        .iter()
        .zip(&biases)
        .map(|(row, bias)| {
            let mut terms: Vec<Atom> = vec![bias.atom.clone()];
            terms.extend(row.iter().zip(&rates).map(|(entry, rate)| &entry.atom * variable_of(*rate)));
            let atom = Atom::add_many(terms.iter());
            let refs = tape.refs_of_new(&atom);
            Value { atom, refs }
        })
        .collect();
    let acceleration: Vec<Value> = velocity
        .iter()
        .map(|h| {
            let rate = tape.derivative(h, directions.motion)?;
            tape.interned(Value { atom: -&rate.atom, refs: rate.refs })
        })
        .collect::<Result<_, _>>()?;
    let equations = ConstraintEquations {
        holonomic,
        matrix: expressions(&rows)?,
        bias: biases.iter().map(|bias| from_atom(&bias.atom)).collect::<Result<_, _>>()?,
        acceleration: acceleration.iter().map(|gamma| from_atom(&gamma.atom)).collect::<Result<_, _>>()?,
        velocity_jacobian: tape.jacobian(&velocity, directions.coordinates)?,
        acceleration_by_coordinates: tape.jacobian(&acceleration, directions.coordinates)?,
        acceleration_by_rates: tape.jacobian(&acceleration, directions.rates)?,
        forcing_by_coordinates: tape.jacobian(forcing, directions.coordinates)?,
        forcing_by_rates: tape.jacobian(forcing, directions.rates)?,
        forcing_by_inputs: tape.jacobian(forcing, directions.inputs)?,
        hessians: rows.iter().map(|row| tape.jacobian(row, directions.coordinates)).collect::<Result<_, _>>()?,
    };
    let shared: Vec<Expr> = tape.entries.iter().map(|entry| from_atom(&entry.value.atom)).collect::<Result<_, _>>()?;
    let values: Vec<Expr> = values.iter().map(|value| from_atom(&value.atom)).collect::<Result<_, _>>()?;
    check_linear_in_rates(model, &shared, &values, &equations)?;
    Ok(Some(equations))
}

fn expressions(rows: &[Vec<Value>]) -> Result<Vec<Vec<Expr>>, DerivationError> {
    rows.iter().map(|row| row.iter().map(|entry| from_atom(&entry.atom)).collect()).collect()
}

/// A rolling constraint is `C(q, t) q̇ + c(q, t)` with the rows and biases derived from it:
/// checked numerically at a sampled configuration with two samples of the rates (nothing is
/// expanded, so its linearity is not seen symbolically).
fn check_linear_in_rates(
    model: &Model,
    shared: &[Expr],
    values: &[Expr],
    equations: &ConstraintEquations,
) -> Result<(), DerivationError> {
    let count = model.coordinates.len();
    let parameters = parameter_samples(model.parameters.len());
    let coordinates = state_samples(count, 43);
    for seed in [47, 53] {
        let rates = state_samples(count, seed);
        let sample = Sample {
            parameters: &parameters[0],
            solutions: &[],
            time: 0.7,
            coordinates: &coordinates,
            rates: &rates,
            inputs: &[],
        };
        let shared = shared_values(shared, &sample);
        let at = |expr: &Expr| expr.evaluate_with_shared(&sample, &shared);
        for (j, constraint) in model.formulation.constraints.iter().enumerate() {
            if constraint.kind != ConstraintKind::Rolling {
                continue;
            }
            let value = at(&values[j]);
            let linear = at(&equations.bias[j])
                + equations.matrix[j].iter().zip(&rates).map(|(entry, rate)| at(entry) * rate).sum::<f64>();
            // Outside the constraint's domain (a square root of a negative number) there is
            // nothing to judge.
            if value.is_finite() && linear.is_finite() && (value - linear).abs() > 1e-9 * value.abs().max(1.0) {
                return Err(DerivationError::Constraint {
                    constraint: constraint.name.clone(),
                    reason: "it is not linear in the rates: its coefficients of the rates depend on the rates".into(),
                });
            }
        }
    }
    Ok(())
}
