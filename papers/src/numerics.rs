//! Numerical helpers that only the papers' reports and checks use: spectra compared root by
//! root, decoupled blocks and mirror factorisations of three-coordinate systems, a numeric
//! linearisation of a Lagrangian (an independent check of derived equations), extrema and zeros
//! of sampled curves, branches of a tracked root, eigenvalues in the analysed time, and the
//! numeric rigid-body kinematics of body-fixed 1-2-3 angles.

use lagrange_runtime::model::Model;
use lagrange_runtime::nalgebra::{Complex, DMatrix, Matrix3, SMatrix, Vector3};
use lagrange_runtime::polynomial::polynomial_product;
use lagrange_runtime::Error;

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

/// The time constant `1 / min(−Re λᵢ)` of the least-damped (slowest-decaying) eigenvalue: the
/// time in which the slowest envelope falls to `1/e`, in the time unit of the eigenvalues.
///
/// `Ok(None)` when some eigenvalue does not decay (`Re λ ≥ 0`): the system is then neutral or
/// unstable and has no time constant. Rigid-body (zero) eigenvalues therefore have to be removed
/// by the caller when only the deformation modes matter.
///
/// ```
/// use lagrange_runtime::nalgebra::Complex;
/// use lagrange_reports::numerics::least_damped_time_constant;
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
/// of [`lagrange_runtime::polynomial::second_order_characteristic_polynomial`]).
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

/// The branch a tracked root (a sweep's least-damped root, say) is on at each point of a sweep,
/// counted from 0, from each point's roots and the tracked one among them. At each point after
/// the first, the root of the previous point nearest to the tracked root continues it; where that
/// is not the previous tracked root, another root has taken over, and the branch number grows by
/// one.
pub fn tracked_branches<'a>(points: impl IntoIterator<Item = (&'a [Complex<f64>], Complex<f64>)>) -> Vec<usize> {
    let mut branches = Vec::new();
    let mut previous = None;
    for (roots, tracked) in points {
        let branch = previous.map_or(0, |(roots, previous_tracked, branch): (&[Complex<f64>], Complex<f64>, usize)| {
            let nearest =
                roots.iter().min_by(|left, right| (**left - tracked).norm().total_cmp(&(**right - tracked).norm()));
            branch + usize::from(nearest != Some(&previous_tracked))
        });
        branches.push(branch);
        previous = Some((roots, tracked, branch));
    }
    branches
}

/// The zeros of `f` along the increasing `grid`: the grid points where it vanishes and, between
/// neighbours where it changes sign, the crossing refined by 60 halvings (below the rounding of
/// any grid step that is not much coarser than its values). For parameter scans: where a
/// condition (a resonance, a crossover) holds.
///
/// # Errors
///
/// The first error of `f`.
pub fn zeros_on_grid<E>(grid: &[f64], f: impl Fn(f64) -> Result<f64, E>) -> Result<Vec<f64>, E> {
    let values: Vec<f64> = grid.iter().map(|&x| f(x)).collect::<Result<_, _>>()?;
    let mut found = Vec::new();
    for index in 1..grid.len() {
        let (mut low, mut high) = (grid[index - 1], grid[index]);
        let (mut f_low, f_high) = (values[index - 1], values[index]);
        if f_low == 0.0 {
            found.push(low);
            continue;
        }
        if f_low.signum() == f_high.signum() || f_high == 0.0 {
            continue;
        }
        for _ in 0..60 {
            let middle = 0.5 * (low + high);
            let f_middle = f(middle)?;
            if f_middle.signum() == f_low.signum() {
                (low, f_low) = (middle, f_middle);
            } else {
                high = middle;
            }
        }
        found.push(0.5 * (low + high));
    }
    if values.last() == Some(&0.0) {
        found.extend(grid.last());
    }
    Ok(found)
}

/// The maximum of `f` in `[low, high]` by golden-section search down to an interval of
/// `tolerance`, as `(x, f(x))`; `f` must be unimodal there (a local maximum of a grid lies
/// between its neighbours).
///
/// # Errors
///
/// The first error of `f`.
pub fn golden_section_maximum<E>(
    mut low: f64,
    mut high: f64,
    tolerance: f64,
    f: impl Fn(f64) -> Result<f64, E>,
) -> Result<(f64, f64), E> {
    let ratio = 0.5 * (5.0_f64.sqrt() - 1.0);
    let mut left = high - ratio * (high - low);
    let mut right = low + ratio * (high - low);
    let (mut f_left, mut f_right) = (f(left)?, f(right)?);
    while high - low > tolerance {
        if f_left < f_right {
            low = left;
            (left, f_left) = (right, f_right);
            right = low + ratio * (high - low);
            f_right = f(right)?;
        } else {
            high = right;
            (right, f_right) = (left, f_left);
            left = high - ratio * (high - low);
            f_left = f(left)?;
        }
    }
    let x = 0.5 * (low + high);
    Ok((x, f(x)?))
}

/// The local maxima of a curve sampled on `grid` (the interior samples greater than the one
/// before and not less than the one after), each refined by [`golden_section_maximum`] of `f`
/// between its grid neighbours to `tolerance`, as `(x, f(x))`, by increasing `x`. A sample that
/// is `None` marks a pole (an exact resonance, where `f` is not defined): a maximum of infinite
/// value at its grid point.
///
/// # Errors
///
/// The first error of `f`.
pub fn refined_maxima<E>(
    grid: &[f64],
    samples: &[Option<f64>],
    tolerance: f64,
    f: impl Fn(f64) -> Result<f64, E>,
) -> Result<Vec<(f64, f64)>, E> {
    let value = |index: usize| samples[index].unwrap_or(f64::INFINITY);
    let mut maxima = Vec::new();
    for index in 1..grid.len().min(samples.len()).saturating_sub(1) {
        if samples[index].is_none() {
            maxima.push((grid[index], f64::INFINITY));
        } else if value(index) > value(index - 1) && value(index) >= value(index + 1) {
            maxima.push(golden_section_maximum(grid[index - 1], grid[index + 1], tolerance, &f)?);
        }
    }
    Ok(maxima)
}

/// The eigenvalues of the model's own linearisation in its analysed time: those of its state
/// matrix (per unit of model time) times [`Model::time_scale`] (model time per analysed unit).
///
/// # Errors
///
/// As [`Model::linear_system`] and [`lagrange_runtime::modal::eigenvalues_dynamic`].
pub fn analysed_time_eigenvalues<M: Model>(model: &M) -> Result<Vec<Complex<f64>>, Error> {
    let values = lagrange_runtime::modal::eigenvalues_dynamic(&model.linear_system()?.state_matrix)?;
    Ok(values.into_iter().map(|value| value * analysis(model).time_scale).collect())
}

/// The direction cosines of body-fixed 1-2-3 angles, `C = Rx(a1) Ry(a2) Rz(a3)`: column `j` is
/// the rotated frame's axis `j` on the original frame.
pub fn rotation_123(angles: [f64; 3]) -> Matrix3<f64> {
    let [x, y, z] = angles;
    let (cx, sx, cy, sy, cz, sz) = (x.cos(), x.sin(), y.cos(), y.sin(), z.cos(), z.sin());
    #[rustfmt::skip]
    let rx = Matrix3::new(
        1.0, 0.0, 0.0,
        0.0, cx,  -sx,
        0.0, sx,  cx,
    );
    #[rustfmt::skip]
    let ry = Matrix3::new(
        cy,  0.0, sy,
        0.0, 1.0, 0.0,
        -sy, 0.0, cy,
    );
    #[rustfmt::skip]
    let rz = Matrix3::new(
        cz,  -sz, 0.0,
        sz,  cz,  0.0,
        0.0, 0.0, 1.0,
    );
    rx * ry * rz
}

/// `E(a) ȧ`, the angular velocity of body-fixed 1-2-3 angles `a` with rates `ȧ`, on the rotated
/// frame: `[ω×] = Cᵀ Ċ` with `C` of [`rotation_123`].
pub fn angle_rates_123(angles: [f64; 3], rates: [f64; 3]) -> Vector3<f64> {
    let [_, y, z] = angles;
    let (cy, sy, cz, sz) = (y.cos(), y.sin(), z.cos(), z.sin());
    Vector3::new(cy * cz * rates[0] + sz * rates[1], -cy * sz * rates[0] + cz * rates[1], sy * rates[0] + rates[2])
}

/// The derivation's analysis of a model linearised about a constant operating point, at its
/// parameters; empty for a model of another kind.
pub fn analysis<M: Model>(model: &M) -> lagrange_runtime::model::Analysis {
    model.kind().analysis().unwrap_or_default()
}

#[cfg(test)]
mod tests {
    //! The helpers against closed forms (they were the runtime's until only the papers used them).

    use lagrange_runtime::linear::second_order_state_matrix;
    use lagrange_runtime::modal::eigenvalues;
    use lagrange_runtime::nalgebra::{Matrix1, Matrix2};
    use lagrange_runtime::polynomial::{characteristic_polynomial_of, polynomial_roots};

    use std::f64::consts::{PI, TAU};

    use lagrange_runtime::nalgebra;

    use super::*;

    /// Asserts that `actual` is within `tolerance` of `expected`, relative to `max(1, |expected|)`.
    fn assert_close(actual: f64, expected: f64, tolerance: f64) {
        let scale = expected.abs().max(1.0);
        assert!(
            (actual - expected).abs() <= tolerance * scale,
            "expected {expected}, got {actual} (difference {:e})",
            actual - expected
        );
    }

    /// Asserts that two coefficient lists agree entry by entry.
    fn assert_all_close(actual: &[f64], expected: &[f64], tolerance: f64) {
        assert_eq!(actual.len(), expected.len(), "lengths differ: {actual:?} vs {expected:?}");
        for (&actual_value, &expected_value) in actual.iter().zip(expected) {
            assert_close(actual_value, expected_value, tolerance);
        }
    }

    /// The state matrix of `m ẍ + c ẋ + k x = 0`.
    fn oscillator_matrix(mass: f64, damping: f64, stiffness: f64) -> Matrix2<f64> {
        Matrix2::new(0.0, 1.0, -stiffness / mass, -damping / mass)
    }

    #[test]
    fn least_damped_time_constant_matches_closed_forms() {
        // Underdamped m ẍ + c ẋ + k x = 0 decays as e^{−ct/(2m)}: time constant 2m/c = 1 for m = 2,
        // c = 4, k = 50.
        let underdamped = eigenvalues(&oscillator_matrix(2.0, 4.0, 50.0)).expect("eigenvalues");
        assert_close(least_damped_time_constant(&underdamped).expect("finite").expect("decays"), 1.0, 1e-12);
        // Overdamped ẍ + 5ẋ + 4x = 0 has roots −1 and −4; the slower one sets the time constant, 1.
        let overdamped = eigenvalues(&oscillator_matrix(1.0, 5.0, 4.0)).expect("eigenvalues");
        assert_close(least_damped_time_constant(&overdamped).expect("finite").expect("decays"), 1.0, 1e-12);
        // The slowest of several modes wins: decay rates 3, 0.25 and 2 give 1/0.25 = 4.
        let mixed =
            [Complex::new(-3.0, 1.0), Complex::new(-3.0, -1.0), Complex::new(-0.25, 0.0), Complex::new(-2.0, 0.0)];
        assert_close(least_damped_time_constant(&mixed).expect("finite").expect("decays"), 4.0, 1e-15);
        // A neutral or a growing eigenvalue leaves no time constant.
        let undamped = eigenvalues(&oscillator_matrix(1.0, 0.0, 4.0)).expect("eigenvalues");
        assert_eq!(least_damped_time_constant(&undamped), Ok(None));
        assert_eq!(least_damped_time_constant(&[Complex::new(-1.0, 0.0), Complex::new(0.1, 0.0)]), Ok(None));
        assert!(matches!(least_damped_time_constant(&[]), Err(Error::InvalidArgument(_))));
        assert_eq!(
            least_damped_time_constant(&[Complex::new(f64::NAN, 0.0)]),
            Err(Error::NonFinite { what: "an eigenvalue" })
        );
    }

    #[test]
    fn zeros_on_grid_and_golden_section_maximum_match_closed_forms() {
        // sin x on 0, 0.5, …, 7: a zero at the grid point 0, and π and 2π by bisection.
        let grid: Vec<f64> = (0..=14).map(|step| 0.5 * step as f64).collect();
        let zeros = zeros_on_grid(&grid, |x| Ok::<_, Error>(x.sin())).unwrap();
        assert_eq!(zeros.len(), 3, "{zeros:?}");
        assert_eq!(zeros[0], 0.0);
        assert!((zeros[1] - PI).abs() < 1e-14 && (zeros[2] - TAU).abs() < 1e-14, "{zeros:?}");
        // An error of the function is returned.
        assert!(zeros_on_grid(&grid, |_| Err::<f64, _>(Error::NoConvergence)).is_err());
        // 2 − (x − 1.3)² has its maximum 2 at 1.3; a maximum is located only to about √ε, where
        // the function's change drops below its rounding.
        let (x, value) =
            golden_section_maximum(0.0, 3.0, 1e-10, |x| Ok::<_, Error>(2.0 - (x - 1.3) * (x - 1.3))).unwrap();
        assert!((x - 1.3).abs() < 1e-7 && (value - 2.0).abs() < 1e-15, "{x} {value}");
    }

    /// A particle on a spring `k` in a frame turning at `Ω`:
    /// `L = ½m(ẋ² + ẏ²) + mΩ(xẏ − yẋ) + ½mΩ²(x² + y²) − ½k(x² + y²)` linearises to `M = m I`,
    /// the Coriolis coupling `C = [[0, −2mΩ], [2mΩ, 0]]`, `K = (k − mΩ²) I`, and `∂L/∂x` at
    /// `(x, y) = (1, 0)` at rest is `mΩ² − k`.
    #[test]
    fn a_lagrangian_linearises_numerically_to_its_closed_form() {
        let (m, omega, k) = (2.0, 0.7, 5.0);
        let lagrangian = |q: &[f64], v: &[f64]| {
            let r2 = q[0] * q[0] + q[1] * q[1];
            0.5 * m * (v[0] * v[0] + v[1] * v[1])
                + m * omega * (q[0] * v[1] - q[1] * v[0])
                + 0.5 * (m * omega * omega - k) * r2
        };
        let linear = linearize_lagrangian(lagrangian, &[1.0, 0.0], &[0.0, 0.0], &[1e-3, 1e-3, 0.1, 0.1]).unwrap();
        assert!(linearize_lagrangian(lagrangian, &[1.0], &[0.0, 0.0], &[1e-3, 0.1]).is_err());
        let expected = [
            (&linear.mass, [m, 0.0, 0.0, m]),
            (&linear.damping, [0.0, -2.0 * m * omega, 2.0 * m * omega, 0.0]),
            (&linear.stiffness, [k - m * omega * omega, 0.0, 0.0, k - m * omega * omega]),
        ];
        for (matrix, rows) in expected {
            let wanted = DMatrix::from_row_slice(2, 2, &rows);
            assert!((matrix - &wanted).amax() < 1e-9, "{matrix} vs {wanted}");
        }
        assert_all_close(&linear.residual, &[m * omega * omega - k, 0.0], 1e-9);
    }

    /// The 1-2-3 direction cosines written out (`C_ij` of Rx Ry Rz), and the angular velocity on the
    /// rotated frame from `[ω×] = Cᵀ Ċ`, `Ċ` by central differences along the rates.
    #[test]
    fn rotation_123_and_its_angular_velocity_are_the_closed_forms() {
        let (angles, rates) = ([0.4, -0.7, 2.1], [0.3, -1.1, 0.8]);
        let [(c1, s1), (c2, s2), (c3, s3)] = angles.map(|angle: f64| (angle.cos(), angle.sin()));
        #[rustfmt::skip]
        let written_out = nalgebra::Matrix3::new(
            c2 * c3,                 -c2 * s3,                 s2,
            s1 * s2 * c3 + c1 * s3,  -s1 * s2 * s3 + c1 * c3,  -s1 * c2,
            -c1 * s2 * c3 + s1 * s3, c1 * s2 * s3 + s1 * c3,   c1 * c2,
        );
        assert!((rotation_123(angles) - written_out).norm() < 1e-15);
        let h = 1e-6;
        let along = |sign: f64| rotation_123(std::array::from_fn(|i| angles[i] + sign * h * rates[i]));
        let skew = written_out.transpose() * (along(1.0) - along(-1.0)) / (2.0 * h);
        let omega = angle_rates_123(angles, rates);
        for (value, expected) in [(skew[(2, 1)], omega[0]), (skew[(0, 2)], omega[1]), (skew[(1, 0)], omega[2])] {
            assert_close(value, expected, 1e-8);
        }
    }

    /// A system symmetric under `q2 ↔ q3`, `X = [[a, b, b], [b, c, d], [b, d, c]]` for each of M, C
    /// and K: the antisymmetric motion's quadratic has the coefficients `c − d` of K, C and M, and
    /// the product of the factors is the cofactor expansion of `det(Mλ² + Cλ + K)`.
    #[test]
    fn mirror_factors_split_the_determinant_of_a_mirror_symmetric_system() {
        let mirror = |a: f64, b: f64, c: f64, d: f64| SMatrix::<f64, 3, 3>::new(a, b, b, b, c, d, b, d, c);
        let (mass, damping, stiffness) =
            (mirror(4.0, 0.5, 1.2, 0.1), mirror(0.0, 0.0, 0.3, 0.0), mirror(3.0, 0.4, 1.5, -0.2));
        let (quadratic, quartic) = mirror_factors(&mass, &damping, &stiffness).unwrap();
        assert_all_close(&quadratic, &[1.7, 0.3, 1.1], 1e-15);
        let product = polynomial_product(&quadratic, &quartic);
        let determinant = cofactor_characteristic_polynomial(&mass, &damping, &stiffness);
        assert_all_close(&product, &determinant, 1e-13);
        let mut lopsided = mass;
        lopsided[(1, 1)] = 2.0;
        assert!(mirror_factors(&lopsided, &damping, &stiffness).is_err());
    }

    /// `sin x` sampled on `0, 0.1, …, 6.2` has one local maximum, refined to `(π/2, 1)`; a missing
    /// sample is a pole, an infinite maximum where it is.
    #[test]
    fn refined_maxima_of_a_sampled_sine_and_a_pole() {
        let grid: Vec<f64> = (0..63).map(|k| k as f64 / 10.0).collect();
        let mut samples: Vec<Option<f64>> = grid.iter().map(|x| Some(x.sin())).collect();
        let sine = |x: f64| Ok::<f64, Error>(x.sin());
        let maxima = refined_maxima(&grid, &samples, 1e-10, sine).unwrap();
        assert_eq!(maxima.len(), 1);
        assert_close(maxima[0].0, PI / 2.0, 1e-5);
        assert_close(maxima[0].1, 1.0, 1e-12);
        samples[40] = None;
        let maxima = refined_maxima(&grid, &samples, 1e-10, sine).unwrap();
        assert_eq!(maxima[1], (4.0, f64::INFINITY));
    }

    /// The two eigenvalues of least magnitude are dropped, and the larger of their magnitudes is
    /// reported; asking for more than there are is an error.
    #[test]
    fn without_smallest_drops_the_least_eigenvalues() {
        let eigenvalues = [Complex::new(-1.0, 0.0), Complex::new(1e-9, 0.0), Complex::new(0.0, -1e-9)];
        let (rest, dropped) = without_smallest(&eigenvalues, 2).unwrap();
        assert_eq!(rest, [Complex::new(-1.0, 0.0)]);
        assert_eq!(dropped, 1e-9);
        assert!(without_smallest(&eigenvalues, 4).is_err());
    }

    /// The Bainum oracle's dimensional linearisation (per second) scaled to its analysed time τ
    /// has the eigenvalues of its nondimensional system in τ, computed from other matrices.
    #[test]
    fn eigenvalues_in_analysed_time_are_scaled_by_the_time_scale() {
        let reference = crate::Reference { parameters: crate::Case::Symmetric.nominal() };
        let scaled = analysed_time_eigenvalues(&reference).unwrap();
        let analysed = analysis(&reference).analysed.unwrap();
        let in_tau =
            eigenvalues(&SMatrix::<f64, 8, 8>::from_column_slice(analysed.state_matrix().unwrap().as_slice())).unwrap();
        // The two zero roots (the cyclic β and its first integral) are defective: they split by
        // about √ε of the scale.
        assert!(root_distance(&scaled, &in_tau) < 1e-6, "{scaled:?} vs {in_tau:?}");
        assert!((analysis(&reference).time_scale - 1.0 / reference.parameters.s).abs() < 1e-15);
    }

    /// The blocks of a system over coordinates decoupled from the others are its entries there, in
    /// the order asked; a coupling entry above the tolerance is an error.
    #[test]
    fn decoupled_blocks_are_the_entries_over_the_kept_coordinates() {
        // Coordinates 0 and 2 couple to each other only; 1 stands alone.
        let mass = Matrix3::new(2.0, 0.0, 0.5, 0.0, 3.0, 0.0, 0.5, 0.0, 4.0);
        let damping = Matrix3::new(0.1, 0.0, 0.0, 0.0, 0.2, 0.0, 0.0, 0.0, 0.3);
        let stiffness = Matrix3::new(5.0, 0.0, -1.0, 0.0, 6.0, 0.0, -1.0, 0.0, 7.0);
        assert_eq!(submatrix(&mass, [2, 0]), Matrix2::new(4.0, 0.5, 0.5, 2.0));
        let [m, c, k] = decoupled_blocks([&mass, &damping, &stiffness], [0, 2], 1e-12).unwrap();
        assert_eq!(m, Matrix2::new(2.0, 0.5, 0.5, 4.0));
        assert_eq!(c, Matrix2::new(0.1, 0.0, 0.0, 0.3));
        assert_eq!(k, Matrix2::new(5.0, -1.0, -1.0, 7.0));
        let [m, _, _] = decoupled_blocks([&mass, &damping, &stiffness], [1], 1e-12).unwrap();
        assert_eq!(m, Matrix1::new(3.0));
        // K couples 1 to 2 by half of 1e-6 of its largest entry 7: within 1e-6, not within 1e-8.
        let mut coupled = stiffness;
        (coupled[(1, 2)], coupled[(2, 1)]) = (3.5e-6, 3.5e-6);
        assert!(decoupled_blocks([&mass, &damping, &coupled], [0, 2], 1e-6).is_ok());
        assert!(decoupled_blocks([&mass, &damping, &coupled], [0, 2], 1e-8).is_err());
    }

    /// Two roots −t + i and (t − 1) + 3i swept over t = 0, 0.2, …, 1: the least-damped (largest
    /// real part) is the first up to t = 0.5 and the second after, so it changes branch once,
    /// between t = 0.4 and 0.6, where its frequency jumps from 1 to 3.
    #[test]
    fn tracked_branches_count_where_another_root_takes_over() {
        let steps: Vec<f64> = (0..=5).map(|step| step as f64 / 5.0).collect();
        let roots: Vec<Vec<Complex<f64>>> =
            steps.iter().map(|&t| vec![Complex::new(-t, 1.0), Complex::new(t - 1.0, 3.0)]).collect();
        let least_damped: Vec<Complex<f64>> =
            roots.iter().map(|pair| if pair[0].re > pair[1].re { pair[0] } else { pair[1] }).collect();
        let along = roots.iter().zip(&least_damped).map(|(roots, &tracked)| (&roots[..], tracked));
        assert_eq!(tracked_branches(along), [0, 0, 0, 1, 1, 1]);
        // Tracking one root throughout never changes branch.
        let first: Vec<Complex<f64>> = roots.iter().map(|pair| pair[0]).collect();
        let along = roots.iter().zip(&first).map(|(roots, &tracked)| (&roots[..], tracked));
        assert_eq!(tracked_branches(along), [0; 6]);
    }

    #[test]
    fn least_damped_time_constants_of_non_finite_or_tiny_rates_are_errors() {
        for value in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let roots = [Complex::new(-1.0, value), Complex::new(-1.0, -value)];
            assert_eq!(least_damped_time_constant(&roots), Err(Error::NonFinite { what: "an eigenvalue" }));
        }
        // The time constant of a very slow eigenvalue overflows: an error, not infinity.
        assert_eq!(
            least_damped_time_constant(&[Complex::new(-1e-320, 0.0)]),
            Err(Error::NonFinite { what: "the time constant" })
        );
    }

    #[test]
    fn root_distances_match_closed_forms() {
        // (λ + 1)(λ + 2)(λ² + 2λ + 5): roots −1, −2, −1 ± 2i, in any order.
        let expected =
            [Complex::new(-1.0, 0.0), Complex::new(-2.0, 0.0), Complex::new(-1.0, 2.0), Complex::new(-1.0, -2.0)];
        let roots = polynomial_roots(&[10.0, 19.0, 13.0, 5.0, 1.0]).unwrap();
        assert!(root_distance(&roots, &expected) < 1e-12);
        // One root moved by 0.01, relative to the largest root of either set, |−1.01 − 2i|.
        let moved = [expected[0], expected[1], expected[2], Complex::new(-1.01, -2.0)];
        let distance = root_distance(&moved, &expected);
        let wanted = 0.01 / (1.01_f64.powi(2) + 4.0).sqrt();
        assert!((distance - wanted).abs() <= 1e-9 * wanted, "{distance} vs {wanted}");
        assert_eq!(root_distance(&expected[..3], &expected), f64::INFINITY);
    }

    /// The cofactor expansion of `det(Mλ² + Cλ + K)` is the state matrix's characteristic
    /// polynomial times `det M`.
    #[test]
    fn cofactor_determinants_are_the_characteristic_polynomial() {
        let mass = SMatrix::<f64, 3, 3>::new(2.0, 0.3, 0.0, 0.3, 1.5, 0.2, 0.0, 0.2, 1.0);
        let damping = SMatrix::<f64, 3, 3>::new(0.1, 0.0, 0.4, 0.0, 0.2, 0.0, -0.4, 0.0, 0.3);
        let stiffness = SMatrix::<f64, 3, 3>::new(4.0, -1.0, 0.0, -1.0, 3.0, -1.0, 0.0, -1.0, 2.0);
        let cofactor = cofactor_characteristic_polynomial(&mass, &damping, &stiffness);
        let monic =
            characteristic_polynomial_of(&second_order_state_matrix::<3, 6>(&mass, &damping, &stiffness).unwrap())
                .unwrap();
        let determinant = mass.determinant();
        let scaled: Vec<f64> = monic.iter().rev().map(|c| c * determinant).collect();
        assert_all_close(&cofactor, &scaled, 1e-12);
        // λ⁰: det K = 4(6 − 1) + 1(−2) = 18.
        assert_close(cofactor[0], 18.0, 1e-14);
    }

    /// The distance of two coefficient lists is the largest difference over the largest magnitude
    /// of the second.
    #[test]
    fn coefficient_distances() {
        // |3 − (−4)| = 7 over max |expected| = 4.
        assert_eq!(coefficient_distance(&[1.0, 2.0, 3.0], &[1.0, 2.5, -4.0]), 1.75);
        assert_eq!(coefficient_distance(&[1.0, 2.0], &[1.0, 2.0]), 0.0);
        assert_eq!(coefficient_distance(&[1.0], &[1.0, 0.0]), f64::INFINITY);
        // An all-zero `expected` is scaled by the smallest positive normal number.
        assert_eq!(coefficient_distance(&[f64::MIN_POSITIVE], &[0.0]), 1.0);
    }
}
