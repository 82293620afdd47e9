//! A rigid satellite's attitude in a circular orbit under the gravity gradient.

use lagrange_runtime::model;

model! {
    /// A rigid body's roll, pitch and yaw relative to the orbiting frame of a circular orbit of
    /// rate n, under the gravity gradient to second order (MacCullagh). The orbiting frame is
    /// Etkin's: x along the velocity, z towards the Earth (nadir), y = z × x (against the orbit
    /// normal), so the frame turns at −n about y. The body's principal axes are roll (A), pitch
    /// (B) and yaw (C), and its attitude is body-fixed 3-2-1 angles (yaw, pitch, roll) from that
    /// frame. Linearised about alignment: pitch ω² = 3n²(A − C)/B; roll and yaw obey
    /// s⁴ + (1 + 3k₁ + k₁k₃)s² + 4k₁k₃ = 0 (s in units of n), k₁ = (B − C)/A, k₃ = (B − A)/C.
    pub struct GravityGradientAttitude;
    coordinates {
        /// Yaw about the nadir axis, rad.
        psi,
        /// Pitch about the orbit-normal axis, rad.
        theta,
        /// Roll about the along-track axis, rad.
        phi,
    }
    parameters {
        /// Principal moment of inertia about the roll axis, A.
        roll_inertia,
        /// Principal moment of inertia about the pitch axis, B.
        pitch_inertia,
        /// Principal moment of inertia about the yaw axis, C.
        yaw_inertia,
        /// The orbit rate, rad/s.
        n,
    }
    /// Direction cosines, orbiting frame (rows) to body (columns).
    let attitude = rotation_321(psi, theta, phi);
    /// The body's inertial angular velocity on its axes: relative, plus the frame's −n about y.
    let omega = angular_velocity_321(psi, theta, phi) + transpose(attitude) * [0, -n, 0];
    /// The local vertical (nadir) on the body's axes.
    let nadir = transpose(attitude) * [0, 0, 1];
    let inertia = diag(roll_inertia, pitch_inertia, yaw_inertia);
    kinetic = dot(omega, inertia * omega) / 2;
    potential = 3 * n.powi(2) / 2 * dot(nadir, inertia * nadir);
}

model! {
    /// Etkin's articulated gravity-oriented satellite in three dimensions, in a circular orbit
    /// of rate n0: the main body's yaw, pitch and roll (body-fixed 3-2-1 angles from the
    /// orbiting frame of `GravityGradientAttitude`: x along track, z nadir, y against the orbit
    /// normal) and the two rods' hinge angles. The hinges are the paper's: at ±a along the
    /// body's vertical axis, turning about its pitch axis, with friction c; each rod is slender
    /// (moment of inertia b_rod about its centre, none about its own axis), its centre ℓ from
    /// its hinge. Positions are relative to the system's mass centre.
    pub struct EtkinSatellite3d;
    coordinates {
        /// Body yaw about the nadir axis, rad.
        psi,
        /// Body pitch about the pitch axis, rad.
        theta,
        /// Body roll about the along-track axis, rad.
        phi,
        /// Nadir-side rod's hinge angle relative to the body, about the pitch axis, rad.
        alpha,
        /// Zenith-side rod's hinge angle relative to the body, about the pitch axis, rad.
        beta,
    }
    parameters {
        /// Body mass.
        m_b,
        /// Body moment of inertia about its roll axis.
        a_b,
        /// Body moment of inertia about its pitch axis.
        b_b,
        /// Body moment of inertia about its yaw axis.
        c_b,
        /// Mass of one rod.
        m_rod,
        /// Moment of inertia of one rod about its centre, across the rod.
        b_rod,
        /// Distance of each hinge from the body's mass centre.
        a,
        /// Distance of a rod's mass centre from its hinge.
        ell,
        /// Hinge friction: couple per unit relative angular rate.
        c,
        /// Orbit rate.
        n0,
    }
    let attitude = rotation_321(psi, theta, phi);
    /// The body's inertial angular velocity on its axes.
    let omega = angular_velocity_321(psi, theta, phi) + transpose(attitude) * [0, -n0, 0];
    let nadir = transpose(attitude) * [0, 0, 1];
    /// The rods' directions on the body's axes, from hinge to centre.
    let upper_axis = [sin(alpha), 0, cos(alpha)];
    let lower_axis = [-sin(beta), 0, -cos(beta)];
    let upper_relative = [0, 0, a] + ell * upper_axis;
    let lower_relative = [0, 0, -a] + ell * lower_axis;
    let upper_relative_rate = ell * alpha.dot() * [cos(alpha), 0, -sin(alpha)];
    let lower_relative_rate = ell * beta.dot() * [-cos(beta), 0, sin(beta)];
    let total_mass = m_b + 2 * m_rod;
    /// The body's centre from the system's mass centre (Σ m ρ = 0).
    let body = -(m_rod / total_mass) * (upper_relative + lower_relative);
    let body_rate = -(m_rod / total_mass) * (upper_relative_rate + lower_relative_rate);
    let upper = body + upper_relative;
    let lower = body + lower_relative;
    let body_velocity = body_rate + cross(omega, body);
    let upper_velocity = body_rate + upper_relative_rate + cross(omega, upper);
    let lower_velocity = body_rate + lower_relative_rate + cross(omega, lower);
    let upper_omega = omega + [0, alpha.dot(), 0];
    let lower_omega = omega + [0, beta.dot(), 0];
    let body_inertia = diag(a_b, b_b, c_b);
    kinetic = m_b / 2 * dot(body_velocity, body_velocity)
        + m_rod / 2 * (dot(upper_velocity, upper_velocity) + dot(lower_velocity, lower_velocity))
        + dot(omega, body_inertia * omega) / 2
        + b_rod / 2 * (dot(upper_omega, upper_omega) - dot(upper_axis, upper_omega).powi(2))
        + b_rod / 2 * (dot(lower_omega, lower_omega) - dot(lower_axis, lower_omega).powi(2));
    // The gravity gradient (MacCullagh): (n0²/2) m (|ρ|² − 3 (nadir·ρ)²) for each mass centre,
    // (3 n0²/2) nadirᵀ I nadir for the body, and −(3 n0²/2) b_rod (nadir·axis)² for a rod.
    potential = n0.powi(2) / 2 * (m_b * (dot(body, body) - 3 * dot(nadir, body).powi(2))
            + m_rod * (dot(upper, upper) - 3 * dot(nadir, upper).powi(2))
            + m_rod * (dot(lower, lower) - 3 * dot(nadir, lower).powi(2)))
        + 3 * n0.powi(2) / 2 * (dot(nadir, body_inertia * nadir) - b_rod * dot(nadir, upper_axis).powi(2) - b_rod * dot(nadir, lower_axis).powi(2));
    dissipation = c / 2 * (alpha.dot().powi(2) + beta.dot().powi(2));
}
