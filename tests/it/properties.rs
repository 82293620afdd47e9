//! Properties every generated model must have, checked numerically against the model's own
//! energies: A and B are the Jacobians of the right-hand side, power balance dE/dt = −2D + Q·q̇,
//! and energy conservation along an integration when undamped.

use lagrange_models::{DoublePendulum, PendulumChain3, SimplePendulum, SpringMassDamper, SpringPendulum};
use lagrange_runtime::integrate::{integrate, StepLimits, Tolerances};
use lagrange_runtime::nalgebra::SVector;
use lagrange_runtime::traits::{Linearized, Mechanical, StateSpace};

/// Deterministic pseudo-random numbers in [-1, 1), so failures reproduce.
pub struct Samples(u64);

impl Samples {
    pub fn new(seed: u64) -> Samples {
        Samples(seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1)
    }

    pub fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        2.0 * ((self.0 >> 11) as f64 / (1u64 << 53) as f64) - 1.0
    }

    pub fn vector<const N: usize>(&mut self, scale: f64) -> SVector<f64, N> {
        SVector::from_fn(|_, _| scale * self.next())
    }
}

/// A and B against central differences of the right-hand side about the operating point.
fn check_jacobians<const NQ: usize, const NX: usize, const NU: usize>(
    model: &(impl Linearized<NQ, NX, NU> + StateSpace<NX, NU>),
) {
    let (q0, q_dot0, u0) = model.operating_point();
    let mut x0 = SVector::<f64, NX>::zeros();
    x0.fixed_rows_mut::<NQ>(0).copy_from(&q0);
    x0.fixed_rows_mut::<NQ>(NQ).copy_from(&q_dot0);
    let state_matrix = model.state_matrix().unwrap();
    let input_matrix = model.input_matrix().unwrap();
    let step = 1e-6;
    for column in 0..NX {
        let mut plus = x0;
        let mut minus = x0;
        plus[column] += step;
        minus[column] -= step;
        let derivative = (model.rhs(0.0, &plus, &u0).unwrap() - model.rhs(0.0, &minus, &u0).unwrap()) / (2.0 * step);
        for row in 0..NX {
            let expected = derivative[row];
            assert!(
                (state_matrix[(row, column)] - expected).abs() <= 1e-6 * (1.0 + expected.abs()),
                "A[{row},{column}] = {} vs {expected}",
                state_matrix[(row, column)]
            );
        }
    }
    for column in 0..NU {
        let mut plus = u0;
        let mut minus = u0;
        plus[column] += step;
        minus[column] -= step;
        let derivative = (model.rhs(0.0, &x0, &plus).unwrap() - model.rhs(0.0, &x0, &minus).unwrap()) / (2.0 * step);
        for row in 0..NX {
            let expected = derivative[row];
            assert!(
                (input_matrix[(row, column)] - expected).abs() <= 1e-6 * (1.0 + expected.abs()),
                "B[{row},{column}] = {} vs {expected}",
                input_matrix[(row, column)]
            );
        }
    }
}

/// dE/dt = −2D at random states with zero input, for time-invariant models whose forces vanish
/// at zero input. dE/dt is the directional derivative of E = T + V along ẋ, by central
/// differences.
fn check_power_balance<const NQ: usize, const NX: usize, const NU: usize>(
    model: &(impl Mechanical<NQ, NU> + StateSpace<NX, NU>),
    seed: u64,
) {
    let mut samples = Samples::new(seed);
    let u = SVector::<f64, NU>::zeros();
    let energy = |x: &SVector<f64, NX>| {
        let q: SVector<f64, NQ> = x.fixed_rows::<NQ>(0).into_owned();
        let q_dot: SVector<f64, NQ> = x.fixed_rows::<NQ>(NQ).into_owned();
        model.kinetic_energy(0.0, &q, &q_dot, &u) + model.potential_energy(0.0, &q, &u)
    };
    for _ in 0..20 {
        let x: SVector<f64, NX> = samples.vector(1.0);
        let x_dot = model.rhs(0.0, &x, &u).unwrap();
        let step = 1e-5;
        let power = (energy(&(x + step * x_dot)) - energy(&(x - step * x_dot))) / (2.0 * step);
        let q: SVector<f64, NQ> = x.fixed_rows::<NQ>(0).into_owned();
        let q_dot: SVector<f64, NQ> = x.fixed_rows::<NQ>(NQ).into_owned();
        let dissipated = -2.0 * model.dissipation(0.0, &q, &q_dot, &u);
        let scale = 1.0 + dissipated.abs() + energy(&x).abs() * x_dot.norm();
        assert!((power - dissipated).abs() <= 1e-7 * scale, "dE/dt = {power}, −2D = {dissipated} at {x:?}");
    }
}

#[test]
fn simple_pendulum_properties() {
    let model = SimplePendulum { m: 1.3, l: 0.7, g: 9.81, c: 0.2 };
    check_jacobians(&model);
    check_power_balance(&model, 1);
}

#[test]
fn spring_mass_damper_properties() {
    let model = SpringMassDamper { m: 2.0, k: 50.0, c: 1.5 };
    check_jacobians(&model);
    check_power_balance(&model, 2);
}

#[test]
fn double_pendulum_properties() {
    let model = DoublePendulum { m1: 1.2, m2: 0.8, l1: 1.1, l2: 0.6, g: 9.81 };
    check_jacobians(&model);
    check_power_balance(&model, 3);
}

#[test]
fn spring_pendulum_properties() {
    let model = SpringPendulum { m: 0.9, k: 40.0, l0: 0.5, g: 9.81, c: 0.3 };
    check_jacobians(&model);
    check_power_balance(&model, 4);
}

#[test]
fn pendulum_chain_properties() {
    let model =
        PendulumChain3 { g: 9.81, m1: 1.0, m2: 0.7, m3: 0.4, l1: 0.9, l2: 0.6, l3: 0.5, c1: 0.1, c2: 0.2, c3: 0.05 };
    check_jacobians(&model);
    check_power_balance(&model, 5);
}

/// The undamped spring pendulum conserves energy along an integration over ten periods of its
/// slower linear mode, to 1e-9 relative.
#[test]
fn spring_pendulum_conserves_energy() {
    let model = SpringPendulum { m: 0.9, k: 40.0, l0: 0.5, g: 9.81, c: 0.0 };
    let (q0, _, _) = model.operating_point();
    // A large swing and stretch, well outside the linear range.
    let x0 = SVector::<f64, 4>::new(q0[0] + 0.1, 0.8, 0.0, 0.0);
    let energy = |x: &SVector<f64, 4>| {
        let q = SVector::<f64, 2>::new(x[0], x[1]);
        let q_dot = SVector::<f64, 2>::new(x[2], x[3]);
        model.kinetic_energy(0.0, &q, &q_dot, &SVector::zeros()) + model.potential_energy(0.0, &q, &SVector::zeros())
    };
    let initial = energy(&x0);
    // Pendulum period 2π√(r_eq/g) bounds the slower of the two modes.
    let r_equilibrium = 0.5 + 0.9 * 9.81 / 40.0;
    let ten_periods = 10.0 * 2.0 * std::f64::consts::PI * (r_equilibrium / 9.81f64).sqrt();
    let u = SVector::<f64, 0>::zeros();
    let mut worst: f64 = 0.0;
    integrate(
        |t, x| model.rhs(t, x, &u),
        0.0,
        x0,
        ten_periods,
        &Tolerances { relative: 1e-13, absolute: 1e-13 },
        &StepLimits::default(),
        |_, x| {
            worst = worst.max(((energy(x) - initial) / initial).abs());
        },
    )
    .unwrap();
    assert!(worst <= 1e-9, "relative energy error {worst}");
}
