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
