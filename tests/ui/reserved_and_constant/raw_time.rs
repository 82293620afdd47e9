// `r#t` is the identifier `t`, reserved for time: it cannot name a coordinate.
use lagrange_derive::model;

model! {
    pub struct RawTime;
    coordinates { r#t }
    parameters { m }
    kinetic = m / 2 * t.dot().powi(2);
}

fn main() {}
