// A `let` that uses a rate carries it: the potential cannot use it either.
use lagrange_derive::model;

model! {
    pub struct Oscillator;
    coordinates { x }
    parameters { m }
    let speed = x.dot();
    kinetic = m / 2 * speed.powi(2);
    potential = m * speed;
}

fn main() {}
