//! The FMU's start values: the parameters by name (every one given), the initial state and the
//! inputs by name (those not given at the model's operating point, 0 without one). The same
//! resolution runs when the model description is written and when the FMU is instantiated, so
//! the two cannot disagree.

use lagrange_runtime::evaluate::Evaluate;

use crate::variables::plain;

/// Start values as written by `cargo lagrange fmu`: `(name, value)` pairs, later ones winning.
#[derive(Clone, Copy, Debug)]
pub struct Assignments {
    /// Parameter values; every parameter must be given.
    pub parameters: &'static [(&'static str, f64)],
    /// Initial coordinates (`x`) and rates (`x.dot` or `x.dot()`).
    pub initial: &'static [(&'static str, f64)],
    /// Input values.
    pub inputs: &'static [(&'static str, f64)],
    /// The relative tolerance of a co-simulation step (the absolute one is a hundredth of it),
    /// unless the importer gives one.
    pub tolerance: f64,
    /// The default experiment's stop time, if any.
    pub stop_time: Option<f64>,
}

/// The resolved start values.
#[derive(Clone, Debug, PartialEq)]
pub struct Start {
    /// Every parameter, in the model's order.
    pub parameters: Vec<f64>,
    /// The initial state `(q, q̇)`.
    pub state: Vec<f64>,
    /// The inputs.
    pub inputs: Vec<f64>,
}

/// The start values of model `M` from `assignments`.
///
/// # Errors
///
/// An unknown name, a parameter without a value (all missing ones named), or a value that is
/// not finite.
pub fn resolve<M: Evaluate>(assignments: &Assignments) -> Result<Start, String> {
    let model = M::model_name();
    let mut parameters: Vec<Option<f64>> = vec![None; M::parameter_names().len()];
    for &(name, value) in assignments.parameters {
        let index =
            M::parameter_names().iter().position(|known| *known == name || plain(known) == name).ok_or_else(|| {
                format!(
                    "model `{model}` has no parameter `{name}`; its parameters are {}",
                    M::parameter_names().join(", ")
                )
            })?;
        parameters[index] = Some(finite(name, value)?);
    }
    let missing: Vec<&str> = M::parameter_names()
        .iter()
        .zip(&parameters)
        .filter(|(_, value)| value.is_none())
        .map(|(name, _)| *name)
        .collect();
    if !missing.is_empty() {
        return Err(format!(
            "`{model}` needs a start value for every parameter; missing: {} (give them with `--set NAME=VALUE` or `--parameters FILE.json`)",
            missing.join(", ")
        ));
    }
    let parameters: Vec<f64> = parameters.into_iter().flatten().collect();
    let instance = M::from_parameter_values(&parameters).map_err(|error| error.to_string())?;
    let (mut state, mut inputs) = instance
        .operating_state()
        .unwrap_or_else(|| (vec![0.0; 2 * M::coordinate_names().len()], vec![0.0; M::input_names().len()]));
    let coordinates = M::coordinate_names();
    for &(name, value) in assignments.initial {
        let rate = name.strip_suffix(".dot()").or_else(|| name.strip_suffix(".dot"));
        let index = match rate {
            Some(coordinate) => coordinates
                .iter()
                .position(|known| *known == coordinate || plain(known) == coordinate)
                .map(|index| index + coordinates.len()),
            None => coordinates.iter().position(|known| *known == name || plain(known) == name),
        }
        .ok_or_else(|| {
            format!(
                "model `{model}` has no coordinate `{}`; its coordinates are {}",
                rate.unwrap_or(name),
                coordinates.join(", ")
            )
        })?;
        state[index] = finite(name, value)?;
    }
    for &(name, value) in assignments.inputs {
        let index =
            M::input_names().iter().position(|known| *known == name || plain(known) == name).ok_or_else(|| {
                let known = if M::input_names().is_empty() { "none".to_owned() } else { M::input_names().join(", ") };
                format!("model `{model}` has no input `{name}`; its inputs are {known}")
            })?;
        inputs[index] = finite(name, value)?;
    }
    if !(assignments.tolerance.is_finite() && assignments.tolerance > 0.0) {
        return Err(format!("the tolerance {} is not positive and finite", assignments.tolerance));
    }
    Ok(Start { parameters, state, inputs })
}

fn finite(name: &str, value: f64) -> Result<f64, String> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(format!("the start value of `{name}` is {value}, not a finite number"))
    }
}

/// A constrained model's continuous states: the independent coordinates and speeds of its
/// partition at the start values (state indices, coordinates then rates), the others solved
/// from the constraints. `None` for an unconstrained model, whose continuous states are its
/// whole state.
#[derive(Clone, Debug, PartialEq)]
pub struct Reduction {
    /// The partition at the start.
    pub partition: lagrange_runtime::constrained::Partition,
    /// The state entries that are continuous states, ascending.
    pub independent: Vec<usize>,
}

/// The reduction of model `M` at `start` ([`Reduction`]).
///
/// # Errors
///
/// A start configuration the constraints cannot be partitioned at (a redundant constraint).
pub fn reduction<M: Evaluate>(start: &Start) -> Result<Option<Reduction>, String> {
    let Ok(model) = M::from_parameter_values(&start.parameters) else {
        return Ok(None);
    };
    let Some(partition) = model.partition_at(0.0, &start.state) else {
        return Ok(None);
    };
    let partition = partition.map_err(|error| format!("the start configuration of `{}`: {error}", M::model_name()))?;
    let nq = M::coordinate_names().len();
    let independent = partition
        .independent_coordinates
        .iter()
        .copied()
        .chain(partition.independent_speeds.iter().map(|index| nq + index))
        .collect();
    Ok(Some(Reduction { partition, independent }))
}
