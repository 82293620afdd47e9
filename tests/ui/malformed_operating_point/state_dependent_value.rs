// An operating-point value must be a constant: it cannot use a coordinate.
use lagrange_derive::model;

model! {
    pub struct TwoMasses;
    coordinates { x1, x2 }
    parameters { m, k }
    kinetic = m / 2 * (x1.dot().powi(2) + x2.dot().powi(2));
    potential = k / 2 * (x2 - x1).powi(2);
    operating_point { x1 = 0, x2 = x1 }
}

fn main() {}
