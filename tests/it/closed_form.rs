//! Linear modes of the textbook models against their closed forms.

use lagrange_models::{DoublePendulum, SimplePendulum, SpringMassDamper};
use lagrange_runtime::{modal_analysis, Linearized, ModeKind};

fn assert_close(actual: f64, expected: f64, what: &str) {
    assert!(
        (actual - expected).abs() <= 1e-9 * expected.abs().max(1.0),
        "{what}: {actual} vs {expected}"
    );
}

#[test]
fn simple_pendulum_frequency_and_damping() {
    let pendulum = SimplePendulum {
        m: 1.3,
        l: 0.7,
        g: 9.81,
        c: 0.2,
    };
    let modes = modal_analysis(&pendulum.state_matrix().unwrap()).unwrap();
    assert_eq!(modes.len(), 1);
    // ω = √(g/l), ζ = c/(2 m l² ω) for m l² θ̈ + c θ̇ + m g l θ = 0.
    let omega = (9.81f64 / 0.7).sqrt();
    assert_eq!(modes[0].kind, ModeKind::Oscillatory);
    assert_close(modes[0].natural_frequency, omega, "natural frequency");
    assert_close(
        modes[0].damping_ratio,
        0.2 / (2.0 * 1.3 * 0.7 * 0.7 * omega),
        "damping ratio",
    );
}

#[test]
fn spring_mass_damper_frequency_and_damping() {
    let oscillator = SpringMassDamper {
        m: 2.0,
        k: 50.0,
        c: 1.5,
    };
    let modes = modal_analysis(&oscillator.state_matrix().unwrap()).unwrap();
    assert_eq!(modes.len(), 1);
    // ω = √(k/m), ζ = c/(2√(km)).
    assert_close(
        modes[0].natural_frequency,
        (50.0f64 / 2.0).sqrt(),
        "natural frequency",
    );
    assert_close(
        modes[0].damping_ratio,
        1.5 / (2.0 * (50.0f64 * 2.0).sqrt()),
        "damping ratio",
    );
    // B = [0, 1/m]ᵀ: the force enters the acceleration divided by the mass.
    let input = oscillator.input_matrix().unwrap();
    assert_close(input[(0, 0)], 0.0, "B position row");
    assert_close(input[(1, 0)], 0.5, "B velocity row");
}

#[test]
fn double_pendulum_mode_frequencies() {
    let (m1, m2, l1, l2, g) = (1.2, 0.8, 1.1, 0.6, 9.81);
    let pendulum = DoublePendulum { m1, m2, l1, l2, g };
    let mut frequencies: Vec<f64> = modal_analysis(&pendulum.state_matrix().unwrap())
        .unwrap()
        .iter()
        .map(|mode| mode.natural_frequency)
        .collect();
    frequencies.sort_by(f64::total_cmp);
    // det(K − ω² M) = 0 with M = [[(m1+m2) l1², m2 l1 l2], [m2 l1 l2, m2 l2²]] and
    // K = diag((m1+m2) g l1, m2 g l2) gives m1 l1 l2 ω⁴ − (m1+m2) g (l1+l2) ω² + (m1+m2) g² = 0.
    let total: f64 = m1 + m2;
    let discriminant = (total * total * (l1 + l2) * (l1 + l2) - 4.0 * m1 * l1 * l2 * total).sqrt();
    let slow = (g * (total * (l1 + l2) - discriminant) / (2.0 * m1 * l1 * l2)).sqrt();
    let fast = (g * (total * (l1 + l2) + discriminant) / (2.0 * m1 * l1 * l2)).sqrt();
    assert_eq!(frequencies.len(), 2);
    assert_close(frequencies[0], slow, "slow mode");
    assert_close(frequencies[1], fast, "fast mode");
}
