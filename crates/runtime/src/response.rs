//! Steady-state forced response of `M q̈ + C q̇ + K q = B u` to harmonic input
//! `u = Re(û e^{iωt})`: the response is `q = Re(q̂ e^{iωt})` with
//! `(K − ω² M + iω C) q̂ = B û`.

use nalgebra::{Complex, SMatrix, SVector};

use crate::linear::{self, check_finite};
use crate::Error;

/// The dynamic stiffness `Z(ω) = K − ω² M + iω C`.
///
/// # Errors
///
/// [`Error::NonFinite`] if an entry of a matrix, or the angular frequency, is NaN or infinite, or
/// an entry of `Z(ω)` overflows.
pub fn dynamic_stiffness<const NQ: usize>(
    mass: &SMatrix<f64, NQ, NQ>,
    damping: &SMatrix<f64, NQ, NQ>,
    stiffness: &SMatrix<f64, NQ, NQ>,
    angular_frequency: f64,
) -> Result<SMatrix<Complex<f64>, NQ, NQ>, Error> {
    check_finite(mass.iter(), "the mass matrix")?;
    check_finite(damping.iter(), "the damping matrix")?;
    check_finite(stiffness.iter(), "the stiffness matrix")?;
    if !angular_frequency.is_finite() {
        return Err(Error::NonFinite { what: "the angular frequency" });
    }
    let squared_frequency = angular_frequency * angular_frequency;
    let matrix = SMatrix::<Complex<f64>, NQ, NQ>::from_fn(|row, column| {
        Complex::new(
            stiffness[(row, column)] - squared_frequency * mass[(row, column)],
            angular_frequency * damping[(row, column)],
        )
    });
    check_finite(matrix.iter(), "the dynamic stiffness")?;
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
/// resonance of an undamped system, or at ω = 0 with a singular stiffness). The test is made on
/// the equilibrated dynamic stiffness, as in [`crate::linear::solve_general`], so it does not depend on
/// the units of the coordinates.
pub fn harmonic_response_to_force<const NQ: usize>(
    mass: &SMatrix<f64, NQ, NQ>,
    damping: &SMatrix<f64, NQ, NQ>,
    stiffness: &SMatrix<f64, NQ, NQ>,
    force_amplitude: &SVector<Complex<f64>, NQ>,
    angular_frequency: f64,
) -> Result<SVector<Complex<f64>, NQ>, Error> {
    check_finite(force_amplitude.iter(), "the force amplitude")?;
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
/// use lagrange_runtime::response::harmonic_response_to_cos_sin;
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
    check_finite(cos_part.iter(), "the cosine part of the force")?;
    check_finite(sin_part.iter(), "the sine part of the force")?;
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
    check_finite(input.iter(), "the input matrix")?;
    check_finite(input_amplitude.iter(), "the input amplitude")?;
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
    check_finite(input.iter(), "the input matrix")?;
    let matrix = dynamic_stiffness(mass, damping, stiffness, angular_frequency)?;
    solve_complex(matrix, &input.map(|value| Complex::new(value, 0.0)))
}

/// Solves `Z X = F` by the equilibrated LU factorisation of [`crate::linear::solve_general`], so that
/// the singularity test does not depend on the units of the coordinates, reporting an
/// overflowing solution as a non-finite response.
fn solve_complex<const NQ: usize, const NC: usize>(
    matrix: SMatrix<Complex<f64>, NQ, NQ>,
    right_hand_side: &SMatrix<Complex<f64>, NQ, NC>,
) -> Result<SMatrix<Complex<f64>, NQ, NC>, Error> {
    linear::solve_general_system(&matrix, right_hand_side).map_err(|error| match error {
        Error::NonFinite { .. } => Error::NonFinite { what: "the response" },
        other => other,
    })
}
