//! Etkin's articulated gravity-oriented satellite in the orbit plane, in the paper's orbit (first
//! order in the eccentricity) and in Kepler's exact orbit, and a rigid satellite in pitch.
//!
//! The orbiting frame has its origin at the system's mass centre: x radially outward (the local
//! vertical), y along track, z the orbit normal; it turns at ν̇ about z. The true anomaly ν is
//! the independent variable: the generated functions' time argument `t` is ν and the rates are
//! `d/dν`.

use lagrange_runtime::model;

model! {
    coordinates {
        /// Body pitch from the local vertical, positive about the orbit normal, rad.
        theta,
        /// Upper rod angle relative to the body, rad.
        alpha,
        /// Lower rod angle relative to the body, rad.
        beta,
    }
    parameters {
        /// Body mass.
        m_b,
        /// Body moment of inertia about its along-track (roll) axis.
        a_b,
        /// Body moment of inertia about the orbit normal (pitch).
        b_b,
        /// Body moment of inertia about its vertical (yaw) axis.
        c_b,
        /// Mass of one rod.
        m_rod,
        /// Pitch moment of inertia of one rod about its own mass centre.
        b_rod,
        /// Distance of each hinge from the body mass centre.
        a,
        /// Distance of a rod's mass centre from its hinge.
        ell,
        /// Hinge friction: couple per unit relative angular rate.
        c,
        /// Mean motion of the orbit, rad per unit time.
        n0,
        /// Orbit eccentricity: small in `EtkinSatellite` (first order in it), below 1 in
        /// `EtkinSatelliteEccentric`.
        e,
    }
    /// Etkin's articulated gravity-oriented satellite ("Attitude stability of articulated
    /// gravity-oriented satellites, Part I", UTIAS, restated in `shared/reference/etkin-model.md`):
    /// a body with two identical slender rods hinged on its vertical axis at ±a from its mass
    /// centre, with hinge friction, pitching in an eccentric orbit. T is the inertial kinetic
    /// energy in the orbiting frame, V the gravity-gradient potential to second order in the
    /// satellite's size (MacCullagh), and the orbit Kepler's to first order in e; the
    /// linearisation is first order in the state and in e jointly, so ellipticity is a forcing.
    pub struct EtkinSatellite {
        // The orbit rate ν̇ to first order in e (true anomaly ν, 0 at perigee).
        independent { nu.dot() = n0 * (1 + 2 * e * cos(nu)) }
        /// μ/R³ to first order in e.
        let tidal = n0.powi(2) * (1 + 3 * e * cos(nu));
    }
    /// [`EtkinSatellite`] in a Kepler orbit of any eccentricity below 1, exactly: linearised
    /// about the local vertical, its coefficients are periodic in the true anomaly (period 2π),
    /// and the orbit forces the pitch.
    pub struct EtkinSatelliteEccentric {
        // Kepler's orbit exactly: R = a (1 − e²)/(1 + e cos ν), μ = n0² a³.
        independent { nu.dot() = n0 * (1 + e * cos(nu)).powi(2) / (1 - e.powi(2)).powf(3 / 2) }
        /// μ/R³.
        let tidal = n0.powi(2) * (1 + e * cos(nu)).powi(3) / (1 - e.powi(2)).powi(3);
    }
    let total_mass = m_b + 2 * m_rod;
    /// The rods' directions from their hinges, and their frame rates.
    let upper_axis = [cos(theta + alpha), sin(theta + alpha), 0];
    let lower_axis = [cos(theta + beta), sin(theta + beta), 0];
    let upper_axis_rate = (theta.dot() + alpha.dot()) * [-sin(theta + alpha), cos(theta + alpha), 0];
    let lower_axis_rate = (theta.dot() + beta.dot()) * [-sin(theta + beta), cos(theta + beta), 0];
    let vertical = [cos(theta), sin(theta), 0];
    let vertical_rate = theta.dot() * [-sin(theta), cos(theta), 0];
    /// The body's mass centre from the system's (Σ m ρ = 0), then the rods'.
    let body = -(m_rod * ell / total_mass) * (upper_axis - lower_axis);
    let body_rate = -(m_rod * ell / total_mass) * (upper_axis_rate - lower_axis_rate);
    let upper = body + a * vertical + ell * upper_axis;
    let lower = body - a * vertical - ell * lower_axis;
    let upper_rate = body_rate + a * vertical_rate + ell * upper_axis_rate;
    let lower_rate = body_rate - a * vertical_rate - ell * lower_axis_rate;
    /// Inertial velocities: the frame rate plus the frame's turning, ν̇ z × ρ.
    let frame = [0, 0, nu.dot()];
    let body_velocity = body_rate + cross(frame, body);
    let upper_velocity = upper_rate + cross(frame, upper);
    let lower_velocity = lower_rate + cross(frame, lower);
    kinetic = m_b / 2 * dot(body_velocity, body_velocity)
        + m_rod / 2 * (dot(upper_velocity, upper_velocity) + dot(lower_velocity, lower_velocity))
        + b_b / 2 * (nu.dot() + theta.dot()).powi(2)
        + b_rod / 2 * ((nu.dot() + theta.dot() + alpha.dot()).powi(2) + (nu.dot() + theta.dot() + beta.dot()).powi(2));
    // MacCullagh: (μ/2R³) m (|ρ|² − 3x²) for each mass centre, and (μ/2R³)(tr J − 3 J_xx) for
    // each body's second moments J: the body's principal second moments are (A + B − C)/2 along
    // its vertical axis and (C + B − A)/2 along track; a slender rod's is B_rod along its axis.
    potential = tidal / 2 * (m_b * (dot(body, body) - 3 * body[0].powi(2))
            + m_rod * (dot(upper, upper) - 3 * upper[0].powi(2))
            + m_rod * (dot(lower, lower) - 3 * lower[0].powi(2)))
        + tidal / 2 * ((a_b + b_b + c_b) / 2
            - 3 * ((a_b + b_b - c_b) / 2 * cos(theta).powi(2) + (c_b + b_b - a_b) / 2 * sin(theta).powi(2))
            + 2 * b_rod - 3 * b_rod * (cos(theta + alpha).powi(2) + cos(theta + beta).powi(2)));
    dissipation = c / 2 * (alpha.dot().powi(2) + beta.dot().powi(2));
    operating_point { theta = 0, alpha = 0, beta = 0 }
    EtkinSatellite {
        small_parameter = e;
        // Etkin divides by n0² B_b; ν is already the time variable.
        nondimensional {
            time = nu,
            energy = n0.powi(2) * b_b,
        }
        coefficients {
            /// Etkin's I: the total pitch inertia about the system mass centre, over B_b.
            i = mass(theta, theta),
            /// Etkin's I1, over B_b.
            i1 = mass(theta, alpha),
            /// Etkin's I2, over B_b.
            i2 = mass(alpha, alpha),
            /// Etkin's I3, over B_b.
            i3 = mass(alpha, beta),
            /// Etkin's I4 = A − C_b (its pitch stiffness is 3 I4), over B_b.
            i4 = stiffness(theta, theta) / 3,
            /// Etkin's hinge damping r = c/(n0 B_b).
            r = damping(alpha, alpha),
        }
    }
    EtkinSatelliteEccentric {
        period = 2 * pi;
    }
}

model! {
    /// A rigid satellite pitching in a circular orbit of rate n0 under the gravity gradient
    /// (principal inertias: roll A, pitch B, yaw C): the classical libration
    /// ω = n0 √(3(A − C)/B).
    pub struct RigidPitchSatellite;
    coordinates {
        /// Pitch from the local vertical, rad.
        theta,
    }
    parameters {
        /// Moment of inertia about the along-track axis (A).
        roll_inertia,
        /// Moment of inertia about the orbit normal (B).
        pitch_inertia,
        /// Moment of inertia about the vertical axis (C).
        yaw_inertia,
        /// Mass.
        mass,
        /// Orbit rate.
        n0,
    }
    kinetic = pitch_inertia / 2 * (n0 + theta.dot()).powi(2);
    // MacCullagh, the mass centre on the orbit: (n0²/2)(tr J − 3 J_xx), with principal second
    // moments (A + B − C)/2 along the vertical axis and (C + B − A)/2 along track.
    potential = n0.powi(2) / 2 * ((roll_inertia + pitch_inertia + yaw_inertia) / 2
        - 3 * ((roll_inertia + pitch_inertia - yaw_inertia) / 2 * cos(theta).powi(2)
            + (yaw_inertia + pitch_inertia - roll_inertia) / 2 * sin(theta).powi(2)));
    operating_point { theta = 0 }
}
