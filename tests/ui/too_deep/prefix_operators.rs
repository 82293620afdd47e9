// Two hundred prefix minus signs in a row parse recursively: rejected.
use lagrange_derive::model;

model! {
    pub struct Negated;
    coordinates { x }
    parameters { m, k }
    kinetic = m / 2 * x.dot().powi(2);
    potential = k / 2 * --------------------------------------------------------------------------------------------------------------------------------------------------------------------------------------------------------x * x;
}

fn main() {}
