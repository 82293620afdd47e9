//! The toolkit's own models: textbook systems whose answers are known in closed form.
//!
//! Each is declared once, by its energies, with [`lagrange_runtime::model!`]; its code is in
//! `generated/`, written by `cargo lagrange generate`; the docs show some verbatim (`language.rs`).

mod attitude;
mod bicycle;
mod constrained;
mod etkin;
mod hostile;
mod language;
mod multibody;
mod pendulum_chain;
mod periodic;
mod robe_kane;
mod station;

pub use attitude::{EtkinSatellite3d, GravityGradientAttitude};
pub use bicycle::BenchmarkBicycle;
pub use constrained::{CartesianPendulum, FourBar, RollingDisc};
pub use etkin::{EtkinSatellite, EtkinSatelliteEccentric, RigidPitchSatellite};
pub use hostile::Hostile;
pub use language::{
    BodyOnArm, Cart, CartPendulum, HangingBody, HangingSpring, HardeningSpring, LinearSpring, UndampedCart,
};
pub use multibody::{BricardMechanism, FlyballGovernor, NFourBar, OverconstrainedParallelogram};
pub use pendulum_chain::{PendulumChain12, PendulumChain3};
pub use periodic::{EllipticPitchSatellite, Mathieu};
pub use robe_kane::{RobeKaneExact, RobeKanePaperGravity, RobeKanePotentialGravity};
pub use station::StationCableCounterweight;

use lagrange_runtime::model;

model! {
    /// A simple pendulum: a point mass on a massless rod, with viscous friction and a torque at
    /// the pivot. Linear modes: ω = √(g/l), ζ = c/(2 m l² ω).
    pub struct SimplePendulum;
    coordinates {
        /// Angle of the rod from the downward vertical, rad.
        theta,
    }
    parameters {
        /// Bob mass, kg.
        m,
        /// Rod length, m.
        l,
        /// Gravitational acceleration, m/s².
        g,
        /// Viscous friction coefficient at the pivot, N·m·s/rad.
        c,
    }
    inputs {
        /// Torque applied at the pivot, N·m.
        torque,
    }
    /// Height of the bob above the pivot.
    let height = -l * cos(theta);
    kinetic = m / 2 * (l * theta.dot()).powi(2);
    potential = m * g * height;
    dissipation = c / 2 * theta.dot().powi(2);
    forces { theta: torque }
    operating_point { theta = 0, theta.dot() = 0 }
}

model! {
    /// A pendulum on a winch: its length is a prescribed input ℓ(t) paid out at the speed v,
    /// so that its mass matrix m ℓ² depends on an input. θ̈ = −(g/ℓ) sin θ − 2 (v/ℓ) θ̇.
    pub struct WinchPendulum;
    coordinates {
        /// Angle of the cable from the downward vertical, rad.
        theta,
    }
    parameters {
        /// Bob mass, kg.
        m,
        /// Gravitational acceleration, m/s².
        g,
    }
    inputs {
        /// Cable length, m (prescribed).
        length,
        /// The winch's paying-out speed, m/s (prescribed constant).
        speed,
    }
    prescribed { length.dot() = speed, speed.dot() = 0 }
    kinetic = m / 2 * (speed.powi(2) + (length * theta.dot()).powi(2));
    potential = -m * g * length * cos(theta);
    operating_point { none }
}

model! {
    /// A mass on a linear spring with a viscous damper, driven by a force.
    /// ω = √(k/m), ζ = c/(2√(km)).
    pub struct SpringMassDamper;
    coordinates {
        /// Displacement from the spring's rest length, m.
        x,
    }
    parameters {
        /// Mass, kg.
        m,
        /// Spring stiffness, N/m.
        k,
        /// Damping coefficient, N·s/m.
        c,
    }
    inputs {
        /// Applied force, N.
        force,
    }
    kinetic = m / 2 * x.dot().powi(2);
    potential = k / 2 * x.powi(2);
    dissipation = c / 2 * x.dot().powi(2);
    forces { x: force }
    outputs {
        /// The spring's force on the mass, N.
        spring_force = -k * x,
        /// The power the applied force puts in, W.
        input_power = force * x.dot(),
    }
}

model! {
    /// A planar double pendulum of point masses on massless rods, angles from the downward
    /// vertical.
    pub struct DoublePendulum;
    coordinates {
        /// Angle of the upper rod, rad.
        theta1,
        /// Angle of the lower rod, rad.
        theta2,
    }
    parameters {
        /// Upper mass, kg.
        m1,
        /// Lower mass, kg.
        m2,
        /// Upper rod length, m.
        l1,
        /// Lower rod length, m.
        l2,
        /// Gravitational acceleration, m/s².
        g,
    }
    /// Upper mass position (x right, y up) and velocity.
    let y1 = -l1 * cos(theta1);
    let vx1 = l1 * cos(theta1) * theta1.dot();
    let vy1 = l1 * sin(theta1) * theta1.dot();
    /// Lower mass position and velocity.
    let y2 = y1 - l2 * cos(theta2);
    let vx2 = vx1 + l2 * cos(theta2) * theta2.dot();
    let vy2 = vy1 + l2 * sin(theta2) * theta2.dot();
    kinetic = m1 / 2 * (vx1.powi(2) + vy1.powi(2)) + m2 / 2 * (vx2.powi(2) + vy2.powi(2));
    potential = m1 * g * y1 + m2 * g * y2;
}

model! {
    /// An elastic (spring) pendulum: a point mass on a linear spring that can swing in a
    /// vertical plane, with viscous damping along the spring. Nonlinear, and conservative when
    /// `c = 0`.
    pub struct SpringPendulum;
    coordinates {
        /// Length of the spring, m.
        r,
        /// Angle of the spring from the downward vertical, rad.
        phi,
    }
    parameters {
        /// Mass, kg.
        m,
        /// Spring stiffness, N/m.
        k,
        /// Unstretched spring length, m.
        l0,
        /// Gravitational acceleration, m/s².
        g,
        /// Damping coefficient along the spring, N·s/m.
        c,
    }
    /// The spring length at the hanging equilibrium.
    let r_equilibrium = l0 + m * g / k;
    kinetic = m / 2 * (r.dot().powi(2) + (r * phi.dot()).powi(2));
    potential = k / 2 * (r - l0).powi(2) - m * g * r * cos(phi);
    dissipation = c / 2 * r.dot().powi(2);
    operating_point { r = r_equilibrium, phi = 0 }
}

model! {
    /// A spherical pendulum in steady conical motion: a point mass m on a massless rod of
    /// length l, the rod at θ0 from the downward vertical and turning about it at
    /// Ω = √(g/(l cos θ0)). The azimuth φ is cyclic; at constant angular momentum about the
    /// vertical, θ oscillates with ω² = Ω²(1 + 3 cos² θ0).
    pub struct ConicalPendulum;
    coordinates {
        /// The rod's angle from the downward vertical, rad.
        theta,
        /// The azimuth of the rod's vertical plane, rad.
        phi,
    }
    parameters {
        /// Bob mass, kg.
        m,
        /// Rod length, m.
        l,
        /// Gravitational acceleration, m/s².
        g,
        /// The cone's half-angle, rad (below π/2).
        theta0,
    }
    /// The steady precession rate Ω.
    let precession = sqrt(g / (l * cos(theta0)));
    kinetic = m * l.powi(2) / 2 * (theta.dot().powi(2) + sin(theta).powi(2) * phi.dot().powi(2));
    potential = -m * g * l * cos(theta);
    operating_point { theta = theta0, phi.dot() = precession }
}
