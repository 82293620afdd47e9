// `x.ddot()` in the kinetic energy is an acceleration, reported on `ddot`.
use lagrange_derive::model;

model! {
    pub struct Oscillator;
    coordinates { x }
    parameters { m }
    kinetic = m / 2 * x.dot() * x.ddot();
}

fn main() {}
