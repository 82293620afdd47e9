// `Name { … }` adds sections to a variant declared above; a name declared by none is an error
// on it (here a typo of the variant's name).
use lagrange_derive::model;

model! {
    coordinates { x }
    parameters { m, k, c }
    kinetic = m / 2 * x.dot().powi(2);
    /// A damped spring.
    pub struct Damped {
        potential = k / 2 * x.powi(2);
    }
    Dampd {
        dissipation = c / 2 * x.dot().powi(2);
    }
}

fn main() {}
