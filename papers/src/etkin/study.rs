//! The sweeps of the report: the Table I grid, the damping sweeps behind Figs. 3.2–3.3, the
//! response sweep behind Figs. 3.4–3.5, the resonances, and the text anchors of §11–§12.

use std::fmt::Write as _;

use crate::numerics::{refined_maxima, tracked_branches, zeros_on_grid};
use anyhow::{ensure, Context, Result};
use indicatif::ProgressBar;
use lagrange_runtime::model::Model;
use lagrange_runtime::nalgebra::Complex;
use lagrange_study::{csv_field, grid_pairs, in_parallel};

use super::{
    analyse_point, least_damped, table_i_system, Convention, Family, ModalQuantities, PointAnalysis, TABLE_I_B_OVER_A,
    TABLE_I_R,
};

/// The values of `b/a` of the damping sweeps (the paper's Fig. 3.2 shows 1, 5 and 8).
pub const SWEEP_B_OVER_A: [f64; 5] = [1.0, 2.0, 3.0, 5.0, 8.0];

/// The `b/a` whose symmetric mode the damping sweeps also show, and of the anchors (§12).
pub const ANCHOR_B_OVER_A: f64 = 5.0;

/// The damping parameter of the anchors (§11–§12): "near optimum" in the paper.
pub const ANCHOR_R: f64 = 0.4;

/// The damping sweeps' values of `r`: 0 to 1 in steps of 0.01.
pub fn sweep_r_values() -> Vec<f64> {
    (0..=100).map(|step| step as f64 / 100.0).collect()
}

/// The response sweep's values of `b/a`: 1 to 11 in steps of 0.01, fine enough for the
/// resonances near 2.3 and 4.2 to show.
pub fn response_b_over_a_values() -> Vec<f64> {
    (0..=1000).map(|step| 1.0 + step as f64 / 100.0).collect()
}

/// The Table I grid, `b/a` outer and `r` inner, analysed in parallel; advances `progress` by
/// one per point.
///
/// # Errors
///
/// When a point's analysis fails.
pub fn run_table<M: Model>(convention: Convention, progress: &ProgressBar) -> Result<Vec<PointAnalysis>> {
    let grid = grid_pairs(&TABLE_I_B_OVER_A, &TABLE_I_R);
    in_parallel(&grid, progress, |&(b_over_a, r)| {
        analyse_point::<M>(b_over_a, r, convention).with_context(|| format!("b/a = {b_over_a}, r = {r}"))
    })
}

/// One point of a damping sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepPoint {
    /// The damping parameter.
    pub r: f64,
    /// The least-damped antisymmetric mode.
    pub least_damped_antisymmetric: ModalQuantities,
    /// The roots of the antisymmetric modes (of a pair, the member with positive imaginary
    /// part).
    pub antisymmetric_roots: Vec<Complex<f64>>,
    /// Counts, along the sweep, the places where another antisymmetric mode becomes the least
    /// damped (so its period jumps): the least-damped root continues, by nearest distance, a
    /// root of the previous point other than that point's least-damped one.
    pub least_damped_branch: usize,
    /// The least-damped symmetric mode.
    pub least_damped_symmetric: ModalQuantities,
}

/// A damping sweep at one `b/a`.
#[derive(Clone, Debug, PartialEq)]
pub struct DampingSweep {
    /// `b/a`.
    pub b_over_a: f64,
    /// The points, by increasing `r`.
    pub points: Vec<SweepPoint>,
}

/// The least-damped mode of each family at one `(b/a, r)`.
fn least_damped_pair<M: Model>(b_over_a: f64, r: f64, convention: Convention) -> Result<SweepPoint> {
    let modes = table_i_system::<M>(b_over_a, r, convention)?.modes()?;
    let pick = |family: Family| {
        least_damped(&modes, family).with_context(|| format!("no {} mode at b/a = {b_over_a}, r = {r}", family.name()))
    };
    Ok(SweepPoint {
        r,
        least_damped_antisymmetric: pick(Family::Antisymmetric)?,
        least_damped_symmetric: pick(Family::Symmetric)?,
        antisymmetric_roots: modes
            .iter()
            .filter(|mode| mode.family == Family::Antisymmetric)
            .map(|mode| mode.root)
            .collect(),
        least_damped_branch: 0,
    })
}

/// Numbers the branches of the least-damped antisymmetric mode along a sweep.
fn number_branches(points: &mut [SweepPoint]) {
    let along = points.iter().map(|point| {
        let roots = &point.antisymmetric_roots[..];
        (roots, point.least_damped_antisymmetric.root)
    });
    for (branch, point) in tracked_branches(along).into_iter().zip(points) {
        point.least_damped_branch = branch;
    }
}

/// The damping sweeps at [`SWEEP_B_OVER_A`] over [`sweep_r_values`], in parallel.
///
/// # Errors
///
/// When a point's roots cannot be computed.
pub fn run_damping_sweeps<M: Model>(convention: Convention, progress: &ProgressBar) -> Result<Vec<DampingSweep>> {
    let r_values = sweep_r_values();
    let work = grid_pairs(&SWEEP_B_OVER_A, &r_values);
    let points = in_parallel(&work, progress, |&(b_over_a, r)| least_damped_pair::<M>(b_over_a, r, convention))?;
    let mut points = points.into_iter();
    Ok(SWEEP_B_OVER_A
        .iter()
        .map(|&b_over_a| {
            let mut points: Vec<SweepPoint> = points.by_ref().take(r_values.len()).collect();
            number_branches(&mut points);
            DampingSweep { b_over_a, points }
        })
        .collect())
}

/// The response amplitudes along `b/a` at one `r`; `None` where the response does not exist
/// (exactly at an undamped resonance).
#[derive(Clone, Debug, PartialEq)]
pub struct ResponseCurve {
    /// The damping parameter.
    pub r: f64,
    /// `|θ0/e|` at each `b/a` of the sweep.
    pub theta: Vec<Option<f64>>,
    /// `|α0/e|` at each `b/a` of the sweep.
    pub alpha: Vec<Option<f64>>,
}

/// The response sweep: `|θ0/e|` and `|α0/e|` against `b/a` for each `r` of Table I.
#[derive(Clone, Debug, PartialEq)]
pub struct ResponseSweep {
    /// The values of `b/a`.
    pub b_over_a: Vec<f64>,
    /// One curve per `r`, in the order of [`TABLE_I_R`].
    pub curves: Vec<ResponseCurve>,
}

/// `(|θ0/e|, |α0/e|)` at one Table I point, `None` where the response does not exist.
fn amplitudes<M: Model>(b_over_a: f64, r: f64, convention: Convention) -> Result<Option<(f64, f64)>> {
    let response = table_i_system::<M>(b_over_a, r, convention)?.response()?;
    Ok(response.map(|response| (response.theta.norm(), response.alpha.norm())))
}

/// The response sweep over [`response_b_over_a_values`] and [`TABLE_I_R`], in parallel.
///
/// # Errors
///
/// When a point's response cannot be computed.
pub fn run_response_sweep<M: Model>(convention: Convention, progress: &ProgressBar) -> Result<ResponseSweep> {
    let b_over_a = response_b_over_a_values();
    let work = grid_pairs(&TABLE_I_R, &b_over_a);
    let values = in_parallel(&work, progress, |&(r, x)| {
        amplitudes::<M>(x, r, convention).with_context(|| format!("response at b/a = {x}, r = {r}"))
    })?;
    let curves = TABLE_I_R
        .iter()
        .zip(values.chunks(b_over_a.len()))
        .map(|(&r, chunk)| ResponseCurve {
            r,
            theta: chunk.iter().map(|value| value.map(|(theta, _)| theta)).collect(),
            alpha: chunk.iter().map(|value| value.map(|(_, alpha)| alpha)).collect(),
        })
        .collect();
    Ok(ResponseSweep { b_over_a, curves })
}

/// A local maximum of a response amplitude along `b/a`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Peak {
    /// Where, refined between the neighbouring grid points.
    pub b_over_a: f64,
    /// The amplitude there (per unit `e`).
    pub amplitude: f64,
}

/// The local maxima of `|θ0/e|` and `|α0/e|` along `b/a` at one `r`.
#[derive(Clone, Debug, PartialEq)]
pub struct ResponsePeaks {
    /// The damping parameter.
    pub r: f64,
    /// The maxima of `|θ0/e|`, by increasing `b/a`.
    pub theta: Vec<Peak>,
    /// The maxima of `|α0/e|`, by increasing `b/a`.
    pub alpha: Vec<Peak>,
}

/// The resonances: where a natural period of the pitch motion is one orbit (§11).
#[derive(Clone, Debug, PartialEq)]
pub struct Resonances {
    /// The `b/a` where the undamped (`r = 0`, free-hinge) antisymmetric quartic has the root
    /// `λ = i`: its value at `i`, `T0 − T2 + T4`, changes sign.
    pub free_hinge: Vec<f64>,
    /// The `b/a` where the rigid satellite (hinges locked, `r → ∞`) pitches with a period of one
    /// orbit: `K_θθ = M_θθ`, that is `3 I4 = I`.
    pub locked: Vec<f64>,
    /// The response peaks at each `r` of the response sweep.
    pub peaks: Vec<ResponsePeaks>,
}

/// The local maxima of one amplitude curve, refined on the model. A grid point where the
/// response does not exist (an exact resonance) is a peak of infinite amplitude.
fn peaks_of<M: Model>(
    grid: &[f64],
    curve: &[Option<f64>],
    r: f64,
    convention: Convention,
    pick: fn((f64, f64)) -> f64,
) -> Result<Vec<Peak>> {
    let amplitude = |x: f64| -> Result<f64> { Ok(amplitudes::<M>(x, r, convention)?.map_or(f64::INFINITY, pick)) };
    let maxima = refined_maxima(grid, curve, 1e-10, amplitude)?;
    let peak = |(b_over_a, amplitude)| Peak { b_over_a, amplitude };
    Ok(maxima.into_iter().map(peak).collect())
}

/// The resonances and the response peaks of the sweep.
///
/// # Errors
///
/// When the sweep is not over [`TABLE_I_R`] or a model evaluation fails.
pub fn find_resonances<M: Model>(convention: Convention, sweep: &ResponseSweep) -> Result<Resonances> {
    let grid = &sweep.b_over_a;
    let free_hinge = zeros_on_grid(grid, |x| -> Result<f64> {
        let quartic = table_i_system::<M>(x, 0.0, convention)?.factors.1;
        // The quartic at λ = i: with r = 0 its odd coefficients vanish, and the value is real.
        Ok(quartic[0] - quartic[2] + quartic[4])
    })?;
    let locked = zeros_on_grid(grid, |x| -> Result<f64> {
        let system = table_i_system::<M>(x, 0.0, convention)?;
        Ok(system.stiffness[(0, 0)] - system.mass[(0, 0)])
    })?;
    ensure!(
        sweep.curves.len() == TABLE_I_R.len(),
        "the response sweep has {} curves, not one per r of Table I",
        sweep.curves.len()
    );
    let peaks = in_parallel(&sweep.curves, &ProgressBar::hidden(), |curve| {
        Ok(ResponsePeaks {
            r: curve.r,
            theta: peaks_of::<M>(grid, &curve.theta, curve.r, convention, |(theta, _)| theta)?,
            alpha: peaks_of::<M>(grid, &curve.alpha, curve.r, convention, |(_, alpha)| alpha)?,
        })
    })?;
    Ok(Resonances { free_hinge, locked, peaks })
}

/// The report's numbers for the statements of §11–§12 at `b/a = 5` (and `r = 0.4`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Anchors {
    /// Orbits to half amplitude of the least-damped antisymmetric mode at `r = 0.4`.
    pub least_damped_orbits_to_half: f64,
    /// Its amplitude after one orbit, `0.5^(1/t½)`.
    pub amplitude_after_one_orbit: f64,
    /// The least and greatest period of the symmetric mode over the `r` of Table I, orbits.
    pub symmetric_period_range: (f64, f64),
    /// The `r` above which the symmetric mode decays faster than the least-damped antisymmetric
    /// one, if there is one in `(0, 1]`.
    pub symmetric_faster_above_r: Option<f64>,
    /// `|θ0/e|` at `r = 0.4`.
    pub abs_theta0_over_e: f64,
    /// `|α0/e|` at `r = 0.4`.
    pub abs_alpha0_over_e: f64,
}

/// The anchors of §11–§12, computed on the model.
///
/// # Errors
///
/// When a model evaluation fails or the response at the anchor does not exist.
pub fn anchors<M: Model>(convention: Convention) -> Result<Anchors> {
    let at_anchor = least_damped_pair::<M>(ANCHOR_B_OVER_A, ANCHOR_R, convention)?;
    let least_damped_orbits_to_half =
        at_anchor.least_damped_antisymmetric.orbits_to_half.context("the least-damped antisymmetric mode grows")?;
    let periods: Vec<f64> = TABLE_I_R
        .iter()
        .map(|&r| {
            let modes = table_i_system::<M>(ANCHOR_B_OVER_A, r, convention)?.modes()?;
            least_damped(&modes, Family::Symmetric)
                .and_then(|mode| mode.period_orbits)
                .with_context(|| format!("the symmetric mode does not oscillate at b/a = 5, r = {r}"))
        })
        .collect::<Result<_>>()?;
    let symmetric_period_range = periods
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(low, high), &period| (low.min(period), high.max(period)));
    // σ_symmetric − σ_antisymmetric; r = 0 is left out, where both vanish.
    let decay_difference = |r: f64| -> Result<f64> {
        let point = least_damped_pair::<M>(ANCHOR_B_OVER_A, r, convention)?;
        Ok(point.least_damped_symmetric.sigma - point.least_damped_antisymmetric.sigma)
    };
    let crossings = zeros_on_grid(&sweep_r_values()[1..], decay_difference)?;
    let response = table_i_system::<M>(ANCHOR_B_OVER_A, ANCHOR_R, convention)?
        .response()?
        .context("no steady response at b/a = 5, r = 0.4")?;
    Ok(Anchors {
        least_damped_orbits_to_half,
        amplitude_after_one_orbit: 0.5_f64.powf(1.0 / least_damped_orbits_to_half),
        symmetric_period_range,
        symmetric_faster_above_r: crossings.first().copied(),
        abs_theta0_over_e: response.theta.norm(),
        abs_alpha0_over_e: response.alpha.norm(),
    })
}

/// The modes of the Table I grid as CSV:
/// `b_over_a,r,family,kind,orbits_to_half,period_orbits,damping_ratio`, one row per oscillatory
/// pair or real root; blank where a quantity is not defined, `inf` when a mode is undamped.
pub fn modes_csv(table: &[PointAnalysis]) -> String {
    let mut csv = String::from("b_over_a,r,family,kind,orbits_to_half,period_orbits,damping_ratio\n");
    for point in table {
        for mode in &point.modes {
            // Writing to a String cannot fail.
            let _ = writeln!(
                csv,
                "{},{},{},{},{},{},{}",
                point.b_over_a,
                point.r,
                mode.family.name(),
                mode.kind.name(),
                csv_field(mode.orbits_to_half),
                csv_field(mode.period_orbits),
                csv_field(mode.damping_ratio)
            );
        }
    }
    csv
}
