// An operating-point entry must be an assignment `q = value`.
use lagrange_derive::model;

model! {
    pub struct Oscillator;
    coordinates { x }
    parameters { m, k }
    kinetic = m / 2 * x.dot().powi(2);
    potential = k / 2 * x.powi(2);
    operating_point { x }
}

fn main() {}
