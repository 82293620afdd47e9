use lagrange_derive::model;

model! {
    pub struct Top;
    coordinates { q1, q2, q3 }
    parameters { a, b, c }
    // Angular velocity needs coordinates (it uses their rates); dot needs two vectors.
    let omega = angular_velocity_123(q1, 2 * q2, q3);
    kinetic = dot(omega, diag(a, b, c)) / 2;
}

fn main() {}
