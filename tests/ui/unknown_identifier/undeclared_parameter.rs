// An undeclared name in an expression is reported on that name.
use lagrange_derive::model;

model! {
    pub struct Oscillator;
    coordinates { x }
    parameters { m }
    kinetic = m / 2 * x.dot().powi(2);
    potential = k / 2 * x.powi(2);
}

fn main() {}
