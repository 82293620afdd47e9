// `x.dot().dot()` in the kinetic energy is an acceleration, reported on the second `dot`.
use lagrange_derive::model;

model! {
    pub struct Oscillator;
    coordinates { x }
    parameters { m }
    kinetic = m / 2 * x.dot() * x.dot().dot();
}

fn main() {}
