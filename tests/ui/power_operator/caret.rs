// `x^2` is exclusive or in Rust: the error, on `^`, names `x.powi(2)`.
use lagrange_derive::model;

model! {
    pub struct Oscillator;
    coordinates { x }
    parameters { m, k }
    kinetic = m / 2 * x.dot().powi(2);
    potential = k / 2 * x^2;
}

fn main() {}
