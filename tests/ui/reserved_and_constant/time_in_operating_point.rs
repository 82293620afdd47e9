// An operating-point value cannot depend on time.
use lagrange_derive::model;

model! {
    pub struct Moving;
    coordinates { x }
    parameters { m, k }
    kinetic = m / 2 * x.dot().powi(2);
    potential = k / 2 * x.powi(2);
    operating_point { x = t }
}

fn main() {}
