// A `let` definition cannot reuse a declared name.
use lagrange_derive::model;

model! {
    pub struct Oscillator;
    coordinates { x }
    parameters { m, k }
    let k = 2 * m;
    kinetic = m / 2 * x.dot().powi(2);
    potential = k / 2 * x.powi(2);
}

fn main() {}
