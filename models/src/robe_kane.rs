//! Robe and Kane's elastic satellite: two rigid bodies on an elastic connector, attitude by
//! 1-2-3 angles, the system mass centre on a prescribed Kepler orbit (inputs Ω, R, Ṙ), in three
//! gravity models: the paper's force system, and the consistent potential of the same order in
//! L/R, first order in the deformation or exact in it.
//!
//! `speed_state_rhs` gives d/dt of the paper's state (p, ṗ, ω, θ, θ̇, ψ) in dimensional time.

use lagrange_runtime::model;

model! {
    coordinates {
        /// Displacement of P1 from its undeformed place L b0, on a0, b0, c0, m.
        p1, p2, p3,
        /// Attitude of R1 relative to R0, body-fixed 1-2-3, rad.
        th1, th2, th3,
        /// Attitude of R0 relative to the orbital frame, body-fixed 1-2-3, rad.
        psi1, psi2, psi3,
    }
    parameters {
        /// Mass of each body, kg.
        m,
        /// Principal moments of inertia of each body, kg m².
        a, b, c,
        /// Undeformed distance P0 P1, m.
        l,
        /// The planet's GM, m³/s².
        gm,
        /// The connector's symmetric stiffness matrix, upper triangle.
        s11, s12, s13, s14, s15, s16, s22, s23, s24, s25, s26, s33, s34, s35, s36, s44, s45, s46, s55, s56, s66,
    }
    inputs {
        /// Orbital rate Ω, rad/s.
        omega_orbit,
        /// Orbit radius R, m.
        radius,
        /// Ṙ, m/s.
        radius_rate,
    }
    prescribed {
        omega_orbit.dot() = -2 * radius_rate * omega_orbit / radius,
        radius.dot() = radius_rate,
        radius_rate.dot() = radius * omega_orbit.powi(2) - gm / radius.powi(2),
    }
    /// n1, n2, n3 (orbital frame) on a0, b0, c0: the rows of C(ψ).
    let orbital = rotation_123(psi1, psi2, psi3);
    let vertical = orbital[0];
    /// The inertial angular velocity of R0 on a0, b0, c0.
    let omega = angular_velocity_123(psi1, psi2, psi3) + omega_orbit * orbital[2];
    /// R1 relative to R0.
    let relative = rotation_123(th1, th2, th3);
    let omega1 = transpose(relative) * omega + angular_velocity_123(th1, th2, th3);
    let inertia = diag(a, b, c);
    let rho = [p1, l + p2, p3];
    let rho_rate = [p1.dot(), p2.dot(), p3.dot()] + cross(omega, rho);
    kinetic = m / 4 * dot(rho_rate, rho_rate) + dot(omega, inertia * omega) / 2 + dot(omega1, inertia * omega1) / 2;
    /// The connector's strain energy ½ xᵀ S x.
    let elastic = (s11 * p1 * p1 + s22 * p2 * p2 + s33 * p3 * p3 + s44 * th1 * th1 + s55 * th2 * th2 + s66 * th3 * th3) / 2
        + s12 * p1 * p2 + s13 * p1 * p3 + s14 * p1 * th1 + s15 * p1 * th2 + s16 * p1 * th3
        + s23 * p2 * p3 + s24 * p2 * th1 + s25 * p2 * th2 + s26 * p2 * th3
        + s34 * p3 * th1 + s35 * p3 * th2 + s36 * p3 * th3
        + s45 * th1 * th2 + s46 * th1 * th3 + s56 * th2 * th3;
    speeds { w1 = omega[0], w2 = omega[1], w3 = omega[2] }
    state { p1, p2, p3, p1.dot(), p2.dot(), p3.dot(), w1, w2, w3, th1, th2, th3, th1.dot(), th2.dot(), th3.dot(), psi1, psi2, psi3 }
    operating_point { none }

    /// Robe and Kane's elastic satellite ("Dynamics of an elastic satellite — I", 1967; restated
    /// in `shared/reference/robe-kane-model.md`) with the paper's gravity force system
    /// (2.42)–(2.43), first order in the deformation: two identical rigid bodies R0, R1 joined
    /// by a massless elastic connector of symmetric stiffness S (V_e = ½ xᵀ S x, x = (p, θ)).
    /// The generalized speeds w = ω, R0's inertial angular velocity on a0, replace ψ̇.
    pub struct RobeKanePaperGravity {
        potential = elastic;
        /// The paper's gravity: the bodies at ∓(L/2) b0 (terms with p dropped), first order in L/R.
        let offset = [0, l / 2, 0];
        power = dot(tidal_force(gm, radius, vertical, offset, m), rho_rate)
            + dot(gravity_torque(gm, radius, vertical, -offset, inertia), omega)
            + dot(gravity_torque(gm, radius, transpose(relative) * vertical, transpose(relative) * offset, inertia), omega1);
        first_order_in { p1, p2, p3, th1, th2, th3 }
    }

    /// Robe and Kane's elastic satellite, first order in the deformation, with the gravity
    /// potential of the same order in L/R (`robe-kane-model.md` §5, V_G1) instead of the paper's
    /// force system.
    pub struct RobeKanePotentialGravity {
        /// The potential of each body to second order in its distance from P* over R (the order of
        /// its leading tidal part), MacCullagh's term to first: the mass centres at ∓ρ/2.
        let offset = rho / 2;
        let relative_vertical = transpose(relative) * vertical;
        potential = elastic + gravity_potential(gm, radius, vertical, -offset, m, inertia)
            + gravity_potential(gm, radius, relative_vertical, transpose(relative) * offset, m, inertia);
        first_order_in { p1, p2, p3, th1, th2, th3 }
    }

    /// Robe and Kane's elastic satellite, exact in the deformation, with the gravity potential to
    /// first order in L/R: for the first integrals (energy in the orbiting frame).
    pub struct RobeKaneExact {
        /// The potential of each body to second order in its distance from P* over R (the order of
        /// its leading tidal part), MacCullagh's term to first: the mass centres at ∓ρ/2.
        let offset = rho / 2;
        let relative_vertical = transpose(relative) * vertical;
        potential = elastic + gravity_potential(gm, radius, vertical, -offset, m, inertia)
            + gravity_potential(gm, radius, relative_vertical, transpose(relative) * offset, m, inertia);
    }
}
