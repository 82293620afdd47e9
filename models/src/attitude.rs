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
