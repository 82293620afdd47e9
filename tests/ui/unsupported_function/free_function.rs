// A call of an unknown function `foo(x)` is reported on `foo`.
use lagrange_derive::model;

model! {
    pub struct Oscillator;
    coordinates { x }
    parameters { m, k }
    kinetic = m / 2 * x.dot().powi(2);
    potential = k * foo(x);
}

fn main() {}
