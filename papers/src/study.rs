//! The damping-design study, the analogue of the paper's Figs. 4–5: the least-damped time
//! constant against one damping or stiffness constant at a time, the others held nominal.

use std::fmt::Write as _;

use anyhow::{Context, Result};
use indicatif::ProgressBar;
use rayon::prelude::*;

use lagrange_runtime::{with_parameters_of, Model};

use crate::{least_damped_time_constant_s, Case};

/// A constant the study varies: its key in the CSV file, the parameters it sets (both members of
/// a pair), an axis label with the unit, and the range swept.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SweptParameter {
    /// The key in the CSV file: `c`, `k1`, `k3` or `k`.
    pub name: &'static str,
    /// The model's parameters set to the swept value.
    pub parameters: &'static [&'static str],
    /// An axis label with the unit.
    pub label: &'static str,
    /// The range swept.
    pub range: (f64, f64),
}

// Zero damping is included to show where the time constant is lost; the cable stiffness starts
// above the least one with an equilibrium (`μ(ω+s)²` ≈ 86–94 lb/ft).

/// The rotary restoring constants, `c1 = c2`.
pub const ROTARY_RESTORING: SweptParameter = SweptParameter {
    name: "c",
    parameters: &["c1", "c2"],
    label: "c1 = c2, ft·lb/rad",
    range: (0.0, 20_000.0),
};
/// The rotary damping constants, `k1 = k2`.
pub const ROTARY_DAMPING: SweptParameter = SweptParameter {
    name: "k1",
    parameters: &["k1", "k2"],
    label: "k1 = k2, ft·lb·s/rad",
    range: (0.0, 40_000.0),
};
/// The cable damping constant `k3`.
pub const CABLE_DAMPING: SweptParameter = SweptParameter {
    name: "k3",
    parameters: &["k3"],
    label: "k3, lb·s/ft",
    range: (0.0, 300.0),
};
/// The cable stiffness `k`.
pub const CABLE_STIFFNESS: SweptParameter = SweptParameter {
    name: "k",
    parameters: &["k"],
    label: "k, lb/ft",
    range: (100.0, 5000.0),
};

impl SweptParameter {
    /// `model` with this parameter set to `value` (both members of a pair).
    ///
    /// # Errors
    ///
    /// When the model has no such parameter.
    pub fn with_value<M: Model>(self, model: &M, value: f64) -> Result<M> {
        let mut changed = model.clone();
        for name in self.parameters {
            changed.set_parameter(name, value)?;
        }
        Ok(changed)
    }
}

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
    let (low, high) = parameter.range;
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
pub fn run_studies<M: Model>(count: usize, progress: &ProgressBar) -> Result<Vec<Study>> {
    let plans = STUDIES
        .iter()
        .map(|&(case, parameter)| {
            let model = with_parameters_of::<M, _>(&case.nominal())?;
            let nominal = model.parameter(parameter.parameters[0])?;
            Ok((
                case,
                parameter,
                nominal,
                study_values(parameter, nominal, count),
                model,
            ))
        })
        .collect::<Result<Vec<_>>>()?;
    let work: Vec<(usize, f64)> = plans
        .iter()
        .enumerate()
        .flat_map(|(index, plan)| plan.3.iter().map(move |&value| (index, value)))
        .collect();
    progress.set_length(work.len() as u64);
    let results: Vec<Option<f64>> = work
        .par_iter()
        .map(|&(index, value)| {
            let (case, parameter, _, _, model) = &plans[index];
            let time_constant = least_damped_time_constant_s(&parameter.with_value(model, value)?)
                .with_context(|| format!("{} case, {} = {value}", case.name(), parameter.name));
            progress.inc(1);
            time_constant
        })
        .collect::<Result<_>>()?;
    progress.finish_and_clear();
    let mut results = results.into_iter();
    Ok(plans
        .into_iter()
        .map(|(case, parameter, nominal, values, _)| Study {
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
                study.parameter.name,
                point.value,
                time_constant,
                point.stable()
            );
        }
    }
    csv
}
