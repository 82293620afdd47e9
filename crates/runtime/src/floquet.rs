//! Linear systems with periodic coefficients, `δẋ = A(t) δx (+ b(t))`, `A(t + T) = A(t)`:
//! the monodromy matrix over one period, Floquet multipliers and characteristic exponents, a
//! stability verdict, the periodic forced response by shooting, and stability boundaries by
//! bisection.

use crate::integrate::{trajectory, StepLimits, Tolerances};
use crate::linear;
use crate::modal::eigenvalues_dynamic;
use crate::traits::PeriodicLinearized;
use crate::Error;
use nalgebra::{Complex, DMatrix, SMatrix, SVector};

/// Whether the periodic system is stable, by its largest multiplier modulus `ρ`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FloquetStability {
    /// `ρ < 1 − tolerance`: every solution decays.
    AsymptoticallyStable,
    /// `ρ` within the tolerance of 1: bounded (a conservative system's stable region), or on a
    /// boundary.
    Marginal,
    /// `ρ > 1 + tolerance`: some solution grows.
    Unstable,
}

/// The Floquet analysis of `ẋ = A(t) x` over one period.
#[derive(Clone, Debug, PartialEq)]
pub struct Floquet {
    /// The period `T`.
    pub period: f64,
    /// The monodromy matrix `Φ(T)`, `Φ(0) = I`.
    pub monodromy: DMatrix<f64>,
    /// The multipliers (eigenvalues of `Φ(T)`), by decreasing modulus, a conjugate pair with
    /// the positive imaginary part first.
    pub multipliers: Vec<Complex<f64>>,
    /// The characteristic exponents `ln μ / T`, in the multipliers' order (imaginary parts in
    /// `(−π/T, π/T]`).
    pub exponents: Vec<Complex<f64>>,
    /// The largest multiplier modulus `ρ`.
    pub largest_modulus: f64,
    /// How far `det Φ(T)` is from Liouville's `exp(∫ tr A dt)`, relative: a measure of what the
    /// integration's tolerance leaves of the multipliers' accuracy.
    pub liouville_error: f64,
    /// The verdict, with the tolerance `max(10⁻⁸, 100 · liouville_error)` around `ρ = 1`.
    pub stability: FloquetStability,
}

impl Floquet {
    /// The period of each exponent's oscillation, `2π / |Im ρ|`, in the unit of the independent
    /// variable (time, or the true anomaly ν), `None` where it does not oscillate. The
    /// exponents' imaginary parts are defined modulo `2π/T`; these are the principal ones.
    pub fn oscillation_periods(&self) -> Vec<Option<f64>> {
        self.exponents
            .iter()
            .map(|exponent| {
                (exponent.im.abs() > 1e-12 / self.period).then(|| std::f64::consts::TAU / exponent.im.abs())
            })
            .collect()
    }

    /// For a model in the true anomaly ν: the oscillation periods in orbits (2π of ν each).
    pub fn oscillation_periods_in_orbits(&self) -> Vec<Option<f64>> {
        self.oscillation_periods()
            .into_iter()
            .map(|period| period.map(|period| period / std::f64::consts::TAU))
            .collect()
    }

    /// For a model in the true anomaly ν: the oscillation periods in seconds, for an orbit of
    /// mean motion `mean_motion` (rad/s; one orbit lasts 2π/n).
    pub fn oscillation_periods_in_seconds(&self, mean_motion: f64) -> Vec<Option<f64>> {
        self.oscillation_periods_in_orbits()
            .into_iter()
            .map(|orbits| orbits.map(|orbits| orbits * std::f64::consts::TAU / mean_motion))
            .collect()
    }

    /// The multipliers paired as those of a conservative (Hamiltonian) system come, `μ` with
    /// `1/μ` (a conjugate pair on the unit circle pairs with itself): greedily, in the order of
    /// [`Floquet::multipliers`], each with the unpaired one that brings `μ μ'` nearest 1, within
    /// `10⁻⁶`. Multipliers without such a partner (a damped system's) are left out.
    pub fn reciprocal_pairs(&self) -> Vec<(Complex<f64>, Complex<f64>)> {
        let mut paired = vec![false; self.multipliers.len()];
        let mut pairs = Vec::new();
        for (i, &first) in self.multipliers.iter().enumerate() {
            if paired[i] {
                continue;
            }
            let partner = (i + 1..self.multipliers.len())
                .filter(|&j| !paired[j])
                .map(|j| (j, (first * self.multipliers[j] - 1.0).norm()))
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .filter(|(_, distance)| *distance < 1e-6);
            if let Some((j, _)) = partner {
                paired[i] = true;
                paired[j] = true;
                pairs.push((first, self.multipliers[j]));
            }
        }
        pairs
    }

    /// A warning when the integration's tolerance limits the multipliers' accuracy (the
    /// Liouville error exceeds 10⁻⁶), else `None`.
    pub fn accuracy_warning(&self) -> Option<String> {
        (self.liouville_error > 1e-6).then(|| {
            format!(
                "det Φ(T) differs from Liouville's exp(∫ tr A) by {:.1e} (relative): tighten the integration tolerance for multipliers this close",
                self.liouville_error
            )
        })
    }
}

/// The default tolerances of a Floquet analysis: tight, since multipliers near the unit circle
/// decide stability.
pub fn floquet_tolerances() -> Tolerances {
    Tolerances::new(1e-12, 1e-14)
}

/// The monodromy matrix of `ẋ = A(t) x` from `t0` over `period`, column by column.
///
/// # Errors
///
/// [`Error::InvalidArgument`] for a period that is not positive and finite, and any error of
/// `a` or of [`trajectory`].
pub fn monodromy<const NX: usize>(
    a: &impl Fn(f64) -> Result<SMatrix<f64, NX, NX>, Error>,
    t0: f64,
    period: f64,
    tolerances: &Tolerances,
) -> Result<SMatrix<f64, NX, NX>, Error> {
    if !(period.is_finite() && period > 0.0 && t0.is_finite()) {
        return Err(Error::InvalidArgument(format!(
            "a Floquet analysis needs a positive, finite period and start time, not T = {period}, t0 = {t0}"
        )));
    }
    let mut result = SMatrix::<f64, NX, NX>::zeros();
    for column in 0..NX {
        let mut start = SVector::<f64, NX>::zeros();
        start[column] = 1.0;
        let states = trajectory(
            |t, x: &SVector<f64, NX>| Ok(a(t)? * x),
            start,
            &[t0, t0 + period],
            tolerances,
            &StepLimits::default(),
            |_| {},
        )?
        .states;
        let end = states.last().copied().unwrap_or(start);
        result.set_column(column, &end);
    }
    linear::check_finite(result.iter(), "the monodromy matrix")?;
    Ok(result)
}

/// The Floquet analysis of `ẋ = A(t) x` with period `period`, from `t0`.
///
/// # Errors
///
/// As [`monodromy`], and [`Error::NoConvergence`] if the eigenvalues do not converge.
pub fn floquet<const NX: usize>(
    a: &impl Fn(f64) -> Result<SMatrix<f64, NX, NX>, Error>,
    t0: f64,
    period: f64,
    tolerances: &Tolerances,
) -> Result<Floquet, Error> {
    let phi = monodromy(a, t0, period, tolerances)?;
    // Liouville: det Φ(T) = exp(∫ tr A dt), the integral by the same integrator.
    let traces = trajectory(
        |t, _: &SVector<f64, 1>| Ok(SVector::from([a(t)?.trace()])),
        SVector::zeros(),
        &[t0, t0 + period],
        tolerances,
        &StepLimits::default(),
        |_| {},
    )?
    .states;
    let expected = traces.last().map_or(1.0, |trace| trace[0].exp());
    let monodromy = DMatrix::from_column_slice(NX, NX, phi.as_slice());
    let determinant = monodromy.determinant();
    let liouville_error: f64 = (determinant - expected).abs() / expected.abs().max(f64::MIN_POSITIVE);
    let mut multipliers = eigenvalues_dynamic(&monodromy)?;
    multipliers.sort_by(|a, b| b.norm().total_cmp(&a.norm()).then(b.im.total_cmp(&a.im)));
    let exponents = multipliers.iter().map(|multiplier| multiplier.ln() / period).collect();
    let largest_modulus = multipliers.first().map_or(0.0, |multiplier| multiplier.norm());
    let tolerance = (100.0 * liouville_error).max(1e-8);
    let stability = if largest_modulus > 1.0 + tolerance {
        FloquetStability::Unstable
    } else if largest_modulus < 1.0 - tolerance {
        FloquetStability::AsymptoticallyStable
    } else {
        FloquetStability::Marginal
    };
    Ok(Floquet { period, monodromy, multipliers, exponents, largest_modulus, liouville_error, stability })
}

/// The Floquet analysis of a generated periodic linearisation, over one period from `t = 0`.
///
/// # Errors
///
/// As [`floquet`], and those of [`PeriodicLinearized::state_matrix_at`].
pub fn floquet_of<const NQ: usize, const NX: usize, const NU: usize>(
    system: &impl PeriodicLinearized<NQ, NX, NU>,
    tolerances: &Tolerances,
) -> Result<Floquet, Error> {
    floquet(&|t| system.state_matrix_at(t), 0.0, system.period(), tolerances)
}

/// The periodic solution of `ẋ = A(t) x + b(t)` (both of period `period`), by shooting: with
/// `x_p` the solution from `x_p(t0) = 0`, the periodic one starts at `(I − Φ(T))⁻¹ x_p(t0 + T)`.
/// Returns its state at `times` (within one period from `t0`).
///
/// # Errors
///
/// [`Error::SingularMatrix`] if 1 is a multiplier to within 10⁻⁹ (a resonance: no periodic
/// solution, or many), and as [`monodromy`] and [`trajectory`].
pub fn periodic_response<const NX: usize>(
    a: &impl Fn(f64) -> Result<SMatrix<f64, NX, NX>, Error>,
    b: &impl Fn(f64) -> Result<SVector<f64, NX>, Error>,
    t0: f64,
    period: f64,
    times: &[f64],
    tolerances: &Tolerances,
) -> Result<Vec<SVector<f64, NX>>, Error> {
    let phi = monodromy(a, t0, period, tolerances)?;
    let forced = |t: f64, x: &SVector<f64, NX>| -> Result<SVector<f64, NX>, Error> { Ok(a(t)? * x + b(t)?) };
    let particular =
        trajectory(forced, SVector::zeros(), &[t0, t0 + period], tolerances, &StepLimits::default(), |_| {})?.states;
    let end = particular.last().copied().unwrap_or_else(SVector::zeros);
    // A multiplier at 1 (a resonance) makes I − Φ(T) singular relative to Φ(T), whatever
    // its own scale: judged by its smallest singular value.
    let shooting = SMatrix::<f64, NX, NX>::identity() - phi;
    let singular_values = DMatrix::from_column_slice(NX, NX, shooting.as_slice()).singular_values();
    let smallest = singular_values.iter().copied().fold(f64::INFINITY, f64::min);
    if smallest <= 1e-9 * phi.norm().max(1.0) {
        return Err(Error::SingularMatrix);
    }
    let start = crate::linear::solve_general(shooting, &end)?;
    let mut output_times = vec![t0];
    output_times.extend_from_slice(times);
    let states = trajectory(forced, start, &output_times, tolerances, &StepLimits::default(), |_| {})?.states;
    Ok(states.into_iter().skip(1).collect())
}

/// The periodic response of a generated periodic linearisation to its own forcing `r(t)`
/// ([`periodic_response`] from `t = 0`), at `times`.
///
/// # Errors
///
/// As [`periodic_response`].
pub fn periodic_response_of<const NQ: usize, const NX: usize, const NU: usize>(
    system: &impl PeriodicLinearized<NQ, NX, NU>,
    times: &[f64],
    tolerances: &Tolerances,
) -> Result<Vec<SVector<f64, NX>>, Error> {
    periodic_response(
        &|t| system.state_matrix_at(t),
        &|t| system.forcing_vector_at(t),
        0.0,
        system.period(),
        times,
        tolerances,
    )
}

/// The root of a sign change of `f` in `[low, high]` by bisection, to `tolerance` in the
/// argument: a stability boundary where `f` is, say, the largest multiplier modulus minus one,
/// or a monodromy trace minus two.
///
/// # Errors
///
/// [`Error::InvalidArgument`] if `f` has the same sign at both ends (or is not finite there),
/// and any error of `f`.
pub fn bisect(mut f: impl FnMut(f64) -> Result<f64, Error>, low: f64, high: f64, tolerance: f64) -> Result<f64, Error> {
    let (mut low, mut high) = (low, high);
    let (low_value, high_value) = (f(low)?, f(high)?);
    if !(low_value.is_finite() && high_value.is_finite()) || low_value.signum() == high_value.signum() {
        return Err(Error::InvalidArgument(format!(
            "no sign change to bisect: f({low}) = {low_value}, f({high}) = {high_value}"
        )));
    }
    let low_sign = low_value.signum();
    for _ in 0..200 {
        if (high - low).abs() <= tolerance {
            break;
        }
        let middle = 0.5 * (low + high);
        let value = f(middle)?;
        if !value.is_finite() {
            return Err(Error::NonFinite { what: "the bisected function" });
        }
        if value.signum() == low_sign {
            low = middle;
        } else {
            high = middle;
        }
    }
    Ok(0.5 * (low + high))
}

/// The largest multiplier modulus at each point of a two-parameter grid (`rows[i][j]` at
/// `(first[i], second[j])`): a stability chart. `largest` computes
/// one point (a generated model built from the two values, analysed by [`floquet_of`]).
///
/// # Errors
///
/// The first error of `largest`.
pub fn stability_chart(
    first: &[f64],
    second: &[f64],
    mut largest: impl FnMut(f64, f64) -> Result<f64, Error>,
) -> Result<Vec<Vec<f64>>, Error> {
    first.iter().map(|&a| second.iter().map(|&b| largest(a, b)).collect()).collect()
}
