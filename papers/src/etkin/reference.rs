//! [`Reference`]: a hand implementation of `shared/reference/etkin-model.md` §5–§11, evaluated
//! numerically from the parameters (the consistent model).
//!
//! It shares no code with the generated model or with the report's analysis, so it is the
//! oracle they are compared with. Section numbers (§) are those of the reference document.

use crate::numerics::cofactor_characteristic_polynomial;
use lagrange_runtime::model::{named, Analysis, LinearSystem, LinearizedModel, Model, SecondOrderSystem};
use lagrange_runtime::nalgebra::{Complex, DVector, Matrix3, Vector3};
use lagrange_runtime::Error;

use super::Satellite;

/// The consistent linear pitch-plane equations of the reference document, from the parameters
/// (the generated struct's fields, by name: no code of the generated model is used).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reference {
    /// The physical parameters.
    pub parameters: Satellite,
}

/// The coefficients' names.
const COEFFICIENT_NAMES: [&str; 6] = ["i", "i1", "i2", "i3", "i4", "r"];

/// The §5 definitions, divided by `B_b` (§6), with `m = m_b + 2 m_rod`.
const COEFFICIENT_EXPRESSIONS: [&str; 6] = [
    "(b_b + 2*b_rod + 2*m_rod*(a + ell)^2)/b_b",
    "(b_rod + m_rod*ell*(a + ell))/b_b",
    "(b_rod + m_rod*ell^2*(1 - m_rod/(m_b + 2*m_rod)))/b_b",
    "m_rod^2*ell^2/((m_b + 2*m_rod)*b_b)",
    "(a_b - c_b + 2*b_rod + 2*m_rod*(a + ell)^2)/b_b",
    "c/(n0*b_b)",
];

/// The characteristic polynomial is evaluated numerically; its coefficients have no texts here.
const CHARACTERISTIC_POLYNOMIAL_EXPRESSIONS: [&str; 7] = [
    "numeric: det(M*lambda^2 + C*lambda + K), coefficient of lambda^0",
    "numeric: det(M*lambda^2 + C*lambda + K), coefficient of lambda^1",
    "numeric: det(M*lambda^2 + C*lambda + K), coefficient of lambda^2",
    "numeric: det(M*lambda^2 + C*lambda + K), coefficient of lambda^3",
    "numeric: det(M*lambda^2 + C*lambda + K), coefficient of lambda^4",
    "numeric: det(M*lambda^2 + C*lambda + K), coefficient of lambda^5",
    "numeric: det(M*lambda^2 + C*lambda + K), coefficient of lambda^6",
];

impl Reference {
    /// The dimensional `I, I1, I2, I3, I4` of §5 (inertias about the system mass centre).
    pub fn dimensional_inertias(&self) -> [f64; 5] {
        let p = &self.parameters;
        let m = p.m_b + 2.0 * p.m_rod;
        let arm = p.a + p.ell;
        [
            p.b_b + 2.0 * p.b_rod + 2.0 * p.m_rod * arm * arm,
            p.b_rod + p.m_rod * p.ell * arm,
            p.b_rod + p.m_rod * p.ell * p.ell * (1.0 - p.m_rod / m),
            p.m_rod * p.m_rod * p.ell * p.ell / m,
            (p.a_b - p.c_b) + 2.0 * p.b_rod + 2.0 * p.m_rod * arm * arm,
        ]
    }

    /// `[I, I1, I2, I3, I4]/B_b` and `r = c/(n0 B_b)` (§6).
    pub fn coefficients(&self) -> [f64; 6] {
        let p = &self.parameters;
        let [i, i1, i2, i3, i4] = self.dimensional_inertias().map(|value| value / p.b_b);
        [i, i1, i2, i3, i4, p.c / (p.n0 * p.b_b)]
    }

    /// The dimensional linear equations in time for the circular orbit, `(M, C, K)`:
    /// `M = [[I, I1, I1], [I1, I2, I3], [I1, I3, I2]]`, `C = c diag(0, 1, 1)`,
    /// `K = 3 n0² [[I4, I1, I1], [I1, I1, 0], [I1, 0, I1]]` (§5 before the change of variable).
    pub fn dimensional_matrices(&self) -> (Matrix3<f64>, Matrix3<f64>, Matrix3<f64>) {
        let p = &self.parameters;
        let [i, i1, i2, i3, i4] = self.dimensional_inertias();
        let three_n_squared = 3.0 * p.n0 * p.n0;
        #[rustfmt::skip]
        let mass = Matrix3::new(
            i,  i1, i1,
            i1, i2, i3,
            i1, i3, i2,
        );
        let damping = Matrix3::from_diagonal(&Vector3::new(0.0, p.c, p.c));
        #[rustfmt::skip]
        let stiffness = three_n_squared * Matrix3::new(
            i4, i1,  i1,
            i1, i1,  0.0,
            i1, 0.0, i1,
        );
        (mass, damping, stiffness)
    }

    /// The §5 equations in ν divided by `n0² B_b`: `M/B_b`, `C/(n0 B_b)` and `K/(n0² B_b)`,
    /// since `d/dt = n0 d/dν` on the circular orbit.
    pub fn analysed_matrices(&self) -> (Matrix3<f64>, Matrix3<f64>, Matrix3<f64>) {
        let p = &self.parameters;
        let (mass, damping, stiffness) = self.dimensional_matrices();
        (mass / p.b_b, damping / (p.n0 * p.b_b), stiffness / (p.n0 * p.n0 * p.b_b))
    }

    /// The §5 forcing per unit `e` in our +z convention, `2 sin ν (I, I1, I1)`, as
    /// `(f_cos, f_sin)`.
    pub fn forcing(&self) -> (Vector3<f64>, Vector3<f64>) {
        let [i, i1, ..] = self.coefficients();
        (Vector3::zeros(), 2.0 * Vector3::new(i, i1, i1))
    }

    /// The §7 factors, ascending: `(I2 − I3) λ² + r λ + 3 I1` and `T4 λ⁴ + … + T0`.
    pub fn section7_factors(&self) -> ([f64; 3], [f64; 5]) {
        let [i, i1, i2, i3, i4, r] = self.coefficients();
        let quadratic = [3.0 * i1, r, i2 - i3];
        let t4 = i * (i2 + i3) - 2.0 * i1 * i1;
        let t3 = i * r;
        let t2 = 3.0 * i * i1 + 3.0 * i4 * (i2 + i3) - 12.0 * i1 * i1;
        let t1 = 3.0 * i4 * r;
        let t0 = 9.0 * i1 * (i4 - 2.0 * i1);
        (quadratic, [t0, t1, t2, t3, t4])
    }

    /// `det(M λ² + C λ + K)` of [`Reference::analysed_matrices`], ascending, by cofactor
    /// expansion in polynomial arithmetic (no factorisation and no eigenvalues involved).
    pub fn characteristic_polynomial(&self) -> [f64; 7] {
        let (mass, damping, stiffness) = self.analysed_matrices();
        cofactor_characteristic_polynomial(&mass, &damping, &stiffness)
    }

    /// Etkin's closed forms for the steady response (§11, his Eqs. 3.6–3.9), in his sign
    /// convention: `(θ0/e, α0/e)` with `θ = Im(θ0 e^{iν})`, `α0 = β0`,
    /// `k = 3 I1 − I2 − I3 + i r`, `θ0/e = 2(4 I1² − I k)/((3 I4 − I) k − 8 I1²)` and
    /// `α0/e = −2 I1 (1 + θ0/e)/k`. In our +z convention both change sign.
    pub fn etkin_amplitudes(&self) -> (Complex<f64>, Complex<f64>) {
        Reference::etkin_amplitudes_for(&self.coefficients())
    }

    /// [`Reference::etkin_amplitudes`] for given coefficients `[I, I1, I2, I3, I4, r]` (the
    /// paper's convention changes `I2`).
    pub fn etkin_amplitudes_for(coefficients: &[f64; 6]) -> (Complex<f64>, Complex<f64>) {
        let [i, i1, i2, i3, i4, r] = *coefficients;
        let k = Complex::new(3.0 * i1 - i2 - i3, r);
        let theta = 2.0 * (4.0 * i1 * i1 - i * k) / ((3.0 * i4 - i) * k - 8.0 * i1 * i1);
        let alpha = -2.0 * i1 * (1.0 + theta) / k;
        (theta, alpha)
    }
}

impl Model for Reference {
    oracle_parameters!(Satellite, &["theta", "alpha", "beta"]);
}

impl LinearizedModel for Reference {
    /// The linearisation of [`Reference::dimensional_matrices`], in time.
    fn linear_system(&self) -> Result<LinearSystem, Error> {
        LinearSystem::of_second_order(SecondOrderSystem::new(Self::coordinate_names(), self.dimensional_matrices()))
    }

    fn operating_state(&self) -> (Vec<f64>, Vec<f64>) {
        (vec![0.0; 6], Vec::new())
    }

    /// The reference's equations are in time (`1/n0` per radian of ν); §7's factors are the
    /// symmetric quadratic and the antisymmetric quartic.
    fn analysis(&self) -> Analysis {
        let (quadratic, quartic) = self.section7_factors();
        let (cosine, sine) = Reference::forcing(self);
        Analysis {
            coefficients: named(&COEFFICIENT_NAMES, &COEFFICIENT_EXPRESSIONS, &self.coefficients()),
            characteristic_polynomial: named(
                &crate::reference::CHARACTERISTIC_POWERS,
                &CHARACTERISTIC_POLYNOMIAL_EXPRESSIONS,
                &self.characteristic_polynomial(),
            ),
            analysed: Some(SecondOrderSystem::new(Self::coordinate_names(), self.analysed_matrices())),
            time_scale: 1.0 / self.parameters.n0,
            characteristic_factors: vec![quadratic.to_vec(), quartic.to_vec()],
            small_parameter_forcing: Some((
                DVector::from_column_slice(cosine.as_slice()),
                DVector::from_column_slice(sine.as_slice()),
            )),
            ..Analysis::default()
        }
    }
}
