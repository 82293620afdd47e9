// Two variants of one name would be two definitions of one type.
use lagrange_derive::model;

model! {
    coordinates { x }
    parameters { m, k }
    kinetic = m / 2 * x.dot().powi(2);
    pub struct Spring {
        potential = k / 2 * x.powi(2);
    }
    pub struct Spring {
        potential = k * x.powi(4);
    }
}

fn main() {}
