use lagrange_derive::model;

model! {
    pub struct Spinner;
    coordinates { q1, q2, q3 }
    parameters { a, b, c }
    inputs { spin, torque }
    prescribed { spin.dot() = q1 }
    let omega = angular_velocity_123(q1, q2, q3) + spin * rotation_123(q1, q2, q3)[2];
    // `torque` has no declared rate, so the energies cannot use it.
    kinetic = dot(omega, diag(a, b, c) * omega) / 2 + torque * q1.dot();
    state { q1, q2, q3, w }
}

fn main() {}
