//! Root loci and stability boundaries over parameters: eigenvalue branches followed from one
//! parameter value to the next, and the parameter value where a system loses stability.

use nalgebra::Complex;

use crate::Error;

/// Relative size of the largest real part, against the largest eigenvalue modulus, below which a
/// system counts as marginally stable: an undamped or gyroscopic system's roots sit on the
/// imaginary axis up to rounding, and a rigid-body (cyclic) coordinate's double zero root, being
/// defective, splits by about √ε of the scale (1.5e-8), not ε.
pub const MARGINAL_TOLERANCE: f64 = 1e-6;

/// The largest real part of `eigenvalues` (the spectral abscissa); −∞ for none.
pub fn spectral_abscissa(eigenvalues: &[Complex<f64>]) -> f64 {
    eigenvalues.iter().map(|value| value.re).fold(f64::NEG_INFINITY, f64::max)
}

/// Whether no eigenvalue has a positive real part beyond rounding: the largest real part is at
/// most [`MARGINAL_TOLERANCE`] times the largest modulus. Marginal systems (undamped, gyroscopic,
/// with a rigid-body mode) count as stable, as in a linear stability chart.
pub fn is_stable(eigenvalues: &[Complex<f64>]) -> bool {
    let scale = eigenvalues.iter().map(|value| value.norm()).fold(0.0, f64::max);
    spectral_abscissa(eigenvalues) <= MARGINAL_TOLERANCE * scale
}

/// Eigenvalue branches of a root locus: `points[k]` are the eigenvalues at the k-th parameter
/// value, and branch `b` of the result holds, for each k, the eigenvalue that continues branch
/// `b` from point k − 1 (the nearest ones are matched first).
///
/// # Errors
///
/// [`Error::InvalidArgument`] if the points do not all have the same number of eigenvalues.
pub fn track_branches(points: &[Vec<Complex<f64>>]) -> Result<Vec<Vec<Complex<f64>>>, Error> {
    let Some(first) = points.first() else {
        return Ok(Vec::new());
    };
    let count = first.len();
    let mut branches: Vec<Vec<Complex<f64>>> = first.iter().map(|&value| vec![value]).collect();
    for (index, point) in points.iter().enumerate().skip(1) {
        if point.len() != count {
            return Err(Error::InvalidArgument(format!(
                "point {index} has {} eigenvalues where the first has {count}",
                point.len()
            )));
        }
        // Greedy matching by distance: every (branch, eigenvalue) pair, closest first.
        let mut pairs: Vec<(f64, usize, usize)> = Vec::with_capacity(count * count);
        for (branch_index, branch) in branches.iter().enumerate() {
            let last = branch[branch.len() - 1];
            for (value_index, value) in point.iter().enumerate() {
                pairs.push(((value - last).norm(), branch_index, value_index));
            }
        }
        pairs.sort_by(|left, right| left.0.total_cmp(&right.0).then(left.1.cmp(&right.1)).then(left.2.cmp(&right.2)));
        let (mut branch_taken, mut value_taken) = (vec![false; count], vec![false; count]);
        let mut next = vec![Complex::new(0.0, 0.0); count];
        for (_, branch_index, value_index) in pairs {
            if !branch_taken[branch_index] && !value_taken[value_index] {
                branch_taken[branch_index] = true;
                value_taken[value_index] = true;
                next[branch_index] = point[value_index];
            }
        }
        for (branch, value) in branches.iter_mut().zip(next) {
            branch.push(value);
        }
    }
    Ok(branches)
}

/// The parameter value between `stable_end` and `other_end` where `stable(p)` changes, by
/// bisection to `tolerance`: the stability boundary on a segment whose ends differ.
///
/// # Errors
///
/// [`Error::InvalidArgument`] if both ends have the same verdict, and any error of `stable`.
pub fn stability_boundary(
    mut stable: impl FnMut(f64) -> Result<bool, Error>,
    low: f64,
    high: f64,
    tolerance: f64,
) -> Result<f64, Error> {
    let (mut low, mut high) = (low, high);
    let low_verdict = stable(low)?;
    if stable(high)? == low_verdict {
        return Err(Error::InvalidArgument(format!(
            "no change of stability to bisect between {low} and {high}: both are {}",
            if low_verdict { "stable" } else { "unstable" }
        )));
    }
    for _ in 0..200 {
        if (high - low).abs() <= tolerance {
            break;
        }
        let middle = 0.5 * (low + high);
        if stable(middle)? == low_verdict {
            low = middle;
        } else {
            high = middle;
        }
    }
    Ok(0.5 * (low + high))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// λ = σ ± iω_d of a mass with a spring and a damper as the damping grows: the branches stay
    /// continuous through the crossing of the points' sort order, and each point's set is kept.
    #[test]
    fn branches_follow_the_nearest_eigenvalue() {
        // Two branches crossing: a(p) = p, b(p) = 1 − p, listed sorted at each point (so their
        // order flips at p = 1/2), on the real axis with a small imaginary offset to tell them
        // apart.
        let points: Vec<Vec<Complex<f64>>> = (0..11)
            .map(|index| {
                let p = index as f64 / 10.0;
                let mut values = vec![Complex::new(p, 0.01), Complex::new(1.0 - p, -0.01)];
                values.sort_by(|x, y| x.re.total_cmp(&y.re));
                values
            })
            .collect();
        let branches = track_branches(&points).unwrap();
        assert_eq!(branches.len(), 2);
        for (index, value) in branches[0].iter().enumerate() {
            assert_eq!(value.im, 0.01, "branch 0 keeps its identity at point {index}");
        }
        assert!(track_branches(&[vec![Complex::new(0.0, 0.0)], vec![]]).is_err());
        assert!(track_branches(&[]).unwrap().is_empty());
    }

    #[test]
    fn stability_verdicts_and_boundaries() {
        // Marginal (undamped) is stable; a real part of 1e-3 of the scale is not.
        assert!(is_stable(&[Complex::new(0.0, 2.0), Complex::new(0.0, -2.0)]));
        assert!(!is_stable(&[Complex::new(2e-3, 2.0), Complex::new(2e-3, -2.0)]));
        assert_eq!(spectral_abscissa(&[]), f64::NEG_INFINITY);
        // A damper c with a negative part: σ = (c0 − c)/2, stable for c > c0 = 0.3.
        let verdict = |c: f64| -> Result<bool, Error> {
            Ok(is_stable(&[Complex::new((0.3 - c) / 2.0, 1.0), Complex::new((0.3 - c) / 2.0, -1.0)]))
        };
        let boundary = stability_boundary(verdict, 0.0, 1.0, 1e-12).unwrap();
        // The verdict admits σ up to MARGINAL_TOLERANCE·|λ| (|λ| = 1 there to 1e-12), so the
        // boundary is at c = c0 − 2·MARGINAL_TOLERANCE.
        assert!((boundary - (0.3 - 2.0 * MARGINAL_TOLERANCE)).abs() < 1e-9, "{boundary}");
        assert!(stability_boundary(verdict, 0.5, 1.0, 1e-9).is_err(), "no change on the segment");
    }
}
