//! Linear modes of the textbook models against their closed forms.

use lagrange_models::{ConicalPendulum, DoublePendulum, SimplePendulum, SpringMassDamper, WinchPendulum};
use lagrange_runtime::modal::{modal_analysis, ModeKind};
use lagrange_runtime::traits::Linearized;

fn assert_close(actual: f64, expected: f64, what: &str) {
    assert!((actual - expected).abs() <= 1e-9 * expected.abs().max(1.0), "{what}: {actual} vs {expected}");
}

#[test]
fn simple_pendulum_frequency_and_damping() {
    let pendulum = SimplePendulum { m: 1.3, l: 0.7, g: 9.81, c: 0.2 };
    let modes = modal_analysis(&pendulum.state_matrix().unwrap()).unwrap();
    assert_eq!(modes.len(), 1);
    // ω = √(g/l), ζ = c/(2 m l² ω) for m l² θ̈ + c θ̇ + m g l θ = 0.
    let omega = (9.81f64 / 0.7).sqrt();
    assert_eq!(modes[0].kind, ModeKind::Oscillatory);
    assert_close(modes[0].natural_frequency, omega, "natural frequency");
    assert_close(modes[0].damping_ratio, 0.2 / (2.0 * 1.3 * 0.7 * 0.7 * omega), "damping ratio");
}

#[test]
fn spring_mass_damper_frequency_and_damping() {
    let oscillator = SpringMassDamper { m: 2.0, k: 50.0, c: 1.5 };
    let modes = modal_analysis(&oscillator.state_matrix().unwrap()).unwrap();
    assert_eq!(modes.len(), 1);
    // ω = √(k/m), ζ = c/(2√(km)).
    assert_close(modes[0].natural_frequency, (50.0f64 / 2.0).sqrt(), "natural frequency");
    assert_close(modes[0].damping_ratio, 1.5 / (2.0 * (50.0f64 * 2.0).sqrt()), "damping ratio");
    // B = [0, 1/m]ᵀ: the force enters the acceleration divided by the mass.
    let input = oscillator.input_matrix().unwrap();
    assert_close(input[(0, 0)], 0.0, "B position row");
    assert_close(input[(1, 0)], 0.5, "B velocity row");
}

#[test]
fn double_pendulum_mode_frequencies() {
    let (m1, m2, l1, l2, g) = (1.2, 0.8, 1.1, 0.6, 9.81);
    let pendulum = DoublePendulum { m1, m2, l1, l2, g };
    let mut frequencies: Vec<f64> =
        modal_analysis(&pendulum.state_matrix().unwrap()).unwrap().iter().map(|mode| mode.natural_frequency).collect();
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

/// A 12-coordinate model's symbolic analysis: twelve equal masses `m` between equal springs `k`,
/// both ends fixed. `det(M λ² + K) = det(m λ² I + k T)` with `T = tridiag(−1, 2, −1)`, so the
/// coefficient of `λ^2j` is `c_j m^j k^(12−j)`, where `c_j` are those of the continuant
/// `p_n(x) = (x + 2) p_(n−1)(x) − p_(n−2)(x)`, `p_0 = 1`, `p_1 = x + 2`; odd powers vanish.
/// (Before fraction-free elimination, analyses stopped at six coordinates.)
#[test]
fn a_twelve_mass_chain_has_the_continuant_characteristic_polynomial() {
    use lagrange_syntax::{Expr, Symbol};
    let n = 12;
    let names: Vec<String> = (1..=n).map(|i| format!("x{i}")).collect();
    let kinetic: Vec<String> = names.iter().map(|x| format!("{x}.dot().powi(2)")).collect();
    let mut springs = vec![format!("{}.powi(2)", names[0]), format!("{}.powi(2)", names[n - 1])];
    springs.extend((1..n).map(|i| format!("({} - {}).powi(2)", names[i], names[i - 1])));
    let text = format!(
        "pub struct SpringChain12; coordinates {{ {} }} parameters {{ m, k }} \
         kinetic = m / 2 * ({}); potential = k / 2 * ({}); \
         operating_point {{ }} coefficients {{ a1 = mass(x1, x1) }}",
        names.join(", "),
        kinetic.join(" + "),
        springs.join(" + ")
    );
    let tokens: proc_macro2::TokenStream = text.parse().unwrap();
    let model = lagrange_syntax::parse_model(tokens).unwrap();
    let equations = lagrange_codegen::derive_equations(&model).unwrap();
    let linear = lagrange_codegen::linearize(&model, &equations).unwrap();
    let analysis = lagrange_codegen::analyze(&model, &equations, &linear).unwrap();
    let polynomial = &analysis.characteristic_polynomial;
    assert_eq!(polynomial.len(), 2 * n + 1);
    let (mut previous, mut current) = (vec![1i64], vec![2i64, 1]);
    for _ in 2..=n {
        let mut next = vec![0; current.len() + 1];
        for (power, coefficient) in current.iter().enumerate() {
            next[power] += 2 * coefficient;
            next[power + 1] += coefficient;
        }
        for (power, coefficient) in previous.iter().enumerate() {
            next[power] -= coefficient;
        }
        previous = std::mem::replace(&mut current, next);
    }
    let (m, k) = (Expr::Symbol(Symbol::Parameter(0)), Expr::Symbol(Symbol::Parameter(1)));
    for (power, coefficient) in polynomial.iter().enumerate() {
        let expected = if power % 2 == 1 {
            Expr::zero()
        } else {
            let j = power / 2;
            Expr::integer(i128::from(current[j])) * m.clone().powi(j as i32) * k.clone().powi((n - j) as i32)
        };
        assert!(
            lagrange_codegen::symbolically_equal(coefficient, &expected).unwrap(),
            "λ^{power}: {coefficient} against {expected}"
        );
    }
}

/// A spherical pendulum in steady conical motion at θ0, Ω² = g/(l cos θ0): at constant angular
/// momentum about the vertical, θ oscillates with ω² = Ω²(1 + 3 cos² θ0) (the classical result,
/// e.g. Goldstein's spherical pendulum near its circular orbit). The full linearisation keeps the
/// cyclic azimuth's double zero; the reduced one is the oscillation alone, and the symbolic
/// analysis writes it the way a textbook does, with sin² θ0 and no terms that cancel.
#[test]
fn conical_pendulum_oscillates_at_the_textbook_frequency() {
    for theta0 in [0.2, 0.7, 1.2] {
        let pendulum = ConicalPendulum { m: 0.9, l: 1.4, g: 9.81, theta0 };
        let precession_squared = 9.81 / (1.4 * f64::cos(theta0));
        let expected = (precession_squared * (1.0 + 3.0 * f64::cos(theta0).powi(2))).sqrt();
        let (mass, damping, stiffness) = pendulum.reduced_linear();
        assert_eq!(damping[(0, 0)], 0.0);
        assert_close((stiffness[(0, 0)] / mass[(0, 0)]).sqrt(), expected, "reduced frequency");
        let modes = modal_analysis(&pendulum.state_matrix().unwrap()).unwrap();
        // The cyclic azimuth's defective double zero splits by about √ε (1e-8 here).
        let oscillatory: Vec<_> =
            modes.iter().filter(|mode| mode.kind == ModeKind::Oscillatory && mode.natural_frequency > 1e-6).collect();
        assert_eq!(oscillatory.len(), 1, "{modes:?}");
        assert_close(oscillatory[0].natural_frequency, expected, "full linearisation");
    }
    // The analysis in the generated file, as a reader sees it.
    assert_eq!(ConicalPendulum::CHARACTERISTIC_POLYNOMIAL[2], "m^2*l^4*sin(theta0)^2");
    assert_eq!(
        ConicalPendulum::CHARACTERISTIC_POLYNOMIAL[0],
        "m^2*l^3*g*sin(theta0)^2*(3*cos(theta0)^2 + 1)/cos(theta0)"
    );
}

/// A pendulum whose length is a prescribed input ℓ(t) paid out at the speed v: its mass
/// matrix m ℓ² depends on an input (generated code once lost that input: `mass_matrix(t, q)`
/// had no `u`, and the model did not compile; the fuzzer found it), and its equation is the
/// textbook's θ̈ = −(g/ℓ) sin θ − 2 (v/ℓ) θ̇, from d/dt(m ℓ² θ̇) = −m g ℓ sin θ.
#[test]
fn a_winch_pendulums_mass_depends_on_its_prescribed_length() {
    use lagrange_runtime::nalgebra::{Vector1, Vector2};
    use lagrange_runtime::traits::Mechanical;
    let (m, g, length, speed, theta, rate) = (1.7, 9.81, 2.5, -0.4, 0.6f64, 0.9);
    let winch = WinchPendulum { m, g };
    let u = Vector2::new(length, speed);
    let mass = winch.mass_matrix(0.0, &Vector1::new(theta), &u);
    assert_close(mass[(0, 0)], m * length * length, "M = m ℓ²");
    let accelerations = winch.accelerations(0.0, &Vector1::new(theta), &Vector1::new(rate), &u).unwrap();
    assert_close(accelerations[0], -g / length * theta.sin() - 2.0 * speed / length * rate, "θ̈");
}
