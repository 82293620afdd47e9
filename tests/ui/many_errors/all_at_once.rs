// Several errors in one model are all reported, each on its own token.
use lagrange_derive::model;

model! {
    pub struct Broken;
    coordinates { x, x }
    parameters { m }
    kinetic = m * x.ddot() + unknown;
    potential = m * x.dot() + x^2;
    dissipation = foo(x);
    operating_point { m = 1 }
}

fn main() {}
