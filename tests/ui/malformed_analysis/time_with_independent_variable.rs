// With an independent variable, time enters only through it.
use lagrange_derive::model;

model! {
    pub struct Pitch;
    coordinates { theta }
    parameters { b, n0, e }
    independent { nu.dot() = n0 * (1 + 2 * e * cos(nu)) }
    small_parameter = n0 * e;
    kinetic = b / 2 * (nu.dot() + theta.dot()).powi(2) * (1 + t);
}

fn main() {}
