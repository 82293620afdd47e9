//! [`EtkinModel`] for the generated `lagrange_models::EtkinSatellite`: every number comes from
//! the code `cargo xtask generate` derived from the energies, through its own API.
//!
//! Not compiled until `generated/etkin_satellite.rs` exists: enable it with
//! `mod generated_model;` in `src/etkin/mod.rs`.
//!
//! The generated model's independent variable is the true anomaly: its time argument `t` is ν,
//! its rates are `d/dν`, its `Linearized` matrices are the dimensional ones in ν (circular orbit)
//! and its `time_scale()` is 1.

use lagrange_models::EtkinSatellite;
use lagrange_runtime::nalgebra::{Matrix3, Matrix6, Vector3};
use lagrange_runtime::Linearized;

use super::{EtkinModel, EtkinParameters};

impl EtkinModel for EtkinSatellite {
    const SOURCE: &'static str =
        "generated: lagrange_models::EtkinSatellite (cargo xtask generate)";

    fn from_parameters(parameters: &EtkinParameters) -> Self {
        let EtkinParameters {
            m_b,
            a_b,
            b_b,
            c_b,
            m_rod,
            b_rod,
            a,
            ell,
            c,
            n0,
            e,
        } = *parameters;
        EtkinSatellite {
            m_b,
            a_b,
            b_b,
            c_b,
            m_rod,
            b_rod,
            a,
            ell,
            c,
            n0,
            e,
        }
    }

    fn coefficient_names(&self) -> [&'static str; 6] {
        Self::COEFFICIENTS
    }

    fn coefficient_expressions(&self) -> [&'static str; 6] {
        Self::COEFFICIENT_EXPRESSIONS
    }

    fn coefficients(&self) -> [f64; 6] {
        EtkinSatellite::coefficients(self)
    }

    fn time_scale(&self) -> f64 {
        EtkinSatellite::time_scale(self)
    }

    fn analysed_linear(&self) -> (Matrix3<f64>, Matrix3<f64>, Matrix3<f64>) {
        EtkinSatellite::analysed_linear(self)
    }

    fn forcing(&self) -> (Vector3<f64>, Vector3<f64>) {
        self.small_parameter_forcing()
    }

    fn characteristic_polynomial(&self) -> [f64; 7] {
        EtkinSatellite::characteristic_polynomial(self)
    }

    fn characteristic_polynomial_expressions(&self) -> [&'static str; 7] {
        Self::CHARACTERISTIC_POLYNOMIAL
    }

    fn characteristic_factors(&self) -> ([f64; 3], [f64; 5]) {
        EtkinSatellite::characteristic_factors(self)
    }

    fn linearized_state_matrix(&self) -> Result<Matrix6<f64>, lagrange_runtime::Error> {
        Linearized::<3, 6, 0>::state_matrix(self)
    }
}

/// The generated code against the oracle, [`crate::etkin::Reference`] (§5–§11 of
/// `shared/reference/etkin-model.md`), at Table I points and at points away from them.
#[cfg(test)]
mod tests {
    use lagrange_models::EtkinSatellite;
    use lagrange_runtime::nalgebra::Complex;
    use lagrange_runtime::{eigenvalues, Linearized};

    use crate::etkin::{analyse_point, Convention, EtkinModel, EtkinParameters, Reference};
    use crate::root_distance;

    /// The parameter sets compared: Table I points, and two far from them (A_b ≠ C_b, other
    /// mass ratios, slow orbits).
    fn parameter_sets() -> Vec<EtkinParameters> {
        let general = EtkinParameters {
            m_b: 3.0,
            a_b: 2.1,
            b_b: 1.7,
            c_b: 1.2,
            m_rod: 0.4,
            b_rod: 0.9,
            a: 0.8,
            ell: 2.5,
            c: 0.03,
            n0: 1.1e-3,
            e: 0.0,
        };
        vec![
            EtkinParameters::table_i(1.0, 0.0),
            EtkinParameters::table_i(5.0, 0.4),
            EtkinParameters::table_i(11.0, 1.0),
            general,
            EtkinParameters {
                c_b: 0.3,
                n0: 7.0,
                c: 2.0,
                ..general
            },
        ]
    }

    fn assert_relative(actual: f64, expected: f64, tolerance: f64, scale: f64, what: &str) {
        assert!(
            (actual - expected).abs() <= tolerance * scale.max(f64::MIN_POSITIVE),
            "{what}: generated {actual}, reference {expected}"
        );
    }

    /// The polynomial divided by its leading coefficient.
    fn monic(coefficients: &[f64]) -> Vec<f64> {
        let leading = coefficients[coefficients.len() - 1];
        coefficients.iter().map(|value| value / leading).collect()
    }

    #[test]
    fn generated_coefficients_matrices_and_forcing_match_the_reference() {
        for parameters in parameter_sets() {
            let generated = EtkinSatellite::from_parameters(&parameters);
            let reference = Reference::from_parameters(&parameters);
            assert_eq!(
                generated.coefficient_names(),
                ["i", "i1", "i2", "i3", "i4", "r"]
            );
            let expected = reference.coefficients();
            for (index, value) in EtkinModel::coefficients(&generated).iter().enumerate() {
                assert_relative(
                    *value,
                    expected[index],
                    1e-12,
                    expected[index].abs(),
                    generated.coefficient_names()[index],
                );
            }
            let (mass, damping, stiffness) = EtkinModel::analysed_linear(&generated);
            let (expected_mass, expected_damping, expected_stiffness) =
                reference.analysed_matrices();
            for (name, value, wanted) in [
                ("M", mass, expected_mass),
                ("C", damping, expected_damping),
                ("K", stiffness, expected_stiffness),
            ] {
                assert!(
                    (value - wanted).amax()
                        <= 1e-12 * expected_mass.amax().max(expected_stiffness.amax()),
                    "{name}: {value} vs {wanted}"
                );
            }
            let (cosine, sine) = generated.forcing();
            let (expected_cosine, expected_sine) = reference.forcing();
            assert!(
                (cosine - expected_cosine).amax() <= 1e-12 * expected_sine.amax(),
                "f_cos {cosine}"
            );
            assert!(
                (sine - expected_sine).amax() <= 1e-12 * expected_sine.amax(),
                "f_sin {sine} vs {expected_sine}"
            );
        }
    }

    #[test]
    fn generated_polynomial_and_factors_match_the_reference() {
        for parameters in parameter_sets() {
            let generated = EtkinSatellite::from_parameters(&parameters);
            let reference = Reference::from_parameters(&parameters);
            let polynomial = EtkinModel::characteristic_polynomial(&generated);
            let expected = reference.characteristic_polynomial();
            let scale = expected
                .iter()
                .fold(0.0_f64, |largest, value| largest.max(value.abs()));
            for power in 0..7 {
                assert_relative(
                    polynomial[power],
                    expected[power],
                    1e-10,
                    scale,
                    &format!("λ^{power}"),
                );
            }
            // The factors may be normalised differently from §7's; made monic they agree, and
            // their product is the characteristic polynomial.
            let (quadratic, quartic) = EtkinModel::characteristic_factors(&generated);
            let (expected_quadratic, expected_quartic) = reference.section7_factors();
            for (value, wanted) in monic(&quadratic).iter().zip(monic(&expected_quadratic)) {
                assert_relative(
                    *value,
                    wanted,
                    1e-12,
                    wanted.abs().max(1.0),
                    "monic quadratic",
                );
            }
            for (value, wanted) in monic(&quartic).iter().zip(monic(&expected_quartic)) {
                assert_relative(
                    *value,
                    wanted,
                    1e-10,
                    wanted.abs().max(1.0),
                    "monic quartic",
                );
            }
            let mut product = [0.0; 7];
            for (i, a) in quadratic.iter().enumerate() {
                for (j, b) in quartic.iter().enumerate() {
                    product[i + j] += a * b;
                }
            }
            let scale = polynomial
                .iter()
                .fold(0.0_f64, |largest, value| largest.max(value.abs()));
            for power in 0..7 {
                assert_relative(
                    product[power],
                    polynomial[power],
                    1e-12,
                    scale,
                    &format!("factor product λ^{power}"),
                );
            }
        }
    }

    #[test]
    fn generated_linearisation_has_the_reference_roots_in_true_anomaly() {
        for parameters in parameter_sets() {
            let generated = EtkinSatellite::from_parameters(&parameters);
            let reference = Reference::from_parameters(&parameters);
            let roots: Vec<Complex<f64>> =
                eigenvalues(&generated.linearized_state_matrix().expect("state matrix"))
                    .expect("eigenvalues")
                    .into_iter()
                    .map(|value| value * EtkinModel::time_scale(&generated))
                    .collect();
            let expected: Vec<Complex<f64>> =
                eigenvalues(&reference.linearized_state_matrix().expect("state matrix"))
                    .expect("eigenvalues")
                    .into_iter()
                    .map(|value| value * reference.time_scale())
                    .collect();
            assert!(
                root_distance(&roots, &expected) < 1e-10,
                "{roots:?} vs {expected:?}"
            );
            // The operating point is q = 0 at rest.
            let (q, q_dot, _) = generated.operating_point();
            assert_eq!((q.amax(), q_dot.amax()), (0.0, 0.0));
        }
    }

    #[test]
    fn generated_model_analyses_consistently_in_both_conventions() {
        for convention in Convention::ALL {
            for (b_over_a, r) in [(1.0, 0.05), (5.0, 0.4), (8.0, 1.0)] {
                let generated =
                    analyse_point::<EtkinSatellite>(b_over_a, r, convention).expect("analysis");
                let reference =
                    analyse_point::<Reference>(b_over_a, r, convention).expect("analysis");
                assert!(
                    generated.consistency.consistent,
                    "{convention:?} {b_over_a} {r}: {:?}",
                    generated.consistency
                );
                let roots = |point: &crate::etkin::PointAnalysis| {
                    point
                        .symmetric_roots
                        .iter()
                        .chain(&point.antisymmetric_roots)
                        .copied()
                        .collect::<Vec<_>>()
                };
                assert!(root_distance(&roots(&generated), &roots(&reference)) < 1e-10);
                let (response, expected) = (
                    generated.response.expect("response"),
                    reference.response.expect("response"),
                );
                assert!((response.theta - expected.theta).norm() < 1e-10 * expected.theta.norm());
                assert!((response.alpha - expected.alpha).norm() < 1e-10 * expected.theta.norm());
            }
        }
    }
}
