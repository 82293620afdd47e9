// `dependent` must list one coordinate per holonomic constraint; a constrained model cannot
// take generalized speeds; two constraints cannot share a name.
use lagrange_derive::model;

model! {
    pub struct Loop;
    coordinates { a, b }
    parameters { m, l }
    kinetic = m / 2 * (a.dot().powi(2) + b.dot().powi(2));
    constraints {
        closure: a - l * b,
        closure: a + b,
    }
    dependent { a, b.dot() }
    speeds { w = a.dot() }
}

fn main() {}
