//! Robe and Kane's elastic satellite, built in code by
//! `lagrange_syntax::families::robe_kane_satellite` with the 3-D kinematics and central-gravity
//! helpers of `lagrange_syntax::space`: two rigid bodies on an elastic connector, attitude by
//! 1-2-3 angles, the system mass centre on a prescribed Kepler orbit (inputs Ω, R, Ṙ).
//!
//! `speed_state_rhs` gives d/dt of the paper's state (p, ṗ, ω, θ, θ̇, ψ) in dimensional time.

include!(concat!(env!("CARGO_MANIFEST_DIR"), "/../generated/robe_kane_paper_gravity.rs"));
include!(concat!(env!("CARGO_MANIFEST_DIR"), "/../generated/robe_kane_potential_gravity.rs"));
include!(concat!(env!("CARGO_MANIFEST_DIR"), "/../generated/robe_kane_exact.rs"));
