//! Constrained systems: a closed kinematic loop, a rolling contact, and a pendulum written in
//! Cartesian coordinates. Each is written in more coordinates than it has degrees of freedom,
//! with the constraints that tie them; the derivation adds the multipliers, and the runtime
//! reduces to the independent coordinates and speeds.

use lagrange_runtime::model;

model! {
    /// A pendulum in Cartesian coordinates: a point mass at (x, y), y up, held at distance l from
    /// the pivot by a rigid massless rod. One degree of freedom in two coordinates: ω = √(g/l).
    pub struct CartesianPendulum;
    coordinates {
        /// Horizontal position of the bob, m.
        x,
        /// Vertical position of the bob (up), m.
        y,
    }
    parameters {
        /// Bob mass, kg.
        m,
        /// Rod length, m.
        l,
        /// Gravitational acceleration, m/s².
        g,
    }
    kinetic = m / 2 * (x.dot().powi(2) + y.dot().powi(2));
    potential = m * g * y;
    constraints {
        /// The rod: the bob stays at distance l from the pivot.
        rod: x.powi(2) + y.powi(2) - l.powi(2),
    }
    operating_point { y = -l }
}

model! {
    /// A four-bar linkage under gravity, y up: the crank (length l1) turns about the origin, the
    /// rocker (l3) about (d, 0), and the coupler (l2) joins their free ends. Each link is a
    /// uniform rod; the coordinates are the links' absolute angles from +x, counter-clockwise.
    /// One degree of freedom in three coordinates: the loop closes in x and y.
    pub struct FourBar;
    coordinates {
        /// Crank angle, rad.
        th1,
        /// Coupler angle, rad.
        th2,
        /// Rocker angle, rad.
        th3,
    }
    parameters {
        /// Crank length, m.
        l1,
        /// Coupler length, m.
        l2,
        /// Rocker length, m.
        l3,
        /// Distance between the fixed pivots, m.
        d,
        /// Crank mass, kg.
        m1,
        /// Coupler mass, kg.
        m2,
        /// Rocker mass, kg.
        m3,
        /// Gravitational acceleration, m/s².
        g,
    }
    /// The coupler's centre, relative to the origin.
    let coupler_x = l1 * cos(th1) + l2 / 2 * cos(th2);
    let coupler_y = l1 * sin(th1) + l2 / 2 * sin(th2);
    let coupler_vx = -l1 * sin(th1) * th1.dot() - l2 / 2 * sin(th2) * th2.dot();
    let coupler_vy = l1 * cos(th1) * th1.dot() + l2 / 2 * cos(th2) * th2.dot();
    // Crank and rocker turn about fixed pivots: inertia m l²/3 there.
    kinetic = m1 * l1.powi(2) / 6 * th1.dot().powi(2)
        + m2 / 2 * (coupler_vx.powi(2) + coupler_vy.powi(2)) + m2 * l2.powi(2) / 24 * th2.dot().powi(2)
        + m3 * l3.powi(2) / 6 * th3.dot().powi(2);
    potential = g * (m1 * l1 / 2 * sin(th1) + m2 * coupler_y + m3 * l3 / 2 * sin(th3));
    constraints {
        /// The loop closes horizontally: crank and coupler end where the rocker ends.
        loop_x: l1 * cos(th1) + l2 * cos(th2) - d - l3 * cos(th3),
        /// The loop closes vertically.
        loop_y: l1 * sin(th1) + l2 * sin(th2) - l3 * sin(th3),
    }
    dependent { th2, th3 }
    // The equilibrium has no closed form: it is found at run time.
    operating_point { none }
}

model! {
    /// A thin uniform disc rolling without slipping on a horizontal plane: the contact point at
    /// (x, y), heading psi (yaw of the rolling direction from +x), lean theta (0 upright) and
    /// spin phi about the disc's axis. Axial inertia m r²/2, diametral m r²/4. Upright rolling
    /// at spin rate `spin` is a steady motion; it is stable above √(g/(3r)).
    pub struct RollingDisc;
    coordinates {
        /// Contact point, m.
        x,
        /// Contact point, m.
        y,
        /// Heading, rad.
        psi,
        /// Lean from the vertical, rad.
        theta,
        /// Spin about the disc's axis, rad.
        phi,
    }
    parameters {
        /// Mass, kg.
        m,
        /// Radius, m.
        r,
        /// Gravitational acceleration, m/s².
        g,
        /// The spin rate of the steady upright rolling to linearise about, rad/s.
        spin,
    }
    // The centre is r above the contact point along the disc's plane: (x + r sin θ sin ψ,
    // y − r sin θ cos ψ, r cos θ).
    let centre_vx = x.dot() + r * cos(theta) * sin(psi) * theta.dot() + r * sin(theta) * cos(psi) * psi.dot();
    let centre_vy = y.dot() - r * cos(theta) * cos(psi) * theta.dot() + r * sin(theta) * sin(psi) * psi.dot();
    let centre_vz = -r * sin(theta) * theta.dot();
    /// Angular velocity on the lean frame's axes: along the rolling direction, the disc's
    /// axis, and in the disc's plane.
    let omega_axis = phi.dot() + psi.dot() * sin(theta);
    let omega_plane = psi.dot() * cos(theta);
    kinetic = m / 2 * (centre_vx.powi(2) + centre_vy.powi(2) + centre_vz.powi(2))
        + m * r.powi(2) / 8 * (theta.dot().powi(2) + omega_plane.powi(2))
        + m * r.powi(2) / 4 * omega_axis.powi(2);
    potential = m * g * r * cos(theta);
    rolling {
        /// No slip along x: the contact point's material velocity vanishes.
        no_slip_x: x.dot() - r * phi.dot() * cos(psi),
        /// No slip along y.
        no_slip_y: y.dot() - r * phi.dot() * sin(psi),
    }
    operating_point { phi.dot() = spin, x.dot() = r * spin }
}
