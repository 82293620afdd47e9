//! First integrals of the elastic satellite, evaluated from the 18-state `(p, ṗ, ω, θ, θ̇, ψ)`
//! with exact 1-2-3 kinematics for both ψ and θ (§2–§5 of `shared/reference/robe-kane-model.md`).
//!
//! - [`energy`] `E = T + V_e + V_G1`: constant for the exact equations when `GM = 0`.
//! - [`angular_momentum`] `H` about the mass centre `P*`, on the orbital frame's `n1, n2, n3`:
//!   with `GM = 0` the vector is constant in the inertial frame, so on `O` it is constant when
//!   `Ω = 0`, and otherwise it turns about `n3` (`|H|` and `H·n3` are constant).
//! - [`jacobi_integral`] `h = T2 − T0 + V_e + V_G1`: constant on a circular orbit (constant `R`
//!   and `Ω`) for equations that derive from `V_G1`.
//!
//! Nothing here is shared with [`super::Reference`].

pub use crate::numerics::{angle_rates_123, rotation_123};
use lagrange_runtime::nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

use super::{Orbit, RobeKaneParameters, State};

/// `I = diag(A, B, C)`.
fn inertia(parameters: &RobeKaneParameters) -> Matrix3<f64> {
    Matrix3::from_diagonal(&Vector3::new(parameters.a, parameters.b, parameters.c))
}

/// `ρ = P0→P1 = (p1, L + p2, p3)` on `a0, b0, c0`.
fn separation(parameters: &RobeKaneParameters, state: &State) -> Vector3<f64> {
    Vector3::new(state.p[0], parameters.l + state.p[1], state.p[2])
}

/// The rates the kinetic energy is a quadratic form of: `ω` (on `a0`), `ṗ` and `θ̇`.
#[derive(Clone, Copy, Debug)]
struct Rates {
    omega: Vector3<f64>,
    p_dot: Vector3<f64>,
    theta_dot: [f64; 3],
}

/// The three momenta of the kinetic energy: `ρ̇ = ṗ + ω×ρ` (the inertial rate of ρ, on `a0`),
/// `ω` and `ω1 = C(θ)ᵀω + E(θ)θ̇` (on `a1`).
fn velocities(parameters: &RobeKaneParameters, state: &State, rates: &Rates) -> (Vector3<f64>, Vector3<f64>) {
    let rho = separation(parameters, state);
    let rho_dot = rates.p_dot + rates.omega.cross(&rho);
    let omega1 = rotation_123(state.theta).transpose() * rates.omega + angle_rates_123(state.theta, rates.theta_dot);
    (rho_dot, omega1)
}

/// `T = m|ρ̇|²/4 + ½ωᵀIω + ½ω1ᵀIω1` at these rates (§3).
fn kinetic_energy_at(parameters: &RobeKaneParameters, state: &State, rates: &Rates) -> f64 {
    let i = inertia(parameters);
    let (rho_dot, omega1) = velocities(parameters, state, rates);
    parameters.m * rho_dot.norm_squared() / 4.0
        + 0.5 * rates.omega.dot(&(i * rates.omega))
        + 0.5 * omega1.dot(&(i * omega1))
}

/// The kinetic energy relative to the mass centre's orbital motion (§3):
/// `T = m|ρ̇|²/4 + ½ωᵀIω + ½ω1ᵀIω1` with `ρ̇ = ṗ + ω×ρ` and the exact `ω1 = C(θ)ᵀω + E(θ)θ̇`.
pub fn kinetic_energy(parameters: &RobeKaneParameters, y: &[f64; 18]) -> f64 {
    let state = State::from_vector(y);
    let rates =
        Rates { omega: Vector3::from(state.omega), p_dot: Vector3::from(state.p_dot), theta_dot: state.theta_dot };
    kinetic_energy_at(parameters, &state, &rates)
}

/// `V_e = ½xᵀSx`, `x = (p, θ)` (§3).
pub fn elastic_energy(parameters: &RobeKaneParameters, y: &[f64; 18]) -> f64 {
    let state = State::from_vector(y);
    let x = Vector6::new(state.p[0], state.p[1], state.p[2], state.theta[0], state.theta[1], state.theta[2]);
    let stiffness = Matrix6::from_fn(|i, j| parameters.s[i][j]);
    0.5 * x.dot(&(stiffness * x))
}

/// The gravity potential `V_G1` of §5, first order in `L/R` (0 when `GM = 0`):
/// `V_G1 = −(GMm/4R³)(3(n1·ρ)² − ρ·ρ) + Σ_i (3GM/2R³)[(1 − 5 n1·e_i) n1·I_i·n1 + 2 n1·I_i·e_i]`
/// with `e1 = −e0 = ρ/(2R)`, and `I_1` turned by the exact `C(θ)`.
pub fn gravity_potential(parameters: &RobeKaneParameters, orbit: &Orbit, y: &[f64; 18]) -> f64 {
    if parameters.gm == 0.0 {
        return 0.0;
    }
    let state = State::from_vector(y);
    let RobeKaneParameters { m, gm, .. } = *parameters;
    let r = orbit.radius;
    let g = gm / r.powi(3);
    let i = inertia(parameters);
    let rho = separation(parameters, &state);
    // n1 on a0: the first row of C(ψ).
    let n1 = rotation_123(state.psi).row(0).transpose();
    let pair = -(g * m / 4.0) * (3.0 * n1.dot(&rho).powi(2) - rho.dot(&rho));
    // Body 0, on a0: e0 = −ρ/(2R).
    let e0 = -rho / (2.0 * r);
    let body0 = (1.0 - 5.0 * n1.dot(&e0)) * n1.dot(&(i * n1)) + 2.0 * n1.dot(&(i * e0));
    // Body 1, on a1: e1 = ρ/(2R), both vectors turned by C(θ)ᵀ.
    let to_a1 = rotation_123(state.theta).transpose();
    let (n1_on_a1, e1_on_a1) = (to_a1 * n1, to_a1 * (rho / (2.0 * r)));
    let body1 =
        (1.0 - 5.0 * n1_on_a1.dot(&e1_on_a1)) * n1_on_a1.dot(&(i * n1_on_a1)) + 2.0 * n1_on_a1.dot(&(i * e1_on_a1));
    pair + 1.5 * g * (body0 + body1)
}

/// The energy `E = T + V_e + V_G1` (`V_G1` only where `GM > 0`).
pub fn energy(parameters: &RobeKaneParameters, orbit: &Orbit, y: &[f64; 18]) -> f64 {
    kinetic_energy(parameters, y) + elastic_energy(parameters, y) + gravity_potential(parameters, orbit, y)
}

/// The angular momentum about `P*` relative to the inertial frame, on the orbital frame's
/// `n1, n2, n3`.
///
/// The bodies' mass centres are at `r1 = −r0 = ρ/2` from `P*`, with inertial velocities `±ρ̇/2`,
/// so their orbital moments are `2 · m (ρ/2)×(ρ̇/2) = (m/2) ρ×ρ̇`; their spins are `Iω` (on `a0`)
/// and `Iω1` (on `a1`, so `C(θ)Iω1` on `a0`). The sum on `a0` is turned onto `O` by `C(ψ)`:
/// `H = C(ψ)[(m/2)ρ×ρ̇ + Iω + C(θ)Iω1]`.
pub fn angular_momentum(parameters: &RobeKaneParameters, y: &[f64; 18]) -> Vector3<f64> {
    let state = State::from_vector(y);
    let i = inertia(parameters);
    let rates =
        Rates { omega: Vector3::from(state.omega), p_dot: Vector3::from(state.p_dot), theta_dot: state.theta_dot };
    let rho = separation(parameters, &state);
    let (rho_dot, omega1) = velocities(parameters, &state, &rates);
    let on_a0 = (parameters.m / 2.0) * rho.cross(&rho_dot) + i * rates.omega + rotation_123(state.theta) * (i * omega1);
    rotation_123(state.psi) * on_a0
}

/// The parts of the kinetic energy by powers of the rates relative to the orbital frame `O`.
///
/// The relative rates are `(ψ̇, ṗ, θ̇)`; `ψ̇` enters only through `ω_rel = ω − Ω n3 = J(ψ)ψ̇`,
/// linear in `ψ̇`, so `(ω_rel, ṗ, θ̇)` serve as the rates. `T` is a quadratic form `T(v)` of
/// `v = (ω, ṗ, θ̇)` (both `ρ̇` and `ω1` are linear in `v`), and `v = v_rel + v_Ω` with
/// `v_rel = (ω_rel, ṗ, θ̇)` and `v_Ω = (Ω n3, 0, 0)`. Hence, exactly:
/// `T2 = T(v_rel)` (quadratic in the relative rates), `T0 = T(v_Ω)` (free of them), and
/// `T1 = T − T2 − T0` (linear in them).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KineticParts {
    /// `T2`, quadratic in the relative rates.
    pub t2: f64,
    /// `T1`, linear in the relative rates.
    pub t1: f64,
    /// `T0`, free of the relative rates.
    pub t0: f64,
}

/// [`KineticParts`] at `y`, for the orbital frame's rate `orbit.omega`.
pub fn kinetic_parts(parameters: &RobeKaneParameters, orbit: &Orbit, y: &[f64; 18]) -> KineticParts {
    let state = State::from_vector(y);
    // n3 on a0: the third row of C(ψ) ((2.7)).
    let n3 = rotation_123(state.psi).row(2).transpose();
    let frame = orbit.omega * n3;
    let relative = Rates {
        omega: Vector3::from(state.omega) - frame,
        p_dot: Vector3::from(state.p_dot),
        theta_dot: state.theta_dot,
    };
    let carried = Rates { omega: frame, p_dot: Vector3::zeros(), theta_dot: [0.0; 3] };
    let t2 = kinetic_energy_at(parameters, &state, &relative);
    let t0 = kinetic_energy_at(parameters, &state, &carried);
    KineticParts { t2, t1: kinetic_energy(parameters, y) - t2 - t0, t0 }
}

/// The Jacobi integral `h = T2 − T0 + V_e + V_G1` for the orbital frame rotating at the constant
/// `orbit.omega` (see [`KineticParts`] for the split). It is constant on a circular orbit for
/// equations derived from `T`, `V_e` and `V_G1`.
pub fn jacobi_integral(parameters: &RobeKaneParameters, orbit: &Orbit, y: &[f64; 18]) -> f64 {
    let parts = kinetic_parts(parameters, orbit, y);
    parts.t2 - parts.t0 + elastic_energy(parameters, y) + gravity_potential(parameters, orbit, y)
}
