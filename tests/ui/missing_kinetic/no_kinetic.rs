// A model without `kinetic = …;` is reported on the model's name.
use lagrange_derive::model;

model! {
    pub struct Spring;
    coordinates { x }
    parameters { k }
    potential = k / 2 * x.powi(2);
}

fn main() {}
