// A `let` definition is only in scope after it: using it earlier is an unknown identifier.
use lagrange_derive::model;

model! {
    pub struct Pendulum;
    coordinates { theta }
    parameters { m, l, g }
    potential = m * g * height;
    let height = -l * cos(theta);
    kinetic = m / 2 * (l * theta.dot()).powi(2);
}

fn main() {}
