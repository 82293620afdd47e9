//! What generated code calls, versioned with the generator: nothing else may rely on it.

use nalgebra::{Complex, DVector, SMatrix, SVector};

use crate::linear::{by_state, check_finite, split_state, state_jacobians, SymmetricSolver};
use crate::model::Analysis;
use crate::traits::Mechanical;
use crate::traits::ResidualJacobians;
use crate::Error;

pub use crate::model::named;
pub use crate::simulation::{simulate_constrained_model, simulate_mechanical};

/// The right-hand side `ẋ = (q̇, M⁻¹ f)` of a [`Mechanical`] system with state `x = (q, q̇)`.
///
/// Generated [`crate::traits::StateSpace`] impls call this ([`impl_model!`]); `NX` must be `2 NQ`.
///
/// # Errors
///
/// [`Error::InvalidArgument`] if `NX ≠ 2 NQ`; [`Error::NonFinite`] if `t`, `x` or `u`, or the
/// accelerations, are NaN or infinite; and any error of [`Mechanical::accelerations`] (a singular
/// mass matrix, say).
pub fn second_order_rhs<const NQ: usize, const NX: usize, const NU: usize>(
    model: &impl Mechanical<NQ, NU>,
    t: f64,
    x: &SVector<f64, NX>,
    u: &SVector<f64, NU>,
) -> Result<SVector<f64, NX>, Error> {
    let (q, q_dot) = split_state::<NQ, NX, NU>(t, x, u)?;
    let q_ddot = model.accelerations(t, &q, &q_dot, u)?;
    // `accelerations` may be implemented by hand, so its result is checked too.
    check_finite(q_ddot.iter(), "the accelerations")?;
    let mut x_dot = SVector::<f64, NX>::zeros();
    x_dot.fixed_rows_mut::<NQ>(0).copy_from(&q_dot);
    x_dot.fixed_rows_mut::<NQ>(NQ).copy_from(&q_ddot);
    Ok(x_dot)
}
/// The Jacobians `(∂ẋ/∂x, ∂ẋ/∂u)` of [`second_order_rhs`], exact: with `q̈` solved from
/// `r = M q̈ − f = 0`, `∂q̈/∂x = −M⁻¹ ∂r/∂x` and `∂q̈/∂u = −M⁻¹ ∂r/∂u`, the generated
/// `residual` Jacobians evaluated at that `q̈` and solved with the one factorisation of `M`
/// that gave `q̈` (the same solve as [`Mechanical::accelerations`], so `q̈` is `rhs`'s).
///
/// # Errors
///
/// As [`second_order_rhs`], and [`Error::NonFinite`] where a Jacobian is NaN or infinite.
pub fn second_order_jacobians<const NQ: usize, const NX: usize, const NU: usize>(
    model: &impl Mechanical<NQ, NU>,
    t: f64,
    x: &SVector<f64, NX>,
    u: &SVector<f64, NU>,
    residual: impl FnOnce(&SVector<f64, NQ>, &SVector<f64, NQ>, &SVector<f64, NQ>) -> ResidualJacobians<NQ, NU>,
) -> Result<(SMatrix<f64, NX, NX>, SMatrix<f64, NX, NU>), Error> {
    let (q, q_dot) = split_state::<NQ, NX, NU>(t, x, u)?;
    let (mass_matrix, forcing) = model.mass_matrix_and_forcing(t, &q, &q_dot, u);
    check_finite(forcing.iter(), "the forcing")?;
    let solver = SymmetricSolver::new(&mass_matrix)?;
    let q_ddot = solver.solve(&forcing)?;
    let (by_coordinates, by_rates, by_inputs) = residual(&q, &q_dot, &q_ddot);
    let accelerations_by_state = -solver.solve(&by_state::<NQ, NX>(&by_coordinates, &by_rates))?;
    let accelerations_by_inputs = -solver.solve(&by_inputs)?;
    state_jacobians(&accelerations_by_state, &accelerations_by_inputs)
}

/// The Jacobians `(∂ẋ/∂x, ∂ẋ/∂u)` of a partially linearised model's right-hand side, whose
/// accelerations are [`crate::linear::first_order_accelerations`]: `a₀ = M₀⁻¹f₀` and
/// `M₀ q̈ = f₀ + f₁ − M₁ a₀`, so with `r₀ = M₀ q̈ − f₀` and `r₁ = M₁ q̈ − f₁`,
/// `∂a₀/∂x = −M₀⁻¹ ∂r₀/∂x` at `a₀` and `∂q̈/∂x = −M₀⁻¹ (∂r₀/∂x at q̈ + ∂r₁/∂x at a₀ + M₁ ∂a₀/∂x)`,
/// all solved with one factorisation of `M₀`. `parts` are the generated `(M₀, M₁, f₀, f₁)` and
/// `residuals` the Jacobians of `(r₀, r₁)` at given accelerations.
///
/// # Errors
///
/// As [`second_order_rhs`], and [`Error::NonFinite`] where a Jacobian is NaN or infinite.
#[allow(clippy::type_complexity)]
pub fn first_order_jacobians<const NQ: usize, const NX: usize, const NU: usize>(
    t: f64,
    x: &SVector<f64, NX>,
    u: &SVector<f64, NU>,
    parts: impl FnOnce(
        &SVector<f64, NQ>,
        &SVector<f64, NQ>,
    ) -> (SMatrix<f64, NQ, NQ>, SMatrix<f64, NQ, NQ>, SVector<f64, NQ>, SVector<f64, NQ>),
    residuals: impl Fn(
        &SVector<f64, NQ>,
        &SVector<f64, NQ>,
        &SVector<f64, NQ>,
    ) -> (ResidualJacobians<NQ, NU>, ResidualJacobians<NQ, NU>),
) -> Result<(SMatrix<f64, NX, NX>, SMatrix<f64, NX, NU>), Error> {
    let (q, q_dot) = split_state::<NQ, NX, NU>(t, x, u)?;
    let (mass_zeroth, mass_first, forcing_zeroth, forcing_first) = parts(&q, &q_dot);
    check_finite(mass_first.iter(), "the first-order mass matrix")?;
    let solver = SymmetricSolver::new(&mass_zeroth)?;
    // As `first_order_accelerations` computes them, solve for solve.
    let zeroth = solver.solve(&forcing_zeroth)?;
    let q_ddot = zeroth + solver.solve(&(forcing_first - mass_first * zeroth))?;
    let ((zeroth_q, zeroth_v, zeroth_u), (first_q, first_v, first_u)) = residuals(&q, &q_dot, &zeroth);
    let zeroth_by_state = -solver.solve(&by_state::<NQ, NX>(&zeroth_q, &zeroth_v))?;
    let zeroth_by_inputs = -solver.solve(&zeroth_u)?;
    let ((at_q, at_v, at_u), _) = residuals(&q, &q_dot, &q_ddot);
    let by_state_rhs = by_state::<NQ, NX>(&(at_q + first_q), &(at_v + first_v)) + mass_first * zeroth_by_state;
    let by_inputs_rhs = at_u + first_u + mass_first * zeroth_by_inputs;
    state_jacobians(&-solver.solve(&by_state_rhs)?, &-solver.solve(&by_inputs_rhs)?)
}

/// `(q, q̇)` as one state and `u`, run-time sized: what generated [`crate::model::Model::operating_state`]s
/// return.
pub fn state_and_inputs<const NQ: usize, const NU: usize>(
    (q, q_dot, u): (SVector<f64, NQ>, SVector<f64, NQ>, SVector<f64, NU>),
) -> (Vec<f64>, Vec<f64>) {
    (q.iter().chain(q_dot.iter()).copied().collect(), u.iter().copied().collect())
}

/// The steady response of an analysed system over `NQ` coordinates to its forcing per unit small
/// parameter, `cos ν` and `sin ν` of the model's own variable ν (time, or the independent
/// variable), whose frequency in the analysed time is [`Analysis::time_scale`], through
/// [`crate::response::harmonic_response_to_cos_sin`]. `None` without a forcing or an analysed
/// system.
pub fn small_parameter_response<const NQ: usize>(analysis: &Analysis) -> Option<Result<Vec<Complex<f64>>, Error>> {
    let (cosine, sine) = analysis.small_parameter_forcing.as_ref()?;
    let system = analysis.analysed.as_ref()?;
    let response = || {
        let (mass, damping, stiffness) = system.fixed::<NQ>()?;
        if cosine.len() != NQ || sine.len() != NQ {
            return Err(Error::InvalidArgument(format!(
                "the forcing has {} and {} entries for {NQ} coordinates",
                cosine.len(),
                sine.len()
            )));
        }
        let (cosine, sine) = (
            SVector::<f64, NQ>::from_column_slice(cosine.as_slice()),
            SVector::<f64, NQ>::from_column_slice(sine.as_slice()),
        );
        let amplitudes = crate::response::harmonic_response_to_cos_sin(
            &mass,
            &damping,
            &stiffness,
            &cosine,
            &sine,
            analysis.time_scale,
        )?;
        Ok(amplitudes.iter().copied().collect())
    };
    Some(response())
}

/// A fixed-size vector as a run-time-sized one.
pub fn dynamic_vector<const N: usize>(vector: &SVector<f64, N>) -> DVector<f64> {
    DVector::from_column_slice(vector.as_slice())
}

/// The error for a parameter list of the wrong length.
pub fn parameter_count_error(model: &str, expected: usize, given: usize) -> Error {
    Error::InvalidArgument(format!("`{model}` has {expected} parameters, not {given}"))
}

/// Implements the glue between a generated model's mathematics and the runtime: [`StateSpace`]
/// over [`second_order_rhs`], [`crate::model::Model`] with its kind, and (for models with generalized speeds)
/// [`crate::traits::SpeedState`]. Generated files hold the mathematics (the impls of
/// [`Mechanical`], [`crate::traits::Linearized`], [`crate::traits::PeriodicLinearized`] or
/// [`crate::traits::Constrained`], and the analysis's constants and functions) and invoke this
/// once, so that a new runtime capability changes this macro rather than every generated file.
///
/// ```text
/// impl_model! {
///     super::DoublePendulum { m1, m2, l1, l2, g },
///     name = "DoublePendulum", nq = 2, nx = 4, nu = 0,
///     kind = linearized [unknowns, groups, coefficients, time_scale, analysed,
///                        reduced, characteristic_polynomial, characteristic_factors(0, 1), small_parameter],
///     residual = plain,
///     speeds = 18,
/// }
/// ```
///
/// `kind` is `linearized [analysis items]`, `constrained(nc)`, `periodic` or `nonlinear`; each
/// listed analysis item names the inherent items the generated file has for it. `residual` says
/// which Jacobians of the residual the file has for [`StateSpace`]'s `jacobians`: `plain`
/// (`residual_jacobians`, of `M q̈ − f`) or `first_order` (`first_order_residual_jacobians`, of
/// a partially linearised model's two parts, with `first_order_parts`).
#[macro_export]
#[doc(hidden)]
macro_rules! __impl_model {
    (
        $ty:path { $($field:ident),* $(,)? },
        name = $name:literal, nq = $nq:literal, nx = $nx:literal, nu = $nu:literal,
        kind = $kind:ident $(($nc:literal))? $([$($item:ident $(($($index:tt),*))?),* $(,)?])?,
        residual = $residual:ident
        $(, speeds = $ny:literal)? $(,)?
    ) => {
        impl $crate::traits::StateSpace<$nx, $nu> for $ty {
            fn rhs(
                &self,
                t: f64,
                x: &$crate::nalgebra::SVector<f64, $nx>,
                u: &$crate::nalgebra::SVector<f64, $nu>,
            ) -> ::core::result::Result<$crate::nalgebra::SVector<f64, $nx>, $crate::Error> {
                $crate::__private::second_order_rhs(self, t, x, u)
            }
            fn jacobians(
                &self,
                t: f64,
                x: &$crate::nalgebra::SVector<f64, $nx>,
                u: &$crate::nalgebra::SVector<f64, $nu>,
            ) -> ::core::result::Result<
                ($crate::nalgebra::SMatrix<f64, $nx, $nx>, $crate::nalgebra::SMatrix<f64, $nx, $nu>),
                $crate::Error,
            > {
                $crate::__impl_model!(@jacobians $kind $(($nc))?, $residual, self, t, x, u, $nq, $nx, $nu)
            }
        }
        impl $crate::model::Model for $ty {
            fn model_name() -> &'static str {
                $name
            }
            fn fingerprint() -> &'static str {
                Self::FINGERPRINT
            }
            fn coordinate_names() -> &'static [&'static str] {
                &Self::COORDINATES
            }
            fn parameter_names() -> &'static [&'static str] {
                &Self::PARAMETERS
            }
            fn input_names() -> &'static [&'static str] {
                &Self::INPUTS
            }
            fn output_names() -> &'static [&'static str] {
                <Self as $crate::traits::Mechanical<$nq, $nu>>::OUTPUTS
            }
            fn multiplier_names() -> &'static [&'static str] {
                $crate::__impl_model!(@multiplier_names $kind $(($nc))?, $nq, $nu)
            }
            fn parameter_values(&self) -> ::std::vec::Vec<f64> {
                ::std::vec![$(self.$field),*]
            }
            fn from_parameter_values(values: &[f64]) -> ::core::result::Result<Self, $crate::Error> {
                if values.len() != Self::PARAMETERS.len() {
                    return ::core::result::Result::Err($crate::__private::parameter_count_error(
                        $name,
                        Self::PARAMETERS.len(),
                        values.len(),
                    ));
                }
                let mut values = values.iter().copied();
                ::core::result::Result::Ok(Self { $($field: values.next().unwrap_or_default()),* })
            }
            fn kind(&self) -> $crate::model::ModelKind<'_> {
                $crate::__impl_model!(@kind $kind self)
            }
            fn simulate(
                &self,
                request: &$crate::integrate::SimulationRequest,
                progress: &mut dyn ::core::ops::FnMut(f64),
            ) -> ::core::result::Result<$crate::integrate::Simulation, $crate::Error> {
                $crate::__impl_model!(@simulate $kind $(($nc))?, self, request, progress, $nq, $nx, $nu)
            }
        }
        impl $crate::evaluate::Evaluate for $ty {
            fn state_derivative_into(&self, t: f64, x: &[f64], u: &[f64], rate: &mut [f64]) -> ::core::result::Result<(), $crate::Error> {
                $crate::evaluate::state_derivative_into::<$nx, $nu, Self>(self, t, x, u, rate)
            }
            fn state_jacobians(
                &self,
                t: f64,
                x: &[f64],
                u: &[f64],
            ) -> ::core::result::Result<($crate::nalgebra::DMatrix<f64>, $crate::nalgebra::DMatrix<f64>), $crate::Error> {
                $crate::evaluate::state_jacobians::<$nx, $nu, Self>(self, t, x, u)
            }
            fn mass_matrix_at(&self, t: f64, q: &[f64], u: &[f64]) -> ::core::result::Result<$crate::nalgebra::DMatrix<f64>, $crate::Error> {
                $crate::evaluate::mass_matrix::<$nq, $nu, Self>(self, t, q, u)
            }
            fn observe(&self, t: f64, x: &[f64], u: &[f64]) -> ::core::result::Result<$crate::evaluate::Observation, $crate::Error> {
                $crate::__impl_model!(@observe $kind $(($nc))?, self, t, x, u, $nq, $nu)
            }
            $crate::__impl_model!(@reduction $kind $(($nc))?, $nq, $nu);
        }
        $crate::__impl_model!(@kind_impl $kind $(($nc))? $([$($item $(($($index),*))?),*])?, $ty, $nq, $nx, $nu);
        $(
            impl $crate::traits::SpeedState<$ny, $nu> for $ty {
                fn speed_state_names() -> &'static [&'static str] {
                    &Self::SPEED_STATE
                }
                fn speed_state_rhs(
                    &self,
                    t: f64,
                    y: &$crate::nalgebra::SVector<f64, $ny>,
                    u: &$crate::nalgebra::SVector<f64, $nu>,
                ) -> ::core::result::Result<$crate::nalgebra::SVector<f64, $ny>, $crate::Error> {
                    <$ty>::speed_state_rhs(self, t, y, u)
                }
            }
        )?
    };

    (@jacobians constrained($nc:literal), plain, $model:ident, $t:ident, $x:ident, $u:ident, $nq:literal, $nx:literal, $nu:literal) => {
        $crate::constrained::constrained_state_jacobians::<$nq, $nc, $nu, $nx, Self>($model, $t, $x, $u, |q, q_dot, q_ddot| {
            Self::residual_jacobians($model, $t, q, q_dot, $u, q_ddot)
        })
    };
    (@jacobians $kind:ident, plain, $model:ident, $t:ident, $x:ident, $u:ident, $nq:literal, $nx:literal, $nu:literal) => {
        $crate::__private::second_order_jacobians::<$nq, $nx, $nu>($model, $t, $x, $u, |q, q_dot, q_ddot| {
            Self::residual_jacobians($model, $t, q, q_dot, $u, q_ddot)
        })
    };
    (@jacobians $kind:ident, first_order, $model:ident, $t:ident, $x:ident, $u:ident, $nq:literal, $nx:literal, $nu:literal) => {
        $crate::__private::first_order_jacobians::<$nq, $nx, $nu>(
            $t,
            $x,
            $u,
            |q, q_dot| Self::first_order_parts($model, $t, q, q_dot, $u),
            |q, q_dot, q_ddot| Self::first_order_residual_jacobians($model, $t, q, q_dot, $u, q_ddot),
        )
    };

    (@reduction constrained($nc:literal), $nq:literal, $nu:literal) => {
        fn partition_at(&self, t: f64, x: &[f64]) -> ::core::option::Option<::core::result::Result<$crate::constrained::Partition, $crate::Error>> {
            $crate::evaluate::partition_at::<$nq, $nc, $nu, Self>(self, t, x)
        }
        fn consistent_state(&self, t: f64, x: &[f64], partition: &$crate::constrained::Partition) -> ::core::result::Result<::std::vec::Vec<f64>, $crate::Error> {
            $crate::evaluate::consistent_state::<$nq, $nc, $nu, Self>(self, t, x, partition)
        }
    };
    (@reduction $kind:ident, $nq:literal, $nu:literal) => {};
    (@multiplier_names constrained($nc:literal), $nq:literal, $nu:literal) => { &<Self as $crate::traits::Constrained<$nq, $nc, $nu>>::CONSTRAINTS };
    (@multiplier_names $kind:ident, $nq:literal, $nu:literal) => { &[] };
    (@observe constrained($nc:literal), $model:ident, $t:ident, $x:ident, $u:ident, $nq:literal, $nu:literal) => {
        $crate::evaluate::observe_constrained::<$nq, $nc, $nu, Self>($model, $t, $x, $u)
    };
    (@observe $kind:ident, $model:ident, $t:ident, $x:ident, $u:ident, $nq:literal, $nu:literal) => {
        $crate::evaluate::observe::<$nq, $nu, Self>($model, $t, $x, $u)
    };

    (@kind linearized $model:ident) => { $crate::model::ModelKind::Linearized($model) };
    (@kind constrained $model:ident) => { $crate::model::ModelKind::Constrained($model) };
    (@kind periodic $model:ident) => { $crate::model::ModelKind::Periodic($model) };
    (@kind nonlinear $model:ident) => { $crate::model::ModelKind::WithoutOperatingPoint };

    (@simulate constrained($nc:literal), $model:ident, $request:ident, $progress:ident, $nq:literal, $nx:literal, $nu:literal) => {
        $crate::__private::simulate_constrained_model::<$nq, $nc, $nu, $nx, Self>($model, $request, $progress)
    };
    (@simulate $kind:ident, $model:ident, $request:ident, $progress:ident, $nq:literal, $nx:literal, $nu:literal) => {
        $crate::__private::simulate_mechanical::<$nq, $nx, $nu, Self>($model, $request, $progress)
    };

    (@kind_impl linearized $([$($item:ident $(($($index:tt),*))?),*])?, $ty:path, $nq:literal, $nx:literal, $nu:literal) => {
        impl $crate::model::LinearizedModel for $ty {
            fn linear_system(&self) -> ::core::result::Result<$crate::model::LinearSystem, $crate::Error> {
                $crate::model::LinearSystem::of::<$nq, $nx, $nu, Self>(self)
            }
            fn operating_state(&self) -> (::std::vec::Vec<f64>, ::std::vec::Vec<f64>) {
                $crate::__private::state_and_inputs(
                    <Self as $crate::traits::Linearized<$nq, $nx, $nu>>::operating_point(self),
                )
            }
            #[allow(unused_mut)]
            fn analysis(&self) -> $crate::model::Analysis {
                let mut analysis = $crate::model::Analysis::default();
                $($($crate::__impl_model!(@analysis $item $(($($index),*))?, self, analysis);)*)?
                analysis.small_parameter_response = $crate::__private::small_parameter_response::<$nq>(&analysis);
                analysis
            }
        }
    };
    (@kind_impl constrained($nc:literal), $ty:path, $nq:literal, $nx:literal, $nu:literal) => {
        impl $crate::model::ConstrainedModel for $ty {
            fn linear_system(&self) -> ::core::result::Result<$crate::model::LinearSystem, $crate::Error> {
                $crate::model::LinearSystem::of_constrained::<$nq, $nc, $nu, Self>(self)
            }
            fn operating_state(&self) -> ::core::option::Option<(::std::vec::Vec<f64>, ::std::vec::Vec<f64>)> {
                <Self as $crate::traits::Constrained<$nq, $nc, $nu>>::constrained_operating_point(self)
                    .map($crate::__private::state_and_inputs)
            }
        }
    };
    (@kind_impl periodic, $ty:path, $nq:literal, $nx:literal, $nu:literal) => {
        impl $crate::model::PeriodicModel for $ty {
            fn floquet(&self) -> ::core::result::Result<$crate::floquet::Floquet, $crate::Error> {
                $crate::floquet::floquet_of::<$nq, $nx, $nu>(self, &$crate::floquet::floquet_tolerances())
            }
            fn operating_state(&self) -> (::std::vec::Vec<f64>, ::std::vec::Vec<f64>) {
                $crate::__private::state_and_inputs(
                    <Self as $crate::traits::PeriodicLinearized<$nq, $nx, $nu>>::operating_point(self),
                )
            }
        }
    };
    (@kind_impl nonlinear, $ty:path, $nq:literal, $nx:literal, $nu:literal) => {};

    (@analysis unknowns, $model:ident, $analysis:ident) => {
        $analysis.unknowns = $crate::__private::named(&Self::UNKNOWNS, &Self::UNKNOWN_EXPRESSIONS, &Self::unknowns($model));
    };
    (@analysis groups, $model:ident, $analysis:ident) => {
        $analysis.groups = $crate::__private::named(&Self::GROUPS, &Self::GROUP_EXPRESSIONS, &Self::groups($model));
    };
    (@analysis coefficients, $model:ident, $analysis:ident) => {
        $analysis.coefficients =
            $crate::__private::named(&Self::COEFFICIENTS, &Self::COEFFICIENT_EXPRESSIONS, &Self::coefficients($model));
    };
    (@analysis time_scale, $model:ident, $analysis:ident) => {
        $analysis.time_scale = Self::time_scale($model);
    };
    (@analysis analysed, $model:ident, $analysis:ident) => {
        $analysis.analysed = ::core::option::Option::Some($crate::model::SecondOrderSystem::new(
            &Self::COORDINATES,
            Self::analysed_linear($model),
        ));
    };
    (@analysis reduced, $model:ident, $analysis:ident) => {
        $analysis.reduced = ::core::option::Option::Some($crate::model::SecondOrderSystem::new(
            &Self::REDUCED_COORDINATES,
            Self::reduced_linear($model),
        ));
    };
    (@analysis characteristic_polynomial, $model:ident, $analysis:ident) => {
        $analysis.characteristic_polynomial = $crate::__private::named(
            &Self::CHARACTERISTIC_POWERS,
            &Self::CHARACTERISTIC_POLYNOMIAL,
            &Self::characteristic_polynomial($model),
        );
    };
    (@analysis characteristic_factors($($index:tt),*), $model:ident, $analysis:ident) => {
        let factors = Self::characteristic_factors($model);
        $analysis.characteristic_factors = ::std::vec![$(factors.$index.to_vec()),*];
    };
    (@analysis small_parameter, $model:ident, $analysis:ident) => {
        let (cosine, sine) = Self::small_parameter_forcing($model);
        $analysis.small_parameter_forcing = ::core::option::Option::Some((
            $crate::__private::dynamic_vector(&cosine),
            $crate::__private::dynamic_vector(&sine),
        ));
    };
}

pub use crate::__impl_model as impl_model;
