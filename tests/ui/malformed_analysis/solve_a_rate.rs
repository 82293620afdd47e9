use lagrange_derive::model;

model! {
    pub struct Spinner;
    coordinates { r, theta }
    parameters { m, k, s }
    kinetic = m / 2 * (r.dot().powi(2) + (r * theta.dot()).powi(2));
    potential = k / 2 * (r - 1).powi(2);
    operating_point { r = 1, theta.dot() = solve(spin) }
    nondimensional { time = s.powi(2) * t.powi(2), energy = m * s.powi(2) }
}

fn main() {}
