//! Sweeps of one scalar of a model (a design objective such as the least-damped time constant)
//! over one parameter, or over several parameters tied to one value (both members of a
//! symmetric pair), from several base models at once, evaluated in parallel, with the minimum
//! and the range of near-minimal values of each sweep; and the parallel evaluation of any grid
//! with a progress bar, which reports built on the studies use for their own grids.

use std::fmt::Debug;

use anyhow::{Context, Result};
use indicatif::ProgressBar;
use lagrange_runtime::model::Model;
use rayon::prelude::*;

/// A parameter a sweep varies: its key, the model's parameters set to the swept value, an axis
/// label with the unit, and the range swept.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SweptParameter {
    /// The key in the report's files.
    pub name: &'static str,
    /// The model's parameters set to the swept value (together).
    pub parameters: &'static [&'static str],
    /// An axis label with the unit.
    pub label: &'static str,
    /// The range swept.
    pub range: (f64, f64),
}

impl SweptParameter {
    /// `model` with this parameter set to `value` (every one of its model parameters).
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

    /// `count` evenly spaced values over the range, with `nominal` added (so that the nominal
    /// design is on every curve), increasing.
    pub fn values(self, nominal: f64, count: usize) -> Vec<f64> {
        let (low, high) = self.range;
        let steps = count.max(2) - 1;
        let mut values: Vec<f64> = (0..=steps).map(|step| low + (high - low) * step as f64 / steps as f64).collect();
        if !values.contains(&nominal) {
            values.push(nominal);
            values.sort_by(f64::total_cmp);
        }
        values
    }
}

/// One point of a scalar sweep.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScalarPoint {
    /// The swept parameter's value.
    pub value: f64,
    /// The scalar there; `None` where it is not defined (an unstable design's time constant).
    pub quantity: Option<f64>,
}

impl ScalarPoint {
    /// Whether the scalar is defined here.
    pub fn defined(&self) -> bool {
        self.quantity.is_some()
    }
}

/// One sweep: its key (which base model), the parameter, and the scalar along it.
#[derive(Clone, Debug, PartialEq)]
pub struct ScalarSweep<K> {
    /// The base model's key.
    pub key: K,
    /// The swept parameter.
    pub parameter: SweptParameter,
    /// Its value in the base model.
    pub nominal: f64,
    /// The points, by increasing value.
    pub points: Vec<ScalarPoint>,
}

impl<K> ScalarSweep<K> {
    /// The scalar at the nominal value.
    pub fn at_nominal(&self) -> Option<f64> {
        self.points.iter().find(|point| point.value == self.nominal).and_then(|point| point.quantity)
    }

    /// The value with the least scalar, and that scalar.
    pub fn minimum(&self) -> Option<(f64, f64)> {
        self.points
            .iter()
            .filter_map(|point| point.quantity.map(|quantity| (point.value, quantity)))
            .min_by(|left, right| left.1.total_cmp(&right.1))
    }

    /// The smallest and largest values whose scalar is within the fraction `tolerance` of the
    /// least one (a flat minimum is a range).
    pub fn near_minimum(&self, tolerance: f64) -> Option<(f64, f64)> {
        let (_, least) = self.minimum()?;
        let near: Vec<f64> = self
            .points
            .iter()
            .filter(|point| point.quantity.is_some_and(|quantity| quantity <= least * (1.0 + tolerance)))
            .map(|point| point.value)
            .collect();
        Some((*near.first()?, *near.last()?))
    }
}

/// The sweeps of `scalar` over each `(key, base model, parameter)` of `plans`, `count` evenly
/// spaced values each plus the base model's own value, evaluated in parallel; `progress`
/// advances by one per point.
///
/// # Errors
///
/// When a base model lacks its parameter, or `scalar` fails at a point.
pub fn scalar_sweeps<M: Model, K: Copy + Debug + Send + Sync>(
    plans: &[(K, M, SweptParameter)],
    count: usize,
    scalar: impl Fn(&M) -> Result<Option<f64>> + Sync,
    progress: &ProgressBar,
) -> Result<Vec<ScalarSweep<K>>> {
    let plans = plans
        .iter()
        .map(|(key, model, parameter)| {
            let nominal = model.parameter(parameter.parameters[0])?;
            Ok((*key, model, *parameter, nominal, parameter.values(nominal, count)))
        })
        .collect::<Result<Vec<_>>>()?;
    let work: Vec<(usize, f64)> =
        plans.iter().enumerate().flat_map(|(index, plan)| plan.4.iter().map(move |&value| (index, value))).collect();
    progress.set_length(0);
    let results = in_parallel(&work, progress, |&(index, value)| {
        let (key, model, parameter, _, _) = &plans[index];
        scalar(&parameter.with_value(*model, value)?).with_context(|| format!("{key:?}, {} = {value}", parameter.name))
    })?;
    progress.finish_and_clear();
    let mut results = results.into_iter();
    Ok(plans
        .into_iter()
        .map(|(key, _, parameter, nominal, values)| ScalarSweep {
            key,
            parameter,
            nominal,
            points: values.into_iter().map(|value| ScalarPoint { value, quantity: results.next().flatten() }).collect(),
        })
        .collect())
}

/// `evaluate` at each of `items`, in parallel (rayon), in their order; `progress` grows by the
/// number of items and advances by one per evaluation.
///
/// # Errors
///
/// An error of `evaluate` (the first in the items' order).
pub fn in_parallel<T: Sync, R: Send>(
    items: &[T],
    progress: &ProgressBar,
    evaluate: impl Fn(&T) -> Result<R> + Sync,
) -> Result<Vec<R>> {
    progress.inc_length(items.len() as u64);
    items
        .par_iter()
        .map(|item| {
            let result = evaluate(item);
            progress.inc(1);
            result
        })
        .collect()
}

/// Every pair `(a, b)` of `first × second`, `first` outermost.
pub fn grid_pairs(first: &[f64], second: &[f64]) -> Vec<(f64, f64)> {
    first.iter().flat_map(|&a| second.iter().map(move |&b| (a, b))).collect()
}

/// A progress bar counting points, labelled `label`, on stderr and only when stdout and stderr
/// are terminals, so that logs (and a report's text on stdout) stay clean.
pub fn points_progress(label: &str) -> ProgressBar {
    use std::io::IsTerminal;
    let template = format!("{label} {{bar:40}} {{pos}}/{{len}} points");
    match indicatif::ProgressStyle::with_template(&template) {
        Ok(style) if std::io::stdout().is_terminal() && std::io::stderr().is_terminal() => {
            ProgressBar::new(0).with_style(style)
        }
        _ => ProgressBar::hidden(),
    }
}
