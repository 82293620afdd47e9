// A Rust float method outside the model language, `x.ln_1p()`, is reported on the method.
use lagrange_derive::model;

model! {
    pub struct Oscillator;
    coordinates { x }
    parameters { m, k }
    kinetic = m / 2 * x.dot().powi(2);
    potential = k * x.ln_1p();
}

fn main() {}
