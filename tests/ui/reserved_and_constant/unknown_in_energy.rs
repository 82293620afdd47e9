// The operating point's unknown is solved from the equations, so the energies cannot use it.
use lagrange_derive::model;

model! {
    pub struct Hanging;
    coordinates { l }
    parameters { m, k, g, l0 }
    operating_point { l = solve(l_eq) }
    kinetic = m / 2 * l.dot().powi(2);
    potential = k / 2 * (l - l0).powi(2) - m * g * l + k * l_eq * l;
}

fn main() {}
