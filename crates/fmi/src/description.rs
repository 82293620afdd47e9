//! `modelDescription.xml`: the FMU's variables ([`crate::variables`]) with their causality,
//! variability, start values and descriptions, its two interfaces (Model Exchange and
//! Co-Simulation) and its model structure (outputs, state derivatives, initial unknowns).

use std::fmt::Write as _;

use lagrange_runtime::evaluate::Evaluate;

use crate::start::{reduction, resolve, Assignments};
use crate::variables::{variables, Role};

/// The model's own words, from its doc comments: its description and each declared name's.
#[derive(Clone, Copy, Debug, Default)]
pub struct Documentation {
    /// The model's doc comment.
    pub model: &'static str,
    /// `(name, doc comment)` of its parameters, coordinates, inputs and outputs, and of its
    /// constraints as `lambda.NAME`.
    pub names: &'static [(&'static str, &'static str)],
}

/// What one FMU is: its model's start values, documentation and the token shared by the model
/// description and the binary.
#[derive(Clone, Copy, Debug)]
pub struct Export {
    /// The start values.
    pub assignments: Assignments,
    /// The documentation.
    pub documentation: Documentation,
    /// The instantiation token: the model's fingerprint and the start values' hash.
    pub token: &'static str,
}

/// Text with `&`, `<`, `>` and `"` escaped for an XML attribute (and control characters as
/// spaces, which XML 1.0 cannot carry).
pub fn escaped(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for character in text.chars() {
        match character {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\n' | '\t' | '\r' => out.push(' '),
            other if other.is_control() => out.push(' '),
            other => out.push(other),
        }
    }
    out
}

/// A number as the shortest text that parses back to it.
fn number(value: f64) -> String {
    format!("{value:?}")
}

/// The doc comment of `name`, first paragraph, on one line.
fn doc_of(documentation: &Documentation, name: &str) -> Option<String> {
    documentation
        .names
        .iter()
        .find(|(known, _)| *known == name || crate::variables::plain(known) == name)
        .map(|(_, doc)| doc.split("\n\n").next().unwrap_or_default().split_whitespace().collect::<Vec<_>>().join(" "))
        .filter(|doc| !doc.is_empty())
}

/// The model description of model `M` exported as `export`, whose binary is
/// `model_identifier` (its shared library's name without the extension).
///
/// # Errors
///
/// The errors of [`resolve`] and [`variables`].
pub fn model_description<M: Evaluate>(export: &Export, model_identifier: &str) -> Result<String, String> {
    let start = resolve::<M>(&export.assignments)?;
    let reduction = reduction::<M>(&start)?;
    let continuous = reduction.as_ref().map(|reduction| reduction.independent.as_slice());
    let variables = variables::<M>(continuous)?;
    let dependent = |index: usize| continuous.is_some_and(|continuous| !continuous.contains(&index));
    let documentation = &export.documentation;
    let state_names = M::state_names();
    let nq = M::coordinate_names().len();
    let mut xml = String::new();
    let model_doc = documentation.model.split("\n\n").next().unwrap_or_default();
    let _ = writeln!(xml, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        xml,
        r#"<fmiModelDescription fmiVersion="3.0" modelName="{}" description="{}" instantiationToken="{}" generationTool="lagrange (cargo lagrange fmu)" variableNamingConvention="flat">"#,
        escaped(M::model_name()),
        escaped(&model_doc.split_whitespace().collect::<Vec<_>>().join(" ")),
        escaped(export.token)
    );
    // A constrained model's continuous states are its independent coordinates and speeds, whose
    // exact Jacobian would need the constraints' second derivatives through the completion.
    let derivatives = if reduction.is_some() { "false" } else { "true" };
    let capabilities = format!(
        r#"canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="{derivatives}" providesAdjointDerivatives="{derivatives}""#
    );
    let identifier = escaped(model_identifier);
    let _ = writeln!(
        xml,
        r#"  <ModelExchange modelIdentifier="{identifier}" needsCompletedIntegratorStep="false" {capabilities}/>"#
    );
    let _ = writeln!(
        xml,
        r#"  <CoSimulation modelIdentifier="{identifier}" canHandleVariableCommunicationStepSize="true" {capabilities}/>"#
    );
    let stop = export.assignments.stop_time.map(|stop| format!(r#" stopTime="{}""#, number(stop))).unwrap_or_default();
    let _ = writeln!(
        xml,
        r#"  <DefaultExperiment startTime="0.0"{stop} tolerance="{}"/>"#,
        number(export.assignments.tolerance)
    );
    let _ = writeln!(xml, "  <ModelVariables>");
    for (reference, variable) in variables.iter().enumerate() {
        let name = escaped(&variable.name);
        let (attributes, description) = match variable.role {
            Role::Time => (
                r#"causality="independent" variability="continuous""#.to_owned(),
                Some("time, in the model's time unit (its independent variable if it declares one)".to_owned()),
            ),
            Role::Parameter(index) => (
                format!(r#"causality="parameter" variability="tunable" start="{}""#, number(start.parameters[index])),
                doc_of(documentation, &variable.name),
            ),
            Role::Input(index) => (
                format!(r#"causality="input" variability="continuous" start="{}""#, number(start.inputs[index])),
                doc_of(documentation, &variable.name),
            ),
            Role::State(index) if dependent(index) => (
                calculated_output(),
                Some(format!(
                    "{}, solved from the constraints",
                    if index < nq {
                        format!("generalized coordinate {}", state_names[index])
                    } else {
                        format!("the rate of {}", M::coordinate_names()[index - nq])
                    }
                )),
            ),
            Role::State(index) => (
                format!(
                    r#"causality="output" variability="continuous" initial="exact" start="{}""#,
                    number(start.state[index])
                ),
                if index < nq {
                    doc_of(documentation, &variable.name).or_else(|| Some("generalized coordinate".to_owned()))
                } else {
                    Some(format!("the rate of {}", M::coordinate_names()[index - nq]))
                },
            ),
            Role::Derivative(index) => (
                format!(
                    r#"causality="local" variability="continuous" initial="calculated" derivative="{}""#,
                    1 + M::parameter_names().len() + M::input_names().len() + index
                ),
                Some(format!("the time derivative of {}", state_names[index])),
            ),
            Role::KineticEnergy => (calculated_output(), Some("kinetic energy T".to_owned())),
            Role::PotentialEnergy => (calculated_output(), Some("potential energy V".to_owned())),
            Role::Output(_) => (calculated_output(), doc_of(documentation, &variable.name)),
            Role::Multiplier(index) => (
                calculated_output(),
                Some(format!(
                    "the multiplier of constraint {} (M q'' = f + C^T lambda){}",
                    M::multiplier_names()[index],
                    doc_of(documentation, &variable.name).map(|doc| format!(": {doc}")).unwrap_or_default()
                )),
            ),
        };
        let description = description.map(|text| format!(r#" description="{}""#, escaped(&text))).unwrap_or_default();
        let _ = writeln!(xml, r#"    <Float64 name="{name}" valueReference="{reference}" {attributes}{description}/>"#);
    }
    let _ = writeln!(xml, "  </ModelVariables>");
    let _ = writeln!(xml, "  <ModelStructure>");
    let outputs = variables.iter().enumerate().filter(|(_, variable)| {
        matches!(
            variable.role,
            Role::State(_) | Role::KineticEnergy | Role::PotentialEnergy | Role::Output(_) | Role::Multiplier(_)
        )
    });
    for (reference, _) in outputs.clone() {
        let _ = writeln!(xml, r#"    <Output valueReference="{reference}"/>"#);
    }
    let derivatives = variables.iter().enumerate().filter(|(_, variable)| matches!(variable.role, Role::Derivative(_)));
    for (reference, _) in derivatives.clone() {
        let _ = writeln!(xml, r#"    <ContinuousStateDerivative valueReference="{reference}"/>"#);
    }
    // Outputs computed at initialisation, and the derivatives (Model Exchange), in value
    // reference order.
    for (reference, variable) in variables.iter().enumerate() {
        let known = match variable.role {
            Role::Time | Role::Parameter(_) | Role::Input(_) => true,
            Role::State(index) => !dependent(index),
            _ => false,
        };
        if !known {
            let _ = writeln!(xml, r#"    <InitialUnknown valueReference="{reference}"/>"#);
        }
    }
    let _ = writeln!(xml, "  </ModelStructure>");
    let _ = writeln!(xml, "</fmiModelDescription>");
    Ok(xml)
}

fn calculated_output() -> String {
    r#"causality="output" variability="continuous" initial="calculated""#.to_owned()
}
