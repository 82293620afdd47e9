//! The damping-design study, the analogue of the paper's Figs. 4–5: the least-damped time
//! constant against one damping or stiffness constant at a time, the others held nominal.

use std::fmt::Write as _;

use anyhow::{Context, Result};
use indicatif::ProgressBar;
use rayon::prelude::*;

use crate::{least_damped_time_constant_s, Case, StationModel, StationParameters};

/// A constant the study varies.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SweptParameter {
    /// The rotary restoring constants, `c1 = c2`.
    RotaryRestoring,
    /// The rotary damping constants, `k1 = k2`.
    RotaryDamping,
    /// The cable damping constant `k3`.
    CableDamping,
    /// The cable stiffness `k`.
    CableStiffness,
}

impl SweptParameter {
    /// The parameter's key in the CSV file: `c`, `k1`, `k3` or `k`.
    pub fn name(self) -> &'static str {
        match self {
            SweptParameter::RotaryRestoring => "c",
            SweptParameter::RotaryDamping => "k1",
            SweptParameter::CableDamping => "k3",
            SweptParameter::CableStiffness => "k",
        }
    }

    /// An axis label with the unit.
    pub fn label(self) -> &'static str {
        match self {
            SweptParameter::RotaryRestoring => "c1 = c2, ft·lb/rad",
            SweptParameter::RotaryDamping => "k1 = k2, ft·lb·s/rad",
            SweptParameter::CableDamping => "k3, lb·s/ft",
            SweptParameter::CableStiffness => "k, lb/ft",
        }
    }

    /// The parameter's value in `parameters` (`c1` and `k1` for the paired constants).
    pub fn value(self, parameters: &StationParameters) -> f64 {
        match self {
            SweptParameter::RotaryRestoring => parameters.c1,
            SweptParameter::RotaryDamping => parameters.k1,
            SweptParameter::CableDamping => parameters.k3,
            SweptParameter::CableStiffness => parameters.k,
        }
    }

    /// `parameters` with this parameter set to `value` (both members of a pair).
    pub fn with_value(self, parameters: &StationParameters, value: f64) -> StationParameters {
        let mut changed = *parameters;
        match self {
            SweptParameter::RotaryRestoring => (changed.c1, changed.c2) = (value, value),
            SweptParameter::RotaryDamping => (changed.k1, changed.k2) = (value, value),
            SweptParameter::CableDamping => changed.k3 = value,
            SweptParameter::CableStiffness => changed.k = value,
        }
        changed
    }

    /// The range swept. Zero damping is included to show where the time constant is lost; the
    /// cable stiffness starts above the least one with an equilibrium (`μ(ω+s)²` ≈ 86–94 lb/ft).
    pub fn range(self) -> (f64, f64) {
        match self {
            SweptParameter::RotaryRestoring => (0.0, 20_000.0),
            SweptParameter::RotaryDamping => (0.0, 40_000.0),
            SweptParameter::CableDamping => (0.0, 300.0),
            SweptParameter::CableStiffness => (100.0, 5000.0),
        }
    }
}

/// The studies of the paper: Fig. 4 sweeps c and k1 for the symmetric case, Fig. 5 sweeps c, k,
/// k1 and k3 for the nonsymmetric one.
pub const STUDIES: [(Case, SweptParameter); 6] = [
    (Case::Symmetric, SweptParameter::RotaryRestoring),
    (Case::Symmetric, SweptParameter::RotaryDamping),
    (Case::Nonsymmetric, SweptParameter::RotaryRestoring),
    (Case::Nonsymmetric, SweptParameter::CableStiffness),
    (Case::Nonsymmetric, SweptParameter::RotaryDamping),
    (Case::Nonsymmetric, SweptParameter::CableDamping),
];

/// One point of a study.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StudyPoint {
    /// The swept parameter's value.
    pub value: f64,
    /// The time to `1/e` of the least-damped mode, s; `None` when some mode does not decay.
    pub least_damped_time_constant_s: Option<f64>,
}

impl StudyPoint {
    /// Whether every mode decays.
    pub fn stable(&self) -> bool {
        self.least_damped_time_constant_s.is_some()
    }
}

/// One sweep: a case, a parameter, and the time constant along it.
#[derive(Clone, Debug, PartialEq)]
pub struct Study {
    /// The case, at its nominal parameters apart from the swept one.
    pub case: Case,
    /// The swept parameter.
    pub parameter: SweptParameter,
    /// Its nominal value.
    pub nominal: f64,
    /// The points, by increasing value.
    pub points: Vec<StudyPoint>,
}

/// Values whose time constant is within this fraction of the shortest one count as optimal too
/// (some curves are flat: in the symmetric case the least-damped mode does not depend on c).
pub const OPTIMUM_TOLERANCE: f64 = 1e-3;

impl Study {
    /// The least-damped time constant at the nominal value, s.
    pub fn at_nominal(&self) -> Option<f64> {
        self.points
            .iter()
            .find(|point| point.value == self.nominal)
            .and_then(|point| point.least_damped_time_constant_s)
    }

    /// The smallest and largest values whose time constant is within [`OPTIMUM_TOLERANCE`] of the
    /// shortest one.
    pub fn optimal_range(&self) -> Option<(f64, f64)> {
        let (_, shortest) = self.optimum()?;
        let near: Vec<f64> = self
            .points
            .iter()
            .filter(|point| {
                point
                    .least_damped_time_constant_s
                    .is_some_and(|time| time <= shortest * (1.0 + OPTIMUM_TOLERANCE))
            })
            .map(|point| point.value)
            .collect();
        Some((*near.first()?, *near.last()?))
    }

    /// The value with the shortest least-damped time constant, and that time constant, s.
    pub fn optimum(&self) -> Option<(f64, f64)> {
        self.points
            .iter()
            .filter_map(|point| {
                point
                    .least_damped_time_constant_s
                    .map(|time| (point.value, time))
            })
            .min_by(|left, right| left.1.total_cmp(&right.1))
    }
}

/// `count` evenly spaced values over the parameter's range, with the nominal value added (so
/// that the nominal design is on every curve), increasing.
pub fn study_values(parameter: SweptParameter, nominal: f64, count: usize) -> Vec<f64> {
    let (low, high) = parameter.range();
    let steps = count.max(2) - 1;
    let mut values: Vec<f64> = (0..=steps)
        .map(|step| low + (high - low) * step as f64 / steps as f64)
        .collect();
    if !values.contains(&nominal) {
        values.push(nominal);
        values.sort_by(f64::total_cmp);
    }
    values
}

/// Runs every study of [`STUDIES`] with `count` points each, in parallel, advancing `progress`
/// by one per point.
///
/// # Errors
///
/// When a point has no equilibrium or an eigenvalue computation fails.
pub fn run_studies<M: StationModel>(count: usize, progress: &ProgressBar) -> Result<Vec<Study>> {
    let plans: Vec<(Case, SweptParameter, f64, Vec<f64>)> = STUDIES
        .iter()
        .map(|&(case, parameter)| {
            let nominal = parameter.value(&case.nominal());
            (
                case,
                parameter,
                nominal,
                study_values(parameter, nominal, count),
            )
        })
        .collect();
    let work: Vec<(usize, f64)> = plans
        .iter()
        .enumerate()
        .flat_map(|(index, plan)| plan.3.iter().map(move |&value| (index, value)))
        .collect();
    progress.set_length(work.len() as u64);
    let results: Vec<Option<f64>> = work
        .par_iter()
        .map(|&(index, value)| {
            let (case, parameter, _, _) = &plans[index];
            let parameters = parameter.with_value(&case.nominal(), value);
            let time_constant = least_damped_time_constant_s::<M>(&parameters)
                .with_context(|| format!("{} case, {} = {value}", case.name(), parameter.name()));
            progress.inc(1);
            time_constant
        })
        .collect::<Result<_>>()?;
    progress.finish_and_clear();
    let mut results = results.into_iter();
    Ok(plans
        .into_iter()
        .map(|(case, parameter, nominal, values)| Study {
            case,
            parameter,
            nominal,
            points: values
                .into_iter()
                .map(|value| StudyPoint {
                    value,
                    least_damped_time_constant_s: results.next().flatten(),
                })
                .collect(),
        })
        .collect())
}

/// The studies as one long-format CSV:
/// `case,parameter,value,least_damped_time_constant_s,stable`, the time constant empty where
/// some mode does not decay.
pub fn studies_csv(studies: &[Study]) -> String {
    let mut csv = String::from("case,parameter,value,least_damped_time_constant_s,stable\n");
    for study in studies {
        for point in &study.points {
            let time_constant = point
                .least_damped_time_constant_s
                .map(|time| time.to_string())
                .unwrap_or_default();
            // Writing to a String cannot fail.
            let _ = writeln!(
                csv,
                "{},{},{},{},{}",
                study.case.name(),
                study.parameter.name(),
                point.value,
                time_constant,
                point.stable()
            );
        }
    }
    csv
}
