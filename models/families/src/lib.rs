//! Families of models built with [`ModelBuilder`], for any size.

use lagrange_syntax::{Expr, Model, ModelBuilder, StateEntry, Symbol};

/// The planar n-link pendulum chain: point masses `m_i` on massless links of length `l_i`,
/// absolute angles `theta_i` from the downward vertical, gravity `g`, and viscous joint
/// damping `c_i` on the relative joint rates through a Rayleigh function. Joint `i` joins link
/// `i - 1` (the support for `i = 1`) to link `i`, and carries the input torque `torque_i`.
/// The operating point is the hanging equilibrium.
///
/// Returns the builder's error for `n = 0`.
pub fn pendulum_chain(n: usize) -> Result<Model, lagrange_syntax::BuildError> {
    let mut builder = ModelBuilder::new(&format!("PendulumChain{n}"), &format!("A planar {n}-link pendulum chain of point masses, with viscous joint damping and joint torques."));
    let angles: Vec<_> = (1..=n)
        .map(|i| {
            builder.coordinate(
                &format!("theta{i}"),
                &format!("Absolute angle of link {i} from the downward vertical, rad."),
            )
        })
        .collect();
    let g = builder.parameter("g", "Gravitational acceleration, m/s².");
    let masses: Vec<Expr> = (1..=n)
        .map(|i| {
            builder.parameter(
                &format!("m{i}"),
                &format!("Point mass at the end of link {i}, kg."),
            )
        })
        .collect();
    let lengths: Vec<Expr> = (1..=n)
        .map(|i| builder.parameter(&format!("l{i}"), &format!("Length of link {i}, m.")))
        .collect();
    let dampers: Vec<Expr> = (1..=n)
        .map(|i| {
            builder.parameter(
                &format!("c{i}"),
                &format!("Viscous damping of joint {i}, N·m·s/rad."),
            )
        })
        .collect();
    let torques: Vec<Expr> = (1..=n)
        .map(|i| {
            builder.input(
                &format!("torque{i}"),
                &format!(
                    "Torque at joint {i}, applied to link {i} and reacted on link {}, N·m.",
                    i - 1
                ),
            )
        })
        .collect();
    let half = || Expr::from(1) / Expr::from(2);
    let (mut x, mut y, mut x_dot, mut y_dot) =
        (Expr::zero(), Expr::zero(), Expr::zero(), Expr::zero());
    let (mut kinetic, mut potential, mut dissipation) = (Vec::new(), Vec::new(), Vec::new());
    for i in 0..n {
        let angle = angles[i].value();
        x = x + lengths[i].clone() * angle.clone().sin();
        y = y - lengths[i].clone() * angle.clone().cos();
        x_dot = x_dot + lengths[i].clone() * angle.clone().cos() * angles[i].rate();
        y_dot = y_dot + lengths[i].clone() * angle.sin() * angles[i].rate();
        kinetic.push(half() * masses[i].clone() * (x_dot.clone().powi(2) + y_dot.clone().powi(2)));
        potential.push(masses[i].clone() * g.clone() * y.clone());
        let relative_rate = if i == 0 {
            angles[0].rate()
        } else {
            angles[i].rate() - angles[i - 1].rate()
        };
        dissipation.push(half() * dampers[i].clone() * relative_rate.powi(2));
    }
    let _ = x;
    builder.kinetic(Expr::sum(kinetic));
    builder.potential(Expr::sum(potential));
    builder.dissipation(Expr::sum(dissipation));
    // The virtual work of joint torques: torque_i δ(theta_i − theta_{i−1}).
    for i in 0..n {
        let reaction = if i + 1 < n {
            torques[i + 1].clone()
        } else {
            Expr::zero()
        };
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
pub fn etkin_satellite() -> Result<Model, lagrange_syntax::BuildError> {
    etkin_satellite_in(EtkinOrbit::FirstOrder)
}

/// The orbit of [`etkin_satellite_in`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EtkinOrbit {
    /// Kepler's orbit to first order in e, e a small parameter (the paper's; `EtkinSatellite`).
    FirstOrder,
    /// Kepler's orbit exactly for any e < 1, the linearisation periodic in ν with period 2π
    /// (`EtkinSatelliteEccentric`, for a Floquet analysis).
    Exact,
}

/// Etkin's articulated satellite in the given orbit: [`etkin_satellite`] for the paper's first
/// order in e (with its groups and coefficients), or the exact orbit with periodic coefficients.
pub fn etkin_satellite_in(orbit: EtkinOrbit) -> Result<Model, lagrange_syntax::BuildError> {
    use lagrange_syntax::orbital::{
        add, gravity_gradient_body, inertial_velocity, kepler_exact, kepler_first_order,
        planar_position, planar_position_rate, planar_second_moments, point_kinetic_energy, scale,
    };
    let mut builder = match orbit {
        EtkinOrbit::FirstOrder => ModelBuilder::new("EtkinSatellite", "Etkin's articulated gravity-oriented satellite: a body and two hinged, damped rods, pitching in an eccentric orbit (independent variable: the true anomaly)."),
        EtkinOrbit::Exact => ModelBuilder::new("EtkinSatelliteEccentric", "Etkin's articulated gravity-oriented satellite in a Kepler orbit of any eccentricity below 1, exactly: linearised about the local vertical, its coefficients are periodic in the true anomaly (period 2π), and the orbit forces the pitch."),
    };
    let theta = builder.coordinate(
        "theta",
        "Body pitch from the local vertical, positive about the orbit normal, rad.",
    );
    let alpha = builder.coordinate("alpha", "Upper rod angle relative to the body, rad.");
    let beta = builder.coordinate("beta", "Lower rod angle relative to the body, rad.");
    let m_b = builder.parameter("m_b", "Body mass.");
    let a_b = builder.parameter(
        "a_b",
        "Body moment of inertia about its along-track (roll) axis.",
    );
    let b_b = builder.parameter(
        "b_b",
        "Body moment of inertia about the orbit normal (pitch).",
    );
    let c_b = builder.parameter(
        "c_b",
        "Body moment of inertia about its vertical (yaw) axis.",
    );
    let m_rod = builder.parameter("m_rod", "Mass of one rod.");
    let b_rod = builder.parameter(
        "b_rod",
        "Pitch moment of inertia of one rod about its own mass centre.",
    );
    let a = builder.parameter("a", "Distance of each hinge from the body mass centre.");
    let ell = builder.parameter("ell", "Distance of a rod's mass centre from its hinge.");
    let c = builder.parameter(
        "c",
        "Hinge friction: couple per unit relative angular rate.",
    );
    let n0 = builder.parameter("n0", "Mean motion of the orbit, rad per unit time.");
    let e = builder.parameter(
        "e",
        if orbit == EtkinOrbit::Exact {
            "Orbit eccentricity, below 1."
        } else {
            "Orbit eccentricity (small)."
        },
    );
    let nu = builder.independent_variable("nu", "True anomaly, rad (0 at perigee).");
    let ((nu_rate, tidal), order) = match orbit {
        EtkinOrbit::FirstOrder => (kepler_first_order(&n0, &e, &nu), "to first order in e"),
        EtkinOrbit::Exact => (kepler_exact(&n0, &e, &nu), "exactly"),
    };
    builder.independent_rate(nu_rate.clone());
    let nu_rate = builder.define("nu_rate", &format!("Orbit rate ν̇ {order}."), nu_rate);
    let tidal = builder.define("tidal", &format!("μ/R³ {order}."), tidal);
    let total_mass = builder.define(
        "total_mass",
        "m = m_b + 2 m_rod.",
        m_b.clone() + Expr::from(2) * m_rod.clone(),
    );

    let (upper_angle, lower_angle) = (theta.value() + alpha.value(), theta.value() + beta.value());
    let (upper_rate, lower_rate) = (theta.rate() + alpha.rate(), theta.rate() + beta.rate());
    let one = || Expr::from(1);
    let minus_one = || Expr::from(-1);
    // Mass-centre positions in the orbiting frame (reference §3): the body's from Σ m_i ρ_i = 0.
    let offset = -(m_rod.clone() * ell.clone() / total_mass.clone());
    let rod_difference = add(
        &planar_position(one(), upper_angle.clone()),
        &scale(&minus_one(), &planar_position(one(), lower_angle.clone())),
    );
    let rod_difference_rate = add(
        &planar_position_rate(one(), upper_angle.clone(), upper_rate.clone()),
        &scale(
            &minus_one(),
            &planar_position_rate(one(), lower_angle.clone(), lower_rate.clone()),
        ),
    );
    let body = scale(&offset, &rod_difference);
    let body_rate = scale(&offset, &rod_difference_rate);
    let upper = add(
        &add(&body, &planar_position(a.clone(), theta.value())),
        &planar_position(ell.clone(), upper_angle.clone()),
    );
    let upper_velocity = add(
        &add(
            &body_rate,
            &planar_position_rate(a.clone(), theta.value(), theta.rate()),
        ),
        &planar_position_rate(ell.clone(), upper_angle.clone(), upper_rate.clone()),
    );
    let lower = add(
        &add(&body, &planar_position(-a.clone(), theta.value())),
        &planar_position(-ell.clone(), lower_angle.clone()),
    );
    let lower_velocity = add(
        &add(
            &body_rate,
            &planar_position_rate(-a, theta.value(), theta.rate()),
        ),
        &planar_position_rate(-ell, lower_angle.clone(), lower_rate.clone()),
    );

    let half = || Expr::from(1) / Expr::from(2);
    let kinetic = Expr::sum([
        point_kinetic_energy(&m_b, &inertial_velocity(&body, &body_rate, &nu_rate)),
        point_kinetic_energy(
            &m_rod,
            &inertial_velocity(&upper, &upper_velocity, &nu_rate),
        ),
        point_kinetic_energy(
            &m_rod,
            &inertial_velocity(&lower, &lower_velocity, &nu_rate),
        ),
        half() * b_b.clone() * (nu_rate.clone() + theta.rate()).powi(2),
        half() * b_rod.clone() * (nu_rate.clone() + upper_rate).powi(2),
        half() * b_rod.clone() * (nu_rate + lower_rate).powi(2),
    ]);
    // A slender rod: roll and pitch inertias B_rod, none about its own axis.
    let potential = Expr::sum([
        gravity_gradient_body(
            &tidal,
            &m_b,
            &body,
            &planar_second_moments(&a_b, &b_b, &c_b, &theta.value()),
        ),
        gravity_gradient_body(
            &tidal,
            &m_rod,
            &upper,
            &planar_second_moments(&b_rod, &b_rod, &Expr::zero(), &upper_angle),
        ),
        gravity_gradient_body(
            &tidal,
            &m_rod,
            &lower,
            &planar_second_moments(&b_rod, &b_rod, &Expr::zero(), &lower_angle),
        ),
    ]);
    builder.kinetic(kinetic);
    builder.potential(potential);
    builder.dissipation(half() * c * (alpha.rate().powi(2) + beta.rate().powi(2)));
    if orbit == EtkinOrbit::Exact {
        builder.period(Expr::from(2) * Expr::symbol(Symbol::Pi));
        return builder.build();
    }
    builder.small_parameter(&e);
    // Etkin divides by n0² B_b; ν is already the time variable.
    builder.nondimensional(Expr::from(1), n0.powi(2) * b_b);
    use lagrange_syntax::Matrix::{Damping, Mass, Stiffness};
    let mass = |builder: &ModelBuilder, row, column| builder.entry(Mass, row, column);
    let value = mass(&builder, theta, theta);
    builder.coefficient(
        "i",
        "Etkin's I: the total pitch inertia about the system mass centre, over B_b.",
        value,
    );
    let value = mass(&builder, theta, alpha);
    builder.coefficient("i1", "Etkin's I1, over B_b.", value);
    let value = mass(&builder, alpha, alpha);
    builder.coefficient("i2", "Etkin's I2, over B_b.", value);
    let value = mass(&builder, alpha, beta);
    builder.coefficient("i3", "Etkin's I3, over B_b.", value);
    let value = builder.entry(Stiffness, theta, theta) / Expr::from(3);
    builder.coefficient(
        "i4",
        "Etkin's I4 = A − C_b (its pitch stiffness is 3 I4), over B_b.",
        value,
    );
    let value = builder.entry(Damping, alpha, alpha);
    builder.coefficient("r", "Etkin's hinge damping r = c/(n0 B_b).", value);
    builder.build()
}

/// A single rigid body pitching in a circular orbit of rate n0 (principal inertias: roll A,
/// pitch B, yaw C): the classical libration ω = n0 √(3(A − C)/B).
pub fn rigid_pitch_satellite() -> Result<Model, lagrange_syntax::BuildError> {
    use lagrange_syntax::orbital::{gravity_gradient_body, planar_second_moments};
    let mut builder = ModelBuilder::new(
        "RigidPitchSatellite",
        "A rigid satellite pitching in a circular orbit under the gravity gradient.",
    );
    let theta = builder.coordinate("theta", "Pitch from the local vertical, rad.");
    let roll = builder.parameter(
        "roll_inertia",
        "Moment of inertia about the along-track axis (A).",
    );
    let pitch = builder.parameter(
        "pitch_inertia",
        "Moment of inertia about the orbit normal (B).",
    );
    let yaw = builder.parameter(
        "yaw_inertia",
        "Moment of inertia about the vertical axis (C).",
    );
    let mass = builder.parameter("mass", "Mass.");
    let n0 = builder.parameter("n0", "Orbit rate.");
    let origin = [Expr::zero(), Expr::zero(), Expr::zero()];
    builder.kinetic(
        Expr::from(1) / Expr::from(2) * pitch.clone() * (n0.clone() + theta.rate()).powi(2),
    );
    builder.potential(gravity_gradient_body(
        &n0.powi(2),
        &mass,
        &origin,
        &planar_second_moments(&roll, &pitch, &yaw, &theta.value()),
    ));
    builder.build()
}

/// The models built in code that `cargo lagrange generate` writes for this workspace.
pub fn workspace_models() -> Vec<Model> {
    // n = 3 is the size the toolkit's own tests use; benchmarks build any n.
    // The paper-gravity variant is written in the model language (`models/src/robe_kane.rs`).
    let robe_kane = [RobeKaneGravity::Potential, RobeKaneGravity::Exact].map(robe_kane_satellite);
    // n = 12 is large enough that the emitted bodies are split into part functions, so that path
    // is generated, compiled and tested in the workspace too.
    [
        pendulum_chain(3),
        pendulum_chain(12),
        etkin_satellite(),
        etkin_satellite_in(EtkinOrbit::Exact),
        rigid_pitch_satellite(),
    ]
    .into_iter()
    .chain(robe_kane)
    .flatten()
    .collect()
}

/// How gravity enters [`robe_kane_satellite`], and to what order in the deformation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RobeKaneGravity {
    /// The paper's force system (2.42)–(2.43) as generalized forces (through the power of the
    /// forces and torques); first order in the deformation. `RobeKanePaperGravity`.
    Paper,
    /// The consistent potential of the same order in L/R (`robe-kane-model.md` §5, V_G1); first
    /// order in the deformation. `RobeKanePotentialGravity`.
    Potential,
    /// The same potential, exact in the deformation (for first integrals). `RobeKaneExact`.
    Exact,
}

/// Robe and Kane's elastic satellite ("Dynamics of an elastic satellite — I", 1967; restated in
/// `shared/reference/robe-kane-model.md`): two identical rigid bodies R0, R1 (mass m, principal
/// moments A, B, C) joined by a massless elastic connector with a symmetric 6×6 stiffness matrix
/// S (`V_e = ½ xᵀ S x`, x = (p, θ)), the system mass centre on a prescribed Kepler orbit (inputs
/// R, Ω, Ṙ), gravity of a point-mass planet to first order in L/R.
///
/// Coordinates: p (displacement of P1 from its undeformed place L b0, on a0), θ (R1 relative to
/// R0, body-fixed 1-2-3, exact), ψ (R0 relative to the orbital frame, body-fixed 1-2-3). The
/// generalized speeds w = ω, the inertial angular velocity of R0 on a0, replace ψ̇; the state is
/// the paper's (p, ṗ, w, θ, θ̇, ψ).
pub fn robe_kane_satellite(gravity: RobeKaneGravity) -> Result<Model, lagrange_syntax::BuildError> {
    use lagrange_syntax::space::{self, Axis, XYZ};
    let (name, docs) = match gravity {
        RobeKaneGravity::Paper => ("RobeKanePaperGravity", "Robe and Kane's elastic satellite, first order in the deformation, with the paper's gravity force system (2.42)–(2.43)."),
        RobeKaneGravity::Potential => ("RobeKanePotentialGravity", "Robe and Kane's elastic satellite, first order in the deformation, with the gravity potential of the same order in L/R."),
        RobeKaneGravity::Exact => ("RobeKaneExact", "Robe and Kane's elastic satellite, exact in the deformation, with the gravity potential to first order in L/R."),
    };
    let mut builder = ModelBuilder::new(name, docs);
    let p = [1, 2, 3].map(|i| {
        builder.coordinate(
            &format!("p{i}"),
            &format!("Displacement of P1 from its undeformed place, on a0 axis {i}, m."),
        )
    });
    let theta = [1, 2, 3].map(|i| {
        builder.coordinate(
            &format!("th{i}"),
            &format!("Attitude of R1 relative to R0, body-fixed 1-2-3 angle {i}, rad."),
        )
    });
    let psi = [1, 2, 3].map(|i| {
        builder.coordinate(
            &format!("psi{i}"),
            &format!(
                "Attitude of R0 relative to the orbital frame, body-fixed 1-2-3 angle {i}, rad."
            ),
        )
    });
    let m = builder.parameter("m", "Mass of each body, kg.");
    let inertia = space::diagonal([("a", 1), ("b", 2), ("c", 3)].map(|(name, axis)| {
        builder.parameter(
            name,
            &format!("Principal moment of inertia of each body about its axis {axis}, kg m²."),
        )
    }));
    let l = builder.parameter("l", "Undeformed distance P0 P1, along b0, m.");
    let gm = builder.parameter("gm", "The planet's gravitational parameter GM, m³/s².");
    let mut stiffness: Vec<Vec<Expr>> = vec![vec![Expr::zero(); 6]; 6];
    for i in 0..6 {
        for j in i..6 {
            let entry = builder.parameter(
                &format!("s{}{}", i + 1, j + 1),
                &format!(
                    "Connector stiffness S[{}][{}] = S[{}][{}] (N/m, N/rad, N m/rad).",
                    i + 1,
                    j + 1,
                    j + 1,
                    i + 1
                ),
            );
            stiffness[i][j] = entry.clone();
            stiffness[j][i] = entry;
        }
    }
    let omega_orbit = builder.input(
        "omega_orbit",
        "Orbital rate Ω of the orbital frame about the orbit normal, rad/s.",
    );
    let radius = builder.input("radius", "Orbit radius R of the system mass centre, m.");
    let radius_rate = builder.input("radius_rate", "Ṙ, m/s.");
    // Kepler: R²Ω is constant, so Ω̇ = −2ṘΩ/R; R̈ = RΩ² − GM/R².
    builder.input_rate(
        &omega_orbit,
        -(Expr::from(2) * radius_rate.clone() * omega_orbit.clone() / radius.clone()),
    );
    builder.input_rate(&radius, radius_rate.clone());
    builder.input_rate(
        &radius_rate,
        radius.clone() * omega_orbit.clone().powi(2) - gm.clone() / radius.clone().powi(2),
    );

    let orientation = space::body_fixed(XYZ, &psi.map(|angle| angle.value()));
    // n1 (outward vertical) and n3 (orbit normal) on a0: rows of C(ψ), C_ij = n_i · a0_j.
    let vertical = orientation[0].clone();
    let normal = orientation[2].clone();
    let omega = space::add(
        &space::angular_velocity(
            XYZ,
            &psi.map(|angle| angle.value()),
            &psi.map(|angle| angle.rate()),
        ),
        &space::scale(&omega_orbit, &normal),
    );
    let speeds = [0, 1, 2].map(|k| {
        builder.speed(
            &format!("w{}", k + 1),
            &format!(
                "Inertial angular velocity of R0 on a0 axis {}, rad/s.",
                k + 1
            ),
            omega[k].clone(),
        )
    });

    let relative = space::body_fixed(XYZ, &theta.map(|angle| angle.value()));
    let omega1 = space::add(
        &space::apply_transpose(&relative, &omega),
        &space::angular_velocity(
            XYZ,
            &theta.map(|angle| angle.value()),
            &theta.map(|angle| angle.rate()),
        ),
    );
    let rho = [p[0].value(), l.clone() + p[1].value(), p[2].value()];
    let rho_rate = space::add(
        &p.map(|coordinate| coordinate.rate()),
        &space::cross(&omega, &rho),
    );
    // The two mass centres sit at ∓ρ/2 from P*: T relative to P*'s prescribed motion.
    let quarter = Expr::from(1) / Expr::from(4);
    builder.kinetic(
        quarter * m.clone() * space::dot(&rho_rate, &rho_rate)
            + space::half() * space::quadratic_form(&omega, &inertia)
            + space::half() * space::quadratic_form(&omega1, &inertia),
    );

    let deformation: Vec<Expr> = p
        .iter()
        .chain(&theta)
        .map(|coordinate| coordinate.value())
        .collect();
    let elastic = Expr::sum(
        (0..6)
            .flat_map(|i| (0..6).map(move |j| (i, j)))
            .map(|(i, j)| stiffness[i][j].clone() * deformation[i].clone() * deformation[j].clone())
            .collect::<Vec<_>>(),
    );
    let elastic = space::half() * elastic;
    let vertical1 = space::apply_transpose(&relative, &vertical);
    match gravity {
        RobeKaneGravity::Paper => {
            // The paper keeps first order in L/R and drops every term with p: the bodies sit at
            // ∓(L/2) b0. The mean forces −GMm n1/R² do no work relative to P* (equal masses,
            // opposite velocities), so only the tidal parts enter the power.
            let offset = space::scale(&(space::half() * l.clone()), &space::unit(Axis::Y));
            let (_, tidal1) = space::central_gravity_force(&gm, &radius, &vertical, &offset, &m);
            let torque0 = space::central_gravity_torque(
                &gm,
                &radius,
                &vertical,
                &space::scale(&Expr::from(-1), &offset),
                &inertia,
            );
            let torque1 = space::central_gravity_torque(
                &gm,
                &radius,
                &vertical1,
                &space::apply_transpose(&relative, &offset),
                &inertia,
            );
            // F0 = −F1 at −ρ̇/2, F1 at +ρ̇/2: power F1·ρ̇.
            builder.power(
                space::dot(&tidal1, &rho_rate)
                    + space::dot(&torque0, &omega)
                    + space::dot(&torque1, &omega1),
            );
            builder.potential(elastic);
        }
        RobeKaneGravity::Potential | RobeKaneGravity::Exact => {
            let offset1 = space::scale(&space::half(), &rho);
            let body0 = space::central_gravity_potential(
                &gm,
                &radius,
                &vertical,
                &space::scale(&Expr::from(-1), &offset1),
                &m,
                &inertia,
            );
            let body1 = space::central_gravity_potential(
                &gm,
                &radius,
                &vertical1,
                &space::apply_transpose(&relative, &offset1),
                &m,
                &inertia,
            );
            builder.potential(elastic + body0 + body1);
        }
    }
    if gravity != RobeKaneGravity::Exact {
        let deformation_coordinates: Vec<_> = p.iter().chain(&theta).copied().collect();
        builder.linear_in(&deformation_coordinates);
    }
    let mut layout: Vec<StateEntry> = p
        .iter()
        .map(|c| StateEntry::Coordinate(c.index()))
        .collect();
    layout.extend(p.iter().map(|c| StateEntry::Rate(c.index())));
    layout.extend(speeds);
    layout.extend(theta.iter().map(|c| StateEntry::Coordinate(c.index())));
    layout.extend(theta.iter().map(|c| StateEntry::Rate(c.index())));
    layout.extend(psi.iter().map(|c| StateEntry::Coordinate(c.index())));
    builder.state_layout(layout);
    builder.without_operating_point();
    builder.build()
}
