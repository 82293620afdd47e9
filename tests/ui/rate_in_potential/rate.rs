// The potential energy cannot use a rate `x.dot()`.
use lagrange_derive::model;

model! {
    pub struct Oscillator;
    coordinates { x }
    parameters { m, k, c }
    kinetic = m / 2 * x.dot().powi(2);
    potential = k / 2 * x.powi(2) + c * x * x.dot();
}

fn main() {}
