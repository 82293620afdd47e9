use lagrange_derive::model;

model! {
    pub struct Spinner;
    coordinates { r, theta }
    parameters { m, k, s }
    kinetic = m / 2 * (r.dot().powi(2) + (r * theta.dot()).powi(2));
    potential = k / 2 * (r - 1).powi(2);
    operating_point { r = solve(r_eq), theta.dot() = s }
    groups { stiffness_ratio = mass(r, r) / k }
}

fn main() {}
