// A division by a constant zero is an error at the divisor.
use lagrange_derive::model;

model! {
    pub struct DividedByZero;
    coordinates { x }
    parameters { m, k }
    kinetic = m / 2 * x.dot().powi(2);
    potential = k / 2 * x.powi(2) / (2 - 2);
    dissipation = x.dot().powi(2) * 0.powi(-1);
}

fn main() {}
