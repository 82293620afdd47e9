// A valid family of two variants, never generated: one error for each, at its own name.
use lagrange_derive::model;

model! {
    coordinates { x }
    parameters { m, k, c }
    kinetic = m / 2 * x.dot().powi(2);
    potential = k / 2 * x.powi(2);
    /// Undamped.
    pub struct Undamped {}
    /// Damped.
    pub struct Damped {
        dissipation = c / 2 * x.dot().powi(2);
    }
}

fn main() {}
