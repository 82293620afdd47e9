//! Unforced second-order systems `M q̈ + C q̇ + K q = 0`: the state matrix, the characteristic
//! polynomial `det(M λ² + C λ + K)`, and the time constant of the least-damped mode.

use nalgebra::{Complex, DMatrix, SMatrix};

use crate::{characteristic_polynomial_of, state_space, Error};

/// The state matrix `A = [[0, I], [−M⁻¹K, −M⁻¹C]]` of the unforced system
/// `M q̈ + C q̇ + K q = 0` with state `x = (q, q̇)`; `NX` must be `2 NQ`.
///
/// This is [`state_space`] without an input matrix.
///
/// ```
/// use lagrange_runtime::nalgebra::SMatrix;
/// use lagrange_runtime::second_order_state_matrix;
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
/// use lagrange_runtime::second_order_characteristic_polynomial;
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

/// The time constant `1 / min(−Re λᵢ)` of the least-damped (slowest-decaying) eigenvalue: the
/// time in which the slowest envelope falls to `1/e`, in the time unit of the eigenvalues.
///
/// `Ok(None)` when some eigenvalue does not decay (`Re λ ≥ 0`): the system is then neutral or
/// unstable and has no time constant. Rigid-body (zero) eigenvalues therefore have to be removed
/// by the caller when only the deformation modes matter.
///
/// ```
/// use lagrange_runtime::nalgebra::Complex;
/// use lagrange_runtime::least_damped_time_constant;
/// let roots = [Complex::new(-2.0, 3.0), Complex::new(-2.0, -3.0), Complex::new(-0.5, 0.0)];
/// assert_eq!(least_damped_time_constant(&roots), Ok(Some(2.0))); // 1 / 0.5
/// assert_eq!(least_damped_time_constant(&[Complex::new(0.0, 1.0)]), Ok(None));
/// ```
///
/// # Errors
///
/// [`Error::InvalidArgument`] for an empty slice, and [`Error::NonFinite`] if an eigenvalue is
/// NaN or infinite or the time constant overflows (a decay rate too small to invert).
pub fn least_damped_time_constant(eigenvalues: &[Complex<f64>]) -> Result<Option<f64>, Error> {
    if eigenvalues.is_empty() {
        return Err(Error::InvalidArgument("a time constant needs at least one eigenvalue".to_owned()));
    }
    if !eigenvalues.iter().all(|value| value.re.is_finite() && value.im.is_finite()) {
        return Err(Error::NonFinite { what: "an eigenvalue" });
    }
    let slowest_decay_rate = eigenvalues.iter().map(|value| -value.re).fold(f64::INFINITY, f64::min);
    if slowest_decay_rate <= 0.0 {
        return Ok(None);
    }
    let time_constant = 1.0 / slowest_decay_rate;
    if !time_constant.is_finite() {
        // A decay rate below 1/f64::MAX (a subnormal one) has no representable time constant.
        return Err(Error::NonFinite { what: "the time constant" });
    }
    Ok(Some(time_constant))
}

/// The product of two polynomials given by ascending coefficients.
///
/// ```
/// // (1 + x)(1 − x) = 1 − x²
/// assert_eq!(lagrange_runtime::polynomial_product(&[1.0, 1.0], &[1.0, -1.0]), [1.0, 0.0, -1.0]);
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

/// The square block of `matrix` over the coordinates `indices` (in that order).
pub fn submatrix<const N: usize, const K: usize>(
    matrix: &SMatrix<f64, N, N>,
    indices: [usize; K],
) -> SMatrix<f64, K, K> {
    SMatrix::from_fn(|row, column| matrix[(indices[row], indices[column])])
}

/// The blocks over the coordinates `kept` of the matrices of a second-order system
/// `M q̈ + C q̇ + K q` whose other coordinates are decoupled from them: every entry between a kept
/// coordinate and another is at most `tolerance` times the largest entry of its matrix.
///
/// # Errors
///
/// [`Error::InvalidArgument`] naming the largest coupling entry when the coordinates are coupled.
pub fn decoupled_blocks<const N: usize, const K: usize>(
    matrices: [&SMatrix<f64, N, N>; 3],
    kept: [usize; K],
    tolerance: f64,
) -> Result<[SMatrix<f64, K, K>; 3], Error> {
    for matrix in matrices {
        let others = (0..N).filter(|index| !kept.contains(index));
        let pairs = others.flat_map(|j| kept.iter().map(move |&i| (i, j)));
        let coupling = pairs.map(|(i, j)| matrix[(i, j)].abs().max(matrix[(j, i)].abs())).fold(0.0, f64::max);
        if coupling > tolerance * matrix.amax() {
            return Err(Error::InvalidArgument(format!(
                "the coordinates {kept:?} are coupled to the others (entry {coupling:e})"
            )));
        }
    }
    Ok(matrices.map(|matrix| submatrix(matrix, kept)))
}

/// The polynomial divided by its leading (last, for ascending) coefficient.
///
/// ```
/// // 2x² + 4x + 6 = 2(x² + 2x + 3)
/// assert_eq!(lagrange_runtime::monic(&[6.0, 4.0, 2.0]), [3.0, 2.0, 1.0]);
/// ```
pub fn monic(coefficients: &[f64]) -> Vec<f64> {
    let leading = coefficients.last().copied().unwrap_or(1.0);
    coefficients.iter().map(|value| value / leading).collect()
}

/// The largest entry-wise difference of two coefficient lists relative to the largest magnitude
/// in `expected` (at least the smallest positive normal number); infinite when the lengths differ.
pub fn coefficient_distance(actual: &[f64], expected: &[f64]) -> f64 {
    if actual.len() != expected.len() {
        return f64::INFINITY;
    }
    let scale = expected.iter().fold(f64::MIN_POSITIVE, |largest, value| largest.max(value.abs()));
    actual.iter().zip(expected).fold(0.0_f64, |largest, (a, b)| largest.max((a - b).abs())) / scale
}

/// `left + sign · right` of two polynomials given by ascending coefficients.
fn polynomial_combination(left: &[f64], right: &[f64], sign: f64) -> Vec<f64> {
    (0..left.len().max(right.len()))
        .map(|power| left.get(power).unwrap_or(&0.0) + sign * right.get(power).unwrap_or(&0.0))
        .collect()
}

/// `det(M λ² + C λ + K)` of 3×3 matrices, ascending powers of λ, by cofactor expansion in
/// polynomial arithmetic: exact, with no eigenvalues and no state matrix (an independent check
/// of [`second_order_characteristic_polynomial`]).
pub fn cofactor_characteristic_polynomial(
    mass: &SMatrix<f64, 3, 3>,
    damping: &SMatrix<f64, 3, 3>,
    stiffness: &SMatrix<f64, 3, 3>,
) -> [f64; 7] {
    let entry = |row: usize, column: usize| [stiffness[(row, column)], damping[(row, column)], mass[(row, column)]];
    let minor = |c1: usize, c2: usize| {
        polynomial_combination(
            &polynomial_product(&entry(1, c1), &entry(2, c2)),
            &polynomial_product(&entry(1, c2), &entry(2, c1)),
            -1.0,
        )
    };
    let first = polynomial_combination(
        &polynomial_product(&entry(0, 0), &minor(1, 2)),
        &polynomial_product(&entry(0, 1), &minor(0, 2)),
        -1.0,
    );
    let determinant = polynomial_combination(&first, &polynomial_product(&entry(0, 2), &minor(0, 1)), 1.0);
    std::array::from_fn(|power| determinant.get(power).copied().unwrap_or(0.0))
}

/// Lagrange's equations of a Lagrangian, linearised numerically about a steady motion: see
/// [`linearize_lagrangian`].
#[derive(Clone, Debug, PartialEq)]
pub struct NumericLinearization {
    /// `M = ∂²L/∂q̇∂q̇`.
    pub mass: DMatrix<f64>,
    /// `C = ∂²L/∂q̇∂q − ∂²L/∂q∂q̇` (the gyroscopic rate coupling; add `∂²D/∂q̇∂q̇` for
    /// dissipation).
    pub damping: DMatrix<f64>,
    /// `K = −∂²L/∂q∂q`.
    pub stiffness: DMatrix<f64>,
    /// `∂L/∂q` at the point, which vanishes at an equilibrium of a steady motion.
    pub residual: Vec<f64>,
}

/// The linearisation `M δq̈ + C δq̇ + K δq = 0` of Lagrange's equations
/// `d/dt ∂L/∂q̇ − ∂L/∂q = 0` about the steady motion `(q0, q̇0)` (constant, with `q̈0 = 0`), by
/// central differences of `lagrangian(q, q̇)` with the step `steps[i]` in the `i`th component of
/// `x = (q, q̇)`: an independent check of derived linear equations from the energies alone. A
/// Lagrangian quadratic in the rates has exact rate differences, whatever their steps.
///
/// # Errors
///
/// [`Error::InvalidArgument`] when `rates` and `q0` differ in length or `steps` is not twice as
/// long, or a step is not positive.
pub fn linearize_lagrangian(
    lagrangian: impl Fn(&[f64], &[f64]) -> f64,
    q0: &[f64],
    rates: &[f64],
    steps: &[f64],
) -> Result<NumericLinearization, Error> {
    let n = q0.len();
    if rates.len() != n || steps.len() != 2 * n || !steps.iter().all(|&step| step > 0.0) {
        return Err(Error::InvalidArgument(format!("{n} coordinates need {n} rates and {} positive steps", 2 * n)));
    }
    let at = |shifts: &[(usize, f64)]| {
        let mut x: Vec<f64> = q0.iter().chain(rates).copied().collect();
        for &(index, sign) in shifts {
            x[index] += sign * steps[index];
        }
        lagrangian(&x[..n], &x[n..])
    };
    let second = |a: usize, b: usize| {
        (at(&[(a, 1.0), (b, 1.0)]) - at(&[(a, 1.0), (b, -1.0)]) - at(&[(a, -1.0), (b, 1.0)])
            + at(&[(a, -1.0), (b, -1.0)]))
            / (4.0 * steps[a] * steps[b])
    };
    Ok(NumericLinearization {
        mass: DMatrix::from_fn(n, n, |i, j| second(n + i, n + j)),
        damping: DMatrix::from_fn(n, n, |i, j| second(n + i, j) - second(i, n + j)),
        stiffness: DMatrix::from_fn(n, n, |i, j| -second(i, j)),
        residual: (0..n).map(|i| (at(&[(i, 1.0)]) - at(&[(i, -1.0)])) / (2.0 * steps[i])).collect(),
    })
}

/// The two factors of `det(M λ² + C λ + K)`, ascending, of a 3-coordinate system symmetric under
/// exchanging its second and third coordinates (a mirror: `q2 ↔ q3`, `q1` fixed), found from the
/// matrices alone: in the coordinates `q1`, `s = (q2 + q3)/2`, `d = (q2 − q3)/2`, with the rows
/// `q1`, `(q2 + q3)/2` and `(q2 − q3)/2`, the system is block diagonal. The `d` block (`q1 = 0`,
/// `q3 = −q2`) gives the quadratic, the `(q1, s)` block (`q2 = q3`) the quartic, and their
/// product is `det(M λ² + C λ + K)` (the row and column changes have determinants −1/2 and −2).
///
/// # Errors
///
/// [`Error::NonFinite`] for a NaN or infinite entry, and [`Error::InvalidArgument`] when a
/// matrix is not symmetric under the exchange (beyond rounding).
pub fn mirror_factors(
    mass: &SMatrix<f64, 3, 3>,
    damping: &SMatrix<f64, 3, 3>,
    stiffness: &SMatrix<f64, 3, 3>,
) -> Result<([f64; 3], [f64; 5]), Error> {
    for (name, matrix) in [("M", mass), ("C", damping), ("K", stiffness)] {
        if !matrix.iter().all(|value| value.is_finite()) {
            return Err(Error::NonFinite { what: "a matrix" });
        }
        let mut mirrored = *matrix;
        mirrored.swap_rows(1, 2);
        mirrored.swap_columns(1, 2);
        let scale = matrix.amax().max(f64::MIN_POSITIVE);
        if (mirrored - matrix).amax() > 16.0 * f64::EPSILON * scale {
            return Err(Error::InvalidArgument(format!(
                "{name} is not symmetric under exchanging its last two coordinates: {matrix}"
            )));
        }
    }
    // An entry of the polynomial matrix after the change of rows and columns, as a function of
    // the entries of one of the matrices.
    let difference = |x: &SMatrix<f64, 3, 3>| 0.5 * (x[(1, 1)] - x[(1, 2)] - x[(2, 1)] + x[(2, 2)]);
    let block = |x: &SMatrix<f64, 3, 3>| {
        [
            x[(0, 0)],
            x[(0, 1)] + x[(0, 2)],
            0.5 * (x[(1, 0)] + x[(2, 0)]),
            0.5 * (x[(1, 1)] + x[(1, 2)] + x[(2, 1)] + x[(2, 2)]),
        ]
    };
    let quadratic = [difference(stiffness), difference(damping), difference(mass)];
    let (m, c, k) = (block(mass), block(damping), block(stiffness));
    let entry = |index: usize| [k[index], c[index], m[index]];
    let quartic = polynomial_combination(
        &polynomial_product(&entry(0), &entry(3)),
        &polynomial_product(&entry(1), &entry(2)),
        -1.0,
    );
    Ok((quadratic, std::array::from_fn(|power| quartic[power])))
}
