//! Families of models built with [`ModelBuilder`], for any size.

use lagrange_syntax::{Expr, Model, ModelBuilder, StateEntry};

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

/// The models built in code that `cargo lagrange generate` writes for this workspace.
pub fn workspace_models() -> Vec<Model> {
    // n = 3 is the size the toolkit's own tests use; benchmarks build any n.
    // The paper-gravity variant is written in the model language (`models/src/robe_kane.rs`).
    let robe_kane = [RobeKaneGravity::Potential, RobeKaneGravity::Exact].map(robe_kane_satellite);
    // n = 12 is large enough that the emitted bodies are split into part functions, so that path
    // is generated, compiled and tested in the workspace too.
    [pendulum_chain(3), pendulum_chain(12)]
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
