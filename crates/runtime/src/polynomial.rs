//! Polynomials of linear systems: characteristic polynomials (from eigenvalues, from a matrix by
//! the Faddeev–LeVerrier recursion, and `det(M λ² + C λ + K)` of a second-order system), roots,
//! products, and the Routh–Hurwitz criterion.

use nalgebra::{Complex, DMatrix, SMatrix};

use crate::linear::second_order_state_matrix;
use crate::linear::{binary_exponent, times_power_of_two};
use crate::modal::{compare_eigenvalues, eigenvalues_dynamic, flush_below};
use crate::Error;

/// Cancellation to below this many units of rounding, relative to the magnitude of the terms that
/// cancelled, counts as an exact zero in the Routh array and the Hurwitz determinants.
const CANCELLATION_UNITS: f64 = 16.0;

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

/// The coefficients of `det(M λ² + C λ + K)`, highest degree first: `2 NQ + 1` of them, the
/// leading one `det M`. `NX` must be `2 NQ`.
///
/// It is computed as `det M · det(λI − A)` with the state matrix `A` of
/// [`second_order_state_matrix`] and the Faddeev–LeVerrier recursion of
/// [`characteristic_polynomial_of`], so it needs a nonsingular `M`, and it is as accurate as
/// that recursion: good for the small, well-scaled matrices of nondimensional models.
///
/// ```
/// use lagrange_runtime::nalgebra::SMatrix;
/// use lagrange_runtime::polynomial::second_order_characteristic_polynomial;
/// // One degree of freedom: det(m λ² + c λ + k) is the differential equation itself.
/// let coefficients = second_order_characteristic_polynomial::<1, 2>(
///     &SMatrix::from([[2.0]]), &SMatrix::from([[4.0]]), &SMatrix::from([[50.0]]),
/// )
/// .unwrap();
/// assert!((coefficients[0] - 2.0).abs() < 1e-12);
/// assert!((coefficients[1] - 4.0).abs() < 1e-12);
/// assert!((coefficients[2] - 50.0).abs() < 1e-12);
/// ```
///
/// # Errors
///
/// As [`second_order_state_matrix`], and [`Error::NonFinite`] if a coefficient overflows.
pub fn second_order_characteristic_polynomial<const NQ: usize, const NX: usize>(
    mass: &SMatrix<f64, NQ, NQ>,
    damping: &SMatrix<f64, NQ, NQ>,
    stiffness: &SMatrix<f64, NQ, NQ>,
) -> Result<Vec<f64>, Error> {
    let state_matrix = second_order_state_matrix::<NQ, NX>(mass, damping, stiffness)?;
    // nalgebra's determinant of a generic-size static matrix needs type-level bounds; the dynamic
    // one does not.
    let mass_determinant = DMatrix::from_column_slice(NQ, NQ, mass.as_slice()).determinant();
    let monic = characteristic_polynomial_of(&state_matrix)?;
    let coefficients: Vec<f64> = monic.iter().map(|coefficient| mass_determinant * coefficient).collect();
    if !coefficients.iter().all(|value| value.is_finite()) {
        return Err(Error::NonFinite { what: "a coefficient of the characteristic polynomial" });
    }
    Ok(coefficients)
}

/// The product of two polynomials given by ascending coefficients.
///
/// ```
/// // (1 + x)(1 − x) = 1 − x²
/// assert_eq!(lagrange_runtime::polynomial::polynomial_product(&[1.0, 1.0], &[1.0, -1.0]), [1.0, 0.0, -1.0]);
/// ```
pub fn polynomial_product(left: &[f64], right: &[f64]) -> Vec<f64> {
    let mut product = vec![0.0; (left.len() + right.len()).max(1) - 1];
    for (i, a) in left.iter().enumerate() {
        for (j, b) in right.iter().enumerate() {
            product[i + j] += a * b;
        }
    }
    product
}

/// The polynomial divided by its leading (last, for ascending) coefficient.
///
/// ```
/// // 2x² + 4x + 6 = 2(x² + 2x + 3)
/// assert_eq!(lagrange_runtime::polynomial::monic(&[6.0, 4.0, 2.0]), [3.0, 2.0, 1.0]);
/// ```
pub fn monic(coefficients: &[f64]) -> Vec<f64> {
    let leading = coefficients.last().copied().unwrap_or(1.0);
    coefficients.iter().map(|value| value / leading).collect()
}
