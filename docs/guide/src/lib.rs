#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

pub mod getting_started {
    #![doc = include_str!("../getting-started.md")]
}

pub mod own_crate {
    #![doc = include_str!("../own-crate.md")]
}

pub mod linear_analysis {
    #![doc = include_str!("../linear-analysis.md")]
}

pub mod simulation {
    #![doc = include_str!("../simulation.md")]
}

pub mod constrained {
    #![doc = include_str!("../constrained.md")]
}

pub mod periodic {
    #![doc = include_str!("../periodic.md")]
}

pub mod papers {
    #![doc = include_str!("../papers.md")]
}

pub mod beyond_rust {
    #![doc = include_str!("../beyond-rust.md")]
}

pub mod fuzzing_and_benchmark {
    #![doc = include_str!("../fuzzing-and-benchmark.md")]
}

/// The repository's README, whose worked example is a doctest here: a README that shows code
/// the runtime no longer accepts fails `cargo test -p lagrange-guide`. Not rendered (the README
/// is read on its own).
#[doc = include_str!("../../../README.md")]
mod readme {}
