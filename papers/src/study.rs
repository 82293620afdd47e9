//! The damping-design study, the analogue of the paper's Figs. 4–5: the least-damped time
//! constant against one damping or stiffness constant at a time, the others held nominal, as
//! the general scalar sweeps (`lagrange_study::scalar_sweeps`).

use std::fmt::Write as _;

use anyhow::Result;
use indicatif::ProgressBar;
use lagrange_runtime::model::{with_parameters_of, Model};
use lagrange_study::{csv_field, scalar_sweeps, ScalarPoint, ScalarSweep};

pub use lagrange_study::SweptParameter;

use crate::{least_damped_time_constant_s, Case};

// Zero damping is included to show where the time constant is lost; the cable stiffness starts
// above the least one with an equilibrium (`μ(ω+s)²` ≈ 86–94 lb/ft).

/// The rotary restoring constants, `c1 = c2`.
pub const ROTARY_RESTORING: SweptParameter =
    SweptParameter { name: "c", parameters: &["c1", "c2"], label: "c1 = c2, ft·lb/rad", range: (0.0, 20_000.0) };
/// The rotary damping constants, `k1 = k2`.
pub const ROTARY_DAMPING: SweptParameter =
    SweptParameter { name: "k1", parameters: &["k1", "k2"], label: "k1 = k2, ft·lb·s/rad", range: (0.0, 40_000.0) };
/// The cable damping constant `k3`.
pub const CABLE_DAMPING: SweptParameter =
    SweptParameter { name: "k3", parameters: &["k3"], label: "k3, lb·s/ft", range: (0.0, 300.0) };
/// The cable stiffness `k`.
pub const CABLE_STIFFNESS: SweptParameter =
    SweptParameter { name: "k", parameters: &["k"], label: "k, lb/ft", range: (100.0, 5000.0) };

/// The studies of the paper: Fig. 4 sweeps c and k1 for the symmetric case, Fig. 5 sweeps c, k,
/// k1 and k3 for the nonsymmetric one.
pub const STUDIES: [(Case, SweptParameter); 6] = [
    (Case::Symmetric, ROTARY_RESTORING),
    (Case::Symmetric, ROTARY_DAMPING),
    (Case::Nonsymmetric, ROTARY_RESTORING),
    (Case::Nonsymmetric, CABLE_STIFFNESS),
    (Case::Nonsymmetric, ROTARY_DAMPING),
    (Case::Nonsymmetric, CABLE_DAMPING),
];

/// One sweep: a case, a parameter, and the least-damped time constant along it, s (`None`
/// where some mode does not decay).
pub type Study = ScalarSweep<Case>;

/// One point of a [`Study`].
pub type StudyPoint = ScalarPoint;

/// Values whose time constant is within this fraction of the shortest one count as optimal too
/// (some curves are flat: in the symmetric case the least-damped mode does not depend on c).
pub const OPTIMUM_TOLERANCE: f64 = 1e-3;

/// Runs every study of [`STUDIES`] with `count` points each, in parallel, advancing `progress`
/// by one per point.
///
/// # Errors
///
/// When a point has no equilibrium or an eigenvalue computation fails.
pub fn run_studies<M: Model>(count: usize, progress: &ProgressBar) -> Result<Vec<Study>> {
    let plans = STUDIES
        .iter()
        .map(|&(case, parameter)| Ok((case, with_parameters_of::<M, _>(&case.nominal())?, parameter)))
        .collect::<Result<Vec<_>>>()?;
    scalar_sweeps(&plans, count, least_damped_time_constant_s, progress)
}

/// The studies as one long-format CSV:
/// `case,parameter,value,least_damped_time_constant_s,stable`, the time constant empty where
/// some mode does not decay.
pub fn studies_csv(studies: &[Study]) -> String {
    let mut csv = String::from("case,parameter,value,least_damped_time_constant_s,stable\n");
    for study in studies {
        for point in &study.points {
            // Writing to a String cannot fail.
            let _ = writeln!(
                csv,
                "{},{},{},{},{}",
                study.key.name(),
                study.parameter.name,
                point.value,
                csv_field(point.quantity),
                point.defined()
            );
        }
    }
    csv
}
