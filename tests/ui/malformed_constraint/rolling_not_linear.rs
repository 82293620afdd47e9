// Rolling constraints must be linear in the rates: a rate inside a function, a rate in a
// denominator, and one without any rate are each reported on the constraint.
use lagrange_derive::model;

model! {
    pub struct Skate;
    coordinates { x, y, psi }
    parameters { m, r }
    kinetic = m / 2 * (x.dot().powi(2) + y.dot().powi(2) + psi.dot().powi(2));
    rolling {
        in_a_function: sin(x.dot()) - r * psi.dot(),
        in_a_denominator: y.dot() - r / psi.dot(),
        without_rates: x - r * psi,
    }
}

fn main() {}
