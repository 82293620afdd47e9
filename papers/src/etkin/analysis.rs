//! One parameter point through a [`Model`] and a [`Convention`]: the convention's linear
//! system, the roots of the two factors, the modal quantities of §8, the steady response to
//! orbit ellipticity (§11), and cross-checks between the model's independent outputs.

use crate::numerics::{analysed_time_eigenvalues, analysis, coefficient_distance, mirror_factors, root_distance};
use anyhow::{ensure, Context, Result};
use lagrange_runtime::linear::second_order_state_matrix;
use lagrange_runtime::modal::{compare_eigenvalues, eigenvalues, modes_from_eigenvalues, ModeKind};
use lagrange_runtime::model::{with_parameters_of, Model};
use lagrange_runtime::nalgebra::{Complex, Matrix3, Vector3};
use lagrange_runtime::polynomial::{
    monic, polynomial_product, polynomial_roots, quadratic_roots, second_order_characteristic_polynomial,
};
use lagrange_runtime::response::harmonic_response_to_cos_sin;
use lagrange_runtime::Error;

use super::{characteristic_factors, forcing, table_i, Convention, Family, Satellite};

/// The coefficients `[I, I1, I2, I3, I4, r]` of a model.
///
/// # Errors
///
/// When they are not named `i, i1, i2, i3, i4, r` in order.
pub fn coefficient_values<M: Model>(model: &M) -> Result<[f64; 6]> {
    let coefficients = analysis(model).coefficients;
    let names: Vec<&str> = coefficients.iter().map(|c| c.name).collect();
    ensure!(
        names == ["i", "i1", "i2", "i3", "i4", "r"],
        "the model's coefficients are {names:?}, not `i, i1, i2, i3, i4, r` in order"
    );
    Ok(std::array::from_fn(|index| coefficients[index].value))
}

/// The analysed linear system `(M, C, K)` of a model, in ν, divided by `n0² B_b`.
///
/// # Errors
///
/// When the model has no analysed system over three coordinates.
pub fn analysed_matrices<M: Model>(model: &M) -> Result<(Matrix3<f64>, Matrix3<f64>, Matrix3<f64>)> {
    let system = analysis(model).analysed;
    let system = system.context("the model has no analysed system")?;
    system.fixed::<3>().context("the analysed system is not over (θ, α, β)")
}

/// The model's outputs agree when they differ by less than this fraction of the largest root or
/// coefficient.
pub const CONSISTENCY_TOLERANCE: f64 = 1e-8;

/// The linear system of one convention at one parameter point, in ν, divided by `n0² B_b`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConventionSystem {
    /// The convention.
    pub convention: Convention,
    /// `[I, I1, I2, I3, I4, r]`.
    pub coefficients: [f64; 6],
    /// `M`.
    pub mass: Matrix3<f64>,
    /// `C`.
    pub damping: Matrix3<f64>,
    /// `K`.
    pub stiffness: Matrix3<f64>,
    /// The forcing per unit `e`: its `cos ν` part.
    pub forcing_cos: Vector3<f64>,
    /// Its `sin ν` part.
    pub forcing_sin: Vector3<f64>,
    /// The symmetric (quadratic) and antisymmetric (quartic) factors of `det(Mλ² + Cλ + K)`,
    /// ascending.
    pub factors: ([f64; 3], [f64; 5]),
}

/// `(M, C, K)` in the form of §5 from the coefficients `[I, I1, I2, I3, I4, r]`:
/// `M = [[I, I1, I1], [I1, I2, I3], [I1, I3, I2]]`, `C = r diag(0, 1, 1)`,
/// `K = 3 [[I4, I1, I1], [I1, I1, 0], [I1, 0, I1]]`.
pub fn section5_matrices(coefficients: &[f64; 6]) -> (Matrix3<f64>, Matrix3<f64>, Matrix3<f64>) {
    let [i, i1, i2, i3, i4, r] = *coefficients;
    #[rustfmt::skip]
    let mass = Matrix3::new(
        i,  i1, i1,
        i1, i2, i3,
        i1, i3, i2,
    );
    let damping = Matrix3::from_diagonal(&Vector3::new(0.0, r, r));
    #[rustfmt::skip]
    let stiffness = 3.0 * Matrix3::new(
        i4, i1,  i1,
        i1, i1,  0.0,
        i1, 0.0, i1,
    );
    (mass, damping, stiffness)
}

/// The two factors of `det(Mλ² + Cλ + K)` for a system symmetric under exchanging the rods
/// (`α ↔ β`), ascending, found without any formula of the model (the runtime's
/// `mirror_factors`): the quadratic of the symmetric mode (`θ = 0`, `β = −α`) and the quartic
/// of the antisymmetric modes (`α = β`).
///
/// # Errors
///
/// When a matrix is not symmetric under `α ↔ β` (to rounding) or has a non-finite entry.
pub fn symmetry_factors(
    mass: &Matrix3<f64>,
    damping: &Matrix3<f64>,
    stiffness: &Matrix3<f64>,
) -> Result<([f64; 3], [f64; 5])> {
    mirror_factors(mass, damping, stiffness).context("the symmetry split under α ↔ β")
}

impl ConventionSystem {
    /// The system of `convention` for `model` with these parameters: the model's own matrices,
    /// forcing and factors for [`Convention::Consistent`]; for [`Convention::Paper`] the
    /// coefficients with the paper's `I2` (§10.1), `M`, `C`, `K` rebuilt in §5's form, the
    /// model's forcing (which has no `I2`), and the factors by [`symmetry_factors`].
    ///
    /// # Errors
    ///
    /// When the paper's matrices are not symmetric under `α ↔ β` or not finite.
    pub fn new<M: Model>(model: &M, convention: Convention) -> Result<ConventionSystem> {
        let parameters = with_parameters_of::<Satellite, _>(model)?;
        let coefficients = convention.coefficients(coefficient_values(model)?, &parameters);
        let (forcing_cos, forcing_sin) = forcing(model)?;
        let ((mass, damping, stiffness), factors) = match convention {
            Convention::Consistent => (analysed_matrices(model)?, characteristic_factors(model)?),
            Convention::Paper => {
                let (mass, damping, stiffness) = section5_matrices(&coefficients);
                ((mass, damping, stiffness), symmetry_factors(&mass, &damping, &stiffness)?)
            }
        };
        Ok(ConventionSystem { convention, coefficients, mass, damping, stiffness, forcing_cos, forcing_sin, factors })
    }

    /// The roots of the symmetric (quadratic) factor, sorted by real then imaginary part.
    ///
    /// # Errors
    ///
    /// When the leading coefficient is zero or a coefficient is not finite.
    pub fn symmetric_roots(&self) -> Result<Vec<Complex<f64>>> {
        Ok(quadratic_roots(&self.factors.0)?)
    }

    /// The roots of the antisymmetric (quartic) factor, sorted by real then imaginary part.
    ///
    /// # Errors
    ///
    /// When the leading coefficient is zero or the eigenvalue computation fails.
    pub fn antisymmetric_roots(&self) -> Result<Vec<Complex<f64>>> {
        let mut roots = polynomial_roots(&self.factors.1).context("roots of the antisymmetric quartic")?;
        roots.sort_by(compare_eigenvalues);
        Ok(roots)
    }

    /// The modes of both families (§8), symmetric first; within a family oscillatory modes by
    /// increasing frequency, then real roots by increasing decay rate.
    ///
    /// # Errors
    ///
    /// As the root computations.
    pub fn modes(&self) -> Result<Vec<ModalQuantities>> {
        let mut modes = family_modes(Family::Symmetric, &self.symmetric_roots()?, self.convention)?;
        modes.extend(family_modes(Family::Antisymmetric, &self.antisymmetric_roots()?, self.convention)?);
        Ok(modes)
    }

    /// The steady response to orbit ellipticity, per unit `e`; `None` when the dynamic stiffness
    /// at the orbital frequency is singular (an undamped system exactly at a resonance).
    ///
    /// # Errors
    ///
    /// When an input is not finite.
    pub fn response(&self) -> Result<Option<Response>> {
        // One radian of ν per radian of ν: the forcing frequency is 1.
        match harmonic_response_to_cos_sin(
            &self.mass,
            &self.damping,
            &self.stiffness,
            &self.forcing_cos,
            &self.forcing_sin,
            1.0,
        ) {
            Ok(amplitude) => {
                // q = Re(q̂ e^{iν}) = Im(i q̂ e^{iν}): Etkin's form has q0 = i q̂.
                let etkin = amplitude.map(|value| Complex::new(0.0, 1.0) * value);
                Ok(Some(Response { theta: etkin[0], alpha: etkin[1], beta: etkin[2] }))
            }
            Err(Error::SingularMatrix) => Ok(None),
            Err(error) => Err(error).context("steady response to orbit ellipticity"),
        }
    }
}

/// The modal quantities of one mode as Table I tabulates them (§8), per radian of ν.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModalQuantities {
    /// The family.
    pub family: Family,
    /// Oscillatory (a conjugate pair) or real.
    pub kind: ModeKind,
    /// The root `λ` (of a pair, the member with positive imaginary part).
    pub root: Complex<f64>,
    /// `σ = −Re λ`.
    pub sigma: f64,
    /// `ω = |Im λ|`.
    pub omega: f64,
    /// The period `1/ω` in orbits; `None` for a real root.
    pub period_orbits: Option<f64>,
    /// `ζ = σ/|λ|`; `None` for a real root (the paper prints none).
    pub damping_ratio: Option<f64>,
    /// The orbits to half amplitude, `κ/σ` with the convention's `κ`; infinite when `σ = 0`,
    /// `None` when the mode grows.
    pub orbits_to_half: Option<f64>,
}

impl ModalQuantities {
    /// The quantities of the mode with root `root` (either member of a pair).
    pub fn new(family: Family, root: Complex<f64>, kind: ModeKind, convention: Convention) -> ModalQuantities {
        let root = Complex::new(root.re, root.im.abs());
        // σ = −Re λ, without the negative zero of an undamped root.
        let (sigma, omega) = (0.0 - root.re, root.im);
        let oscillatory = kind == ModeKind::Oscillatory;
        let orbits_to_half = if sigma > 0.0 {
            Some(convention.half_amplitude_constant() / sigma)
        } else if sigma == 0.0 {
            Some(f64::INFINITY)
        } else {
            None
        };
        ModalQuantities {
            family,
            kind,
            root,
            sigma,
            omega,
            period_orbits: oscillatory.then(|| 1.0 / omega),
            damping_ratio: oscillatory.then(|| sigma / root.norm()),
            orbits_to_half,
        }
    }
}

/// The modes of one family from its roots: one per conjugate pair and one per real root;
/// oscillatory modes by increasing frequency, then real roots by increasing decay rate.
///
/// # Errors
///
/// When a root is not finite or a complex root has no conjugate.
pub fn family_modes(family: Family, roots: &[Complex<f64>], convention: Convention) -> Result<Vec<ModalQuantities>> {
    let mut modes: Vec<ModalQuantities> = modes_from_eigenvalues(roots)
        .with_context(|| format!("modes of the {} family", family.name()))?
        .iter()
        .map(|mode| ModalQuantities::new(family, mode.eigenvalue, mode.kind, convention))
        .collect();
    modes.sort_by(|left, right| {
        let rank = |mode: &ModalQuantities| u8::from(mode.kind == ModeKind::Real);
        rank(left).cmp(&rank(right)).then(match left.kind {
            ModeKind::Oscillatory => left.omega.total_cmp(&right.omega),
            ModeKind::Real => left.sigma.total_cmp(&right.sigma),
        })
    });
    Ok(modes)
}

/// The mode of `family` that decays slowest (least `σ`), if the family has any.
pub fn least_damped(modes: &[ModalQuantities], family: Family) -> Option<ModalQuantities> {
    modes.iter().filter(|mode| mode.family == family).copied().min_by(|left, right| left.sigma.total_cmp(&right.sigma))
}

/// The steady response to orbit ellipticity per unit `e`, as complex amplitudes in Etkin's form
/// `q = Im(q0 e^{iν})` (§11) but with our +z signs (Etkin's amplitudes are the negatives).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Response {
    /// `θ0/e`.
    pub theta: Complex<f64>,
    /// `α0/e`.
    pub alpha: Complex<f64>,
    /// `β0/e` (equal to `α0/e` by symmetry).
    pub beta: Complex<f64>,
}

/// The cross-checks of [`PointConsistency::distances`], in order: the key in `etkin.json` and
/// the label in the text report. In words: the product of the factors against
/// `det(Mλ² + Cλ + K)` of the convention's matrices computed by the runtime (det M · det(λI − A),
/// Faddeev–LeVerrier); the roots of the factors against the eigenvalues of the convention's state
/// matrix; the model's matrices and forcing against §5's form built from the model's
/// coefficients (largest difference relative to the largest entry); the model's factors against
/// [`symmetry_factors`] of its matrices, both made monic; the model's characteristic polynomial
/// against the runtime's determinant; the eigenvalues of the model's own linearisation (its
/// dimensional state matrix), times the time scale, against the roots of the factors.
pub const CHECKS: [(&str, &str); 6] = [
    ("factors_vs_determinant", "factors vs det"),
    ("roots_vs_state_eigenvalues", "roots vs state eigenvalues"),
    ("structure", "model vs §5 form"),
    ("model_factors_vs_symmetry_split", "model factors vs symmetry split"),
    ("model_polynomial_vs_determinant", "model polynomial vs det"),
    ("linearized_vs_analysed", "model linearisation vs analysed"),
];

/// How well the model's independent outputs agree at one point, as relative distances (roots
/// relative to the largest root, polynomials to their largest coefficient).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointConsistency {
    /// The distances of [`CHECKS`]; the last three, which only the consistent convention has (it
    /// uses the model's own outputs), are `None` for the paper's.
    pub distances: [Option<f64>; 6],
    /// Whether every distance is below [`CONSISTENCY_TOLERANCE`].
    pub consistent: bool,
}

/// Everything the report says about one grid point.
#[derive(Clone, Debug, PartialEq)]
pub struct PointAnalysis {
    /// `b/a`.
    pub b_over_a: f64,
    /// The damping parameter `r` of the grid (the coefficient `r` is the model's value).
    pub r: f64,
    /// The parameters.
    pub parameters: Satellite,
    /// The convention's linear system.
    pub system: ConventionSystem,
    /// The roots of the symmetric factor.
    pub symmetric_roots: Vec<Complex<f64>>,
    /// The roots of the antisymmetric factor.
    pub antisymmetric_roots: Vec<Complex<f64>>,
    /// The modes, symmetric first.
    pub modes: Vec<ModalQuantities>,
    /// The steady response to orbit ellipticity.
    pub response: Option<Response>,
    /// Cross-checks.
    pub consistency: PointConsistency,
}

/// The convention's system for the Table I parameters at `(b/a, r)`.
///
/// # Errors
///
/// As [`ConventionSystem::new`].
pub fn table_i_system<M: Model>(b_over_a: f64, r: f64, convention: Convention) -> Result<ConventionSystem> {
    ConventionSystem::new(&with_parameters_of::<M, _>(&table_i(b_over_a, r))?, convention)
}

/// The full analysis of the Table I point `(b/a, r)`.
///
/// # Errors
///
/// When the coefficients are not named `i, i1, i2, i3, i4, r` in order, or a numeric step fails.
pub fn analyse_point<M: Model>(b_over_a: f64, r: f64, convention: Convention) -> Result<PointAnalysis> {
    let parameters = table_i(b_over_a, r);
    let model = with_parameters_of::<M, _>(&parameters)?;
    let system = ConventionSystem::new(&model, convention)?;
    let symmetric_roots = system.symmetric_roots()?;
    let antisymmetric_roots = system.antisymmetric_roots()?;
    let modes = system.modes()?;
    let response = system.response()?;
    let roots: Vec<Complex<f64>> = symmetric_roots.iter().chain(&antisymmetric_roots).copied().collect();

    let product = polynomial_product(&system.factors.0, &system.factors.1);
    let determinant: Vec<f64> =
        second_order_characteristic_polynomial::<3, 6>(&system.mass, &system.damping, &system.stiffness)
            .context("det(Mλ² + Cλ + K)")?
            .into_iter()
            .rev()
            .collect();
    let state_eigenvalues =
        eigenvalues(&second_order_state_matrix::<3, 6>(&system.mass, &system.damping, &system.stiffness)?)?;

    let (model_mass, model_damping, model_stiffness) = analysed_matrices(&model)?;
    let model_coefficients = coefficient_values(&model)?;
    let (form_mass, form_damping, form_stiffness) = section5_matrices(&model_coefficients);
    let (model_cos, model_sin) = forcing(&model)?;
    let [i, i1, ..] = model_coefficients;
    let form_sin = 2.0 * Vector3::new(i, i1, i1);
    let scale = model_mass.amax().max(model_stiffness.amax()).max(model_sin.amax());
    let structure = [
        (model_mass - form_mass).amax(),
        (model_damping - form_damping).amax(),
        (model_stiffness - form_stiffness).amax(),
        model_cos.amax(),
        (model_sin - form_sin).amax(),
    ]
    .into_iter()
    .fold(0.0_f64, f64::max)
        / scale;

    let model_checks = match convention {
        Convention::Consistent => {
            let (split_symmetric, split_antisymmetric) =
                symmetry_factors(&model_mass, &model_damping, &model_stiffness)?;
            let (model_symmetric, model_antisymmetric) = characteristic_factors(&model)?;
            let split = coefficient_distance(&monic(&model_symmetric), &monic(&split_symmetric))
                .max(coefficient_distance(&monic(&model_antisymmetric), &monic(&split_antisymmetric)));
            let polynomial: Vec<f64> =
                model.kind().analysis().unwrap_or_default().characteristic_polynomial.iter().map(|c| c.value).collect();
            let linearized = analysed_time_eigenvalues(&model)?;
            [split, coefficient_distance(&polynomial, &determinant), root_distance(&linearized, &roots)].map(Some)
        }
        Convention::Paper => [None; 3],
    };
    let [split, polynomial, linearized] = model_checks;
    let distances = [
        Some(coefficient_distance(&product, &determinant)),
        Some(root_distance(&roots, &state_eigenvalues)),
        Some(structure),
        split,
        polynomial,
        linearized,
    ];
    let consistent = distances.iter().flatten().all(|&distance| distance < CONSISTENCY_TOLERANCE);

    Ok(PointAnalysis {
        b_over_a,
        r,
        parameters,
        system,
        symmetric_roots,
        antisymmetric_roots,
        modes,
        response,
        consistency: PointConsistency { distances, consistent },
    })
}
