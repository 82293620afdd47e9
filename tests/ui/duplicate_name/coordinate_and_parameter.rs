// A name declared twice, here as a coordinate and as a parameter, is reported at the second.
use lagrange_derive::model;

model! {
    pub struct Oscillator;
    coordinates { x }
    parameters { m, x }
    kinetic = m / 2 * x.dot().powi(2);
}

fn main() {}
