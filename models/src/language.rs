//! The models that the language reference (`docs/language.md`, the rustdoc of
//! `lagrange_runtime::model!`) and the user guide (`docs/guide`) show in full.
//!
//! Each is written here exactly as the documentation shows it: a doctest's `model!` compiles
//! only against a generated file whose fingerprint is its own, so an example that drifts from
//! its model here fails its doctest. Change both together, then run `cargo xtask generate`.

use lagrange_runtime::model;

model! {
    coordinates { x }
    parameters { m, k, e, c }
    /// A linear spring.
    pub struct LinearSpring { let spring = k / 2 * x.powi(2); }
    /// A hardening spring, damped.
    pub struct HardeningSpring { let spring = k / 2 * x.powi(2) + e / 4 * x.powi(4); }
    kinetic = m / 2 * x.dot().powi(2);
    potential = spring;
    HardeningSpring { dissipation = c / 2 * x.dot().powi(2); }
}

model! {
    coordinates { x }
    parameters { m, k, c }
    inputs { push }
    kinetic = m / 2 * x.dot().powi(2);
    potential = k / 2 * x.powi(2);
    forces { x: push }
    operating_point { x = 0 }
    /// A cart on a spring with a damper, pushed by a force.
    pub struct Cart {
        dissipation = c / 2 * x.dot().powi(2);
    }
    /// The same cart without its damper.
    pub struct UndampedCart {}
}

model! {
    /// A rigid body hanging from a ball joint, its mass centre a distance l from the joint
    /// along the body's third axis; attitude by body-fixed 3-2-1 angles from axes with z up.
    pub struct HangingBody;
    coordinates {
        /// Yaw about the vertical, rad (cyclic).
        yaw,
        /// Pitch, rad.
        pitch,
        /// Roll, rad.
        roll,
    }
    parameters {
        /// Mass, kg.
        m,
        /// Distance from the joint to the mass centre, m.
        l,
        /// Principal moments of inertia about the mass centre, kg·m².
        a,
        b,
        c,
        /// Gravitational acceleration, m/s².
        g,
    }
    /// Direction cosines: reference axes (rows) to body axes (columns).
    let attitude = rotation_321(yaw, pitch, roll);
    /// The angular velocity on the body's axes.
    let omega = angular_velocity_321(yaw, pitch, roll);
    /// The mass centre from the joint, on the body's axes.
    let arm = [0, 0, -l];
    /// Its velocity, on the body's axes.
    let velocity = cross(omega, arm);
    kinetic = m / 2 * dot(velocity, velocity) + dot(omega, diag(a, b, c) * omega) / 2;
    potential = m * g * (attitude * arm)[2];
}

model! {
    /// A pendulum hanging from a free cart, written by the position of its bob alone: the
    /// velocity is the derivative of the position. Its swing has ω² = g (M + m) / (M l).
    pub struct CartPendulum;
    coordinates {
        /// Position of the cart along its rail, m (cyclic).
        s,
        /// Angle of the rod from the downward vertical, rad.
        theta,
    }
    parameters {
        /// Cart mass M, kg.
        cart,
        /// Bob mass, kg.
        m,
        /// Rod length, m.
        l,
        /// Gravitational acceleration, m/s².
        g,
    }
    /// The bob, on axes with z up: the rod turned by θ about the y axis, hung from the cart.
    let bob = [s, 0, 0] + rotation_y(theta) * [0, 0, -l];
    let velocity = bob.dot();
    kinetic = cart / 2 * s.dot().powi(2) + m / 2 * dot(velocity, velocity);
    potential = m * g * bob[2];
    operating_point { s = 0, theta = 0 }
}

model! {
    /// A mass hanging from a spring with a damper, analysed about its static stretch in the
    /// nondimensional time τ = ω t: q̄'' + 2ζ q̄' + q̄ = 0.
    pub struct HangingSpring;
    coordinates {
        /// Stretch of the spring, m.
        x,
    }
    parameters {
        /// Mass, kg.
        m,
        /// Natural frequency ω = √(k/m), rad/s.
        w,
        /// Damping, N·s/m.
        c,
        /// Gravitational acceleration, m/s².
        g,
    }
    kinetic = m / 2 * x.dot().powi(2);
    potential = m * w.powi(2) / 2 * x.powi(2) - m * g * x;
    dissipation = c / 2 * x.dot().powi(2);
    operating_point { x = solve(stretch) }
    nondimensional { time = w * t, energy = m * w.powi(2) * stretch.powi(2), x = stretch }
    groups { zeta = c / (2 * m * w) }
    coefficients { two_zeta = damping(x, x) }
}

model! {
    /// A rigid body on an arm turning freely about the vertical, hinged to pitch about the
    /// arm: written by its orientation and centre alone. At rest it pitches with
    /// ω² = m g h / (A + m h²).
    pub struct BodyOnArm;
    coordinates {
        /// Angle of the arm about the vertical, rad (cyclic).
        psi,
        /// Pitch of the body about the arm, from hanging straight down, rad.
        theta,
    }
    parameters {
        /// Body mass, kg.
        m,
        /// Arm length to the hinge, m.
        r,
        /// Distance from the hinge to the body's centre, m.
        h,
        /// Moment of inertia about the centre, about the body's x axis (along the arm), kg·m².
        a,
        /// Moment of inertia about the centre, about the body's y axis, kg·m².
        b,
        /// Moment of inertia about the centre, about the body's z axis, kg·m².
        c,
        /// Gravitational acceleration, m/s².
        g,
    }
    let orientation = rotation_z(psi) * rotation_x(theta);
    let centre = rotation_z(psi) * [r, 0, 0] + orientation * [0, 0, -h];
    kinetic = body_kinetic(m, diag(a, b, c), centre, orientation);
    potential = uniform_gravity_potential(m, [0, 0, -g], centre);
    operating_point { psi = 0, theta = 0 }
}
