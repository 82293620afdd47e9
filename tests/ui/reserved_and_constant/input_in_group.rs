// A group is a constant: it cannot use an input.
use lagrange_derive::model;

model! {
    pub struct Grouped;
    coordinates { x }
    parameters { m, k }
    kinetic = m / 2 * x.dot().powi(2);
    inputs { f }
    potential = k / 2 * x.powi(2);
    forces { x: f }
    nondimensional { time = (k / m).sqrt() * t, energy = k, x = 1 }
    groups { g = f / k }
}

fn main() {}
