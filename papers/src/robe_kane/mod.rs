//! Robe & Kane's elastic satellite (Int. J. Solids Structures 3, 1967): two identical rigid
//! bodies joined by a massless linear-elastic connector, with large attitude motion and small
//! deformation, about a mass centre on a prescribed Kepler orbit.
//!
//! Everything numeric is written against the runtime's [`SpeedState`]`<18, 3>`, the right-hand
//! side `dy/dt` of the 18-state `y = (p, ṗ, ω, θ, θ̇, ψ)` in dimensional time with the orbit
//! `(Ω, R, Ṙ)` as its inputs, so the same code runs on the types `cargo xtask generate` derives
//! from the energies ([`RobeKaneParameters::model`] sets their parameters by name) and on
//! [`ReferenceModel`]: [`Reference`], an independent hand implementation of the corrected
//! normalized equations (2.87)–(2.98) of `shared/reference/robe-kane-model.md` (the oracle of the
//! tests), with its parameters.
//!
//! - [`invariants`]: the energy, the angular momentum about the mass centre and the Jacobi
//!   integral, evaluated from the 18-state.
//! - [`output`]: the `robe_kane` binary's cases-in, derivatives-out JSON.
//! - [`station`]: a spinning, slightly deformed space station integrated over several orbits.
//!
//! Section numbers (§) are those of the reference document, equation numbers (2.xx) the paper's.

pub mod invariants;
pub mod output;
mod reference;
pub mod station;
#[cfg(test)]
mod tests;

pub use reference::{Reference, ReferenceModel};

use anyhow::{ensure, Result};
use lagrange_runtime::model::{from_named_values, Model};
use lagrange_runtime::nalgebra::SVector;
use lagrange_runtime::traits::SpeedState;
use serde::Deserialize;

/// The number of entries of the state `y = (p, ṗ, ω, θ, θ̇, ψ)` (§1).
pub const STATE_LENGTH: usize = 18;

/// The physical parameters (§1), in any consistent units.
///
/// It reads a vectors file's `params` object (keys `m`, `A`, `B`, `C`, `L`, `GM`, `S`; others are
/// ignored).
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
pub struct RobeKaneParameters {
    /// The mass of each body, `m`.
    pub m: f64,
    /// The principal moment of inertia `A` of each body about its mass centre, along `a0` (`a1`).
    #[serde(rename = "A")]
    pub a: f64,
    /// The principal moment `B`, along `b0` (`b1`), the connector's direction.
    #[serde(rename = "B")]
    pub b: f64,
    /// The principal moment `C`, along `c0` (`c1`).
    #[serde(rename = "C")]
    pub c: f64,
    /// The undeformed distance `L` between the mass centres, `P0→P1 = L b0`.
    #[serde(rename = "L")]
    pub l: f64,
    /// The Earth's gravitational parameter `GM` (0 for no gravity).
    #[serde(rename = "GM")]
    pub gm: f64,
    /// The connector's 6×6 stiffness matrix `S`, symmetric: `[F1; T1] = −S x`, `x = (p, θ)` (§4).
    #[serde(rename = "S")]
    pub s: [[f64; 6]; 6],
}

/// The prescribed orbit of the system mass centre at one instant (§1).
///
/// It reads a vectors file's `orbit` object (keys `R`, `Omega`, `Rdot`; others are ignored).
/// The rate of `Ω` is not an input: it is `Ω̇ = −2ṘΩ/R` (Kepler).
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
pub struct Orbit {
    /// The distance `R` of the mass centre from the Earth's centre.
    #[serde(rename = "R")]
    pub radius: f64,
    /// The orbital frame's angular rate `Ω` about the orbit normal `n3`.
    #[serde(rename = "Omega")]
    pub omega: f64,
    /// `Ṙ`; 0 when absent.
    #[serde(rename = "Rdot", default)]
    pub radius_rate: f64,
}

impl Orbit {
    /// The circular orbit of radius `radius` about `gm`: `Ω = √(GM/R³)`, `Ṙ = 0`.
    pub fn circular(gm: f64, radius: f64) -> Orbit {
        Orbit { radius, omega: (gm / radius.powi(3)).sqrt(), radius_rate: 0.0 }
    }

    /// `Ω̇ = −2ṘΩ/R`.
    pub fn omega_rate(&self) -> f64 {
        -2.0 * self.radius_rate * self.omega / self.radius
    }

    /// The models' inputs `(Ω, R, Ṙ)` (`omega_orbit`, `radius`, `radius_rate`).
    pub fn inputs(&self) -> SVector<f64, 3> {
        SVector::from([self.omega, self.radius, self.radius_rate])
    }
}

/// The gravity of a model (§5, §6.4).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, clap::ValueEnum)]
pub enum Gravity {
    /// The paper's force system (2.42)–(2.43), with its measure numbers (2.63)–(2.65).
    Paper,
    /// The potential `V_G1` of §5, of the same order in `L/R`.
    Potential,
}

impl Gravity {
    /// Both, in report order.
    pub const ALL: [Gravity; 2] = [Gravity::Paper, Gravity::Potential];

    /// The name on the command line: `paper` or `potential`.
    pub fn name(self) -> &'static str {
        match self {
            Gravity::Paper => "paper",
            Gravity::Potential => "potential",
        }
    }
}

impl RobeKaneParameters {
    /// A generated model of the family (`RobeKanePaperGravity`, `RobeKanePotentialGravity`,
    /// `RobeKaneExact`) with these parameters, set by name (`s12` is `S[1][2]`).
    ///
    /// # Errors
    ///
    /// When S is not symmetric (the energy `V_e = ½xᵀSx` holds for a symmetric S only, §4), or
    /// when the model has a parameter the paper does not.
    pub fn model<M: Model>(&self) -> Result<M> {
        let s = &self.s;
        let largest = s.iter().flatten().fold(0.0f64, |largest, entry| largest.max(entry.abs()));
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
        let stiffness: Vec<(String, f64)> =
            (0..6).flat_map(|i| (i..6).map(move |j| (format!("s{}{}", i + 1, j + 1), s[i][j]))).collect();
        let named = [("m", self.m), ("a", self.a), ("b", self.b), ("c", self.c), ("l", self.l), ("gm", self.gm)];
        let values = named.into_iter().chain(stiffness.iter().map(|(name, value)| (name.as_str(), *value)));
        Ok(from_named_values(values)?)
    }
}

/// The derivative `dy/dt` of `model` at `state` in the orbit `orbit`, in the layout of the state
/// `(p, ṗ, ω, θ, θ̇, ψ)` (§1): so the result is `(ṗ, p̈, ω̇, θ̇, θ̈, ψ̇)`.
///
/// # Errors
///
/// When the equations cannot be evaluated there, e.g. at the kinematic singularity
/// `cos ψ2 = 0` of the 1-2-3 angles, or when an input is not finite.
pub fn derivative(model: &impl SpeedState<18, 3>, orbit: &Orbit, state: &[f64; 18]) -> Result<[f64; 18]> {
    Ok(model.speed_state_rhs(0.0, &SVector::from(*state), &orbit.inputs())?.into())
}

/// The parts of a state, named (§1); the default is all zeros.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct State {
    /// `p`: the displacement of `P1` from its undeformed place, on `a0, b0, c0`.
    pub p: [f64; 3],
    /// `ṗ`, on `a0, b0, c0`.
    pub p_dot: [f64; 3],
    /// `ω`: the inertial angular velocity of `R0`, on `a0, b0, c0`.
    pub omega: [f64; 3],
    /// `θ`: the 1-2-3 attitude of `R1` relative to `R0`.
    pub theta: [f64; 3],
    /// `θ̇`.
    pub theta_dot: [f64; 3],
    /// `ψ`: the 1-2-3 attitude of `R0` relative to the orbital frame `O`.
    pub psi: [f64; 3],
}

impl State {
    /// The named parts of `y`.
    pub fn from_vector(y: &[f64; 18]) -> State {
        let part = |start: usize| [y[start], y[start + 1], y[start + 2]];
        State { p: part(0), p_dot: part(3), omega: part(6), theta: part(9), theta_dot: part(12), psi: part(15) }
    }

    /// `y`.
    pub fn to_vector(&self) -> [f64; 18] {
        let mut y = [0.0; 18];
        for (index, part) in [self.p, self.p_dot, self.omega, self.theta, self.theta_dot, self.psi].iter().enumerate() {
            y[3 * index..3 * index + 3].copy_from_slice(part);
        }
        y
    }
}
