//! [`StationModel`] for the generated `lagrange_models::StationCableCounterweight`: every number
//! comes from the code `cargo xtask generate` derived, through its own API.
//!
//! Not compiled until `generated/station_cable_counterweight.rs` exists: enable it with
//! `mod generated_model;` in `src/lib.rs`.

use lagrange_models::StationCableCounterweight;
use lagrange_runtime::nalgebra::{Complex, Matrix3, Matrix4};
use lagrange_runtime::{eigenvalues, Linearized};

use crate::{Group, StationModel, StationParameters};

impl StationModel for StationCableCounterweight {
    const SOURCE: &'static str =
        "generated: lagrange_models::StationCableCounterweight (cargo xtask generate)";

    fn from_parameters(parameters: &StationParameters) -> Self {
        let StationParameters {
            omega,
            s,
            m1,
            m2,
            rho1,
            rho2,
            i1,
            i2,
            k,
            l0,
            c1,
            c2,
            k1,
            k2,
            k3,
        } = *parameters;
        StationCableCounterweight {
            omega,
            s,
            m1,
            m2,
            rho1,
            rho2,
            i1,
            i2,
            k,
            l0,
            c1,
            c2,
            k1,
            k2,
            k3,
        }
    }

    fn equilibrium_length(&self) -> f64 {
        // UNKNOWNS is ["l_eq"].
        self.unknowns()[0]
    }

    fn seconds_per_tau(&self) -> f64 {
        StationCableCounterweight::time_scale(self)
    }

    fn groups(&self) -> Vec<Group> {
        let values = StationCableCounterweight::groups(self);
        Self::GROUPS
            .iter()
            .zip(Self::GROUP_EXPRESSIONS.iter())
            .zip(values)
            .map(|((&name, &expression), value)| Group {
                name,
                expression,
                value,
            })
            .collect()
    }

    fn coefficient_names(&self) -> [&'static str; 18] {
        Self::COEFFICIENTS
    }

    fn coefficient_expressions(&self) -> [&'static str; 18] {
        Self::COEFFICIENT_EXPRESSIONS
    }

    fn coefficient_values(&self) -> [f64; 18] {
        StationCableCounterweight::coefficients(self)
    }

    fn nondimensional_matrices(&self) -> (Matrix4<f64>, Matrix4<f64>, Matrix4<f64>) {
        StationCableCounterweight::analysed_linear(self)
    }

    fn reduced_matrices(&self) -> (Matrix3<f64>, Matrix3<f64>, Matrix3<f64>) {
        StationCableCounterweight::reduced_linear(self)
    }

    fn reduced_coordinate_names(&self) -> [&'static str; 3] {
        Self::REDUCED_COORDINATES
    }

    fn full_eigenvalues_tau(&self) -> Result<Vec<Complex<f64>>, lagrange_runtime::Error> {
        // The dimensional linearisation about the steady spin, eigenvalues in 1/s; one unit of τ
        // lasts `time_scale` seconds, so λ_τ = λ · time_scale.
        let state_matrix = Linearized::<4, 8, 0>::state_matrix(self)?;
        let time_scale = StationCableCounterweight::time_scale(self);
        Ok(eigenvalues(&state_matrix)?
            .into_iter()
            .map(|value| value * time_scale)
            .collect())
    }

    fn characteristic_polynomial(&self) -> [f64; 7] {
        // det(Mλ² + Cλ + K)/λ² of the 4-DOF system, which is a1·det(M_r λ² + C_r λ + K_r) of the
        // reduced one (the Schur complement on β).
        StationCableCounterweight::characteristic_polynomial(self)
    }

    fn characteristic_polynomial_expressions(&self) -> [&'static str; 7] {
        Self::CHARACTERISTIC_POLYNOMIAL
    }
}

/// The generated code against the oracle, [`crate::Reference`] (the corrected equations of
/// `shared/reference/bainum-coefficients.md`), at both nominal cases and at points away from
/// them.
#[cfg(test)]
mod tests {
    use lagrange_models::StationCableCounterweight;

    use crate::{
        analyse, drop_zero_roots, reduced_roots_tau, root_distance, Case, Reference, StationModel,
        StationParameters,
    };

    /// The parameter sets compared: the two nominal cases, and two far from them.
    fn parameter_sets() -> Vec<StationParameters> {
        let nonsymmetric = Case::Nonsymmetric.nominal();
        vec![
            nonsymmetric,
            Case::Symmetric.nominal(),
            StationParameters {
                k: 300.0,
                k3: 5.0,
                c1: 0.0,
                c2: 20_000.0,
                k1: 1000.0,
                ..nonsymmetric
            },
            StationParameters {
                omega: -0.3 * nonsymmetric.s,
                rho2: 30.0,
                i2: 5000.0,
                k2: 30_000.0,
                ..nonsymmetric
            },
        ]
    }

    fn assert_relative(actual: f64, expected: f64, tolerance: f64, what: &str) {
        assert!(
            (actual - expected).abs() <= tolerance * expected.abs().max(1e-300),
            "{what}: generated {actual}, reference {expected}"
        );
    }

    #[test]
    fn generated_equilibrium_and_coefficients_match_the_reference() {
        for parameters in parameter_sets() {
            let generated = StationCableCounterweight::from_parameters(&parameters);
            let reference = Reference::from_parameters(&parameters);
            assert_relative(
                generated.equilibrium_length(),
                reference.equilibrium_length(),
                1e-12,
                "l_eq",
            );
            assert_relative(
                generated.seconds_per_tau(),
                reference.seconds_per_tau(),
                1e-15,
                "time scale",
            );
            let names = generated.coefficient_names();
            for (index, (value, expected)) in generated
                .coefficient_values()
                .iter()
                .zip(reference.coefficients())
                .enumerate()
            {
                assert_relative(*value, expected, 1e-12, names[index]);
            }
        }
    }

    #[test]
    fn generated_roots_and_polynomial_match_the_reference() {
        for parameters in parameter_sets() {
            let generated = StationCableCounterweight::from_parameters(&parameters);
            let reference = Reference::from_parameters(&parameters);
            let roots = reduced_roots_tau(&generated).expect("generated reduced roots");
            let expected = reduced_roots_tau(&reference).expect("reference reduced roots");
            assert!(
                root_distance(&roots, &expected) < 1e-10,
                "reduced roots {roots:?} vs {expected:?}"
            );
            // The dimensional 4-DOF linearisation, scaled to τ, without its two zero roots.
            let (full, _) =
                drop_zero_roots(&generated.full_eigenvalues_tau().expect("full eigenvalues"))
                    .expect("eight");
            assert!(
                root_distance(&full, &expected) < 1e-8,
                "full eigenvalues {full:?} vs {expected:?}"
            );
            // Same normalisation, a1·det(Mλ² + Cλ + K): the coefficients agree one by one.
            let polynomial = generated.characteristic_polynomial();
            for (power, value) in polynomial.iter().enumerate() {
                assert_relative(
                    *value,
                    reference.characteristic_polynomial()[power],
                    1e-9,
                    &format!("λ^{power}"),
                );
            }
        }
    }

    #[test]
    fn generated_model_analyses_consistently() {
        for case in Case::ALL {
            let analysis = analyse::<StationCableCounterweight>(&case.nominal()).expect("analysis");
            assert!(
                analysis.consistency.consistent,
                "{} case: {:?}",
                case.name(),
                analysis.consistency
            );
        }
    }
}
