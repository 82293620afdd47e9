//! The `robe_kane` binary's logic: `robe_kane --gravity paper|potential --cases FILE` reads cases
//! in the format of `robe-kane-vectors.json` and prints `{"cases": [{"name": …, "derivative":
//! [18 numbers]}]}`, each derivative computed by the generated model of that gravity.

use anyhow::{ensure, Context, Result};
use serde::{Deserialize, Serialize};

use lagrange_models::{RobeKanePaperGravity, RobeKanePotentialGravity};
use lagrange_runtime::traits::SpeedState;

use super::{derivative, Gravity, Orbit, RobeKaneParameters};

/// One case of a cases file: what a model needs (other keys are ignored).
#[derive(Clone, Debug, PartialEq, Deserialize)]
pub struct Case {
    /// The case's name.
    pub name: String,
    /// The physical parameters.
    pub params: RobeKaneParameters,
    /// The orbit at the instant.
    pub orbit: Orbit,
    /// The state `(p, ṗ, ω, θ, θ̇, ψ)`.
    pub state_vector: [f64; 18],
}

/// A cases file.
#[derive(Clone, Debug, PartialEq, Deserialize)]
pub struct CasesFile {
    /// The cases, in order.
    pub cases: Vec<Case>,
}

/// One case's result.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CaseDerivative {
    /// The case's name.
    pub name: String,
    /// `dy/dt`, dimensional time, in the layout of the state.
    pub derivative: [f64; 18],
}

/// What `robe_kane` prints.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Derivatives {
    /// One result per case, in the file's order.
    pub cases: Vec<CaseDerivative>,
}

/// The cases of a cases file's text.
///
/// # Errors
///
/// When the text is not a cases file.
pub fn parse_cases(text: &str) -> Result<Vec<Case>> {
    let file: CasesFile = serde_json::from_str(text).context("not a cases file (robe-kane-vectors.json format)")?;
    Ok(file.cases)
}

/// The derivative of every case by the model `model_of` gives for its parameters.
///
/// # Errors
///
/// When the model fails on a case, or gives a derivative that is not finite (JSON has no
/// infinity).
pub fn derivatives<M: SpeedState<18, 3>>(
    model_of: impl Fn(&RobeKaneParameters) -> Result<M>,
    cases: &[Case],
) -> Result<Derivatives> {
    let cases = cases
        .iter()
        .map(|case| {
            let derivative = model_of(&case.params)
                .and_then(|model| derivative(&model, &case.orbit, &case.state_vector))
                .with_context(|| format!("case `{}`", case.name))?;
            ensure!(
                derivative.iter().all(|value| value.is_finite()),
                "case `{}`: the derivative is not finite: {derivative:?}",
                case.name
            );
            Ok(CaseDerivative { name: case.name.clone(), derivative })
        })
        .collect::<Result<_>>()?;
    Ok(Derivatives { cases })
}

/// The command line of `robe_kane`.
#[derive(clap::Parser)]
#[command(name = "robe_kane", about = "The derivatives dy/dt of Robe & Kane's elastic satellite")]
struct Arguments {
    /// The gravity of the model.
    #[arg(long, value_enum)]
    gravity: Gravity,
    /// The cases, in the format of `robe-kane-vectors.json`.
    #[arg(long, value_name = "FILE")]
    cases: String,
}

/// Runs `robe_kane` with these arguments (without the program name): the text to print on
/// stdout, one line of JSON.
///
/// # Errors
///
/// On a bad command line, an unreadable or malformed file, or a failing case.
pub fn run(arguments: impl IntoIterator<Item = String>) -> Result<String> {
    let program = std::iter::once("robe_kane".to_owned());
    let Arguments { gravity, cases } = <Arguments as clap::Parser>::try_parse_from(program.chain(arguments))?;
    let text = std::fs::read_to_string(&cases).with_context(|| format!("cannot read `{cases}`"))?;
    let parsed = parse_cases(&text).with_context(|| format!("`{cases}`"))?;
    // Both are linearised in the deformation only; see `models/src/robe_kane.rs`.
    let result = match gravity {
        Gravity::Paper => derivatives(RobeKaneParameters::model::<RobeKanePaperGravity>, &parsed),
        Gravity::Potential => derivatives(RobeKaneParameters::model::<RobeKanePotentialGravity>, &parsed),
    }?;
    serde_json::to_string(&result).context("serialising the derivatives")
}
