//! Etkin's articulated gravity-oriented satellite and a rigid satellite in pitch, built in code by
//! `lagrange_families::{etkin_satellite, rigid_pitch_satellite}` with the orbital
//! helpers of `lagrange_syntax::orbital`; their code is generated like every other model's.
//!
//! With an independent variable, the generated functions' time argument `t` is the true anomaly
//! ν and the rates are `d/dν`.

include!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../generated/etkin_satellite.rs"
));
include!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../generated/rigid_pitch_satellite.rs"
));
include!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../generated/etkin_satellite_eccentric.rs"
));
