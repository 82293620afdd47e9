// Without an operating point there is no linearisation: the sections that analyse one would
// have no effect, and each is an error on its keyword rather than silently ignored.
use lagrange_derive::model;

model! {
    pub struct Unanalysable;
    coordinates { x }
    parameters { m, k, e }
    kinetic = m / 2 * x.dot().powi(2);
    potential = k / 2 * x.powi(2);
    operating_point { none }
    nondimensional { time = sqrt(k / m) * t, energy = k }
    groups { ratio = e / m }
    coefficients { a1 = mass(x, x) }
    small_parameter = e;
}

fn main() {}
