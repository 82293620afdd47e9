//! Building blocks for models in an orbiting reference frame, for [`crate::ModelBuilder`]: the
//! inertial velocity of points given in the rotating frame, the gravity-gradient potential of
//! point masses and rigid bodies to second order in their size, and the Kepler orbit to first
//! order in the eccentricity.
//!
//! The frame `O x y z` has its origin at the system's mass centre on the orbit: `x` radially
//! outward (the local vertical), `y` along-track, `z` the orbit normal; it turns at `Ω = ν̇` about
//! `z`. Vectors are `[x, y, z]` components in that frame.
//!
//! ```
//! use lagrange_syntax::{orbital, Expr, ModelBuilder};
//! // A dumbbell of two masses m at ±l along a rod at angle θ from the local vertical.
//! let mut builder = ModelBuilder::new("Dumbbell", "Two point masses on a rigid rod in a circular orbit.");
//! let theta = builder.coordinate("theta", "Pitch angle from the local vertical, rad.");
//! let (m, l, n) = (builder.parameter("m", "Mass, kg."), builder.parameter("l", "Half length, m."), builder.parameter("n", "Orbit rate, rad/s."));
//! let mut kinetic = Vec::new();
//! let mut potential = Vec::new();
//! for sign in [1, -1] {
//!     let position = orbital::planar_position(Expr::from(sign) * l.clone(), theta.value());
//!     let velocity = orbital::planar_position_rate(Expr::from(sign) * l.clone(), theta.value(), theta.rate());
//!     kinetic.push(orbital::point_kinetic_energy(&m, &orbital::inertial_velocity(&position, &velocity, &n)));
//!     potential.push(orbital::gravity_gradient_point(&n.clone().powi(2), &m, &position));
//! }
//! builder.kinetic(Expr::sum(kinetic));
//! builder.potential(Expr::sum(potential));
//! assert!(builder.build().is_ok());
//! ```

use crate::Expr;

/// A 3-vector of expressions, frame components.
pub type Vector = [Expr; 3];

/// A 3×3 matrix of expressions, frame components.
pub type Tensor = [[Expr; 3]; 3];

fn half() -> Expr {
    Expr::from(1) / Expr::from(2)
}

/// `length · (cos φ, sin φ, 0)`: a point at `length` along a line at angle `φ` from `x`.
pub fn planar_position(length: Expr, angle: Expr) -> Vector {
    [length.clone() * angle.clone().cos(), length * angle.sin(), Expr::zero()]
}

/// The frame-relative rate of [`planar_position`] for a constant length.
pub fn planar_position_rate(length: Expr, angle: Expr, angle_rate: Expr) -> Vector {
    [-(length.clone() * angle.clone().sin() * angle_rate.clone()), length * angle.cos() * angle_rate, Expr::zero()]
}

/// Componentwise sum.
pub fn add(left: &Vector, right: &Vector) -> Vector {
    [left[0].clone() + right[0].clone(), left[1].clone() + right[1].clone(), left[2].clone() + right[2].clone()]
}

/// `factor · vector`.
pub fn scale(factor: &Expr, vector: &Vector) -> Vector {
    [factor.clone() * vector[0].clone(), factor.clone() * vector[1].clone(), factor.clone() * vector[2].clone()]
}

/// `left · right`.
pub fn dot(left: &Vector, right: &Vector) -> Expr {
    Expr::sum((0..3).map(|i| left[i].clone() * right[i].clone()).collect::<Vec<_>>())
}

/// The inertial velocity `ρ̇ + Ω z × ρ` of a point at frame position `ρ` moving at frame rate
/// `ρ̇`, the frame turning at `frame_rate` about `z`.
pub fn inertial_velocity(position: &Vector, velocity: &Vector, frame_rate: &Expr) -> Vector {
    [
        velocity[0].clone() - frame_rate.clone() * position[1].clone(),
        velocity[1].clone() + frame_rate.clone() * position[0].clone(),
        velocity[2].clone(),
    ]
}

/// `½ m |v|²`.
pub fn point_kinetic_energy(mass: &Expr, velocity: &Vector) -> Expr {
    half() * mass.clone() * dot(velocity, velocity)
}

/// `½ ω · I ω` of a rigid body whose inertia tensor (about its mass centre) is `inertia` and whose
/// absolute angular velocity is `angular_velocity`, both in one frame.
pub fn rotational_kinetic_energy(inertia: &Tensor, angular_velocity: &Vector) -> Expr {
    let terms: Vec<Expr> = (0..3)
        .flat_map(|i| (0..3).map(move |j| (i, j)))
        .map(|(i, j)| inertia[i][j].clone() * angular_velocity[i].clone() * angular_velocity[j].clone())
        .collect();
    half() * Expr::sum(terms)
}

/// The gravity-gradient potential of a point mass `m` at `ρ` from the orbiting mass centre, to
/// second order in `|ρ|/R`: `(μ/2R³) m (|ρ|² − 3x²)`, with `tidal = μ/R³`. (The first-order term
/// cancels over a system about its mass centre.)
pub fn gravity_gradient_point(tidal: &Expr, mass: &Expr, position: &Vector) -> Expr {
    half() * tidal.clone() * mass.clone() * (dot(position, position) - Expr::from(3) * position[0].clone().powi(2))
}

/// The same for a rigid body of mass `m` at `ρ` with second-moment tensor `J = ∫ r rᵀ dm` about
/// its own mass centre (frame components): the point term plus `(μ/2R³)(tr J − 3 J_xx)`
/// (MacCullagh's formula).
pub fn gravity_gradient_body(tidal: &Expr, mass: &Expr, position: &Vector, second_moment: &Tensor) -> Expr {
    let trace = second_moment[0][0].clone() + second_moment[1][1].clone() + second_moment[2][2].clone();
    gravity_gradient_point(tidal, mass, position)
        + half() * tidal.clone() * (trace - Expr::from(3) * second_moment[0][0].clone())
}

/// The second-moment tensor `J = ½ tr(I) 1 − I` of a body with principal moments of inertia
/// `roll` (about its along-track axis), `pitch` (about the orbit normal) and `yaw` (about its
/// vertical axis), its vertical axis turned by `angle` from `x` about `z`.
pub fn planar_second_moments(roll: &Expr, pitch: &Expr, yaw: &Expr, angle: &Expr) -> Tensor {
    // Principal second moments: along the vertical axis (A + B − C)/2, along-track (C + B − A)/2,
    // normal (A + C − B)/2.
    let vertical = half() * (roll.clone() + pitch.clone() - yaw.clone());
    let along = half() * (yaw.clone() + pitch.clone() - roll.clone());
    let normal = half() * (roll.clone() + yaw.clone() - pitch.clone());
    let (cos, sin) = (angle.clone().cos(), angle.clone().sin());
    let xx = vertical.clone() * cos.clone().powi(2) + along.clone() * sin.clone().powi(2);
    let yy = vertical.clone() * sin.clone().powi(2) + along.clone() * cos.clone().powi(2);
    let xy = (vertical - along) * sin * cos;
    [[xx, xy.clone(), Expr::zero()], [xy, yy, Expr::zero()], [Expr::zero(), Expr::zero(), normal]]
}

/// A Kepler orbit to first order in the eccentricity `e`, as functions of the true anomaly `ν`
/// (`ν = 0` at perigee) with mean motion `n0`: `(ν̇, μ/R³) = (n0(1 + 2e cos ν), n0²(1 + 3e cos ν))`.
pub fn kepler_first_order(mean_motion: &Expr, eccentricity: &Expr, true_anomaly: &Expr) -> (Expr, Expr) {
    let cosine = true_anomaly.clone().cos();
    let rate = mean_motion.clone() * (Expr::from(1) + Expr::from(2) * eccentricity.clone() * cosine.clone());
    let tidal = mean_motion.clone().powi(2) * (Expr::from(1) + Expr::from(3) * eccentricity.clone() * cosine);
    (rate, tidal)
}

/// A Kepler orbit of any eccentricity `0 ≤ e < 1`, exactly, as functions of the true anomaly
/// `ν` with mean motion `n0`: `ν̇ = n0 (1 + e cos ν)² / (1 − e²)^{3/2}` and
/// `μ/R³ = n0² (1 + e cos ν)³ / (1 − e²)³` (with `R = a (1 − e²)/(1 + e cos ν)`, `μ = n0² a³`).
pub fn kepler_exact(mean_motion: &Expr, eccentricity: &Expr, true_anomaly: &Expr) -> (Expr, Expr) {
    let factor = Expr::from(1) + eccentricity.clone() * true_anomaly.clone().cos();
    let one_minus_e_squared = Expr::from(1) - eccentricity.clone().powi(2);
    let rate =
        mean_motion.clone() * factor.clone().powi(2) / one_minus_e_squared.clone().pow(Expr::from(3) / Expr::from(2));
    let tidal = mean_motion.clone().powi(2) * factor.powi(3) / one_minus_e_squared.powi(3);
    (rate, tidal)
}
