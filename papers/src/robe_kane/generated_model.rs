//! The generated models (`cargo xtask generate` from `models/src/robe_kane.rs`) behind
//! [`RobeKaneModel`]: the parameters become the generated struct, the orbit its inputs
//! `(Ω, R, Ṙ)`, and the derivative is its `speed_state_rhs` in the paper's layout.

use anyhow::{ensure, Result};
use lagrange_models::{RobeKaneExact, RobeKanePaperGravity, RobeKanePotentialGravity};
use lagrange_runtime::nalgebra::SVector;

use super::{Orbit, RobeKaneModel, RobeKaneParameters};

/// `RobeKanePaperGravity`: first order in the deformation, the paper's gravity force system.
#[derive(Clone, Copy, Debug, Default)]
pub struct GeneratedPaperGravity;

/// `RobeKanePotentialGravity`: first order in the deformation, the consistent potential V_G1.
#[derive(Clone, Copy, Debug, Default)]
pub struct GeneratedPotentialGravity;

/// `RobeKaneExact`: exact in the deformation, the potential V_G1.
#[derive(Clone, Copy, Debug, Default)]
pub struct GeneratedExact;

/// The energy formulation holds for a symmetric S only (`V_e = ½xᵀSx`, reference §4).
fn check_symmetric(parameters: &RobeKaneParameters) -> Result<()> {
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
    Ok(())
}

macro_rules! generated {
    ($wrapper:ident, $ty:ident) => {
        impl $wrapper {
            /// The generated struct for these parameters.
            pub fn model(parameters: &RobeKaneParameters) -> Result<$ty> {
                check_symmetric(parameters)?;
                let (p, s) = (parameters, &parameters.s);
                Ok($ty {
                    m: p.m,
                    a: p.a,
                    b: p.b,
                    c: p.c,
                    l: p.l,
                    gm: p.gm,
                    s11: s[0][0],
                    s12: s[0][1],
                    s13: s[0][2],
                    s14: s[0][3],
                    s15: s[0][4],
                    s16: s[0][5],
                    s22: s[1][1],
                    s23: s[1][2],
                    s24: s[1][3],
                    s25: s[1][4],
                    s26: s[1][5],
                    s33: s[2][2],
                    s34: s[2][3],
                    s35: s[2][4],
                    s36: s[2][5],
                    s44: s[3][3],
                    s45: s[3][4],
                    s46: s[3][5],
                    s55: s[4][4],
                    s56: s[4][5],
                    s66: s[5][5],
                })
            }
        }

        impl RobeKaneModel for $wrapper {
            fn derivative(
                &self,
                parameters: &RobeKaneParameters,
                orbit: &Orbit,
                state: &[f64; 18],
            ) -> Result<[f64; 18]> {
                let model = Self::model(parameters)?;
                let inputs = SVector::from([orbit.omega, orbit.radius, orbit.radius_rate]);
                let derivative = model.speed_state_rhs(0.0, &SVector::from(*state), &inputs)?;
                Ok(derivative.into())
            }
        }
    };
}

generated!(GeneratedPaperGravity, RobeKanePaperGravity);
generated!(GeneratedPotentialGravity, RobeKanePotentialGravity);
generated!(GeneratedExact, RobeKaneExact);
