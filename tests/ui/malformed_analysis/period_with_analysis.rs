// A periodic linearisation is analysed at run time: `period` with a symbolic analysis section
// (or a small parameter) is an error on that section, and a period must be a constant.
use lagrange_derive::model;

model! {
    pub struct Parametric;
    coordinates { x }
    parameters { m, k, w }
    kinetic = m / 2 * x.dot().powi(2);
    potential = k / 2 * (1 + cos(w * t)) * x.powi(2);
    groups { kappa = k / m }
    small_parameter = w;
    period = 2 * pi / x;
}

fn main() {}
