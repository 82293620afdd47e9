//! [`Reference`]: a hand implementation of the corrected linear equations of
//! `shared/reference/bainum-coefficients.md`, evaluated numerically from the parameters.
//!
//! It shares no code with the generated model, so it is the oracle the report and the tests
//! compare the generated code with. Section numbers (§) are those of the reference document.

use crate::numerics::cofactor_characteristic_polynomial;
use lagrange_runtime::model::{named, Analysis, LinearSystem, LinearizedModel, Model, Named, SecondOrderSystem};
use lagrange_runtime::nalgebra::{DMatrix, DVector, Matrix3, Matrix4};
use lagrange_runtime::Error;

use crate::{reduced_mass, Station};

/// The corrected linear equations of the reference document, from the parameters (the
/// generated struct's fields, by name: no code of the generated model is used).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reference {
    /// The physical parameters.
    pub parameters: Station,
}

/// The nondimensional groups of §2 (the "comment" column gives the corrections to the paper).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReferenceGroups {
    /// Ī1 = I1 / (μ l_eq²).
    pub i1_bar: f64,
    /// Ī2 = I2 / (μ l_eq²).
    pub i2_bar: f64,
    /// ρ̄1 = ρ1 / l_eq.
    pub rho1_bar: f64,
    /// ρ̄2 = ρ2 / l_eq.
    pub rho2_bar: f64,
    /// L̄ = 1 + ρ̄1 + ρ̄2.
    pub l_bar: f64,
    /// Γ = 1 + ω/s.
    pub gamma: f64,
    /// k̄ = k / (μ s²).
    pub k_bar: f64,
    /// k̄3 = k3 / (μ s).
    pub k3_bar: f64,
    /// k̄1 = k1 / (μ l_eq² s).
    pub k1_bar: f64,
    /// k̄2 = k2 / (μ l_eq² s).
    pub k2_bar: f64,
    /// c̄1 = c1 / (μ l_eq² s²).
    pub c1_bar: f64,
    /// c̄2 = c2 / (μ l_eq² s²).
    pub c2_bar: f64,
}

/// The groups' names and definitions, in the order of [`Reference::groups`] (§2).
const GROUP_DEFINITIONS: [(&str, &str); 12] = [
    ("i1_bar", "i1/(mu*l_eq^2)"),
    ("i2_bar", "i2/(mu*l_eq^2)"),
    ("rho1_bar", "rho1/l_eq"),
    ("rho2_bar", "rho2/l_eq"),
    ("l_bar", "1 + rho1_bar + rho2_bar"),
    ("gamma", "1 + omega/s"),
    ("k_bar", "k/(mu*s^2)"),
    ("k3_bar", "k3/(mu*s)"),
    ("k1_bar", "k1/(mu*l_eq^2*s)"),
    ("k2_bar", "k2/(mu*l_eq^2*s)"),
    ("c1_bar", "c1/(mu*l_eq^2*s^2)"),
    ("c2_bar", "c2/(mu*l_eq^2*s^2)"),
];

/// The coefficients' names.
const COEFFICIENT_NAMES: [&str; 18] = [
    "a1", "a2", "a3", "a4", "a5", "a6", "a7", "a8", "a9", "a10", "a11", "a12", "a13", "a14", "a15", "a16", "a17", "a18",
];

/// The correct coefficients of the §3 table, in the groups.
const COEFFICIENT_EXPRESSIONS: [&str; 18] = [
    "i1_bar + i2_bar + l_bar^2",
    "i1_bar + rho1_bar*l_bar",
    "i2_bar + rho2_bar*l_bar",
    "2*gamma*l_bar",
    "k3_bar",
    "-gamma^2",
    "i1_bar + rho1_bar^2",
    "k1_bar",
    "gamma^2*rho1_bar*(1 + rho2_bar) + c1_bar",
    "i1_bar + rho1_bar*l_bar",
    "2*gamma*rho1_bar",
    "rho1_bar*rho2_bar",
    "i2_bar + rho2_bar^2",
    "k2_bar",
    "gamma^2*rho2_bar*(1 + rho1_bar) + c2_bar",
    "i2_bar + rho2_bar*l_bar",
    "2*gamma*rho2_bar",
    "k_bar",
];

/// The characteristic-polynomial coefficients that §4 gives in closed form; the others are
/// evaluated numerically by cofactor expansion.
const CHARACTERISTIC_POLYNOMIAL_EXPRESSIONS: [&str; 7] = [
    "(a9*a15 - a6^2*a12^2)*(a4^2 + a1*a6 + a1*a18)",
    "numeric: a1*det(M*lambda^2 + C*lambda + K), coefficient of lambda^1",
    "numeric: a1*det(M*lambda^2 + C*lambda + K), coefficient of lambda^2",
    "numeric: a1*det(M*lambda^2 + C*lambda + K), coefficient of lambda^3",
    "numeric: a1*det(M*lambda^2 + C*lambda + K), coefficient of lambda^4",
    "numeric: a1*det(M*lambda^2 + C*lambda + K), coefficient of lambda^5",
    "i1_bar*i2_bar",
];

impl Reference {
    /// The equilibrium length, Eq. (47) with its denominator bracketed as §2 corrects it:
    /// `l_eq = [k l0 + μ(ρ1+ρ2)(ω+s)²] / [k − μ(ω+s)²]`, ft.
    pub fn equilibrium_length(&self) -> f64 {
        let p = &self.parameters;
        let centrifugal_stiffness = reduced_mass(p) * (p.omega + p.s).powi(2);
        (p.k * p.l0 + centrifugal_stiffness * (p.rho1 + p.rho2)) / (p.k - centrifugal_stiffness)
    }

    /// The nondimensional groups of §2.
    pub fn reference_groups(&self) -> ReferenceGroups {
        let p = &self.parameters;
        let mu = reduced_mass(p);
        let l_eq = self.equilibrium_length();
        let rho1_bar = p.rho1 / l_eq;
        let rho2_bar = p.rho2 / l_eq;
        ReferenceGroups {
            i1_bar: p.i1 / (mu * l_eq * l_eq),
            i2_bar: p.i2 / (mu * l_eq * l_eq),
            rho1_bar,
            rho2_bar,
            l_bar: 1.0 + rho1_bar + rho2_bar,
            gamma: 1.0 + p.omega / p.s,
            k_bar: p.k / (mu * p.s * p.s),
            k3_bar: p.k3 / (mu * p.s),
            k1_bar: p.k1 / (mu * l_eq * l_eq * p.s),
            k2_bar: p.k2 / (mu * l_eq * l_eq * p.s),
            c1_bar: p.c1 / (mu * l_eq * l_eq * p.s * p.s),
            c2_bar: p.c2 / (mu * l_eq * l_eq * p.s * p.s),
        }
    }

    /// The coefficients `a1 … a18` of the §3 table ("correct value" column).
    pub fn coefficients(&self) -> [f64; 18] {
        let g = self.reference_groups();
        let gamma_squared = g.gamma * g.gamma;
        [
            g.i1_bar + g.i2_bar + g.l_bar * g.l_bar,
            g.i1_bar + g.rho1_bar * g.l_bar,
            g.i2_bar + g.rho2_bar * g.l_bar,
            2.0 * g.gamma * g.l_bar,
            g.k3_bar,
            -gamma_squared,
            g.i1_bar + g.rho1_bar * g.rho1_bar,
            g.k1_bar,
            gamma_squared * g.rho1_bar * (1.0 + g.rho2_bar) + g.c1_bar,
            g.i1_bar + g.rho1_bar * g.l_bar,
            2.0 * g.gamma * g.rho1_bar,
            g.rho1_bar * g.rho2_bar,
            g.i2_bar + g.rho2_bar * g.rho2_bar,
            g.k2_bar,
            gamma_squared * g.rho2_bar * (1.0 + g.rho1_bar) + g.c2_bar,
            g.i2_bar + g.rho2_bar * g.l_bar,
            2.0 * g.gamma * g.rho2_bar,
            g.k_bar,
        ]
    }

    /// The §3 equations as `(M, C, K)` in `(l̄, β, φ1, φ2)`: the l-row divided by `μ l_eq s²`,
    /// the others by `μ l_eq² s²`, so that `M` is symmetric and the l̄–β and l̄–φ rate couplings
    /// are skew.
    pub fn full_matrices(&self) -> (Matrix4<f64>, Matrix4<f64>, Matrix4<f64>) {
        let [a1, _, _, a4, a5, a6, a7, a8, a9, a10, a11, a12, a13, a14, a15, a16, a17, a18] = self.coefficients();
        #[rustfmt::skip]
        let mass = Matrix4::new(
            1.0, 0.0, 0.0, 0.0,
            0.0, a1,  a10, a16,
            0.0, a10, a7,  a12,
            0.0, a16, a12, a13,
        );
        #[rustfmt::skip]
        let damping = Matrix4::new(
            a5,  -a4, -a11, -a17,
            a4,  0.0, 0.0,  0.0,
            a11, 0.0, a8,   0.0,
            a17, 0.0, 0.0,  a14,
        );
        #[rustfmt::skip]
        let stiffness = Matrix4::new(
            a6 + a18, 0.0, 0.0,      0.0,
            0.0,      0.0, 0.0,      0.0,
            0.0,      0.0, a9,       a6 * a12,
            0.0,      0.0, a6 * a12, a15,
        );
        (mass, damping, stiffness)
    }

    /// The reduced equations of §4 as `(M, C, K)` in `(l̄, φ1, φ2)`, after substituting
    /// `β' = −(a10 φ1' + a16 φ2' + a4 l̄)/a1` from `δp_θ = 0`.
    pub fn reduced(&self) -> (Matrix3<f64>, Matrix3<f64>, Matrix3<f64>) {
        let [a1, _, _, a4, a5, a6, a7, a8, a9, a10, a11, a12, a13, a14, a15, a16, a17, a18] = self.coefficients();
        // The gyroscopic couplings g1 = a4 a10/a1 − a11 and g2 = a4 a16/a1 − a17 of §4.
        let g1 = a4 * a10 / a1 - a11;
        let g2 = a4 * a16 / a1 - a17;
        let phi_coupling = a12 - a10 * a16 / a1;
        #[rustfmt::skip]
        let mass = Matrix3::new(
            1.0, 0.0,                 0.0,
            0.0, a7 - a10 * a10 / a1, phi_coupling,
            0.0, phi_coupling,        a13 - a16 * a16 / a1,
        );
        #[rustfmt::skip]
        let damping = Matrix3::new(
            a5,  g1,  g2,
            -g1, a8,  0.0,
            -g2, 0.0, a14,
        );
        #[rustfmt::skip]
        let stiffness = Matrix3::new(
            a6 + a18 + a4 * a4 / a1, 0.0,      0.0,
            0.0,                     a9,       a6 * a12,
            0.0,                     a6 * a12, a15,
        );
        (mass, damping, stiffness)
    }

    /// `a1·det(M λ² + C λ + K)` of the reduced system, ascending powers of λ, by cofactor
    /// expansion of the 3×3 polynomial matrix (exactly, in polynomial arithmetic; no eigenvalues
    /// and no state matrix are involved).
    pub fn characteristic_polynomial(&self) -> [f64; 7] {
        let a1 = self.coefficients()[0];
        let (mass, damping, stiffness) = self.reduced();
        cofactor_characteristic_polynomial(&mass, &damping, &stiffness).map(|value| a1 * value)
    }
}

impl Model for Reference {
    oracle_parameters!(Station, &["l", "theta", "phi1", "phi2"]);
}

impl LinearizedModel for Reference {
    /// The §3 equations back in dimensional `(l, θ, φ1, φ2)` and t: `q̄ = D⁻¹ q` with
    /// `D = diag(l_eq, 1, 1, 1)` and `d/dτ = (1/s) d/dt`, so `M D⁻¹`, `s C D⁻¹`, `s² K D⁻¹`.
    fn linear_system(&self) -> Result<LinearSystem, Error> {
        let full = SecondOrderSystem::new(Self::coordinate_names(), self.full_matrices());
        let s = self.parameters.s;
        let inverse = [1.0 / self.equilibrium_length(), 1.0, 1.0, 1.0];
        let scale = DMatrix::from_diagonal(&DVector::from_column_slice(&inverse));
        LinearSystem::of_second_order(SecondOrderSystem {
            coordinates: full.coordinates,
            mass: &full.mass * &scale,
            damping: &full.damping * &scale * s,
            stiffness: &full.stiffness * &scale * (s * s),
        })
    }

    fn operating_state(&self) -> (Vec<f64>, Vec<f64>) {
        (vec![self.equilibrium_length(), 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0], Vec::new())
    }

    fn analysis(&self) -> Analysis {
        Analysis {
            unknowns: named(
                &["l_eq"],
                &["(k*l0 + mu*(rho1 + rho2)*(omega + s)^2)/(k - mu*(omega + s)^2)"],
                &[self.equilibrium_length()],
            ),
            groups: self.named_groups(),
            coefficients: named(&COEFFICIENT_NAMES, &COEFFICIENT_EXPRESSIONS, &self.coefficients()),
            characteristic_polynomial: named(
                &CHARACTERISTIC_POWERS,
                &CHARACTERISTIC_POLYNOMIAL_EXPRESSIONS,
                &self.characteristic_polynomial(),
            ),
            analysed: Some(SecondOrderSystem::new(Self::coordinate_names(), self.full_matrices())),
            reduced: Some(SecondOrderSystem::new(&["l", "phi1", "phi2"], self.reduced())),
            time_scale: 1.0 / self.parameters.s,
            ..Analysis::default()
        }
    }
}

impl Reference {
    /// The §3 groups with their definitions.
    fn named_groups(&self) -> Vec<Named> {
        let g = self.reference_groups();
        let values = [
            g.i1_bar, g.i2_bar, g.rho1_bar, g.rho2_bar, g.l_bar, g.gamma, g.k_bar, g.k3_bar, g.k1_bar, g.k2_bar,
            g.c1_bar, g.c2_bar,
        ];
        GROUP_DEFINITIONS
            .iter()
            .zip(values)
            .map(|(&(name, expression), value)| Named { name, expression, value })
            .collect()
    }
}

/// The powers of λ of a sextic's coefficients, ascending.
pub(crate) const CHARACTERISTIC_POWERS: [&str; 7] =
    ["lambda^0", "lambda^1", "lambda^2", "lambda^3", "lambda^4", "lambda^5", "lambda^6"];
