use lagrange_derive::model;

model! {
    pub struct Top;
    coordinates { q1, q2, q3 }
    parameters { a, b, c }
    let omega = angular_velocity_123(q1, q2, q3);
    // A vector where an energy (a scalar) is expected, and a product of two vectors.
    kinetic = omega;
    potential = omega * omega;
}

fn main() {}
