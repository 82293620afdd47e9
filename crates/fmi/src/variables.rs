//! The FMU's variables: one value reference per scalar, in a fixed order that the model
//! description and the C API share.
//!
//! | value references | variables | causality |
//! |---|---|---|
//! | 0 | `time` | independent |
//! | then one each | the parameters | parameter (tunable) |
//! | then one each | the inputs | input |
//! | then one each | the state: the coordinates, then their rates (`x.dot()`) | output (continuous states, but a constrained model's dependent entries) |
//! | then one each | the continuous states' derivatives, `der(x)`, `der(x.dot())` | local |
//! | then | `kinetic_energy`, `potential_energy`, the model's outputs, a constrained model's multipliers (`lambda.NAME`) | output |

use lagrange_runtime::evaluate::Evaluate;

/// What a value reference stands for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    /// The independent variable.
    Time,
    /// The parameter of this index.
    Parameter(usize),
    /// The input of this index.
    Input(usize),
    /// The state entry of this index (coordinates, then rates).
    State(usize),
    /// The derivative of the state entry of this index.
    Derivative(usize),
    /// The kinetic energy.
    KineticEnergy,
    /// The potential energy.
    PotentialEnergy,
    /// The model's output of this index.
    Output(usize),
    /// The multiplier of this index.
    Multiplier(usize),
}

/// One scalar variable.
#[derive(Clone, Debug, PartialEq)]
pub struct Variable {
    /// Its name in the model description.
    pub name: String,
    /// What it stands for.
    pub role: Role,
}

/// A declared name as the FMU spells it: a Rust raw identifier without its `r#` (`r#type` is
/// `type`).
pub fn plain(name: &str) -> &str {
    name.strip_prefix("r#").unwrap_or(name)
}

/// Every variable of model `M`, indexed by value reference: with `continuous`, only those state
/// entries have derivatives (a constrained model's independent coordinates and speeds).
///
/// # Errors
///
/// Two variables with one name (a model output named `kinetic_energy`, say), which FMI forbids.
pub fn variables<M: Evaluate>(continuous: Option<&[usize]>) -> Result<Vec<Variable>, String> {
    let mut variables = vec![Variable { name: "time".into(), role: Role::Time }];
    let named = |names: &[&str], role: fn(usize) -> Role| -> Vec<Variable> {
        names
            .iter()
            .enumerate()
            .map(|(index, name)| Variable { name: plain(name).to_owned(), role: role(index) })
            .collect()
    };
    variables.extend(named(M::parameter_names(), Role::Parameter));
    variables.extend(named(M::input_names(), Role::Input));
    let states = M::state_names();
    variables.extend(
        states
            .iter()
            .enumerate()
            .map(|(index, name)| Variable { name: name.replace("r#", ""), role: Role::State(index) }),
    );
    let continuous_state = |index: &usize| continuous.is_none_or(|continuous| continuous.contains(index));
    variables.extend(states.iter().enumerate().filter(|(index, _)| continuous_state(index)).map(|(index, name)| {
        Variable { name: format!("der({})", name.replace("r#", "")), role: Role::Derivative(index) }
    }));
    variables.push(Variable { name: "kinetic_energy".into(), role: Role::KineticEnergy });
    variables.push(Variable { name: "potential_energy".into(), role: Role::PotentialEnergy });
    variables.extend(named(M::output_names(), Role::Output));
    variables.extend(
        M::multiplier_names()
            .iter()
            .enumerate()
            .map(|(index, name)| Variable { name: format!("lambda.{}", plain(name)), role: Role::Multiplier(index) }),
    );
    let mut seen = std::collections::HashSet::new();
    for variable in &variables {
        if !seen.insert(variable.name.as_str()) {
            return Err(format!(
                "model `{}` has two variables named `{}` in its FMU (the time, parameters, inputs, state, derivatives, energies, outputs and multipliers share one namespace); rename one",
                M::model_name(),
                variable.name
            ));
        }
    }
    Ok(variables)
}

/// The value reference of the first variable with this role.
pub fn reference_of(variables: &[Variable], role: Role) -> Option<u32> {
    variables.iter().position(|variable| variable.role == role).and_then(|index| u32::try_from(index).ok())
}
