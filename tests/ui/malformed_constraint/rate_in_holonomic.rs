// A holonomic constraint with a rate, and one with an acceleration, each reported on the
// offending expression.
use lagrange_derive::model;

model! {
    pub struct Slider;
    coordinates { x, y }
    parameters { m, l }
    kinetic = m / 2 * (x.dot().powi(2) + y.dot().powi(2));
    constraints {
        moving: x.dot() - l * y,
        accelerating: x.ddot() - y,
    }
}

fn main() {}
