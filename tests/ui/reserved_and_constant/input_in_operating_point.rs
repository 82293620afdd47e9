// An operating-point value must be a constant: it cannot use an input.
use lagrange_derive::model;

model! {
    pub struct Pushed;
    coordinates { x }
    parameters { m, k }
    kinetic = m / 2 * x.dot().powi(2);
    inputs { f }
    potential = k / 2 * x.powi(2);
    forces { x: f }
    operating_point { x = f / k }
}

fn main() {}
