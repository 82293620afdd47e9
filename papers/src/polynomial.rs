//! Polynomials as ascending coefficient lists, for the hand-written reference oracles.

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
