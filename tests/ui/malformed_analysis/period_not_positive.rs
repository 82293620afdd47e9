// A constant period must be positive: it is checked on its token, not at run time.
use lagrange_derive::model;

model! {
    pub struct BackwardsPeriod;
    coordinates { x }
    parameters { m, k, w }
    kinetic = m / 2 * x.dot().powi(2);
    potential = k / 2 * (1 + cos(w * t)) * x.powi(2);
    period = pi - 2 * pi;
}

fn main() {}
