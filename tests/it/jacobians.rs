//! The exact Jacobians of every generated right-hand side (`StateSpace::jacobians`) against
//! what is computed independently: at the operating point of every linearised model, the
//! separate symbolic linearisation's `A` and `B` (`Linearized`, `PeriodicLinearized`); away from
//! it, central differences of `rhs`; for constrained models, central differences and, at the
//! operating point, the spectrum of the run-time linearisation in independent coordinates.

use crate::properties::Samples;
use lagrange_models::*;
use lagrange_runtime::constrained::linearize_constrained;
use lagrange_runtime::model::Model;
use lagrange_runtime::nalgebra::{SMatrix, SVector};
use lagrange_runtime::traits::{Constrained, Linearized, PeriodicLinearized, StateSpace};

/// Parameter values in [0.4, 0.9], distinct per position: positive, and below 1 where a model
/// needs it (an eccentricity, inertia ratios).
fn parameters<M: Model>() -> M {
    let values: Vec<f64> =
        (0..M::parameter_names().len()).map(|index| 0.4 + 0.5 * ((index as f64 * 0.618_034) % 1.0)).collect();
    M::from_parameter_values(&values).expect("parameter values")
}

/// `x = (q, q̇)`.
fn state<const NQ: usize, const NX: usize>(q: &SVector<f64, NQ>, q_dot: &SVector<f64, NQ>) -> SVector<f64, NX> {
    let mut x = SVector::<f64, NX>::zeros();
    x.fixed_rows_mut::<NQ>(0).copy_from(q);
    x.fixed_rows_mut::<NQ>(NQ).copy_from(q_dot);
    x
}

/// `actual` equals `expected` entry by entry to `tolerance` of the largest entry of its row
/// (or of a thousandth of the matrix's largest, for a row of zeros).
fn assert_matrix_close<const R: usize, const C: usize>(
    actual: &SMatrix<f64, R, C>,
    expected: &SMatrix<f64, R, C>,
    tolerance: f64,
    what: &str,
) {
    let largest = expected.amax();
    for row in 0..R {
        let scale = expected.row(row).amax().max(1e-3 * largest).max(f64::MIN_POSITIVE);
        for column in 0..C {
            let difference = (actual[(row, column)] - expected[(row, column)]).abs();
            assert!(
                difference <= tolerance * scale,
                "{what}[({row}, {column})]: {} vs {} (difference {difference:e}, scale {scale:e})\nactual {actual}\nexpected {expected}",
                actual[(row, column)],
                expected[(row, column)],
            );
        }
    }
}

/// `(∂ẋ/∂x, ∂ẋ/∂u)` by central differences of `rhs` with step `h` per entry. The truncation
/// error is `h²/6` times third derivatives and the rounding error about `ε |ẋ| / h`; with
/// `h = 1e-5` both are near 1e-10 for the O(1) states and parameters used here.
fn central_differences<const NX: usize, const NU: usize>(
    model: &impl StateSpace<NX, NU>,
    t: f64,
    x: &SVector<f64, NX>,
    u: &SVector<f64, NU>,
) -> (SMatrix<f64, NX, NX>, SMatrix<f64, NX, NU>) {
    let h = 1e-5;
    let mut by_state = SMatrix::<f64, NX, NX>::zeros();
    for k in 0..NX {
        let mut step = SVector::<f64, NX>::zeros();
        step[k] = h;
        let difference = model.rhs(t, &(x + step), u).unwrap() - model.rhs(t, &(x - step), u).unwrap();
        by_state.set_column(k, &(difference / (2.0 * h)));
    }
    let mut by_inputs = SMatrix::<f64, NX, NU>::zeros();
    for k in 0..NU {
        let mut step = SVector::<f64, NU>::zeros();
        step[k] = h;
        let difference = model.rhs(t, x, &(u + step)).unwrap() - model.rhs(t, x, &(u - step)).unwrap();
        by_inputs.set_column(k, &(difference / (2.0 * h)));
    }
    (by_state, by_inputs)
}

/// At the operating point the Jacobians are `A` and `B` of the linearisation, derived
/// separately (the derivation's `M₀`, `C₀`, `K₀`, `B₀`); both are exact expressions evaluated
/// in `f64` and solved with `M₀`, so they agree to rounding, amplified by `M₀`'s condition.
fn check_linearized<M, const NQ: usize, const NX: usize, const NU: usize>(model: M)
where
    M: Model + Linearized<NQ, NX, NU> + StateSpace<NX, NU>,
{
    let (q, q_dot, u) = model.operating_point();
    let x = state::<NQ, NX>(&q, &q_dot);
    let (by_state, by_inputs) = model.jacobians(0.0, &x, &u).unwrap();
    let name = M::model_name();
    assert_matrix_close(&by_state, &model.state_matrix().unwrap(), 1e-10, &format!("{name}: A"));
    assert_matrix_close(&by_inputs, &model.input_matrix().unwrap(), 1e-10, &format!("{name}: B"));
    // Away from the operating point, against central differences (tolerance as justified there,
    // with a margin for the models' larger third derivatives).
    let mut samples = Samples::new(name.len() as u64);
    let x = x + samples.vector::<NX>(0.3);
    let u = u + samples.vector::<NU>(0.3);
    let (by_state, by_inputs) = model.jacobians(0.4, &x, &u).unwrap();
    let (expected_state, expected_inputs) = central_differences(&model, 0.4, &x, &u);
    assert_matrix_close(&by_state, &expected_state, 1e-6, &format!("{name}: ∂ẋ/∂x off the point"));
    assert_matrix_close(&by_inputs, &expected_inputs, 1e-6, &format!("{name}: ∂ẋ/∂u off the point"));
}

/// With periodic coefficients the Jacobians at the operating point are `A(t)`, `B(t)`.
fn check_periodic<M, const NQ: usize, const NX: usize, const NU: usize>()
where
    M: Model + PeriodicLinearized<NQ, NX, NU> + StateSpace<NX, NU>,
{
    let model: M = parameters();
    let (q, q_dot, u) = model.operating_point();
    let x = state::<NQ, NX>(&q, &q_dot);
    let name = M::model_name();
    for step in 0..5 {
        let t = model.period() * f64::from(step) / 5.0;
        let (by_state, by_inputs) = model.jacobians(t, &x, &u).unwrap();
        assert_matrix_close(&by_state, &model.state_matrix_at(t).unwrap(), 1e-10, &format!("{name}: A({t})"));
        assert_matrix_close(&by_inputs, &model.input_matrix_at(t).unwrap(), 1e-10, &format!("{name}: B({t})"));
    }
}

#[test]
fn jacobians_are_the_linearisation_at_every_operating_point() {
    check_linearized::<_, 1, 2, 1>(parameters::<Cart>());
    check_linearized::<_, 2, 4, 0>(parameters::<ConicalPendulum>());
    check_linearized::<_, 2, 4, 0>(parameters::<DoublePendulum>());
    // Its linearisation is first order in the small parameter `e`, at `e = 0`.
    check_linearized::<_, 3, 6, 0>(EtkinSatellite { e: 0.0, ..parameters() });
    check_linearized::<_, 5, 10, 0>(parameters::<EtkinSatellite3d>());
    check_linearized::<_, 3, 6, 0>(parameters::<GravityGradientAttitude>());
    check_linearized::<_, 3, 6, 0>(parameters::<HangingBody>());
    check_linearized::<_, 1, 2, 0>(parameters::<HangingSpring>());
    check_linearized::<_, 1, 2, 0>(parameters::<HardeningSpring>());
    check_linearized::<_, 2, 4, 1>(parameters::<Hostile>());
    check_linearized::<_, 1, 2, 0>(parameters::<LinearSpring>());
    check_linearized::<_, 12, 24, 12>(parameters::<PendulumChain12>());
    check_linearized::<_, 3, 6, 3>(parameters::<PendulumChain3>());
    check_linearized::<_, 1, 2, 0>(parameters::<RigidPitchSatellite>());
    check_linearized::<_, 1, 2, 1>(parameters::<SimplePendulum>());
    check_linearized::<_, 1, 2, 1>(parameters::<SpringMassDamper>());
    check_linearized::<_, 2, 4, 0>(parameters::<SpringPendulum>());
    check_linearized::<_, 4, 8, 0>(parameters::<StationCableCounterweight>());
    check_linearized::<_, 1, 2, 1>(parameters::<UndampedCart>());
}

#[test]
fn jacobians_are_the_periodic_linearisation_along_the_period() {
    check_periodic::<EllipticPitchSatellite, 1, 2, 0>();
    check_periodic::<EtkinSatelliteEccentric, 3, 6, 0>();
    check_periodic::<Mathieu, 1, 2, 0>();
}

#[test]
fn partially_linearised_and_speed_models_match_central_differences() {
    // Robe and Kane's models (generalized speeds; two of them first order in the deformation,
    // whose accelerations are M₀⁻¹(f₀ + f₁ − M₁ M₀⁻¹ f₀)) have no `Linearized` impl.
    fn check<M: Model + StateSpace<18, 3>>() {
        let model: M = parameters();
        let mut samples = Samples::new(7);
        let (x, u) = (samples.vector::<18>(0.3), samples.vector::<3>(0.3));
        let (by_state, by_inputs) = model.jacobians(0.2, &x, &u).unwrap();
        let (expected_state, expected_inputs) = central_differences(&model, 0.2, &x, &u);
        let name = M::model_name();
        assert_matrix_close(&by_state, &expected_state, 1e-6, &format!("{name}: ∂ẋ/∂x"));
        assert_matrix_close(&by_inputs, &expected_inputs, 1e-6, &format!("{name}: ∂ẋ/∂u"));
    }
    check::<RobeKaneExact>();
    check::<RobeKanePaperGravity>();
    check::<RobeKanePotentialGravity>();
}

/// A constrained model's Jacobians of its full-state right-hand side (the augmented solve of
/// `[M −Cᵀ; C 0]`): against central differences of `rhs` at a state on its constraints, and at
/// the operating point against the run-time linearisation in independent coordinates, whose
/// non-zero eigenvalues the full-state Jacobian must share (the others are the zeros of the
/// constraint directions, along which `Φ̈ = 0` and `ḣ = 0` leave `δΦ`, `δΦ̇`, `δh` unchanged or
/// drifting linearly).
fn check_constrained<M, const NQ: usize, const NC: usize, const NX: usize, const NU: usize>(
    model: &M,
    (q, q_dot, u): (SVector<f64, NQ>, SVector<f64, NQ>, SVector<f64, NU>),
) where
    M: Model + Constrained<NQ, NC, NU> + StateSpace<NX, NU>,
{
    let name = M::model_name();
    let x = state::<NQ, NX>(&q, &q_dot);
    let (by_state, by_inputs) = model.jacobians(0.0, &x, &u).unwrap();
    let (expected_state, expected_inputs) = central_differences(model, 0.0, &x, &u);
    assert_matrix_close(&by_state, &expected_state, 1e-6, &format!("{name}: ∂ẋ/∂x"));
    assert_matrix_close(&by_inputs, &expected_inputs, 1e-6, &format!("{name}: ∂ẋ/∂u"));
    // Off the operating point too (the rhs is defined off the constraints as well).
    let mut samples = Samples::new(11);
    let moved = x + samples.vector::<NX>(0.1);
    let (by_state_moved, _) = model.jacobians(0.3, &moved, &u).unwrap();
    let (expected_moved, _) = central_differences(model, 0.3, &moved, &u);
    assert_matrix_close(&by_state_moved, &expected_moved, 1e-6, &format!("{name}: ∂ẋ/∂x off the point"));

    let linear = linearize_constrained(model, 0.0, &q, &q_dot, &u, None).unwrap();
    let reduced = linear.nonzero_eigenvalues().unwrap();
    let full = lagrange_runtime::modal::eigenvalues(&by_state).unwrap();
    // A zero eigenvalue of multiplicity k comes out at about ε^{1/k} times the matrix's size.
    let threshold = 1e-5 * by_state.amax().max(1.0);
    let mut nonzero: Vec<_> = full.into_iter().filter(|value| value.norm() > threshold).collect();
    nonzero.sort_by(|a, b| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im)));
    assert_eq!(nonzero.len(), reduced.len(), "{name}: {nonzero:?} vs {reduced:?}");
    for (actual, expected) in nonzero.iter().zip(&reduced) {
        assert!((actual - expected).norm() <= 1e-8 * expected.norm().max(1.0), "{name}: {actual} vs {expected}");
    }
}

#[test]
fn constrained_jacobians_match_differences_and_the_runtime_linearisation() {
    let pendulum = CartesianPendulum { m: 1.3, l: 0.8, g: 9.81 };
    check_constrained::<_, 2, 1, 4, 0>(&pendulum, pendulum.constrained_operating_point().unwrap());
    // The four-bar's declared point is not an equilibrium; its lowest one is found numerically.
    let bar = lagrange_reports::constrained::four_bar();
    let lowest = lagrange_reports::constrained::lowest_four_bar_equilibrium(&bar).unwrap();
    check_constrained::<_, 3, 2, 6, 0>(&bar, (lowest, SVector::zeros(), SVector::zeros()));
    let disc = RollingDisc { m: 2.0, r: 0.5, g: 9.81, spin: 5.0 };
    check_constrained::<_, 5, 2, 10, 0>(&disc, disc.constrained_operating_point().unwrap());
}
