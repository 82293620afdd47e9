//! Modal analysis: the eigenvalues of a state matrix and the modes they describe (natural
//! frequency, damping ratio, period, time to half or double amplitude).
//!
//! Eigenvalues come from nalgebra's real Schur decomposition with an iteration limit, after an
//! exact power-of-two scaling and a Parlett–Reinsch balancing. When the shifted QR iteration
//! stalls, which nalgebra's implementation can do on matrices with a symmetric spectrum (an
//! undamped chain, for example), it is restarted on an orthogonally similar matrix; only when
//! every attempt stalls is [`Error::NoConvergence`] returned.

use std::cmp::Ordering;
use std::f64::consts::{LN_2, TAU};

use nalgebra::linalg::balancing::balance_parlett_reinsch;
use nalgebra::{Complex, DMatrix, DVector, SMatrix, Schur};

use crate::Error;

/// How many orthogonally similar matrices are tried after the first Schur attempt stalls.
const SCHUR_RESTARTS: usize = 3;

/// The Schur iteration limit is this many sweeps per row of the matrix.
const SCHUR_SWEEPS_PER_ROW: usize = 100;

/// Eigenvalue parts smaller than this many units of rounding, relative to the norm of the balanced
/// matrix, cannot be told from zero; they are set to exactly zero.
const ROUNDING_UNITS: f64 = 8.0;

/// Two eigenvalues are taken as a conjugate pair when they differ from exact conjugates by at
/// most this fraction of their magnitude.
const CONJUGATE_PAIR_TOLERANCE: f64 = 1e-9;

/// Whether a mode oscillates.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ModeKind {
    /// A complex-conjugate pair `λ = σ ± iω_d`: the motion oscillates at the damped frequency
    /// `ω_d` inside an envelope `e^{σt}`.
    Oscillatory,
    /// A real eigenvalue `λ = σ`: the motion decays (σ < 0), grows (σ > 0) or stays put (σ = 0,
    /// a neutral or rigid-body mode) without oscillating.
    Real,
}

impl ModeKind {
    /// The kind's name in report files: `oscillatory` or `real`.
    pub fn name(self) -> &'static str {
        match self {
            ModeKind::Oscillatory => "oscillatory",
            ModeKind::Real => "real",
        }
    }
}

/// One mode of a linear system `ẋ = A x`: a complex-conjugate pair of eigenvalues, or one real
/// eigenvalue.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mode {
    /// The eigenvalue `λ = σ + iω_d`; of a conjugate pair, the member with positive imaginary
    /// part is kept.
    pub eigenvalue: Complex<f64>,
    /// The natural frequency `ω_n = |λ|`, in radians per unit time; 0 for `λ = 0`.
    pub natural_frequency: f64,
    /// The damped frequency `ω_d = |Im λ|`, in radians per unit time; 0 for real modes.
    pub damped_frequency: f64,
    /// The damping ratio `ζ = −Re λ / |λ|`: between −1 and 1 for oscillatory modes, and exactly
    /// 1 (decaying) or −1 (growing) for real ones. For `λ = 0` it is defined as 1, so that every
    /// real mode has `|ζ| = 1` and no value is NaN.
    pub damping_ratio: f64,
    /// Whether the mode oscillates.
    pub kind: ModeKind,
}

impl Mode {
    /// The mode of one eigenvalue. A complex eigenvalue stands for its conjugate pair, so the
    /// sign of its imaginary part is dropped.
    ///
    /// This constructor does not check its argument: a NaN or infinite eigenvalue, or one whose
    /// modulus overflows, gives a mode with non-finite fields. [`modes_from_eigenvalues`] and
    /// [`modal_analysis`] check, and report such modes as [`Error::NonFinite`].
    pub fn new(eigenvalue: Complex<f64>) -> Mode {
        let damped_frequency = eigenvalue.im.abs();
        let eigenvalue = Complex::new(eigenvalue.re, damped_frequency);
        let natural_frequency = eigenvalue.norm();
        let damping_ratio = if natural_frequency > 0.0 { -eigenvalue.re / natural_frequency } else { 1.0 };
        let kind = if damped_frequency > 0.0 { ModeKind::Oscillatory } else { ModeKind::Real };
        Mode { eigenvalue, natural_frequency, damped_frequency, damping_ratio, kind }
    }

    /// The period of oscillation `2π / ω_d`, expressed in units of `time_unit` (that is, divided
    /// by it: pass 1.0 to get it in the model's own time unit).
    ///
    /// `None` for real modes, when `time_unit` is not a positive finite number, and when the
    /// period overflows (a damped frequency too small to invert).
    pub fn period(&self, time_unit: f64) -> Option<f64> {
        if self.kind != ModeKind::Oscillatory {
            return None;
        }
        in_units(TAU / self.damped_frequency, time_unit)
    }

    /// The time `ln 2 / (−Re λ)` in which the envelope of a decaying mode halves, in units of
    /// `time_unit`.
    ///
    /// `None` when the mode does not decay (`Re λ ≥ 0`), when `time_unit` is not a positive
    /// finite number, and when the time overflows.
    pub fn time_to_half(&self, time_unit: f64) -> Option<f64> {
        if self.eigenvalue.re < 0.0 {
            in_units(LN_2 / -self.eigenvalue.re, time_unit)
        } else {
            None
        }
    }

    /// The time `ln 2 / Re λ` in which the envelope of a growing mode doubles, in units of
    /// `time_unit`.
    ///
    /// `None` when the mode does not grow (`Re λ ≤ 0`), when `time_unit` is not a positive
    /// finite number, and when the time overflows.
    pub fn time_to_double(&self, time_unit: f64) -> Option<f64> {
        if self.eigenvalue.re > 0.0 {
            in_units(LN_2 / self.eigenvalue.re, time_unit)
        } else {
            None
        }
    }

    /// The time constant `1 / (−Re λ)` of a decaying mode, the time in which its envelope falls
    /// to `1/e`, in units of `time_unit`.
    ///
    /// `None` when the mode does not decay (`Re λ ≥ 0`; see [`Mode::time_to_double`] for
    /// growing modes), when `time_unit` is not a positive finite number, and when the time
    /// overflows.
    pub fn time_constant(&self, time_unit: f64) -> Option<f64> {
        if self.eigenvalue.re < 0.0 {
            in_units(1.0 / -self.eigenvalue.re, time_unit)
        } else {
            None
        }
    }

    /// Whether the mode decays, `Re λ < 0`.
    ///
    /// Neutral modes (`Re λ = 0`, such as undamped oscillations and rigid-body modes) are not
    /// stable in this sense. Real parts too small to be told from zero by the eigenvalue
    /// computation are set to exactly zero by [`eigenvalues`], so undamped modes come out
    /// neutral rather than randomly stable or unstable.
    pub fn is_stable(&self) -> bool {
        self.eigenvalue.re < 0.0
    }
}

/// Expresses `time` in units of `time_unit`, or `None` when the unit is not positive and finite
/// or the result is not finite (a time too long to represent).
fn in_units(time: f64, time_unit: f64) -> Option<f64> {
    if !(time_unit.is_finite() && time_unit > 0.0) {
        return None;
    }
    Some(time / time_unit).filter(|value| value.is_finite())
}

/// The eigenvalues of a square matrix, sorted by real part and then by imaginary part.
///
/// Complex eigenvalues come in exact conjugate pairs. Real and imaginary parts below the rounding
/// level of the computation (a few units of rounding times the norm of the balanced matrix) are
/// set to exactly zero.
///
/// # Errors
///
/// [`Error::NonFinite`] if an entry is NaN or infinite, and [`Error::NoConvergence`] if the Schur
/// iteration does not converge.
pub fn eigenvalues<const N: usize>(a: &SMatrix<f64, N, N>) -> Result<Vec<Complex<f64>>, Error> {
    eigenvalues_dynamic(&DMatrix::from_column_slice(N, N, a.as_slice()))
}

/// The eigenvalues of a square matrix of run-time size, as [`eigenvalues`] computes them.
///
/// # Errors
///
/// [`Error::InvalidArgument`] if the matrix is not square, [`Error::NonFinite`] if an entry is
/// NaN or infinite, and [`Error::NoConvergence`] if the Schur iteration does not converge.
pub fn eigenvalues_dynamic(a: &DMatrix<f64>) -> Result<Vec<Complex<f64>>, Error> {
    if !a.is_square() {
        return Err(Error::InvalidArgument(format!(
            "the eigenvalues of a {}×{} matrix are not defined: it must be square",
            a.nrows(),
            a.ncols()
        )));
    }
    if !a.iter().all(|value| value.is_finite()) {
        return Err(Error::NonFinite { what: "the matrix" });
    }
    let dimension = a.nrows();
    let largest = a.amax();
    if largest == 0.0 {
        // The zero matrix (including the empty one) is handled here, because nalgebra's Schur
        // decomposition divides by the largest entry.
        return Ok(vec![Complex::new(0.0, 0.0); dimension]);
    }

    // Scaling by a power of two is exact, and it keeps the balancing's row and column norms far
    // from overflow. The exponent is applied in two halves so that neither factor overflows.
    let exponent = largest.log2().ceil() as i32;
    let first_half = exponent / 2;
    let second_half = exponent - first_half;
    let mut scaled = a * 2f64.powi(-first_half) * 2f64.powi(-second_half);
    balance_parlett_reinsch(&mut scaled);
    let rounding_level = ROUNDING_UNITS * dimension as f64 * f64::EPSILON * scaled.norm();

    let mut values = schur_eigenvalues(&scaled).ok_or(Error::NoConvergence)?;
    for value in values.iter_mut() {
        let flushed = Complex::new(flush_below(value.re, rounding_level), flush_below(value.im, rounding_level));
        *value = flushed * 2f64.powi(first_half) * 2f64.powi(second_half);
    }
    if !values.iter().all(|value| value.re.is_finite() && value.im.is_finite()) {
        return Err(Error::NonFinite { what: "an eigenvalue" });
    }
    values.sort_by(compare_eigenvalues);
    Ok(values)
}

/// Sets `value` to exactly zero when its magnitude is at most `level`, and turns −0 into +0.
pub(crate) fn flush_below(value: f64, level: f64) -> f64 {
    if value.abs() <= level {
        0.0
    } else {
        value
    }
}

/// Orders eigenvalues (or any complex numbers) by real part, then by imaginary part.
pub fn compare_eigenvalues(left: &Complex<f64>, right: &Complex<f64>) -> Ordering {
    left.re.total_cmp(&right.re).then(left.im.total_cmp(&right.im))
}

/// The eigenvalues of a finite, nonzero square matrix by the real Schur decomposition, restarting
/// on orthogonally similar matrices when the iteration stalls; `None` if every attempt stalls.
fn schur_eigenvalues(matrix: &DMatrix<f64>) -> Option<Vec<Complex<f64>>> {
    let dimension = matrix.nrows();
    let max_iterations = SCHUR_SWEEPS_PER_ROW * dimension.max(1);
    for attempt in 0..=SCHUR_RESTARTS {
        let candidate = if attempt == 0 { matrix.clone() } else { reflect(matrix, attempt) };
        if let Some(schur) = Schur::try_new(candidate, f64::EPSILON, max_iterations) {
            let values: Vec<Complex<f64>> = schur.complex_eigenvalues().iter().copied().collect();
            if values.iter().all(|value| value.re.is_finite() && value.im.is_finite()) {
                return Some(values);
            }
        }
    }
    None
}

/// The similar matrix `H A H` for a Householder reflection `H = I − 2 v vᵀ / vᵀv` whose vector
/// depends on `attempt`. A different first column of the similarity gives a different Hessenberg
/// form, which breaks the symmetry that makes the double-shift QR iteration stall.
fn reflect(matrix: &DMatrix<f64>, attempt: usize) -> DMatrix<f64> {
    let dimension = matrix.nrows();
    let golden_fraction = 0.618_033_988_749_894_9;
    let direction =
        DVector::from_fn(dimension, |row, _| 1.0 + ((row + 1) as f64 * attempt as f64 * golden_fraction).fract());
    let direction = direction.normalize();
    let reflection = DMatrix::identity(dimension, dimension) - 2.0 * &direction * direction.transpose();
    &reflection * matrix * &reflection
}

/// The modes of `ẋ = A x`: one per complex-conjugate pair of eigenvalues and one per real
/// eigenvalue, sorted by natural frequency (then by real part).
///
/// # Errors
///
/// As [`eigenvalues`].
pub fn modal_analysis<const N: usize>(a: &SMatrix<f64, N, N>) -> Result<Vec<Mode>, Error> {
    modes_from_eigenvalues(&eigenvalues(a)?)
}

/// The modes of `ẋ = A x` for a matrix of run-time size, as [`modal_analysis`] finds them.
///
/// # Errors
///
/// As [`eigenvalues_dynamic`].
pub fn modal_analysis_dynamic(a: &DMatrix<f64>) -> Result<Vec<Mode>, Error> {
    modes_from_eigenvalues(&eigenvalues_dynamic(a)?)
}

/// Groups the eigenvalues of a real matrix into modes: each complex eigenvalue is paired with
/// its conjugate (to a relative tolerance of 1e-9) into one [`Mode`], and each real eigenvalue
/// is a mode of its own. The modes are sorted by natural frequency, then by real part.
///
/// # Errors
///
/// [`Error::NonFinite`] if an eigenvalue is NaN or infinite or its modulus (the natural
/// frequency) overflows, and [`Error::InvalidArgument`] if a complex eigenvalue has no conjugate
/// partner (the eigenvalues are not those of a real matrix).
pub fn modes_from_eigenvalues(eigenvalues: &[Complex<f64>]) -> Result<Vec<Mode>, Error> {
    if !eigenvalues.iter().all(|value| value.re.is_finite() && value.im.is_finite()) {
        return Err(Error::NonFinite { what: "an eigenvalue" });
    }
    let mut paired = vec![false; eigenvalues.len()];
    let mut modes = Vec::with_capacity(eigenvalues.len());
    for index in 0..eigenvalues.len() {
        if paired[index] {
            continue;
        }
        paired[index] = true;
        let value = eigenvalues[index];
        if value.im == 0.0 {
            modes.push(Mode::new(value));
            continue;
        }
        let conjugate = value.conj();
        let partner = (0..eigenvalues.len())
            .filter(|&other| !paired[other])
            .map(|other| (other, (eigenvalues[other] - conjugate).norm()))
            .filter(|&(other, distance)| {
                distance <= CONJUGATE_PAIR_TOLERANCE * value.norm().max(eigenvalues[other].norm())
            })
            .min_by(|left, right| left.1.total_cmp(&right.1));
        let Some((other, _)) = partner else {
            return Err(Error::InvalidArgument(format!(
                "the eigenvalue {value} has no complex-conjugate partner, so these are not the \
                 eigenvalues of a real matrix"
            )));
        };
        paired[other] = true;
        let partner_value = eigenvalues[other];
        // The two members are averaged so that the mode does not depend on their order (by
        // `midpoint`, which cannot overflow).
        let real_part = value.re.midpoint(partner_value.re);
        let imaginary_part = value.im.abs().midpoint(partner_value.im.abs());
        modes.push(Mode::new(Complex::new(real_part, imaginary_part)));
    }
    if !modes.iter().all(|mode| mode.natural_frequency.is_finite()) {
        return Err(Error::NonFinite { what: "a natural frequency" });
    }
    modes.sort_by(|left, right| {
        left.natural_frequency
            .total_cmp(&right.natural_frequency)
            .then(compare_eigenvalues(&left.eigenvalue, &right.eigenvalue))
    });
    Ok(modes)
}
