// One `model!` declares either one model or a family of variants, not both.
use lagrange_derive::model;

model! {
    pub struct Single;
    coordinates { x }
    parameters { m, k }
    kinetic = m / 2 * x.dot().powi(2);
    pub struct Variant {
        potential = k / 2 * x.powi(2);
    }
}

fn main() {}
