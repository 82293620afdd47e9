//! Steady-state forced response of `M q̈ + C q̇ + K q = B u` to harmonic input
//! `u = Re(û e^{iωt})`: the response is `q = Re(q̂ e^{iωt})` with
//! `(K − ω² M + iω C) q̂ = B û`.

use nalgebra::{Complex, ComplexField, SMatrix, SVector};

use crate::Error;

/// A pivot of the LU factorisation smaller than this many units of rounding, times the dimension
/// and the largest entry of the dynamic stiffness, marks the matrix as singular.
const SINGULAR_PIVOT_UNITS: f64 = 1.0;

/// The dynamic stiffness `Z(ω) = K − ω² M + iω C`.
///
/// # Errors
///
/// [`Error::NonFinite`] if an entry of a matrix, or the angular frequency, is NaN or infinite.
pub fn dynamic_stiffness<const NQ: usize>(
    mass: &SMatrix<f64, NQ, NQ>,
    damping: &SMatrix<f64, NQ, NQ>,
    stiffness: &SMatrix<f64, NQ, NQ>,
    angular_frequency: f64,
) -> Result<SMatrix<Complex<f64>, NQ, NQ>, Error> {
    let all_finite = mass.iter().chain(damping.iter()).chain(stiffness.iter()).all(|value| value.is_finite());
    if !all_finite || !angular_frequency.is_finite() {
        return Err(Error::NonFinite);
    }
    let squared_frequency = angular_frequency * angular_frequency;
    let matrix = SMatrix::<Complex<f64>, NQ, NQ>::from_fn(|row, column| {
        Complex::new(
            stiffness[(row, column)] - squared_frequency * mass[(row, column)],
            angular_frequency * damping[(row, column)],
        )
    });
    if !matrix.iter().all(|value| value.re.is_finite() && value.im.is_finite()) {
        return Err(Error::NonFinite);
    }
    Ok(matrix)
}

/// The complex amplitude `q̂` of the steady-state response to a harmonic force
/// `f = Re(f̂ e^{iωt})`, from `(K − ω² M + iω C) q̂ = f̂`, by a complex LU factorisation.
///
/// The magnitude `|q̂ᵢ|` is the amplitude of coordinate `i` and `arg q̂ᵢ` its phase lead over
/// the force's reference phase.
///
/// # Errors
///
/// [`Error::NonFinite`] if an input is NaN or infinite or the result overflows, and
/// [`Error::SingularMatrix`] if the dynamic stiffness is singular to working precision (at a
/// resonance of an undamped system, or at ω = 0 with a singular stiffness).
pub fn harmonic_response_to_force<const NQ: usize>(
    mass: &SMatrix<f64, NQ, NQ>,
    damping: &SMatrix<f64, NQ, NQ>,
    stiffness: &SMatrix<f64, NQ, NQ>,
    force_amplitude: &SVector<Complex<f64>, NQ>,
    angular_frequency: f64,
) -> Result<SVector<Complex<f64>, NQ>, Error> {
    if !force_amplitude.iter().all(|value| value.re.is_finite() && value.im.is_finite()) {
        return Err(Error::NonFinite);
    }
    let matrix = dynamic_stiffness(mass, damping, stiffness, angular_frequency)?;
    solve_complex(matrix, force_amplitude)
}

/// The complex amplitude `q̂` of the steady-state response to a force given by its cosine and
/// sine parts, `f = f_c cos ωt + f_s sin ωt`: the response is `q = Re(q̂ e^{iωt})
/// = Re q̂ cos ωt − Im q̂ sin ωt`, from `(K − ω² M + iω C) q̂ = f_c − i f_s`.
///
/// This is [`harmonic_response_to_force`] with `f̂ = f_c − i f_s`, the one step where the sign
/// of the sine part is easily lost. Forcing written as `Im(F e^{iωt})` (the form of many papers)
/// has `F = f_s + i f_c`, and its response `q = Im(q₀ e^{iωt})` has `q₀ = i q̂`.
///
/// ```
/// use lagrange_runtime::harmonic_response_to_cos_sin;
/// use lagrange_runtime::nalgebra::{Complex, Matrix1, Vector1};
/// // ẍ + 4x = sin t: x = sin(t)/3, that is q̂ = −i/3.
/// let q = harmonic_response_to_cos_sin(
///     &Matrix1::new(1.0), &Matrix1::new(0.0), &Matrix1::new(4.0),
///     &Vector1::new(0.0), &Vector1::new(1.0), 1.0,
/// )
/// .unwrap();
/// assert!((q[0] - Complex::new(0.0, -1.0 / 3.0)).norm() < 1e-15);
/// ```
///
/// # Errors
///
/// As [`harmonic_response_to_force`]: [`Error::NonFinite`] for a NaN or infinite input or an
/// overflowing result, and [`Error::SingularMatrix`] when the dynamic stiffness is singular.
pub fn harmonic_response_to_cos_sin<const NQ: usize>(
    mass: &SMatrix<f64, NQ, NQ>,
    damping: &SMatrix<f64, NQ, NQ>,
    stiffness: &SMatrix<f64, NQ, NQ>,
    cos_part: &SVector<f64, NQ>,
    sin_part: &SVector<f64, NQ>,
    angular_frequency: f64,
) -> Result<SVector<Complex<f64>, NQ>, Error> {
    if !cos_part.iter().chain(sin_part.iter()).all(|value| value.is_finite()) {
        return Err(Error::NonFinite);
    }
    let force_amplitude = SVector::<Complex<f64>, NQ>::from_fn(|row, _| Complex::new(cos_part[row], -sin_part[row]));
    harmonic_response_to_force(mass, damping, stiffness, &force_amplitude, angular_frequency)
}

/// The complex amplitude `q̂` of the steady-state response to a harmonic input
/// `u = Re(û e^{iωt})`, from `(K − ω² M + iω C) q̂ = B û`, by a complex LU factorisation.
///
/// # Errors
///
/// As [`harmonic_response_to_force`].
pub fn harmonic_response<const NQ: usize, const NU: usize>(
    mass: &SMatrix<f64, NQ, NQ>,
    damping: &SMatrix<f64, NQ, NQ>,
    stiffness: &SMatrix<f64, NQ, NQ>,
    input: &SMatrix<f64, NQ, NU>,
    input_amplitude: &SVector<Complex<f64>, NU>,
    angular_frequency: f64,
) -> Result<SVector<Complex<f64>, NQ>, Error> {
    if !input.iter().all(|value| value.is_finite())
        || !input_amplitude.iter().all(|value| value.re.is_finite() && value.im.is_finite())
    {
        return Err(Error::NonFinite);
    }
    let force_amplitude = input.map(|value| Complex::new(value, 0.0)) * input_amplitude;
    harmonic_response_to_force(mass, damping, stiffness, &force_amplitude, angular_frequency)
}

/// The frequency-response (receptance) matrix `G(iω) = (K − ω² M + iω C)⁻¹ B`, whose column `j`
/// is the response to a unit harmonic input on input `j`.
///
/// # Errors
///
/// As [`harmonic_response_to_force`].
pub fn transfer_matrix<const NQ: usize, const NU: usize>(
    mass: &SMatrix<f64, NQ, NQ>,
    damping: &SMatrix<f64, NQ, NQ>,
    stiffness: &SMatrix<f64, NQ, NQ>,
    input: &SMatrix<f64, NQ, NU>,
    angular_frequency: f64,
) -> Result<SMatrix<Complex<f64>, NQ, NU>, Error> {
    if !input.iter().all(|value| value.is_finite()) {
        return Err(Error::NonFinite);
    }
    let matrix = dynamic_stiffness(mass, damping, stiffness, angular_frequency)?;
    solve_complex(matrix, &input.map(|value| Complex::new(value, 0.0)))
}

/// Solves `Z X = F` by LU with partial pivoting, reporting a singular `Z` (a pivot at the
/// rounding level of its largest entry) and a non-finite solution as errors.
fn solve_complex<const NQ: usize, const NC: usize>(
    matrix: SMatrix<Complex<f64>, NQ, NQ>,
    right_hand_side: &SMatrix<Complex<f64>, NQ, NC>,
) -> Result<SMatrix<Complex<f64>, NQ, NC>, Error> {
    solve_linear(matrix, right_hand_side)
}

/// Solves `A X = B` for a square `A` of compile-time size by Gaussian elimination with partial
/// pivoting, without heap allocation, for real or complex entries.
///
/// nalgebra's `lu()` cannot be called for a generic `Const<N>` (its `DimMin` impl needs
/// `Const<N>: ToTypenum`), hence this solver for code generic over the dimension.
///
/// # Errors
///
/// [`Error::NonFinite`] if an entry of `A` or `B`, or of the solution, is NaN or infinite, and
/// [`Error::SingularMatrix`] if a pivot is at most `N · ε` times the largest entry of `A`
/// (singular to working precision).
pub(crate) fn solve_linear<T, const N: usize, const C: usize>(
    mut matrix: SMatrix<T, N, N>,
    right_hand_side: &SMatrix<T, N, C>,
) -> Result<SMatrix<T, N, C>, Error>
where
    T: ComplexField<RealField = f64> + Copy,
{
    if !matrix.iter().chain(right_hand_side.iter()).all(|value| value.is_finite()) {
        return Err(Error::NonFinite);
    }
    let largest = matrix.iter().map(|value| value.modulus()).fold(0.0, f64::max);
    let threshold = SINGULAR_PIVOT_UNITS * N as f64 * f64::EPSILON * largest;
    let mut solution = *right_hand_side;
    for column in 0..N {
        // The pivot is the entry of largest modulus on or below the diagonal.
        let (pivot_row, pivot_modulus) = (column..N)
            .map(|row| (row, matrix[(row, column)].modulus()))
            .fold((column, f64::NEG_INFINITY), |best, candidate| if candidate.1 > best.1 { candidate } else { best });
        if pivot_modulus <= threshold {
            return Err(Error::SingularMatrix);
        }
        if pivot_row != column {
            matrix.swap_rows(column, pivot_row);
            solution.swap_rows(column, pivot_row);
        }
        let pivot = matrix[(column, column)];
        for row in column + 1..N {
            let factor = matrix[(row, column)] / pivot;
            for entry in column..N {
                let above = matrix[(column, entry)];
                matrix[(row, entry)] -= factor * above;
            }
            for entry in 0..C {
                let above = solution[(column, entry)];
                solution[(row, entry)] -= factor * above;
            }
        }
    }
    // Back substitution through the upper triangle.
    for row in (0..N).rev() {
        for entry in 0..C {
            let mut value = solution[(row, entry)];
            for later in row + 1..N {
                value -= matrix[(row, later)] * solution[(later, entry)];
            }
            solution[(row, entry)] = value / matrix[(row, row)];
        }
    }
    if !solution.iter().all(|value| value.is_finite()) {
        return Err(Error::NonFinite);
    }
    Ok(solution)
}
