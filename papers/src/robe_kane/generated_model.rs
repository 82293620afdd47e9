//! The generated models (`cargo xtask generate` from `models/src/robe_kane.rs`) behind
//! [`RobeKaneModel`], through the runtime's traits: the parameters set by name, the orbit the
//! inputs `(Ω, R, Ṙ)`, and the derivative the model's [`SpeedState`] in the paper's layout.

use std::marker::PhantomData;

use anyhow::{ensure, Context, Result};
use lagrange_runtime::nalgebra::SVector;
use lagrange_runtime::{Model, SpeedState};

use super::{Orbit, RobeKaneModel, RobeKaneParameters};

/// A generated Robe & Kane model (`RobeKanePaperGravity`, `RobeKanePotentialGravity`,
/// `RobeKaneExact`) as a [`RobeKaneModel`].
pub struct Generated<M>(PhantomData<M>);

impl<M> Default for Generated<M> {
    fn default() -> Self {
        Generated(PhantomData)
    }
}

impl<M: Model + SpeedState<18, 3>> Generated<M> {
    /// The generated struct for these parameters, set by name (`s12` is `S[1][2]`).
    pub fn model(parameters: &RobeKaneParameters) -> Result<M> {
        // The energy formulation holds for a symmetric S only (`V_e = ½xᵀSx`, reference §4).
        let s = &parameters.s;
        let largest = s
            .iter()
            .flatten()
            .fold(0.0f64, |largest, entry| largest.max(entry.abs()));
        for i in 0..6 {
            for j in 0..i {
                ensure!(
                    (s[i][j] - s[j][i]).abs() <= 1e-12 * largest,
                    "the stiffness matrix S must be symmetric: S[{i}][{j}] = {} but S[{j}][{i}] = {}",
                    s[i][j],
                    s[j][i]
                );
            }
        }
        let value = |name: &str| -> Option<f64> {
            let named = [
                ("m", parameters.m),
                ("a", parameters.a),
                ("b", parameters.b),
                ("c", parameters.c),
                ("l", parameters.l),
                ("gm", parameters.gm),
            ];
            if let Some((_, value)) = named.iter().find(|(known, _)| *known == name) {
                return Some(*value);
            }
            let digits = name.strip_prefix('s')?.as_bytes();
            match digits {
                [row @ b'1'..=b'6', column @ b'1'..=b'6'] => {
                    Some(s[usize::from(row - b'1')][usize::from(column - b'1')])
                }
                _ => None,
            }
        };
        let values = M::parameter_names()
            .iter()
            .map(|name| {
                value(name).with_context(|| {
                    format!(
                        "`{}` has a parameter `{name}` the paper does not",
                        M::model_name()
                    )
                })
            })
            .collect::<Result<Vec<f64>>>()?;
        Ok(M::from_parameter_values(&values)?)
    }
}

impl<M: Model + SpeedState<18, 3>> RobeKaneModel for Generated<M> {
    fn derivative(
        &self,
        parameters: &RobeKaneParameters,
        orbit: &Orbit,
        state: &[f64; 18],
    ) -> Result<[f64; 18]> {
        let model = Self::model(parameters)?;
        let inputs = SVector::from([orbit.omega, orbit.radius, orbit.radius_rate]);
        Ok(model
            .speed_state_rhs(0.0, &SVector::from(*state), &inputs)?
            .into())
    }
}
