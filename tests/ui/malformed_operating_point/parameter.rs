// A parameter cannot be given a value in the operating point.
use lagrange_derive::model;

model! {
    pub struct Oscillator;
    coordinates { x }
    parameters { m, k }
    kinetic = m / 2 * x.dot().powi(2);
    potential = k / 2 * x.powi(2);
    operating_point { x = 0, k = 1 }
}

fn main() {}
