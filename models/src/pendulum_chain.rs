//! The 3- and 12-link pendulum chains, built in code by `lagrange_families::pendulum_chain`
//! rather than declared with `model!`; its code is generated like every other model's.
//! The tests check that the generated fingerprint matches the builder's model.

include!(concat!(env!("CARGO_MANIFEST_DIR"), "/../generated/pendulum_chain3.rs"));
include!(concat!(env!("CARGO_MANIFEST_DIR"), "/../generated/pendulum_chain12.rs"));
