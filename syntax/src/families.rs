//! Families of models built with [`ModelBuilder`], for any size.

use crate::{Expr, Model, ModelBuilder};

/// The planar n-link pendulum chain: point masses `m_i` on massless links of length `l_i`,
/// absolute angles `theta_i` from the downward vertical, gravity `g`, and viscous joint
/// damping `c_i` on the relative joint rates through a Rayleigh function. Joint `i` joins link
/// `i - 1` (the support for `i = 1`) to link `i`, and carries the input torque `torque_i`.
/// The operating point is the hanging equilibrium.
///
/// Returns the builder's error for `n = 0`.
pub fn pendulum_chain(n: usize) -> Result<Model, crate::BuildError> {
    let mut builder = ModelBuilder::new(&format!("PendulumChain{n}"), &format!("A planar {n}-link pendulum chain of point masses, with viscous joint damping and joint torques."));
    let angles: Vec<_> = (1..=n).map(|i| builder.coordinate(&format!("theta{i}"), &format!("Absolute angle of link {i} from the downward vertical, rad."))).collect();
    let g = builder.parameter("g", "Gravitational acceleration, m/s².");
    let masses: Vec<Expr> = (1..=n).map(|i| builder.parameter(&format!("m{i}"), &format!("Point mass at the end of link {i}, kg."))).collect();
    let lengths: Vec<Expr> = (1..=n).map(|i| builder.parameter(&format!("l{i}"), &format!("Length of link {i}, m."))).collect();
    let dampers: Vec<Expr> = (1..=n).map(|i| builder.parameter(&format!("c{i}"), &format!("Viscous damping of joint {i}, N·m·s/rad."))).collect();
    let torques: Vec<Expr> = (1..=n).map(|i| builder.input(&format!("torque{i}"), &format!("Torque at joint {i}, applied to link {i} and reacted on link {}, N·m.", i - 1))).collect();
    let half = || Expr::from(1) / Expr::from(2);
    let (mut x, mut y, mut x_dot, mut y_dot) = (Expr::zero(), Expr::zero(), Expr::zero(), Expr::zero());
    let (mut kinetic, mut potential, mut dissipation) = (Vec::new(), Vec::new(), Vec::new());
    for i in 0..n {
        let angle = angles[i].value();
        x = x + lengths[i].clone() * angle.clone().sin();
        y = y - lengths[i].clone() * angle.clone().cos();
        x_dot = x_dot + lengths[i].clone() * angle.clone().cos() * angles[i].rate();
        y_dot = y_dot + lengths[i].clone() * angle.sin() * angles[i].rate();
        kinetic.push(half() * masses[i].clone() * (x_dot.clone().powi(2) + y_dot.clone().powi(2)));
        potential.push(masses[i].clone() * g.clone() * y.clone());
        let relative_rate = if i == 0 { angles[0].rate() } else { angles[i].rate() - angles[i - 1].rate() };
        dissipation.push(half() * dampers[i].clone() * relative_rate.powi(2));
    }
    let _ = x;
    builder.kinetic(Expr::sum(kinetic));
    builder.potential(Expr::sum(potential));
    builder.dissipation(Expr::sum(dissipation));
    // The virtual work of joint torques: torque_i δ(theta_i − theta_{i−1}).
    for i in 0..n {
        let reaction = if i + 1 < n { torques[i + 1].clone() } else { Expr::zero() };
        builder.force(angles[i], torques[i].clone() - reaction);
    }
    builder.build()
}

/// Etkin's articulated gravity-oriented satellite in the orbit plane ("Attitude stability of
/// articulated gravity-oriented satellites, Part I", UTIAS, restated in
/// `shared/reference/etkin-model.md`): a body (m_b; roll, pitch, yaw inertias A_b, B_b, C_b) with
/// two identical rods hinged on its vertical axis at ±a from its mass centre (rod mass m_rod,
/// mass centre at ell from the hinge, centroidal inertia B_rod, slender), hinge friction c, the
/// system mass centre on a Kepler orbit of mean motion n0 and small eccentricity e.
///
/// T is the inertial kinetic energy in the orbiting frame, V the gravity-gradient potential to
/// second order in the satellite's size; the true anomaly ν is the independent variable; the
/// linearisation is first order in the state and in e jointly, so ellipticity is a forcing.
pub fn etkin_satellite() -> Result<Model, crate::BuildError> {
    use crate::orbital::{add, gravity_gradient_body, inertial_velocity, kepler_first_order, planar_position, planar_position_rate, planar_second_moments, point_kinetic_energy, scale};
    let mut builder = ModelBuilder::new("EtkinSatellite", "Etkin's articulated gravity-oriented satellite: a body and two hinged, damped rods, pitching in an eccentric orbit (independent variable: the true anomaly).");
    let theta = builder.coordinate("theta", "Body pitch from the local vertical, positive about the orbit normal, rad.");
    let alpha = builder.coordinate("alpha", "Upper rod angle relative to the body, rad.");
    let beta = builder.coordinate("beta", "Lower rod angle relative to the body, rad.");
    let m_b = builder.parameter("m_b", "Body mass.");
    let a_b = builder.parameter("a_b", "Body moment of inertia about its along-track (roll) axis.");
    let b_b = builder.parameter("b_b", "Body moment of inertia about the orbit normal (pitch).");
    let c_b = builder.parameter("c_b", "Body moment of inertia about its vertical (yaw) axis.");
    let m_rod = builder.parameter("m_rod", "Mass of one rod.");
    let b_rod = builder.parameter("b_rod", "Pitch moment of inertia of one rod about its own mass centre.");
    let a = builder.parameter("a", "Distance of each hinge from the body mass centre.");
    let ell = builder.parameter("ell", "Distance of a rod's mass centre from its hinge.");
    let c = builder.parameter("c", "Hinge friction: couple per unit relative angular rate.");
    let n0 = builder.parameter("n0", "Mean motion of the orbit, rad per unit time.");
    let e = builder.parameter("e", "Orbit eccentricity (small).");
    let nu = builder.independent_variable("nu", "True anomaly, rad (0 at perigee).");
    let (nu_rate, tidal) = kepler_first_order(&n0, &e, &nu);
    builder.independent_rate(nu_rate.clone());
    let nu_rate = builder.define("nu_rate", "Orbit rate ν̇ to first order in e.", nu_rate);
    let tidal = builder.define("tidal", "μ/R³ to first order in e.", tidal);
    let total_mass = builder.define("total_mass", "m = m_b + 2 m_rod.", m_b.clone() + Expr::from(2) * m_rod.clone());

    let (upper_angle, lower_angle) = (theta.value() + alpha.value(), theta.value() + beta.value());
    let (upper_rate, lower_rate) = (theta.rate() + alpha.rate(), theta.rate() + beta.rate());
    let one = || Expr::from(1);
    let minus_one = || Expr::from(-1);
    // Mass-centre positions in the orbiting frame (reference §3): the body's from Σ m_i ρ_i = 0.
    let offset = -(m_rod.clone() * ell.clone() / total_mass.clone());
    let rod_difference = add(&planar_position(one(), upper_angle.clone()), &scale(&minus_one(), &planar_position(one(), lower_angle.clone())));
    let rod_difference_rate = add(&planar_position_rate(one(), upper_angle.clone(), upper_rate.clone()), &scale(&minus_one(), &planar_position_rate(one(), lower_angle.clone(), lower_rate.clone())));
    let body = scale(&offset, &rod_difference);
    let body_rate = scale(&offset, &rod_difference_rate);
    let upper = add(&add(&body, &planar_position(a.clone(), theta.value())), &planar_position(ell.clone(), upper_angle.clone()));
    let upper_velocity = add(&add(&body_rate, &planar_position_rate(a.clone(), theta.value(), theta.rate())), &planar_position_rate(ell.clone(), upper_angle.clone(), upper_rate.clone()));
    let lower = add(&add(&body, &planar_position(-a.clone(), theta.value())), &planar_position(-ell.clone(), lower_angle.clone()));
    let lower_velocity = add(&add(&body_rate, &planar_position_rate(-a, theta.value(), theta.rate())), &planar_position_rate(-ell, lower_angle.clone(), lower_rate.clone()));

    let half = || Expr::from(1) / Expr::from(2);
    let kinetic = Expr::sum([
        point_kinetic_energy(&m_b, &inertial_velocity(&body, &body_rate, &nu_rate)),
        point_kinetic_energy(&m_rod, &inertial_velocity(&upper, &upper_velocity, &nu_rate)),
        point_kinetic_energy(&m_rod, &inertial_velocity(&lower, &lower_velocity, &nu_rate)),
        half() * b_b.clone() * (nu_rate.clone() + theta.rate()).powi(2),
        half() * b_rod.clone() * (nu_rate.clone() + upper_rate).powi(2),
        half() * b_rod.clone() * (nu_rate + lower_rate).powi(2),
    ]);
    // A slender rod: roll and pitch inertias B_rod, none about its own axis.
    let potential = Expr::sum([
        gravity_gradient_body(&tidal, &m_b, &body, &planar_second_moments(&a_b, &b_b, &c_b, &theta.value())),
        gravity_gradient_body(&tidal, &m_rod, &upper, &planar_second_moments(&b_rod, &b_rod, &Expr::zero(), &upper_angle)),
        gravity_gradient_body(&tidal, &m_rod, &lower, &planar_second_moments(&b_rod, &b_rod, &Expr::zero(), &lower_angle)),
    ]);
    builder.kinetic(kinetic);
    builder.potential(potential);
    builder.dissipation(half() * c * (alpha.rate().powi(2) + beta.rate().powi(2)));
    builder.small_parameter(&e);
    // Etkin divides by n0² B_b; ν is already the time variable.
    builder.nondimensional(Expr::from(1), n0.powi(2) * b_b);
    use crate::Matrix::{Damping, Mass, Stiffness};
    let mass = |builder: &ModelBuilder, row, column| builder.entry(Mass, row, column);
    let value = mass(&builder, theta, theta);
    builder.coefficient("i", "Etkin's I: the total pitch inertia about the system mass centre, over B_b.", value);
    let value = mass(&builder, theta, alpha);
    builder.coefficient("i1", "Etkin's I1, over B_b.", value);
    let value = mass(&builder, alpha, alpha);
    builder.coefficient("i2", "Etkin's I2, over B_b.", value);
    let value = mass(&builder, alpha, beta);
    builder.coefficient("i3", "Etkin's I3, over B_b.", value);
    let value = builder.entry(Stiffness, theta, theta) / Expr::from(3);
    builder.coefficient("i4", "Etkin's I4 = A − C_b (its pitch stiffness is 3 I4), over B_b.", value);
    let value = builder.entry(Damping, alpha, alpha);
    builder.coefficient("r", "Etkin's hinge damping r = c/(n0 B_b).", value);
    builder.build()
}

/// A single rigid body pitching in a circular orbit of rate n0 (principal inertias: roll A,
/// pitch B, yaw C): the classical libration ω = n0 √(3(A − C)/B).
pub fn rigid_pitch_satellite() -> Result<Model, crate::BuildError> {
    use crate::orbital::{gravity_gradient_body, planar_second_moments};
    let mut builder = ModelBuilder::new("RigidPitchSatellite", "A rigid satellite pitching in a circular orbit under the gravity gradient.");
    let theta = builder.coordinate("theta", "Pitch from the local vertical, rad.");
    let roll = builder.parameter("roll_inertia", "Moment of inertia about the along-track axis (A).");
    let pitch = builder.parameter("pitch_inertia", "Moment of inertia about the orbit normal (B).");
    let yaw = builder.parameter("yaw_inertia", "Moment of inertia about the vertical axis (C).");
    let mass = builder.parameter("mass", "Mass.");
    let n0 = builder.parameter("n0", "Orbit rate.");
    let origin = [Expr::zero(), Expr::zero(), Expr::zero()];
    builder.kinetic(Expr::from(1) / Expr::from(2) * pitch.clone() * (n0.clone() + theta.rate()).powi(2));
    builder.potential(gravity_gradient_body(&n0.powi(2), &mass, &origin, &planar_second_moments(&roll, &pitch, &yaw, &theta.value())));
    builder.build()
}

/// The models built in code that `cargo xtask generate` writes for this workspace.
pub fn workspace_models() -> Vec<Model> {
    // n = 3 is the size the toolkit's own tests use; benchmarks build any n.
    [pendulum_chain(3), etkin_satellite(), rigid_pitch_satellite()].into_iter().flatten().collect()
}
