//! The rotating space station–cable–counterweight of Bainum, Harkness and Stuiver, "Motion and
//! Stability of a Rotating Space Station-Cable-Counterweight Configuration" (J. Spacecraft,
//! 1972): two rigid bodies joined by an extensible massless cable, spinning in the orbital plane
//! of a circular orbit.
//!
//! Written from the paper's own definitions only: T from its Eqs. (1)–(8), V from (10) and
//! (12), the Rayleigh function from (14) (with the paper's typo `k2 φ̇1²` read as `k2 φ̇2²`).
//! Nothing of its equations of motion is typed in; `cargo lagrange generate` derives them, finds
//! the steady spin's cable length (Eq. 47), removes the cyclic angle θ by its first integral
//! (Eqs. 20/26), and writes the linear equations in the paper's groups and coefficients
//! a1–a18 (Appendix). See `../shared/reference/bainum-coefficients.md` for the paper's errors.

use lagrange_runtime::model;

model! {
    /// Station (body 1) and counterweight (body 2) joined by an extensible massless cable,
    /// spinning at rate s in the plane of a circular orbit of rate ω. Units are the paper's:
    /// slug, ft, s, lb, rad.
    pub struct StationCableCounterweight;
    coordinates {
        /// Cable length between the attachment points, ft.
        l,
        /// Spin angle of the cable line relative to the local vertical, rad (cyclic).
        theta,
        /// Rotation of the station relative to the cable line, rad.
        phi1,
        /// Rotation of the counterweight relative to the cable line, rad.
        phi2,
    }
    parameters {
        /// Orbit rate ω, rad/s.
        omega,
        /// Nominal spin rate s of the cable line relative to the local vertical, rad/s.
        s,
        /// Station mass, slug.
        m1,
        /// Counterweight mass, slug.
        m2,
        /// Station attachment arm (attachment point to mass centre), ft.
        rho1,
        /// Counterweight attachment arm, ft.
        rho2,
        /// Station moment of inertia about its spin axis, slug·ft².
        i1,
        /// Counterweight moment of inertia about its spin axis, slug·ft².
        i2,
        /// Cable spring constant, lb/ft.
        k,
        /// Unstressed cable length, ft.
        l0,
        /// Station rotational restoring constant, ft·lb/rad.
        c1,
        /// Counterweight rotational restoring constant, ft·lb/rad.
        c2,
        /// Station rotational damping constant, ft·lb·s/rad.
        k1,
        /// Counterweight rotational damping constant, ft·lb·s/rad.
        k2,
        /// Cable damping constant, lb·s/ft.
        k3,
    }
    /// Reduced mass μ = m1 m2/(m1 + m2), Eq. (7).
    let mu = m1 * m2 / (m1 + m2);
    /// Absolute rate of the cable line, γ = ω + θ̇.
    let gamma_rate = omega + theta.dot();
    /// Absolute rate of the station, ω_y1 = ω + θ̇ + φ̇1.
    let body1_rate = gamma_rate + phi1.dot();
    /// Absolute rate of the counterweight, ω_y2 = ω + θ̇ + φ̇2.
    let body2_rate = gamma_rate + phi2.dot();
    /// Relative velocity of the mass centres along the cable, Eq. (8).
    let u_along = l.dot() - body1_rate * rho1 * sin(phi1) - body2_rate * rho2 * sin(phi2);
    /// Relative velocity of the mass centres across the cable, Eq. (8).
    let u_across = gamma_rate * l + body1_rate * rho1 * cos(phi1) + body2_rate * rho2 * cos(phi2);
    // Eq. (7) without its constant orbital term ½(m1 + m2)R²ω².
    kinetic = i1 / 2 * body1_rate.powi(2) + i2 / 2 * body2_rate.powi(2) + mu / 2 * (u_along.powi(2) + u_across.powi(2));
    potential = k / 2 * (l - l0).powi(2) + (c1 * phi1.powi(2) + c2 * phi2.powi(2)) / 2;
    dissipation = (k1 * phi1.dot().powi(2) + k2 * phi2.dot().powi(2) + k3 * l.dot().powi(2)) / 2;
    // The steady spin: the cable length l_eq is solved from the l-equation (Eqs. 21, 47).
    operating_point { l = solve(l_eq), theta.dot() = s, phi1 = 0, phi2 = 0 }
    // τ = s t, l̄ = (l − l_eq)/l_eq; the l-equation is divided by μ l_eq s² and the others by
    // μ l_eq² s², which is multiplying each by its scale over the energy unit μ l_eq² s².
    nondimensional {
        time = s * t,
        energy = mu * l_eq.powi(2) * s.powi(2),
        l = l_eq,
    }
    // The paper's Appendix groups, with k̄i and c̄i in their dimensionally consistent form and
    // k̄3 added (reference §2).
    groups {
        i1_bar = i1 / (mu * l_eq.powi(2)),
        i2_bar = i2 / (mu * l_eq.powi(2)),
        rho1_bar = rho1 / l_eq,
        rho2_bar = rho2 / l_eq,
        gamma = 1 + omega / s,
        k_bar = k / (mu * s.powi(2)),
        k3_bar = k3 / (mu * s),
        k1_bar = k1 / (mu * l_eq.powi(2) * s),
        k2_bar = k2 / (mu * l_eq.powi(2) * s),
        c1_bar = c1 / (mu * l_eq.powi(2) * s.powi(2)),
        c2_bar = c2 / (mu * l_eq.powi(2) * s.powi(2)),
        l_bar = 1 + rho1_bar + rho2_bar,
    }
    // a1–a18 by their places in the paper's linear equations (22)–(25): rows are equations,
    // columns coordinates (θ's column is the paper's β = θ − s t).
    coefficients {
        a1 = mass(theta, theta),
        a2 = mass(theta, phi1),
        a3 = mass(theta, phi2),
        a4 = damping(theta, l),
        a5 = damping(l, l),
        // a6 a12 is the φ1–φ2 coupling stiffness of (24), so a6 is that over a12 = mass(phi1, phi2);
        a6 = stiffness(phi1, phi2) / mass(phi1, phi2),
        a7 = mass(phi1, phi1),
        a8 = damping(phi1, phi1),
        a9 = stiffness(phi1, phi1),
        a10 = mass(phi1, theta),
        a11 = damping(phi1, l),
        a12 = mass(phi1, phi2),
        a13 = mass(phi2, phi2),
        a14 = damping(phi2, phi2),
        a15 = stiffness(phi2, phi2),
        a16 = mass(phi2, theta),
        a17 = damping(phi2, l),
        // the l̄ stiffness of (22) is a6 + a18.
        a18 = stiffness(l, l) - a6,
    }
}
