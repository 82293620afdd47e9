//! Linear modal analysis and stability tests: eigenvalues of a state matrix, the modes they
//! describe, characteristic polynomials, and the Routh–Hurwitz criterion.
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

use crate::linear::{binary_exponent, times_power_of_two};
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

/// Cancellation to below this many units of rounding, relative to the magnitude of the terms that
/// cancelled, counts as an exact zero in the Routh array and the Hurwitz determinants.
const CANCELLATION_UNITS: f64 = 16.0;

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
fn flush_below(value: f64, level: f64) -> f64 {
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

/// The coefficients of `∏ (λ − λᵢ)`, highest degree first, with leading coefficient 1.
///
/// The product is formed in complex arithmetic and the real parts of its coefficients are
/// returned; the imaginary parts vanish, up to rounding, when the eigenvalues are closed under
/// conjugation, as those of a real matrix are. An empty slice gives `[1.0]`.
///
/// # Errors
///
/// [`Error::NonFinite`] if an eigenvalue or a coefficient (when it overflows) is NaN or infinite.
pub fn characteristic_polynomial(eigenvalues: &[Complex<f64>]) -> Result<Vec<f64>, Error> {
    if !eigenvalues.iter().all(|value| value.re.is_finite() && value.im.is_finite()) {
        return Err(Error::NonFinite { what: "an eigenvalue" });
    }
    let mut coefficients = vec![Complex::new(1.0, 0.0)];
    for &value in eigenvalues {
        // Multiplying by (λ − λᵢ) shifts the coefficients up one degree and subtracts λᵢ times
        // the old ones.
        coefficients.push(Complex::new(0.0, 0.0));
        for degree_index in (1..coefficients.len()).rev() {
            let lower = coefficients[degree_index - 1];
            coefficients[degree_index] -= value * lower;
        }
    }
    if !coefficients.iter().all(|coefficient| coefficient.re.is_finite() && coefficient.im.is_finite()) {
        return Err(Error::NonFinite { what: "a coefficient of the characteristic polynomial" });
    }
    Ok(coefficients.iter().map(|coefficient| coefficient.re).collect())
}

/// The roots of a polynomial given by ascending coefficients, as the eigenvalues of its
/// companion matrix (sorted as [`eigenvalues_dynamic`] sorts them).
///
/// # Errors
///
/// [`Error::InvalidArgument`] for no coefficients or a zero leading coefficient, and the errors
/// of [`eigenvalues_dynamic`].
pub fn polynomial_roots(ascending: &[f64]) -> Result<Vec<Complex<f64>>, Error> {
    let Some((&leading, lower)) = ascending.split_last() else {
        return Err(Error::InvalidArgument("a polynomial without coefficients has no roots".into()));
    };
    if leading == 0.0 {
        return Err(Error::InvalidArgument(format!("the leading coefficient of {ascending:?} is zero")));
    }
    let degree = lower.len();
    let companion = DMatrix::from_fn(degree, degree, |row, column| {
        if row + 1 == degree {
            -lower[column] / leading
        } else if column == row + 1 {
            1.0
        } else {
            0.0
        }
    });
    eigenvalues_dynamic(&companion)
}

/// The roots of `c0 + c1 λ + c2 λ²`, in closed form (so that an undamped pair has a real part of
/// exactly zero), sorted by real then imaginary part.
///
/// # Errors
///
/// [`Error::NonFinite`] for a coefficient that is not finite, [`Error::InvalidArgument`] for
/// `c2 = 0`.
pub fn quadratic_roots(coefficients: &[f64; 3]) -> Result<Vec<Complex<f64>>, Error> {
    let [c0, c1, c2] = *coefficients;
    if !coefficients.iter().all(|value| value.is_finite()) {
        return Err(Error::NonFinite { what: "a coefficient of the quadratic" });
    }
    if c2 == 0.0 {
        return Err(Error::InvalidArgument(format!("the quadratic {coefficients:?} has a zero leading coefficient")));
    }
    let discriminant = c1 * c1 - 4.0 * c2 * c0;
    let mut roots = if discriminant < 0.0 {
        let (re, im) = (-c1 / (2.0 * c2), (-discriminant).sqrt() / (2.0 * c2).abs());
        vec![Complex::new(re, -im), Complex::new(re, im)]
    } else {
        // The larger root without cancellation, the other from the product of the roots.
        let q = -0.5 * (c1 + c1.signum() * discriminant.sqrt());
        if q == 0.0 {
            vec![Complex::new(0.0, 0.0); 2]
        } else {
            vec![Complex::new(q / c2, 0.0), Complex::new(c0 / q, 0.0)]
        }
    };
    roots.sort_by(compare_eigenvalues);
    Ok(roots)
}

/// The eigenvalues without the `count` of least magnitude (the structural zero roots of cyclic
/// coordinates and their first integrals, resolved only to about √ε when defective), in order
/// of increasing magnitude, and the largest magnitude of those dropped (0 when none are).
///
/// # Errors
///
/// [`Error::InvalidArgument`] when there are fewer than `count` eigenvalues.
pub fn without_smallest(eigenvalues: &[Complex<f64>], count: usize) -> Result<(Vec<Complex<f64>>, f64), Error> {
    if eigenvalues.len() < count {
        return Err(Error::InvalidArgument(format!(
            "{} eigenvalues, not at least the {count} to drop",
            eigenvalues.len()
        )));
    }
    let mut by_magnitude = eigenvalues.to_vec();
    by_magnitude.sort_by(|left, right| left.norm().total_cmp(&right.norm()));
    let dropped = by_magnitude[..count].iter().fold(0.0_f64, |largest, value| largest.max(value.norm()));
    Ok((by_magnitude.split_off(count), dropped))
}

/// The largest distance between matched roots of two sets, relative to the largest root: each
/// root of `left` is matched with the nearest unmatched root of `right`, in order. Infinite when
/// the sets differ in size; a cross-check of two computations of the same spectrum.
pub fn root_distance(left: &[Complex<f64>], right: &[Complex<f64>]) -> f64 {
    if left.len() != right.len() {
        return f64::INFINITY;
    }
    let scale = left.iter().chain(right).fold(f64::MIN_POSITIVE, |largest, root| largest.max(root.norm()));
    let mut matched = vec![false; right.len()];
    let mut largest_distance = 0.0_f64;
    for root in left {
        let nearest = (0..right.len())
            .filter(|&index| !matched[index])
            .min_by(|&a, &b| (right[a] - root).norm().total_cmp(&(right[b] - root).norm()));
        let Some(index) = nearest else {
            return f64::INFINITY;
        };
        matched[index] = true;
        largest_distance = largest_distance.max((right[index] - root).norm());
    }
    largest_distance / scale
}

/// The coefficients of `det(λI − A)`, highest degree first, with leading coefficient 1, by the
/// Faddeev–LeVerrier recursion (independently of any eigenvalue computation).
///
/// The recursion `M₀ = 0`, `Mₖ = A Mₖ₋₁ + cₙ₋ₖ₊₁ I`, `cₙ₋ₖ = −tr(A Mₖ) / k` is exact in exact
/// arithmetic but loses accuracy for large or badly scaled matrices; it is meant for the small
/// state matrices of mechanical models and for cross-checks.
///
/// # Errors
///
/// [`Error::NonFinite`] if an entry of `a` or a coefficient is NaN or infinite.
pub fn characteristic_polynomial_of<const N: usize>(a: &SMatrix<f64, N, N>) -> Result<Vec<f64>, Error> {
    characteristic_polynomial_of_dynamic(&DMatrix::from_column_slice(N, N, a.as_slice()))
}

/// The characteristic polynomial of a square matrix of run-time size, as
/// [`characteristic_polynomial_of`] computes it.
///
/// # Errors
///
/// [`Error::InvalidArgument`] if the matrix is not square, and [`Error::NonFinite`] if an entry
/// or a coefficient is NaN or infinite.
pub fn characteristic_polynomial_of_dynamic(a: &DMatrix<f64>) -> Result<Vec<f64>, Error> {
    if !a.is_square() {
        return Err(Error::InvalidArgument(format!(
            "the characteristic polynomial of a {}×{} matrix is not defined: it must be square",
            a.nrows(),
            a.ncols()
        )));
    }
    if !a.iter().all(|value| value.is_finite()) {
        return Err(Error::NonFinite { what: "the matrix" });
    }
    let dimension = a.nrows();
    let mut coefficients = Vec::with_capacity(dimension + 1);
    coefficients.push(1.0);
    let mut auxiliary = DMatrix::<f64>::zeros(dimension, dimension);
    for step in 1..=dimension {
        let mut next = a * &auxiliary;
        for diagonal in 0..dimension {
            next[(diagonal, diagonal)] += coefficients[step - 1];
        }
        auxiliary = next;
        let coefficient = -(a * &auxiliary).trace() / step as f64;
        coefficients.push(coefficient);
    }
    if !coefficients.iter().all(|value| value.is_finite()) {
        return Err(Error::NonFinite { what: "a coefficient of the characteristic polynomial" });
    }
    Ok(coefficients)
}

/// The result of the Routh–Hurwitz test on a real polynomial `a₀ sⁿ + a₁ sⁿ⁻¹ + … + aₙ`.
#[derive(Clone, Debug, PartialEq)]
pub struct RouthHurwitz {
    /// The coefficients tested, highest degree first, with their signs flipped if `a₀` was
    /// negative so that `a₀ > 0`.
    pub coefficients: Vec<f64>,
    /// The Hurwitz determinants `Δ₁ … Δₙ` of those coefficients (see [`hurwitz_determinants`]).
    pub hurwitz_determinants: Vec<f64>,
    /// Whether every coefficient is positive, a necessary condition for stability.
    pub all_coefficients_positive: bool,
    /// Whether every root lies in the open left half-plane, which holds exactly when every
    /// Hurwitz determinant is positive. Polynomials with roots on the imaginary axis are not
    /// stable.
    pub stable: bool,
    /// The number of roots in the open right half-plane, from the sign changes in the first
    /// column of the Routh array; `None` when a zero appears in that column (a marginal case,
    /// such as a root at zero or a pair on the imaginary axis, where the count is undetermined
    /// without special rules).
    pub unstable_root_count: Option<usize>,
}

impl RouthHurwitz {
    /// The verdict in words: stable, the number of roots in the right half-plane, or marginal.
    pub fn verdict(&self) -> String {
        match (self.stable, self.unstable_root_count) {
            (true, _) => "stable: every Hurwitz determinant is positive".to_owned(),
            (false, Some(count)) => format!("not stable: {count} root(s) in the right half-plane"),
            (false, None) => "not stable: marginal (a zero in the Routh array)".to_owned(),
        }
    }
}

/// Checks a coefficient list for the Routh–Hurwitz tests and flips its signs if needed so that
/// the leading coefficient is positive.
fn normalized_coefficients(coefficients: &[f64]) -> Result<Vec<f64>, Error> {
    let Some(&leading) = coefficients.first() else {
        return Err(Error::InvalidArgument("the polynomial has no coefficients".to_owned()));
    };
    if !coefficients.iter().all(|value| value.is_finite()) {
        return Err(Error::NonFinite { what: "a coefficient of the polynomial" });
    }
    if leading == 0.0 {
        return Err(Error::InvalidArgument(
            "the leading coefficient is zero: drop leading zeros so that the degree is right".to_owned(),
        ));
    }
    let sign = leading.signum();
    Ok(coefficients.iter().map(|value| sign * value).collect())
}

/// The Hurwitz determinants `Δ₁ … Δₙ` of `a₀ sⁿ + a₁ sⁿ⁻¹ + … + aₙ`, coefficients highest degree
/// first: the leading principal minors of the Hurwitz matrix `Hᵢⱼ = a₂ⱼ₋ᵢ` (1-based, with
/// `aₖ = 0` outside `0..=n`).
///
/// If `a₀ < 0` every coefficient is negated first, so that the determinants are those of the
/// same polynomial with `a₀ > 0`; the roots are all in the open left half-plane exactly when
/// every determinant is positive. A determinant that cancels to within rounding of zero
/// (relative to Hadamard's bound on it) is returned as exactly zero. A constant polynomial has
/// no determinants.
///
/// The determinants are computed with their rows scaled by powers of two and the product of the
/// pivots kept apart from its power of two, so that only a determinant whose value overflows is
/// an error, however large or small the coefficients.
///
/// # Errors
///
/// [`Error::InvalidArgument`] if the slice is empty or `a₀ = 0`, and [`Error::NonFinite`] if a
/// coefficient is NaN or infinite or a determinant overflows.
pub fn hurwitz_determinants(coefficients: &[f64]) -> Result<Vec<f64>, Error> {
    let coefficients = normalized_coefficients(coefficients)?;
    Ok(determinants_of_normalized(&coefficients)?.iter().map(|determinant| determinant.value).collect())
}

/// A Hurwitz determinant, with its sign kept apart from its value so that a determinant too small
/// to represent (which underflows to zero) still counts with its sign.
#[derive(Clone, Copy)]
struct HurwitzDeterminant {
    /// The value, exactly zero when it cancels to within rounding.
    value: f64,
    /// The sign, −1, 0 or 1.
    sign: f64,
}

/// The Hurwitz determinants of coefficients already checked and normalised.
fn determinants_of_normalized(coefficients: &[f64]) -> Result<Vec<HurwitzDeterminant>, Error> {
    let degree = coefficients.len() - 1;
    let coefficient = |index: isize| -> f64 {
        if index < 0 || index as usize > degree {
            0.0
        } else {
            coefficients[index as usize]
        }
    };
    let hurwitz = DMatrix::from_fn(degree, degree, |row, column| coefficient(2 * column as isize - row as isize + 1));
    (1..=degree)
        .map(|order| {
            let minor = hurwitz.view((0, 0), (order, order)).into_owned();
            let (mantissa, exponent, log2_bound) = determinant_parts(minor);
            let zero = HurwitzDeterminant { value: 0.0, sign: 0.0 };
            if mantissa == 0.0 {
                return Ok(zero);
            }
            // |Δ| ≤ (cancellation level) · (Hadamard's bound), compared as base-2 logarithms.
            let log2_size = mantissa.abs().log2() + f64::from(exponent);
            let log2_level = (CANCELLATION_UNITS * order as f64 * f64::EPSILON).log2() + log2_bound;
            if log2_size <= log2_level {
                return Ok(zero);
            }
            let value = times_power_of_two(mantissa, exponent);
            if !value.is_finite() {
                return Err(Error::NonFinite { what: "a Hurwitz determinant" });
            }
            Ok(HurwitzDeterminant { value, sign: mantissa.signum() })
        })
        .collect()
}

/// The determinant of a square matrix as `(mantissa, exponent)`, with value `mantissa · 2^exponent`
/// and `1 ≤ |mantissa| < 2` or `mantissa = 0`, and the base-2 logarithm of Hadamard's bound on it
/// (the product of the Euclidean norms of the rows).
///
/// The rows are scaled by powers of two to a largest entry in [1, 2) before the LU factorisation
/// with partial pivoting, and the product of the pivots is renormalised after every factor, so
/// nothing overflows or underflows whatever the size of the entries.
fn determinant_parts(mut matrix: DMatrix<f64>) -> (f64, i32, f64) {
    let dimension = matrix.nrows();
    let mut exponent: i32 = 0;
    let mut log2_bound = 0.0;
    for row in 0..dimension {
        let largest = matrix.row(row).amax();
        if largest == 0.0 {
            return (0.0, 0, f64::NEG_INFINITY);
        }
        let shift = binary_exponent(largest);
        for column in 0..dimension {
            matrix[(row, column)] = times_power_of_two(matrix[(row, column)], -shift);
        }
        exponent += shift;
        log2_bound += matrix.row(row).norm().log2() + f64::from(shift);
    }
    let mut mantissa = 1.0;
    for column in 0..dimension {
        let (pivot_row, pivot_size) = (column..dimension)
            .map(|row| (row, matrix[(row, column)].abs()))
            .fold((column, 0.0), |best, candidate| if candidate.1 > best.1 { candidate } else { best });
        if pivot_size == 0.0 {
            return (0.0, 0, log2_bound);
        }
        if pivot_row != column {
            matrix.swap_rows(column, pivot_row);
            mantissa = -mantissa;
        }
        let pivot = matrix[(column, column)];
        for row in column + 1..dimension {
            let factor = matrix[(row, column)] / pivot;
            for entry in column..dimension {
                let above = matrix[(column, entry)];
                matrix[(row, entry)] -= factor * above;
            }
        }
        mantissa *= pivot;
        let shift = binary_exponent(mantissa.abs());
        mantissa = times_power_of_two(mantissa, -shift);
        exponent += shift;
    }
    (mantissa, exponent, log2_bound)
}

/// The Routh–Hurwitz test of `a₀ sⁿ + a₁ sⁿ⁻¹ + … + aₙ`, coefficients highest degree first: the
/// Hurwitz determinants, the stability verdict, and the Routh-array count of right-half-plane
/// roots.
///
/// # Errors
///
/// As [`hurwitz_determinants`], and [`Error::NonFinite`] if an entry of the Routh array
/// overflows.
pub fn routh_hurwitz(coefficients: &[f64]) -> Result<RouthHurwitz, Error> {
    let coefficients = normalized_coefficients(coefficients)?;
    let determinants = determinants_of_normalized(&coefficients)?;
    let hurwitz_determinants = determinants.iter().map(|determinant| determinant.value).collect();
    let all_coefficients_positive = coefficients.iter().all(|&value| value > 0.0);
    let stable = determinants.iter().all(|determinant| determinant.sign > 0.0);
    let unstable_root_count = routh_sign_changes(&coefficients)?;
    Ok(RouthHurwitz { coefficients, hurwitz_determinants, all_coefficients_positive, stable, unstable_root_count })
}

/// The number of roots of `a₀ sⁿ + … + aₙ` (coefficients highest degree first) in the open
/// right half-plane, by counting the sign changes in the first column of the Routh array.
///
/// `Ok(None)` when a zero appears in the first column (or cancellation leaves one within
/// rounding of zero): the polynomial then has roots on the imaginary axis or placed
/// symmetrically about the origin, and the count needs the special rules of the Routh test.
///
/// # Errors
///
/// As [`hurwitz_determinants`], and [`Error::NonFinite`] if an entry of the Routh array
/// overflows (which takes a first-column entry below about 10⁻³⁰⁸ times the largest entry of its
/// row).
pub fn unstable_root_count(coefficients: &[f64]) -> Result<Option<usize>, Error> {
    routh_sign_changes(&normalized_coefficients(coefficients)?)
}

/// Scales a row of the Routh array by the power of two that brings its largest entry into
/// [1, 2). A positive factor changes no sign; the row below is unchanged by it and the rows two,
/// four, … below are scaled by the same factor, so the first column keeps the signs of the
/// unscaled array.
fn normalized_row(row: Vec<f64>) -> Vec<f64> {
    let largest = row.iter().fold(0.0, |largest: f64, value| largest.max(value.abs()));
    if largest == 0.0 {
        return row;
    }
    let shift = binary_exponent(largest);
    row.into_iter().map(|value| times_power_of_two(value, -shift)).collect()
}

/// The Routh-array sign-change count for coefficients already checked and normalised.
///
/// Each row is `nextⱼ = upperⱼ₊₁ − (upper₀ / pivot) lowerⱼ₊₁`, with `pivot = lower₀`, and is then
/// scaled by [`normalized_row`], so that no entry overflows on the way.
fn routh_sign_changes(coefficients: &[f64]) -> Result<Option<usize>, Error> {
    let degree = coefficients.len() - 1;
    if degree == 0 {
        return Ok(Some(0));
    }
    let width = degree / 2 + 1;
    let row_of = |offset: usize| -> Vec<f64> {
        (0..width).map(|column| coefficients.get(2 * column + offset).copied().unwrap_or(0.0)).collect()
    };
    let mut upper = normalized_row(row_of(0));
    let mut lower = normalized_row(row_of(1));
    let mut first_column = vec![upper[0], lower[0]];
    for _ in 2..=degree {
        let pivot = lower[0];
        if pivot == 0.0 {
            return Ok(None);
        }
        let ratio = upper[0] / pivot;
        let next: Vec<f64> = (0..width)
            .map(|column| {
                let upper_next = upper.get(column + 1).copied().unwrap_or(0.0);
                let product = ratio * lower.get(column + 1).copied().unwrap_or(0.0);
                let scale = upper_next.abs() + product.abs();
                flush_below(upper_next - product, CANCELLATION_UNITS * f64::EPSILON * scale)
            })
            .collect();
        if !next.iter().all(|value| value.is_finite()) {
            return Err(Error::NonFinite { what: "an entry of the Routh array" });
        }
        let next = normalized_row(next);
        first_column.push(next[0]);
        upper = lower;
        lower = next;
    }
    if first_column.contains(&0.0) {
        return Ok(None);
    }
    let changes = first_column.windows(2).filter(|pair| (pair[0] > 0.0) != (pair[1] > 0.0)).count();
    Ok(Some(changes))
}
