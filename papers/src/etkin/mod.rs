//! The pitch-plane report of Etkin's articulated gravity-oriented satellite (UTIAS, ca. 1962):
//! the modes of the body with two hinged, damped stabilizer rods (the paper's Table I and
//! Figs. 3.2–3.3) and the steady response to orbit ellipticity (Figs. 3.4–3.5).
//!
//! Everything is written against `lagrange_runtime::model::Model` (its forcing and factors through
//! [`forcing`] and [`characteristic_factors`]), so the same report runs on [`Reference`], an independent hand
//! implementation of `shared/reference/etkin-model.md` §5–§11 (the oracle of the tests), and on
//! the type `cargo xtask generate` derives from the energies ([`Satellite`],
//! `lagrange_models::EtkinSatellite`), whose struct is also the parameters by name.
//!
//! Section numbers (§) are those of the reference document. Coordinates are `(θ, α, β)`, all
//! angles positive about the orbit normal (§2); the independent variable is the true anomaly ν,
//! so roots are per radian of ν and one orbit is 2π radians (§6). The paper's two computational
//! conventions (§10) are applied by the report, on top of the model: see [`Convention`].

mod analysis;
pub mod output;
mod plot;
mod reference;
mod study;
#[cfg(test)]
mod tests;

pub use analysis::*;
pub use plot::*;
pub use reference::Reference;
pub use study::*;

use std::f64::consts::{LN_2, TAU};

use crate::numerics::analysis;
use anyhow::{bail, ensure, Context, Result};
use lagrange_runtime::model::Model;
use lagrange_runtime::nalgebra::Vector3;
use serde::Serialize;

/// The satellite's parameters by name (reference §1, §5): the generated struct's fields, which
/// the oracle shares.
pub use lagrange_models::EtkinSatellite as Satellite;

/// The parameters that reproduce Table I (reference §9): lengths in units of `a`, masses in
/// units of `m_b`, `ℓ = b`, `m_α = 0.005 (b/a) m_b`, a centroidal slender-rod `B_α = m_α ℓ²/3`,
/// `B_b = 0.6 m_b a²`, `A_b = C_b` (both 0.6), `n0 = 1`, the hinge friction `c = r n0 B_b` for
/// the damping parameter `r`, and `e = 0` (the linear equations are for the circular orbit and
/// the forcing is per unit `e`).
pub fn table_i(b_over_a: f64, r: f64) -> Satellite {
    let (a, m_b, n0, b_b) = (1.0, 1.0, 1.0, 0.6);
    let ell = b_over_a * a;
    let m_rod = 0.005 * b_over_a * m_b;
    Satellite {
        m_b,
        a_b: b_b,
        b_b,
        c_b: b_b,
        m_rod,
        b_rod: m_rod * ell * ell / 3.0,
        a,
        ell,
        c: r * n0 * b_b,
        n0,
        e: 0.0,
    }
}

/// The Table I values of `b/a` (reference §9).
pub const TABLE_I_B_OVER_A: [f64; 12] = [1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 4.5, 5.0, 6.0, 8.0, 11.0];

/// The Table I values of the damping parameter `r = 0.2 n`, n = 0, 1/4, …, 5 (reference §9, §13.6).
pub const TABLE_I_R: [f64; 9] = [0.0, 0.05, 0.1, 0.15, 0.2, 0.4, 0.6, 0.8, 1.0];

/// Which numbers the report computes: the consistent model, or the paper's (§10).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, clap::ValueEnum)]
pub enum Convention {
    /// The consistent derivation: the model's own coefficients and matrices, and the exact
    /// half-amplitude time `ln 2/(2πσ)` orbits.
    Consistent,
    /// The conventions behind the paper's printed numbers (§10): `I2` evaluated with
    /// `m_α/m_b` instead of `m_α/m` (the model's `M`, `C`, `K` rebuilt in §5's form with that
    /// `I2`), and the half-amplitude time `0.110/σ` orbits.
    Paper,
}

impl Convention {
    /// Both conventions.
    pub const ALL: [Convention; 2] = [Convention::Consistent, Convention::Paper];

    /// The convention's name on the command line and in the report files.
    pub fn name(self) -> &'static str {
        match self {
            Convention::Consistent => "consistent",
            Convention::Paper => "paper",
        }
    }

    /// `κ` in `t_½ = κ/σ` orbits: `ln 2/(2π)` = 0.110318 (exact), or the paper's rounded 0.110.
    pub fn half_amplitude_constant(self) -> f64 {
        match self {
            Convention::Consistent => LN_2 / TAU,
            Convention::Paper => 0.110,
        }
    }

    /// The formula for `I2/B_b` the convention uses.
    pub fn i2_formula(self) -> &'static str {
        match self {
            Convention::Consistent => "the model's: (B_alpha + m_alpha*ell^2*(1 - m_alpha/m))/B_b, m = m_b + 2*m_alpha",
            Convention::Paper => "(B_alpha + m_alpha*ell^2*(1 - m_alpha/m_b))/B_b (reference §10.1; I3 keeps m)",
        }
    }

    /// The formula for the orbits to half amplitude.
    pub fn half_amplitude_formula(self) -> &'static str {
        match self {
            Convention::Consistent => "ln2/(2*pi*sigma)",
            Convention::Paper => "0.110/sigma (reference §10.2)",
        }
    }

    /// The coefficients `[I, I1, I2, I3, I4, r]` of this convention, from the model's: the
    /// paper's convention replaces `I2` by `(B_α + m_α ℓ² (1 − m_α/m_b))/B_b` (§10.1).
    pub fn coefficients(self, model_coefficients: [f64; 6], parameters: &Satellite) -> [f64; 6] {
        match self {
            Convention::Consistent => model_coefficients,
            Convention::Paper => {
                let p = parameters;
                let mut coefficients = model_coefficients;
                coefficients[2] = (p.b_rod + p.m_rod * p.ell * p.ell * (1.0 - p.m_rod / p.m_b)) / p.b_b;
                coefficients
            }
        }
    }
}

/// The two families of modes (§7).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Family {
    /// The "staggering" mode: `θ = 0`, `β = −α`; the quadratic factor.
    Symmetric,
    /// The two modes with `α = β`, coupled to the body pitch; the quartic factor.
    Antisymmetric,
}

impl Family {
    /// Both families, in report order.
    pub const ALL: [Family; 2] = [Family::Symmetric, Family::Antisymmetric];

    /// The family's name in the report files.
    pub fn name(self) -> &'static str {
        match self {
            Family::Symmetric => "symmetric",
            Family::Antisymmetric => "antisymmetric",
        }
    }
}

/// The satellite's pitch-plane model is a [`Model`] whose coordinates are `(θ, α, β)`, whose
/// coefficients are `i, i1, i2, i3, i4, r` (Etkin's `I, I1 … I4` divided by `B_b`, and
/// `r = c/(n0 B_b)`) and whose analysed equations are `M q'' + C q' + K q
/// = e (f_cos cos ν + f_sin sin ν)` in the true anomaly ν, divided by `n0² B_b` (§5–§6). This is
/// its forcing per unit `e`, `(f_cos, f_sin)` ([`Model::small_parameter_forcing`]).
///
/// # Errors
///
/// When the model has no small parameter or not three coordinates.
pub fn forcing<M: Model>(model: &M) -> Result<(Vector3<f64>, Vector3<f64>)> {
    let (cosine, sine) = model
        .kind()
        .analysis()
        .unwrap_or_default()
        .small_parameter_forcing
        .with_context(|| format!("`{}` has no small parameter", M::model_name()))?;
    ensure!(
        cosine.len() == 3 && sine.len() == 3,
        "`{}` is not a pitch-plane model of three coordinates",
        M::model_name()
    );
    Ok((Vector3::from_column_slice(cosine.as_slice()), Vector3::from_column_slice(sine.as_slice())))
}

/// The factors of its characteristic polynomial ([`Model::characteristic_factors`]), ascending
/// powers: the quadratic of the symmetric mode and the quartic of the antisymmetric modes.
///
/// # Errors
///
/// When the model's polynomial does not factor so.
pub fn characteristic_factors<M: Model>(model: &M) -> Result<([f64; 3], [f64; 5])> {
    match analysis(model).characteristic_factors.as_slice() {
        [quadratic, quartic] => Ok((
            quadratic.as_slice().try_into().context("the first factor is not a quadratic")?,
            quartic.as_slice().try_into().context("the second factor is not a quartic")?,
        )),
        factors => bail!(
            "the characteristic polynomial of `{}` has {} factors, not a quadratic and a quartic",
            M::model_name(),
            factors.len()
        ),
    }
}
