//! Families of models built with [`ModelBuilder`], for any size.

use lagrange_syntax::{Expr, Model, ModelBuilder};

/// The planar n-link pendulum chain: point masses `m_i` on massless links of length `l_i`,
/// absolute angles `theta_i` from the downward vertical, gravity `g`, and viscous joint
/// damping `c_i` on the relative joint rates through a Rayleigh function. Joint `i` joins link
/// `i - 1` (the support for `i = 1`) to link `i`, and carries the input torque `torque_i`.
/// The operating point is the hanging equilibrium.
///
/// Returns the builder's error for `n = 0`.
pub fn pendulum_chain(n: usize) -> Result<Model, lagrange_syntax::BuildError> {
    let mut builder = ModelBuilder::new(
        &format!("PendulumChain{n}"),
        &format!("A planar {n}-link pendulum chain of point masses, with viscous joint damping and joint torques."),
    );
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
        .map(|i| builder.parameter(&format!("m{i}"), &format!("Point mass at the end of link {i}, kg.")))
        .collect();
    let lengths: Vec<Expr> =
        (1..=n).map(|i| builder.parameter(&format!("l{i}"), &format!("Length of link {i}, m."))).collect();
    let dampers: Vec<Expr> = (1..=n)
        .map(|i| builder.parameter(&format!("c{i}"), &format!("Viscous damping of joint {i}, N·m·s/rad.")))
        .collect();
    let torques: Vec<Expr> = (1..=n)
        .map(|i| {
            builder.input(
                &format!("torque{i}"),
                &format!("Torque at joint {i}, applied to link {i} and reacted on link {}, N·m.", i - 1),
            )
        })
        .collect();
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

/// The models built in code that `cargo lagrange generate` writes for this workspace.
pub fn workspace_models() -> Vec<Model> {
    // n = 3 is the size the toolkit's own tests use; benchmarks build any n.
    // n = 12 is large enough that the emitted bodies are split into part functions, so that path
    // is generated, compiled and tested in the workspace too.
    [pendulum_chain(3), pendulum_chain(12)].into_iter().flatten().collect()
}
