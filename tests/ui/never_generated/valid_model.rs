// A valid model whose code was never generated: the error tells the user to run the xtask.
use lagrange_derive::model;

model! {
    pub struct NeverGenerated;
    coordinates { x }
    parameters { m, k }
    kinetic = m / 2 * x.dot().powi(2);
    potential = k / 2 * x.powi(2);
}

fn main() {}
