//! Linear solves of compile-time size, without heap allocation, whose singularity test does not
//! depend on the units of the unknowns or of the equations, and the first-order form of a
//! linear second-order system ([`state_space`]), and the state-space form of Jacobians of the
//! accelerations.
//!
//! A pivot can only be called small relative to something. Judged against the largest entry of
//! the matrix as it comes, `diag(1e16, 1)` would be singular (its second pivot is 1e-16 of the
//! largest entry), although it is the identity with one coordinate in other units. Both solvers
//! therefore equilibrate the matrix first, by exact powers of two, and judge the pivots against
//! the equilibrated matrix:
//!
//! - the symmetric positive definite solver scales `M` to `S M S`, `S` the powers of two nearest
//!   `|diag M|^{-1/2}`, which puts the diagonal in [1, 4) and, for a positive definite `M`, every
//!   other entry below 4 in magnitude, and factors that by Cholesky;
//! - the general solver scales `A` to `R A C` by Ruiz's iteration (every row and every column
//!   divided by the square root of its largest entry, rounded to a power of two, until each
//!   largest entry lies in [1, 4)), and factors that by LU with partial pivoting.
//!
//! A matrix `D₁ A D₂` with diagonal `D₁`, `D₂` therefore gets the verdict of `A` (exactly so when
//! the `D`s are powers of two), while a rank-deficient matrix stays singular: scaling does not
//! change the rank.

use nalgebra::{ComplexField, SMatrix, SVector};

use crate::Error;

/// Solves `M a = f` for a symmetric `M`: Cholesky when `M` is positive definite, LU otherwise.
///
/// The Cholesky factorisation is of `S M S`, `S` the powers of two nearest `|diag M|^{-1/2}`;
/// when `M` is not positive definite to working precision it falls back to the LU
/// factorisation of [`solve_general`]. Either way the pivots are judged against the
/// equilibrated matrix, so the verdict does not depend on the units of the coordinates:
/// `diag(1e16, 1)` solves as well as the identity, while a rank-deficient matrix is singular.
///
/// ```
/// use lagrange_runtime::nalgebra::{SMatrix, SVector};
/// // A diagonal system solves to bᵢ / dᵢ, however different the dᵢ.
/// let a = lagrange_runtime::linear::solve_symmetric(SMatrix::<f64, 2, 2>::new(1e16, 0.0, 0.0, 1.0), &SVector::from([3e16, 2.0])).unwrap();
/// assert_eq!(a, SVector::from([3.0, 2.0]));
/// ```
///
/// # Errors
///
/// [`Error::NonFinite`] if an entry of `M` or `f`, or of the solution (when it overflows), is NaN
/// or infinite, and [`Error::SingularMatrix`] if `M` is singular to working precision.
pub fn solve_symmetric<const N: usize>(
    matrix: SMatrix<f64, N, N>,
    rhs: &SVector<f64, N>,
) -> Result<SVector<f64, N>, Error> {
    check_finite(matrix.iter(), "the matrix")?;
    check_finite(rhs.iter(), "the right-hand side")?;
    match solve_positive_definite(&matrix, rhs) {
        Some(solution) => {
            check_finite(solution.iter(), "the solution")?;
            Ok(solution)
        }
        None => solve_general_system(&matrix, rhs),
    }
}

/// `(q, q̇)` of a state `x`, checked: `NX = 2 NQ`, and `t`, `x` and `u` finite.
pub(crate) fn split_state<const NQ: usize, const NX: usize, const NU: usize>(
    t: f64,
    x: &SVector<f64, NX>,
    u: &SVector<f64, NU>,
) -> Result<(SVector<f64, NQ>, SVector<f64, NQ>), Error> {
    if NX != 2 * NQ {
        return Err(Error::InvalidArgument(format!(
            "the state of a second-order system is (q, q̇): NX = {NX} must be 2 NQ = {}",
            2 * NQ
        )));
    }
    if !t.is_finite() {
        return Err(Error::NonFinite { what: "the time" });
    }
    check_finite(x.iter(), "the state")?;
    check_finite(u.iter(), "the input")?;
    Ok((x.fixed_rows::<NQ>(0).into_owned(), x.fixed_rows::<NQ>(NQ).into_owned()))
}

/// `∂r/∂x = [∂r/∂q, ∂r/∂q̇]`, one matrix over the state.
pub(crate) fn by_state<const NQ: usize, const NX: usize>(
    by_coordinates: &SMatrix<f64, NQ, NQ>,
    by_rates: &SMatrix<f64, NQ, NQ>,
) -> SMatrix<f64, NQ, NX> {
    let mut by_state = SMatrix::<f64, NQ, NX>::zeros();
    by_state.fixed_columns_mut::<NQ>(0).copy_from(by_coordinates);
    by_state.fixed_columns_mut::<NQ>(NQ).copy_from(by_rates);
    by_state
}

/// The Jacobians `(∂ẋ/∂x, ∂ẋ/∂u)` of `ẋ = (q̇, q̈)` from those of the accelerations,
/// `∂q̈/∂x` and `∂q̈/∂u`: `[[0, I], [∂q̈/∂q, ∂q̈/∂q̇]]` and `[[0], [∂q̈/∂u]]`.
pub(crate) fn state_jacobians<const NQ: usize, const NX: usize, const NU: usize>(
    accelerations_by_state: &SMatrix<f64, NQ, NX>,
    accelerations_by_inputs: &SMatrix<f64, NQ, NU>,
) -> Result<(SMatrix<f64, NX, NX>, SMatrix<f64, NX, NU>), Error> {
    check_finite(accelerations_by_state.iter(), "the Jacobian of the accelerations")?;
    check_finite(accelerations_by_inputs.iter(), "the Jacobian of the accelerations")?;
    let mut by_state = SMatrix::<f64, NX, NX>::zeros();
    by_state.fixed_view_mut::<NQ, NQ>(0, NQ).fill_with_identity();
    by_state.fixed_rows_mut::<NQ>(NQ).copy_from(accelerations_by_state);
    let mut by_inputs = SMatrix::<f64, NX, NU>::zeros();
    by_inputs.fixed_rows_mut::<NQ>(NQ).copy_from(accelerations_by_inputs);
    Ok((by_state, by_inputs))
}

/// Solves `A x = b` for a general (non-symmetric) square `A` by LU with partial pivoting,
/// without heap allocation: the kinematic equations of generalized speeds, say.
///
/// `A` is first equilibrated to `R A C` by Ruiz's iteration (rows and columns scaled by powers of
/// two until each one's largest entry lies in [1, 4)), and the pivots are judged against that, so
/// the verdict does not depend on the units of the unknowns or of the equations.
///
/// ```
/// use lagrange_runtime::nalgebra::{SMatrix, SVector};
/// let x = lagrange_runtime::linear::solve_general(SMatrix::<f64, 2, 2>::new(0.0, 2.0, 1.0, 1.0), &SVector::from([4.0, 3.0])).unwrap();
/// assert!((x - SVector::from([1.0, 2.0])).norm() < 1e-15);
/// ```
///
/// # Errors
///
/// [`Error::NonFinite`] if an entry of `A` or `b`, or of the solution (when it overflows), is NaN
/// or infinite, and [`Error::SingularMatrix`] if `A` has a zero row or column or is otherwise
/// singular to working precision.
pub fn solve_general<const N: usize>(
    matrix: SMatrix<f64, N, N>,
    rhs: &SVector<f64, N>,
) -> Result<SVector<f64, N>, Error> {
    solve_general_system(&matrix, rhs)
}

/// The accelerations of a system taken to first order in some coordinates:
/// `M = M₀ + M₁`, `f = f₀ + f₁` with `M₁`, `f₁` first order, so
/// `q̈ = M₀⁻¹f₀ + M₀⁻¹(f₁ − M₁ M₀⁻¹f₀)`, the first-order Taylor expansion of `M⁻¹f`.
///
/// ```
/// use lagrange_runtime::nalgebra::{SMatrix, SVector};
/// // (2 + ε) a = 4 + ε: a = 2 − ε/2 + O(ε²).
/// let a = lagrange_runtime::linear::first_order_accelerations(SMatrix::<f64, 1, 1>::from([[2.0]]), &SMatrix::from([[1e-3]]), &SVector::from([4.0]), &SVector::from([1e-3])).unwrap();
/// assert!((a[0] - (2.0 - 0.5e-3)).abs() < 1e-15);
/// ```
///
/// # Errors
///
/// [`Error::NonFinite`] if an entry of an argument, of `f₁ − M₁ M₀⁻¹f₀` or of the accelerations
/// is NaN or infinite, and [`Error::SingularMatrix`] if `M₀` is singular (as [`solve_symmetric`]
/// judges it).
pub fn first_order_accelerations<const N: usize>(
    mass_zeroth: SMatrix<f64, N, N>,
    mass_first: &SMatrix<f64, N, N>,
    forcing_zeroth: &SVector<f64, N>,
    forcing_first: &SVector<f64, N>,
) -> Result<SVector<f64, N>, Error> {
    check_finite(mass_zeroth.iter(), "the zeroth-order mass matrix")?;
    check_finite(mass_first.iter(), "the first-order mass matrix")?;
    check_finite(forcing_zeroth.iter(), "the zeroth-order forcing")?;
    check_finite(forcing_first.iter(), "the first-order forcing")?;
    let zeroth = solve_symmetric(mass_zeroth, forcing_zeroth)?;
    let correction = forcing_first - mass_first * zeroth;
    check_finite(correction.iter(), "the first-order correction to the forcing")?;
    let first = solve_symmetric(mass_zeroth, &correction)?;
    let accelerations = zeroth + first;
    check_finite(accelerations.iter(), "the accelerations")?;
    Ok(accelerations)
}

/// The first-order matrices `(A, B)` from `M₀ δq̈ + C₀ δq̇ + K₀ δq = B₀ δu`, by numeric solves
/// with `M₀` (no inverse is formed).
///
/// The solves equilibrate `M₀` as [`solve_general`] does, so a mass matrix with coordinates in
/// very different units (metres and micrometres, say) is as regular as it is in one unit.
///
/// # Errors
///
/// [`Error::InvalidArgument`] if `NX ≠ 2 NQ`, [`Error::NonFinite`] if an entry of a matrix or of
/// the result is NaN or infinite, and [`Error::SingularMatrix`] if `M₀` is singular.
pub fn state_space<const NQ: usize, const NX: usize, const NU: usize>(
    mass: &SMatrix<f64, NQ, NQ>,
    damping: &SMatrix<f64, NQ, NQ>,
    stiffness: &SMatrix<f64, NQ, NQ>,
    input: &SMatrix<f64, NQ, NU>,
) -> Result<(SMatrix<f64, NX, NX>, SMatrix<f64, NX, NU>), Error> {
    if NX != 2 * NQ {
        return Err(Error::InvalidArgument(format!(
            "the state of a second-order system is (q, q̇): NX = {NX} must be 2 NQ = {}",
            2 * NQ
        )));
    }
    check_finite(mass.iter(), "the mass matrix")?;
    check_finite(damping.iter(), "the damping matrix")?;
    check_finite(stiffness.iter(), "the stiffness matrix")?;
    check_finite(input.iter(), "the input matrix")?;
    let minus_k = solve_general_system(mass, &(-stiffness))?;
    let minus_c = solve_general_system(mass, &(-damping))?;
    let b = solve_general_system(mass, input)?;
    let mut a_matrix = SMatrix::<f64, NX, NX>::zeros();
    a_matrix.fixed_view_mut::<NQ, NQ>(0, NQ).fill_with_identity();
    a_matrix.fixed_view_mut::<NQ, NQ>(NQ, 0).copy_from(&minus_k);
    a_matrix.fixed_view_mut::<NQ, NQ>(NQ, NQ).copy_from(&minus_c);
    let mut b_matrix = SMatrix::<f64, NX, NU>::zeros();
    b_matrix.fixed_view_mut::<NQ, NU>(NQ, 0).copy_from(&b);
    Ok((a_matrix, b_matrix))
}

/// The state matrix `A = [[0, I], [−M⁻¹K, −M⁻¹C]]` of the unforced system
/// `M q̈ + C q̇ + K q = 0` with state `x = (q, q̇)`; `NX` must be `2 NQ`.
///
/// This is [`state_space`] without an input matrix.
///
/// ```
/// use lagrange_runtime::nalgebra::SMatrix;
/// use lagrange_runtime::linear::second_order_state_matrix;
/// // 2 ẍ + 4 ẋ + 50 x = 0: A = [[0, 1], [−k/m, −c/m]] = [[0, 1], [−25, −2]].
/// let a = second_order_state_matrix::<1, 2>(
///     &SMatrix::from([[2.0]]), &SMatrix::from([[4.0]]), &SMatrix::from([[50.0]]),
/// )
/// .unwrap();
/// assert_eq!(a, SMatrix::<f64, 2, 2>::new(0.0, 1.0, -25.0, -2.0));
/// ```
///
/// # Errors
///
/// As [`state_space`]: [`Error::InvalidArgument`] if `NX ≠ 2 NQ`, [`Error::NonFinite`] for a
/// NaN or infinite entry, and [`Error::SingularMatrix`] if `M` is singular.
pub fn second_order_state_matrix<const NQ: usize, const NX: usize>(
    mass: &SMatrix<f64, NQ, NQ>,
    damping: &SMatrix<f64, NQ, NQ>,
    stiffness: &SMatrix<f64, NQ, NQ>,
) -> Result<SMatrix<f64, NX, NX>, Error> {
    Ok(state_space::<NQ, NX, 0>(mass, damping, stiffness, &SMatrix::zeros())?.0)
}

/// A pivot at most this many units of rounding, times the dimension and the largest entry of the
/// equilibrated matrix (its largest diagonal entry, for the Cholesky factorisation), marks the
/// matrix as singular (or, for the Cholesky factorisation, as not positive definite).
const SINGULAR_PIVOT_UNITS: f64 = 1.0;

/// The most sweeps of Ruiz's equilibration. It stops as soon as no scale changes; each sweep
/// halves the spread of the exponents, so even the full range of `f64` takes about a dozen.
const MAX_EQUILIBRATION_SWEEPS: usize = 64;

/// Checks that every value is finite.
///
/// # Errors
///
/// [`Error::NonFinite`] naming `what` if one is NaN or infinite.
pub(crate) fn check_finite<'a, T>(values: impl IntoIterator<Item = &'a T>, what: &'static str) -> Result<(), Error>
where
    T: ComplexField<RealField = f64> + Copy,
{
    if values.into_iter().all(|value| value.is_finite()) {
        Ok(())
    } else {
        Err(Error::NonFinite { what })
    }
}

/// `⌊log₂ x⌋` of a positive finite `x`, subnormal numbers included, read off its bits.
pub(crate) fn binary_exponent(x: f64) -> i32 {
    let bits = x.to_bits();
    let biased = ((bits >> 52) & 0x7ff) as i32;
    if biased == 0 {
        // A subnormal number is its mantissa times 2^-1074.
        let mantissa = bits & ((1 << 52) - 1);
        -1011 - mantissa.leading_zeros() as i32
    } else {
        biased - 1023
    }
}

/// `2^exponent` for an exponent in the normal range `-1022..=1023`.
fn power_of_two(exponent: i32) -> f64 {
    f64::from_bits(((exponent + 1023) as u64) << 52)
}

/// `value · 2^exponent` for any exponent: exact unless the result is subnormal, and infinite only
/// if the result overflows.
pub(crate) fn times_power_of_two<T>(mut value: T, exponent: i32) -> T
where
    T: ComplexField<RealField = f64> + Copy,
{
    if (-1022..=1023).contains(&exponent) {
        return value.scale(power_of_two(exponent));
    }
    let mut remaining = exponent;
    while remaining != 0 {
        let step = remaining.clamp(-1022, 1023);
        value = value.scale(power_of_two(step));
        remaining -= step;
    }
    value
}

/// The larger of the magnitudes of the real and imaginary parts: a measure of size that, unlike
/// the modulus, cannot overflow.
fn magnitude<T>(value: T) -> f64
where
    T: ComplexField<RealField = f64> + Copy,
{
    let (real, imaginary) = (value.real().abs(), value.imaginary().abs());
    if imaginary > real {
        imaginary
    } else {
        real
    }
}

/// The binary exponent of the largest of `magnitudes`, or 0 when they are all zero.
fn largest_exponent(magnitudes: impl Iterator<Item = f64>) -> i32 {
    let largest = magnitudes.fold(0.0, f64::max);
    if largest > 0.0 {
        binary_exponent(largest)
    } else {
        0
    }
}

/// Solves `M X = B` for a symmetric positive definite `M`, of which only the lower triangle is
/// read, by the Cholesky factorisation of its diagonal equilibration `S M S`.
///
/// `None` when `M` is not positive definite to working precision: a diagonal entry is not
/// positive, or a pivot of `S M S` is at most `N · ε` times its largest diagonal entry (which
/// lies in [1, 4), and bounds every entry of a positive definite `S M S`). `M` and `B` must
/// be finite; the solution is infinite only if it overflows.
pub(crate) fn solve_positive_definite<const N: usize, const C: usize>(
    matrix: &SMatrix<f64, N, N>,
    right_hand_side: &SMatrix<f64, N, C>,
) -> Option<SMatrix<f64, N, C>> {
    PositiveDefinite::factor(matrix).map(|factor| factor.solve(right_hand_side))
}

/// The Cholesky factorisation of `S M S` of [`solve_positive_definite`], kept to solve several
/// right-hand sides with one factorisation.
pub(crate) struct PositiveDefinite<const N: usize> {
    /// `hᵢ` of `S = diag(2^-hᵢ)`.
    half_exponent: [i32; N],
    cholesky: nalgebra::Cholesky<f64, nalgebra::Const<N>>,
}

impl<const N: usize> PositiveDefinite<N> {
    /// The factorisation, or `None` when `M` is not positive definite to working precision.
    fn factor(matrix: &SMatrix<f64, N, N>) -> Option<PositiveDefinite<N>> {
        // S = diag(2^-hᵢ) with hᵢ = ⌊⌊log₂ mᵢᵢ⌋ / 2⌋, so that 2^-2hᵢ mᵢᵢ lies in [1, 4). hᵢ lies in
        // -537..=511, so 2^-hᵢ is a normal number.
        let mut half_exponent = [0i32; N];
        let mut scale = [0.0; N];
        for index in 0..N {
            let diagonal = matrix[(index, index)];
            if diagonal <= 0.0 {
                return None;
            }
            half_exponent[index] = binary_exponent(diagonal).div_euclid(2);
            scale[index] = power_of_two(-half_exponent[index]);
        }
        // S M S, whose diagonal lies in [1, 4), and so (for a positive definite M) every entry below 4
        // in magnitude. The products are exact but for underflow in entries far below their diagonal
        // ones. An entry that overflows rules out a positive definite M; it makes the factorisation
        // fail or its pivots NaN, which the test below rejects.
        let scale_vector = SVector::<f64, N>::from(scale);
        let mut scaled = *matrix;
        for (column, mut values) in scaled.column_iter_mut().enumerate() {
            values.component_mul_assign(&scale_vector);
            values *= scale[column];
        }
        let largest_diagonal = scaled.diagonal().amax();
        let cholesky = scaled.cholesky()?;
        // The pivots of S M S are the squares of the diagonal of its Cholesky factor.
        let threshold = SINGULAR_PIVOT_UNITS * N as f64 * f64::EPSILON * largest_diagonal;
        let factor = cholesky.l_dirty();
        let too_small = |pivot: f64| pivot.is_nan() || pivot <= threshold;
        if (0..N).any(|index| too_small(factor[(index, index)] * factor[(index, index)])) {
            return None;
        }
        Some(PositiveDefinite { half_exponent, cholesky })
    }

    /// `X` of `M X = B`.
    fn solve<const C: usize>(&self, right_hand_side: &SMatrix<f64, N, C>) -> SMatrix<f64, N, C> {
        let half_exponent = &self.half_exponent;
        // S M S Y = S B 2^-e and X = S Y 2^e, with 2^e near the largest entry of B, so that the
        // substitutions overflow only when the solution does.
        let rhs_exponent = largest_exponent(right_hand_side.iter().map(|value| value.abs()));
        let mut solution = SMatrix::<f64, N, C>::from_fn(|row, column| {
            times_power_of_two(right_hand_side[(row, column)], -(half_exponent[row] + rhs_exponent))
        });
        self.cholesky.solve_mut(&mut solution);
        for row in 0..N {
            for column in 0..C {
                solution[(row, column)] =
                    times_power_of_two(solution[(row, column)], rhs_exponent - half_exponent[row]);
            }
        }
        solution
    }
}

/// A symmetric `M` factored once for several solves, as [`solve_symmetric`] solves: Cholesky
/// (of `S M S`) when `M` is positive definite, else LU with partial pivoting of the
/// equilibrated matrix at each solve (the rare case of an indefinite or singular `M`). Its
/// solutions equal [`solve_symmetric`]'s bit for bit.
pub(crate) enum SymmetricSolver<const N: usize> {
    PositiveDefinite(PositiveDefinite<N>),
    General(SMatrix<f64, N, N>),
}

impl<const N: usize> SymmetricSolver<N> {
    /// # Errors
    ///
    /// [`Error::NonFinite`] if an entry of `M` is NaN or infinite.
    pub(crate) fn new(matrix: &SMatrix<f64, N, N>) -> Result<SymmetricSolver<N>, Error> {
        check_finite(matrix.iter(), "the matrix")?;
        Ok(match PositiveDefinite::factor(matrix) {
            Some(factor) => SymmetricSolver::PositiveDefinite(factor),
            None => SymmetricSolver::General(*matrix),
        })
    }

    /// `X` of `M X = B`.
    ///
    /// # Errors
    ///
    /// As [`solve_symmetric`].
    pub(crate) fn solve<const C: usize>(&self, rhs: &SMatrix<f64, N, C>) -> Result<SMatrix<f64, N, C>, Error> {
        check_finite(rhs.iter(), "the right-hand side")?;
        match self {
            SymmetricSolver::PositiveDefinite(factor) => {
                let solution = factor.solve(rhs);
                check_finite(solution.iter(), "the solution")?;
                Ok(solution)
            }
            SymmetricSolver::General(matrix) => solve_general_system(matrix, rhs),
        }
    }
}

/// Equilibrates `A` in place to `R A C` by Ruiz's iteration, with `R = diag(2^ρᵢ)` and
/// `C = diag(2^γⱼ)`, and returns `(ρ, γ)`: each sweep divides every row and every column by
/// `2^⌊k/2⌋`, `k` the binary exponent of its largest entry, until every row's and every column's
/// largest entry lies in [1, 4).
///
/// An entry is at most the largest of its row and of its column, so after a sweep it is below 4
/// in magnitude: nothing overflows. The factors are powers of two applied one at a time, so the
/// scaling is exact, but for underflow in entries far below the largest of their row and column.
///
/// # Errors
///
/// [`Error::SingularMatrix`] if a row or a column is zero.
fn equilibrate<T, const N: usize>(matrix: &mut SMatrix<T, N, N>) -> Result<([i32; N], [i32; N]), Error>
where
    T: ComplexField<RealField = f64> + Copy,
{
    let mut row_exponents = [0i32; N];
    let mut column_exponents = [0i32; N];
    for _ in 0..MAX_EQUILIBRATION_SWEEPS {
        // The entries are finite, so plain comparisons find the largest (no NaN to skip).
        let mut row_largest = [0.0; N];
        let mut column_largest = [0.0; N];
        for (column, values) in matrix.column_iter().enumerate() {
            let mut largest = 0.0;
            for (row, value) in values.iter().enumerate() {
                let size = magnitude(*value);
                if size > largest {
                    largest = size;
                }
                if size > row_largest[row] {
                    row_largest[row] = size;
                }
            }
            column_largest[column] = largest;
        }
        // A row or column whose largest entry is zero is zero: its largest entry never underflows.
        if row_largest.contains(&0.0) || column_largest.contains(&0.0) {
            return Err(Error::SingularMatrix);
        }
        let row_shifts = row_largest.map(|largest| binary_exponent(largest).div_euclid(2));
        let column_shifts = column_largest.map(|largest| binary_exponent(largest).div_euclid(2));
        if row_shifts.iter().chain(column_shifts.iter()).all(|&shift| shift == 0) {
            break;
        }
        // Each shift lies in -537..=511, so each factor is a normal number.
        let row_factors = row_shifts.map(|shift| power_of_two(-shift));
        for (column, mut values) in matrix.column_iter_mut().enumerate() {
            let column_factor = power_of_two(-column_shifts[column]);
            for (value, row_factor) in values.iter_mut().zip(row_factors.iter()) {
                *value = value.scale(*row_factor).scale(column_factor);
            }
        }
        for (exponent, shift) in row_exponents.iter_mut().zip(row_shifts) {
            *exponent -= shift;
        }
        for (exponent, shift) in column_exponents.iter_mut().zip(column_shifts) {
            *exponent -= shift;
        }
    }
    Ok((row_exponents, column_exponents))
}

/// Solves `A X = B` for a square `A`, real or complex, by LU factorisation with partial pivoting
/// of its Ruiz equilibration `R A C`.
///
/// nalgebra's `lu()` cannot be called for a generic `Const<N>` (its `DimMin` impl needs
/// `Const<N>: ToTypenum`), hence this solver for code generic over the dimension.
///
/// # Errors
///
/// [`Error::NonFinite`] if an entry of `A`, of `B` or of the solution is NaN or infinite, and
/// [`Error::SingularMatrix`] if `A` has a zero row or column, or a pivot of `R A C` is at most
/// `N · ε` times its largest entry (singular to working precision).
pub(crate) fn solve_general_system<T, const N: usize, const C: usize>(
    matrix: &SMatrix<T, N, N>,
    right_hand_side: &SMatrix<T, N, C>,
) -> Result<SMatrix<T, N, C>, Error>
where
    T: ComplexField<RealField = f64> + Copy,
{
    check_finite(matrix.iter(), "the matrix")?;
    check_finite(right_hand_side.iter(), "the right-hand side")?;
    let mut scaled = *matrix;
    let (row_exponents, column_exponents) = equilibrate(&mut scaled)?;
    // R A C Y = R B 2^-e and X = C Y 2^e, with 2^e near the largest entry of B.
    let rhs_exponent = largest_exponent(right_hand_side.iter().map(|value| magnitude(*value)));
    let mut solution = SMatrix::<T, N, C>::from_fn(|row, column| {
        times_power_of_two(right_hand_side[(row, column)], row_exponents[row] - rhs_exponent)
    });
    let largest = scaled.iter().map(|value| magnitude(*value)).fold(0.0, f64::max);
    let threshold = SINGULAR_PIVOT_UNITS * N as f64 * f64::EPSILON * largest;
    for column in 0..N {
        // The pivot is the entry of largest magnitude on or below the diagonal.
        let (pivot_row, pivot_size) = (column..N)
            .map(|row| (row, magnitude(scaled[(row, column)])))
            .fold((column, f64::NEG_INFINITY), |best, candidate| if candidate.1 > best.1 { candidate } else { best });
        if pivot_size <= threshold {
            return Err(Error::SingularMatrix);
        }
        if pivot_row != column {
            scaled.swap_rows(column, pivot_row);
            solution.swap_rows(column, pivot_row);
        }
        let pivot = scaled[(column, column)];
        for row in column + 1..N {
            let factor = scaled[(row, column)] / pivot;
            for entry in column..N {
                let above = scaled[(column, entry)];
                scaled[(row, entry)] -= factor * above;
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
                value -= scaled[(row, later)] * solution[(later, entry)];
            }
            solution[(row, entry)] = value / scaled[(row, row)];
        }
    }
    let solution = SMatrix::<T, N, C>::from_fn(|row, column| {
        times_power_of_two(solution[(row, column)], column_exponents[row] + rhs_exponent)
    });
    check_finite(solution.iter(), "the solution")?;
    Ok(solution)
}
