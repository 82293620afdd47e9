// An error in a section the variants share is reported once, at its token, not once per
// variant; an error in a variant's own section is reported at that section.
use lagrange_derive::model;

model! {
    coordinates { x }
    parameters { m, k }
    kinetic = m / 2 * speed * x.dot();
    pub struct Linear {
        potential = k / 2 * x.powi(2);
    }
    pub struct Stiff {
        potential = k * x.powi(4);
        potential = k * x.powi(2);
    }
}

fn main() {}
