//! Polynomials as ascending coefficient lists, for the hand-written reference oracles.

use lagrange_runtime::nalgebra::Matrix3;

/// The product of two polynomials given by ascending coefficients.
pub(crate) fn multiply(left: &[f64], right: &[f64]) -> Vec<f64> {
    let mut product = vec![0.0; left.len() + right.len() - 1];
    for (i, a) in left.iter().enumerate() {
        for (j, b) in right.iter().enumerate() {
            product[i + j] += a * b;
        }
    }
    product
}

/// The sum of two polynomials given by ascending coefficients.
pub(crate) fn add(left: &[f64], right: &[f64]) -> Vec<f64> {
    (0..left.len().max(right.len()))
        .map(|power| left.get(power).unwrap_or(&0.0) + right.get(power).unwrap_or(&0.0))
        .collect()
}

/// The difference of two polynomials given by ascending coefficients.
pub(crate) fn subtract(left: &[f64], right: &[f64]) -> Vec<f64> {
    let negated: Vec<f64> = right.iter().map(|value| -value).collect();
    add(left, &negated)
}

/// `det(M λ² + C λ + K)` of 3×3 matrices, ascending powers of λ, by cofactor expansion in
/// polynomial arithmetic (exactly: no eigenvalues and no state matrix are involved).
pub(crate) fn determinant_polynomial(
    (mass, damping, stiffness): (Matrix3<f64>, Matrix3<f64>, Matrix3<f64>),
) -> [f64; 7] {
    let entry = |row: usize, column: usize| {
        [
            stiffness[(row, column)],
            damping[(row, column)],
            mass[(row, column)],
        ]
    };
    let minor = |r1: usize, r2: usize, c1: usize, c2: usize| {
        subtract(
            &multiply(&entry(r1, c1), &entry(r2, c2)),
            &multiply(&entry(r1, c2), &entry(r2, c1)),
        )
    };
    let determinant = add(
        &subtract(
            &multiply(&entry(0, 0), &minor(1, 2, 1, 2)),
            &multiply(&entry(0, 1), &minor(1, 2, 0, 2)),
        ),
        &multiply(&entry(0, 2), &minor(1, 2, 0, 1)),
    );
    std::array::from_fn(|power| determinant.get(power).copied().unwrap_or(0.0))
}
