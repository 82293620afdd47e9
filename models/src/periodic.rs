//! Models whose linearisations have periodic coefficients, analysed by Floquet theory.

use lagrange_runtime::model;

model! {
    /// The Mathieu equation `y'' + (a − 2 q cos 2t) y = 0` (Abramowitz & Stegun's form, with t
    /// for their z): a parametrically excited oscillator of period π. Its stability boundaries
    /// in (q, a) are the characteristic values `a_r(q)` and `b_r(q)`.
    pub struct Mathieu;
    coordinates {
        /// The displacement.
        y,
    }
    parameters {
        /// The constant part of the stiffness.
        a,
        /// The amplitude of the parametric excitation.
        q,
    }
    kinetic = y.dot().powi(2) / 2;
    potential = (a - 2 * q * cos(2 * t)) * y.powi(2) / 2;
    period = pi;
}

model! {
    /// A rigid satellite pitching in an elliptic orbit of any eccentricity 0 ≤ e < 1 under the
    /// gravity gradient, written in the true anomaly ν (Kepler's orbit exactly: ν̇ = n (1 + e cos
    /// ν)² / (1 − e²)^{3/2}, and μ/R³ = n² (1 + e cos ν)³ / (1 − e²)³). The pitch inertia is the
    /// unit and `k` the inertia ratio (A − C)/B in Etkin's axes, so that e = 0 gives ω² = 3 k n².
    /// Its equation is (1 + e cos ν) θ'' − 2 e sin ν (θ' + 1) + 3 k sin θ cos θ = 0; linearised
    /// about θ = 0 (not a solution once e > 0), the orbit's −2 e sin ν is the forcing.
    pub struct EllipticPitchSatellite;
    coordinates {
        /// Pitch from the local vertical, rad.
        theta,
    }
    parameters {
        /// The inertia ratio (A − C)/B.
        k,
        /// The orbit's eccentricity.
        e,
        /// The mean motion, rad/s.
        n,
    }
    independent { nu.dot() = n * (1 + e * cos(nu)).powi(2) / (1 - e.powi(2)).powf(3 / 2) }
    /// μ/R³ of the orbit at ν.
    let tidal = n.powi(2) * (1 + e * cos(nu)).powi(3) / (1 - e.powi(2)).powi(3);
    kinetic = (nu.dot() + theta.dot()).powi(2) / 2;
    potential = 3 * k * tidal * sin(theta).powi(2) / 2;
    operating_point { theta = 0 }
    period = 2 * pi;
}
