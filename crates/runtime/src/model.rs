//! The run-time-sized face of a generated model: its names, its parameters by name, and what it
//! offers of the linear analysis, so that general studies (sweeps, mode tables, charts) apply to
//! any model without an adapter written per model.

use nalgebra::{Complex, DMatrix, DVector, SMatrix};

use crate::modal::{modes_from_eigenvalues, Mode};
use crate::traits::Linearized;
use crate::Error;

/// A generated model, seen through run-time-sized values. `cargo lagrange generate` implements
/// it for every model; the provided methods look parameters up by name.
///
/// The fixed-size traits ([`crate::traits::Mechanical`], [`Linearized`], …) stay the fast path;
/// this one is for studies and tools that handle many models alike. What a model offers beyond
/// its names, parameters and simulation depends on its kind: [`Model::kind`].
///
/// ```
/// use lagrange_runtime::model::{Model, ModelKind};
///
/// /// What a study can say about any model.
/// fn describe<M: Model>(model: &M) -> String {
///     match model.kind() {
///         ModelKind::Linearized(linear) => match linear.linear_system() {
///             Ok(system) => format!("{} states about its operating point", system.state_matrix.nrows()),
///             Err(error) => format!("no linearisation: {error}"),
///         },
///         ModelKind::Constrained(_) => "constrained: linearised in its independent coordinates".into(),
///         ModelKind::Periodic(_) => "periodic coefficients: a Floquet analysis".into(),
///         ModelKind::WithoutOperatingPoint => "simulation only".into(),
///     }
/// }
/// ```
pub trait Model: Sized + Clone + Send + Sync {
    /// The model's name, as declared (`SimplePendulum`).
    fn model_name() -> &'static str;
    /// The fingerprint of the model text its code was generated from (the generated file's
    /// `FINGERPRINT`); empty for a model implemented by hand.
    fn fingerprint() -> &'static str {
        ""
    }
    /// The generalized coordinates, in state order.
    fn coordinate_names() -> &'static [&'static str];
    /// The parameters, in declaration order (the struct's fields).
    fn parameter_names() -> &'static [&'static str];
    /// The inputs, in order.
    fn input_names() -> &'static [&'static str];
    /// The outputs (the model's `outputs { … }` section), in order: the columns a simulation
    /// records as [`crate::integrate::Simulation::outputs`]. None by default.
    fn output_names() -> &'static [&'static str] {
        &[]
    }
    /// A constrained model's multipliers (its constraints' names), in order: the columns a
    /// simulation records as [`crate::integrate::Simulation::multipliers`]. None by default.
    fn multiplier_names() -> &'static [&'static str] {
        &[]
    }
    /// The parameters' values, in the order of [`Model::parameter_names`].
    fn parameter_values(&self) -> Vec<f64>;
    /// The model with these parameter values, in the order of [`Model::parameter_names`].
    ///
    /// # Errors
    ///
    /// [`Error::InvalidArgument`] if there are not as many values as parameters.
    fn from_parameter_values(values: &[f64]) -> Result<Self, Error>;

    /// What kind of model this is, with what that kind offers: the linearisation and the
    /// derivation's analysis of a model with a constant operating point, the run-time
    /// linearisation of a constrained one, the Floquet analysis of one with periodic
    /// coefficients, or nothing beyond simulation for one declared without an operating point.
    fn kind(&self) -> ModelKind<'_>;

    /// A simulation of the nonlinear equations of motion, calling `progress(t)` after every
    /// accepted step: from the request's state under its constant inputs, recorded on its grid.
    /// A constrained model starts from the requested state made consistent with its constraints
    /// (the independent coordinates and rates kept) and is projected back onto them at every
    /// recorded time.
    ///
    /// # Errors
    ///
    /// [`Error::InvalidArgument`] for a state or inputs of the wrong length or a bad grid,
    /// [`Error::NonFinite`] for a state or input that is NaN or infinite, a configuration the
    /// constraints cannot close, and the integration's errors ([`crate::integrate::integrate`]).
    fn simulate(
        &self,
        request: &crate::integrate::SimulationRequest,
        progress: &mut dyn FnMut(f64),
    ) -> Result<crate::integrate::Simulation, Error>;

    /// The value of the parameter `name`.
    ///
    /// # Errors
    ///
    /// [`Error::UnknownName`] if the model has no such parameter.
    fn parameter(&self, name: &str) -> Result<f64, Error> {
        let index = parameter_index::<Self>(name)?;
        Ok(self.parameter_values()[index])
    }

    /// Sets the parameter `name` to `value`.
    ///
    /// # Errors
    ///
    /// [`Error::UnknownName`] if the model has no such parameter.
    fn set_parameter(&mut self, name: &str, value: f64) -> Result<(), Error> {
        let index = parameter_index::<Self>(name)?;
        let mut values = self.parameter_values();
        values[index] = value;
        *self = Self::from_parameter_values(&values)?;
        Ok(())
    }

    /// The state [`Model::simulate`] integrates: the coordinates, then their rates
    /// (`theta.dot()`).
    fn state_names() -> Vec<String> {
        let coordinates = Self::coordinate_names();
        let rates = coordinates.iter().map(|name| format!("{name}.dot()"));
        coordinates.iter().map(|name| name.to_string()).chain(rates).collect()
    }

    /// The linearisation about the operating point, as run-time-sized matrices: a
    /// [`ModelKind::Linearized`] model's, or a [`ModelKind::Constrained`] one's about its
    /// declared point.
    ///
    /// # Errors
    ///
    /// [`Error::NotLinearized`] for a model of another kind (periodic coefficients, or no
    /// operating point), and the errors of evaluating the linearisation.
    fn linear_system(&self) -> Result<LinearSystem, Error> {
        match self.kind() {
            ModelKind::Linearized(linear) => linear.linear_system(),
            ModelKind::Constrained(constrained) => constrained.linear_system(),
            ModelKind::Periodic(_) => Err(Error::NotLinearized {
                model: Self::model_name(),
                why: "it has periodic coefficients: its stability is a Floquet analysis (`ModelKind::Periodic`)",
            }),
            ModelKind::WithoutOperatingPoint => Err(Error::NotLinearized {
                model: Self::model_name(),
                why: "it is declared without an operating point",
            }),
        }
    }

    /// The model's declared operating point as a state in the order of [`Model::state_names`]
    /// (`q₀`, then `q̇₀`), with the inputs there (`u₀`); `None` for a model declared without
    /// one.
    fn operating_state(&self) -> Option<(Vec<f64>, Vec<f64>)> {
        match self.kind() {
            ModelKind::Linearized(linear) => Some(linear.operating_state()),
            ModelKind::Constrained(constrained) => constrained.operating_state(),
            ModelKind::Periodic(periodic) => Some(periodic.operating_state()),
            ModelKind::WithoutOperatingPoint => None,
        }
    }
}

/// What a [`Model`] is, with what its kind offers ([`Model::kind`]).
#[derive(Clone, Copy)]
pub enum ModelKind<'a> {
    /// Unconstrained, linearised about a constant operating point (an equilibrium or a steady
    /// motion): `M₀ δq̈ + C₀ δq̇ + K₀ δq = B₀ δu`, with the derivation's analysis of it.
    Linearized(&'a dyn LinearizedModel),
    /// With holonomic or rolling constraints: linearised at run time, in the independent
    /// coordinates and speeds, about its declared operating point if it has one.
    Constrained(&'a dyn ConstrainedModel),
    /// Linearised with periodic coefficients (a declared `period`): a Floquet analysis.
    Periodic(&'a dyn PeriodicModel),
    /// Declared without an operating point (`operating_point { none }`): simulation only.
    WithoutOperatingPoint,
}

impl ModelKind<'_> {
    /// The derivation's analysis of a [`ModelKind::Linearized`] model; `None` for the other
    /// kinds (`.unwrap_or_default()` gives an empty one).
    pub fn analysis(&self) -> Option<Analysis> {
        match self {
            ModelKind::Linearized(linear) => Some(linear.analysis()),
            _ => None,
        }
    }
}

impl std::fmt::Debug for ModelKind<'_> {
    fn fmt(&self, formatter: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        formatter.write_str(match self {
            ModelKind::Linearized(_) => "Linearized",
            ModelKind::Constrained(_) => "Constrained",
            ModelKind::Periodic(_) => "Periodic",
            ModelKind::WithoutOperatingPoint => "WithoutOperatingPoint",
        })
    }
}

/// What a [`ModelKind::Linearized`] model offers: its linearisation and the derivation's
/// analysis of it.
pub trait LinearizedModel {
    /// `A`, `B` and `(M₀, C₀, K₀, B₀)` about the operating point.
    ///
    /// # Errors
    ///
    /// The errors of [`Linearized::state_matrix`] (a singular `M₀`, non-finite entries).
    fn linear_system(&self) -> Result<LinearSystem, Error>;
    /// The operating point as a state `(q₀, q̇₀)` with its inputs `u₀`.
    fn operating_state(&self) -> (Vec<f64>, Vec<f64>);
    /// The derivation's analysis of the linear equations at these parameters.
    fn analysis(&self) -> Analysis;
}

/// What a [`ModelKind::Constrained`] model offers beyond simulation.
pub trait ConstrainedModel {
    /// The linearisation about the declared operating point ([`LinearSystem::of_constrained`]).
    ///
    /// # Errors
    ///
    /// [`Error::NotLinearized`] without an operating point, and the errors of
    /// [`crate::constrained::linearize_constrained`].
    fn linear_system(&self) -> Result<LinearSystem, Error>;
    /// The declared operating point as a state with its inputs, if it declares one.
    fn operating_state(&self) -> Option<(Vec<f64>, Vec<f64>)>;
}

/// What a [`ModelKind::Periodic`] model offers beyond simulation.
pub trait PeriodicModel {
    /// The Floquet analysis over one period, at the tolerances of
    /// [`crate::floquet::floquet_tolerances`].
    ///
    /// # Errors
    ///
    /// As [`crate::floquet::floquet_of`].
    fn floquet(&self) -> Result<crate::floquet::Floquet, Error>;
    /// The operating point as a state `(q₀, q̇₀)` with its inputs `u₀`.
    fn operating_state(&self) -> (Vec<f64>, Vec<f64>);
}

/// The derivation's analysis of a [`ModelKind::Linearized`] model's linear equations, evaluated
/// at its parameters ([`LinearizedModel::analysis`]): what the model's `nondimensional`,
/// `groups`, `coefficients` and `small_parameter` sections ask for, and what the derivation
/// found (solved unknowns, the characteristic polynomial and its factors, cyclic coordinates).
/// Empty lists and `None` where the model asks for none of it.
#[derive(Clone, Debug, PartialEq)]
pub struct Analysis {
    /// The operating point's unknowns solved from the equations of motion (an equilibrium
    /// cable length, say), by name.
    pub unknowns: Vec<Named>,
    /// The model's named groups (dimensionless parameters) with their definitions.
    pub groups: Vec<Named>,
    /// The model's named coefficients with their derived expressions.
    pub coefficients: Vec<Named>,
    /// The coefficients of the characteristic polynomial the derivation found, ascending in λ,
    /// with their expressions; empty when it found none.
    pub characteristic_polynomial: Vec<Named>,
    /// The factors of the characteristic polynomial over the rationals, when it has more than
    /// one: each factor's coefficients, ascending in λ, lowest degree first (their product is
    /// the polynomial).
    pub characteristic_factors: Vec<Vec<f64>>,
    /// Seconds (model time units) per unit of the analysed time τ; 1 without scales.
    pub time_scale: f64,
    /// The analysed (nondimensional where the model declares scales) second-order system over
    /// all coordinates, in the analysed time.
    pub analysed: Option<SecondOrderSystem>,
    /// The analysed system with the cyclic coordinates eliminated by their first integrals.
    pub reduced: Option<SecondOrderSystem>,
    /// For a model with a `small_parameter` e: the forcing of [`Analysis::analysed`] per unit e,
    /// `(cosine, sine)` in `M q'' + C q' + K q = e (cosine cos ν + sine sin ν)` (ν the
    /// independent variable or time).
    pub small_parameter_forcing: Option<(DVector<f64>, DVector<f64>)>,
    /// For a model with a `small_parameter` e: the steady response of [`Analysis::analysed`] to
    /// that forcing per unit e, the complex amplitude `q̂` of each coordinate in
    /// `q = Re(q̂ e^{iν})`, whose frequency in the analysed time is [`Analysis::time_scale`]
    /// (an error at a resonance).
    pub small_parameter_response: Option<Result<Vec<Complex<f64>>, Error>>,
}

impl Default for Analysis {
    /// Nothing analysed, in the model's own time.
    fn default() -> Analysis {
        Analysis {
            unknowns: Vec::new(),
            groups: Vec::new(),
            coefficients: Vec::new(),
            characteristic_polynomial: Vec::new(),
            characteristic_factors: Vec::new(),
            time_scale: 1.0,
            analysed: None,
            reduced: None,
            small_parameter_forcing: None,
            small_parameter_response: None,
        }
    }
}

/// The position of the parameter `name` in [`Model::parameter_names`].
///
/// # Errors
///
/// [`Error::UnknownName`] listing the model's parameters if it has none of that name.
pub fn parameter_index<M: Model>(name: &str) -> Result<usize, Error> {
    M::parameter_names().iter().position(|&known| known == name).ok_or_else(|| Error::UnknownName {
        kind: "parameter",
        name: name.to_string(),
        model: M::model_name(),
        known: M::parameter_names().to_vec(),
    })
}

/// The model `T` with the parameters of `from`, by name: a hand-written oracle from the generated
/// struct that holds its parameters (and back), or one model from another that shares its names
/// (a three-dimensional model from the planar one's parameters).
///
/// # Errors
///
/// [`Error::UnknownName`] if `from` lacks one of `T`'s parameters.
pub fn with_parameters_of<T: Model, F: Model>(from: &F) -> Result<T, Error> {
    let values: Vec<f64> = T::parameter_names().iter().map(|name| from.parameter(name)).collect::<Result<_, _>>()?;
    T::from_parameter_values(&values)
}

/// The model with the parameters given by name, each of them exactly once (parameters read from
/// a data file).
///
/// # Errors
///
/// [`Error::UnknownName`] for a name the model does not have, [`Error::InvalidArgument`] for a
/// parameter given twice or not given.
pub fn from_named_values<'a, M: Model>(values: impl IntoIterator<Item = (&'a str, f64)>) -> Result<M, Error> {
    let names = M::parameter_names();
    let mut ordered: Vec<Option<f64>> = vec![None; names.len()];
    for (name, value) in values {
        if ordered[parameter_index::<M>(name)?].replace(value).is_some() {
            return Err(Error::InvalidArgument(format!("the parameter `{name}` is given twice")));
        }
    }
    let missing: Vec<&str> =
        names.iter().zip(&ordered).filter(|(_, value)| value.is_none()).map(|(name, _)| *name).collect();
    if !missing.is_empty() {
        return Err(Error::InvalidArgument(format!("no value for the parameter(s) {}", missing.join(", "))));
    }
    M::from_parameter_values(&ordered.into_iter().flatten().collect::<Vec<f64>>())
}

/// A named value with the expression it was derived from (empty when there is none).
#[derive(Clone, Debug, PartialEq)]
pub struct Named {
    /// The name, as the model declares it (`l_eq`, `mu1`, `c3`).
    pub name: &'static str,
    /// Its expression in the model's names, as the derivation wrote it.
    pub expression: &'static str,
    /// Its value.
    pub value: f64,
}

/// Zips names, expressions and values into [`Named`]s (what generated code returns, and oracles written by hand).
pub fn named(names: &[&'static str], expressions: &[&'static str], values: &[f64]) -> Vec<Named> {
    names
        .iter()
        .zip(expressions)
        .zip(values)
        .map(|((&name, &expression), &value)| Named { name, expression, value })
        .collect()
}

/// `M q̈ + C q̇ + K q = 0` over named coordinates (of the analysed or reduced system).
#[derive(Clone, Debug, PartialEq)]
pub struct SecondOrderSystem {
    /// The coordinates, in order.
    pub coordinates: Vec<&'static str>,
    /// `M`.
    pub mass: DMatrix<f64>,
    /// `C`.
    pub damping: DMatrix<f64>,
    /// `K`.
    pub stiffness: DMatrix<f64>,
}

impl SecondOrderSystem {
    /// A system from fixed-size matrices (what generated code returns).
    pub fn new<const N: usize>(
        coordinates: &[&'static str],
        (mass, damping, stiffness): (SMatrix<f64, N, N>, SMatrix<f64, N, N>, SMatrix<f64, N, N>),
    ) -> SecondOrderSystem {
        SecondOrderSystem {
            coordinates: coordinates.to_vec(),
            mass: dynamic(&mass),
            damping: dynamic(&damping),
            stiffness: dynamic(&stiffness),
        }
    }

    /// Its matrices `(M, C, K)` as fixed-size ones, the inverse of [`SecondOrderSystem::new`].
    ///
    /// # Errors
    ///
    /// [`Error::InvalidArgument`] when the system is not over `N` coordinates.
    #[allow(clippy::type_complexity)]
    pub fn fixed<const N: usize>(&self) -> Result<(SMatrix<f64, N, N>, SMatrix<f64, N, N>, SMatrix<f64, N, N>), Error> {
        let n = self.coordinates.len();
        if n != N || [&self.mass, &self.damping, &self.stiffness].iter().any(|m| m.shape() != (N, N)) {
            return Err(Error::InvalidArgument(format!("the system is over {n} coordinates, not {N}")));
        }
        let fixed = |matrix: &DMatrix<f64>| SMatrix::<f64, N, N>::from_fn(|i, j| matrix[(i, j)]);
        Ok((fixed(&self.mass), fixed(&self.damping), fixed(&self.stiffness)))
    }

    /// Its state matrix `[[0, I], [−M⁻¹K, −M⁻¹C]]`.
    ///
    /// # Errors
    ///
    /// [`Error::SingularMatrix`] if `M` is singular, [`Error::NonFinite`] for a non-finite entry.
    pub fn state_matrix(&self) -> Result<DMatrix<f64>, Error> {
        let n = self.coordinates.len();
        let mass_inverse_stiffness = solve_real(&self.mass, &self.stiffness)?;
        let mass_inverse_damping = solve_real(&self.mass, &self.damping)?;
        let mut a = DMatrix::zeros(2 * n, 2 * n);
        for i in 0..n {
            a[(i, n + i)] = 1.0;
            for j in 0..n {
                a[(n + i, j)] = -mass_inverse_stiffness[(i, j)];
                a[(n + i, n + j)] = -mass_inverse_damping[(i, j)];
            }
        }
        Ok(a)
    }
}

fn dynamic<const R: usize, const C: usize>(matrix: &SMatrix<f64, R, C>) -> DMatrix<f64> {
    DMatrix::from_column_slice(R, C, matrix.as_slice())
}

/// A model's linearisation about its operating point, `δẋ = A δx + B δu`, as run-time-sized
/// matrices over named coordinates and inputs: the state is `x = (q, q̇)` of an unconstrained
/// model (with its second-order form `M₀ δq̈ + C₀ δq̇ + K₀ δq = B₀ δu`), or the independent
/// coordinates and speeds of a constrained one. Either way the state starts with
/// [`LinearSystem::coordinates`].
#[derive(Clone, Debug, PartialEq)]
pub struct LinearSystem {
    /// The coordinates of the state's first entries, in order.
    pub coordinates: Vec<&'static str>,
    /// The inputs.
    pub inputs: Vec<&'static str>,
    /// `A`.
    pub state_matrix: DMatrix<f64>,
    /// `B`.
    pub input_matrix: DMatrix<f64>,
    /// `(M₀, C₀, K₀, B₀)` of an unconstrained model, and of a constrained one in its
    /// independent coordinates where the constraints are holonomic (Kane's form,
    /// [`crate::constrained::ConstrainedLinearization::second_order`]).
    pub second_order: Option<SecondOrderForm>,
}

/// Kane's second-order form of a constrained linearisation over the states kept (`rows`, of
/// which the first `coordinates` are coordinates), where it is one: as many speeds kept as
/// coordinates, and the coordinates' rows of `A` exactly `δq̇ = δv` (holonomic constraints, the
/// speeds the coordinates' rates).
fn kept_second_order(
    linear: &crate::constrained::ConstrainedLinearization,
    rows: &[usize],
    coordinates: usize,
) -> Option<SecondOrderForm> {
    let all_coordinates = linear.partition.independent_coordinates.len();
    let (kept_coordinates, kept_speeds) = (&rows[..coordinates], &rows[coordinates..]);
    if kept_coordinates.len() != kept_speeds.len() || kept_speeds.iter().any(|&row| row < all_coordinates) {
        return None;
    }
    let kinematic = kept_coordinates.iter().enumerate().all(|(i, &row)| {
        rows.iter().enumerate().all(|(j, &column)| {
            let expected = if j == coordinates + i { 1.0 } else { 0.0 };
            linear.state_matrix[(row, column)] == expected
        })
    });
    if !kinematic {
        return None;
    }
    let form = linear.second_order();
    let speeds: Vec<usize> = kept_speeds.iter().map(|&row| row - all_coordinates).collect();
    let pick = |matrix: &DMatrix<f64>, rows: &[usize], columns: &[usize]| {
        DMatrix::from_fn(rows.len(), columns.len(), |i, j| matrix[(rows[i], columns[j])])
    };
    let inputs: Vec<usize> = (0..form.input.ncols()).collect();
    Some(SecondOrderForm {
        mass: pick(&form.mass, &speeds, &speeds),
        damping: pick(&form.damping, &speeds, &speeds),
        stiffness: pick(&form.stiffness, &speeds, kept_coordinates),
        input: pick(&form.input, &speeds, &inputs),
    })
}

/// `M₀ δq̈ + C₀ δq̇ + K₀ δq = B₀ δu`.
#[derive(Clone, Debug, PartialEq)]
pub struct SecondOrderForm {
    /// `M₀`.
    pub mass: DMatrix<f64>,
    /// `C₀`.
    pub damping: DMatrix<f64>,
    /// `K₀`.
    pub stiffness: DMatrix<f64>,
    /// `B₀`.
    pub input: DMatrix<f64>,
}

/// Eigenvalues of a [`LinearSystem`] at most this fraction of the largest modulus are zero
/// (rigid-body modes); a genuine mode this much slower than the fastest is beyond what double
/// precision resolves beside it anyway (a defective double root splits by √ε ≈ 1.5e-8).
pub const RIGID_BODY_TOLERANCE: f64 = 1e-7;

/// A mode with its shape: the coordinates' complex amplitudes in the eigenvector.
#[derive(Clone, Debug, PartialEq)]
pub struct ModeShape {
    /// The mode (its eigenvalue, frequencies and damping ratio).
    pub mode: Mode,
    /// The amplitude of each coordinate (in [`LinearSystem::coordinates`] order), scaled so that
    /// the largest is exactly 1: `|shape[i]|` is the relative amplitude of coordinate `i` and
    /// `arg shape[i]` its phase lead over the largest.
    pub shape: Vec<Complex<f64>>,
}

impl LinearSystem {
    /// The linearisation of a model with a constant-coefficient operating point.
    ///
    /// # Errors
    ///
    /// The errors of [`Linearized::state_matrix`] (a singular `M₀`, non-finite entries).
    pub fn of<const NQ: usize, const NX: usize, const NU: usize, S>(model: &S) -> Result<LinearSystem, Error>
    where
        S: Linearized<NQ, NX, NU> + Model,
    {
        let (state_matrix, input_matrix) = crate::linear::state_space::<NQ, NX, NU>(
            &model.linear_mass(),
            &model.linear_damping(),
            &model.linear_stiffness(),
            &model.linear_input(),
        )?;
        Ok(LinearSystem {
            coordinates: S::coordinate_names().to_vec(),
            inputs: S::input_names().to_vec(),
            state_matrix: dynamic(&state_matrix),
            input_matrix: dynamic(&input_matrix),
            second_order: Some(SecondOrderForm {
                mass: dynamic(&model.linear_mass()),
                damping: dynamic(&model.linear_damping()),
                stiffness: dynamic(&model.linear_stiffness()),
                input: dynamic(&model.linear_input()),
            }),
        })
    }

    /// The linearisation of `M q̈ + C q̇ + K q = 0` without inputs (a hand-written oracle's, say),
    /// in the system's own time.
    ///
    /// # Errors
    ///
    /// As [`SecondOrderSystem::state_matrix`].
    pub fn of_second_order(system: SecondOrderSystem) -> Result<LinearSystem, Error> {
        let n = system.coordinates.len();
        Ok(LinearSystem {
            state_matrix: system.state_matrix()?,
            input_matrix: DMatrix::zeros(2 * n, 0),
            second_order: Some(SecondOrderForm {
                mass: system.mass,
                damping: system.damping,
                stiffness: system.stiffness,
                input: DMatrix::zeros(n, 0),
            }),
            coordinates: system.coordinates,
            inputs: Vec::new(),
        })
    }

    /// The linearisation of a constrained model about its declared operating point, in the
    /// independent coordinates and speeds [`crate::constrained::linearize_constrained`] chooses there,
    /// without the states no derivative depends on
    /// ([`crate::constrained::ConstrainedLinearization::essential_state_matrix`]).
    ///
    /// # Errors
    ///
    /// [`Error::NotLinearized`] for a model without an operating point, and the errors of
    /// [`crate::constrained::linearize_constrained`] (a point off the constraints or not steady).
    pub fn of_constrained<const NQ: usize, const NC: usize, const NU: usize, S>(
        model: &S,
    ) -> Result<LinearSystem, Error>
    where
        S: crate::traits::Constrained<NQ, NC, NU> + Model,
    {
        let Some((q, q_dot, u)) = model.constrained_operating_point() else {
            return Err(Error::NotLinearized {
                model: S::model_name(),
                why: "it has constraints and declares no operating point to linearise about",
            });
        };
        let linear = crate::constrained::linearize_constrained(model, 0.0, &q, &q_dot, &u, None)?;
        // Without the states nothing depends on (a rolling disc's contact point and spin
        // angle): each is an exact zero eigenvalue, and a cluster of them would blur the others'
        // real parts (a k-fold zero comes out at about ε^{1/k}).
        let (state_matrix, kept) = linear.essential_state_matrix();
        let rows: Vec<usize> =
            kept.iter().filter_map(|name| linear.state_names.iter().position(|state| state == name)).collect();
        let input_matrix = DMatrix::from_fn(rows.len(), linear.input_matrix.ncols(), |row, column| {
            linear.input_matrix[(rows[row], column)]
        });
        let names = S::coordinate_names();
        let independent: Vec<&'static str> =
            linear.partition.independent_coordinates.iter().filter_map(|&index| names.get(index).copied()).collect();
        let coordinates: Vec<&'static str> =
            kept.iter().filter_map(|state| independent.iter().copied().find(|name| *name == state.as_str())).collect();
        let second_order = kept_second_order(&linear, &rows, coordinates.len());
        Ok(LinearSystem { coordinates, inputs: S::input_names().to_vec(), state_matrix, input_matrix, second_order })
    }

    /// The state's dimension and the number of coordinates at its start, checked: `A` square and
    /// at least as large as the coordinates (the fields are public, so the system may be built
    /// by hand).
    fn shape(&self) -> Result<(usize, usize), Error> {
        let dimension = self.state_matrix.nrows();
        if self.state_matrix.ncols() != dimension || self.coordinates.len() > dimension {
            return Err(Error::InvalidArgument(format!(
                "a {}×{} state matrix for {} coordinates: A must be square and the coordinates its first states",
                dimension,
                self.state_matrix.ncols(),
                self.coordinates.len()
            )));
        }
        Ok((dimension, self.coordinates.len()))
    }

    /// The eigenvalues of `A`, sorted by real part then imaginary part.
    ///
    /// # Errors
    ///
    /// As [`crate::modal::eigenvalues_dynamic`].
    ///
    /// An eigenvalue within [`RIGID_BODY_TOLERANCE`] of the largest modulus is exactly zero: a
    /// rigid-body (cyclic) coordinate's double zero root is defective and comes out of the Schur
    /// iteration split by about √ε of the scale, as a spurious slow oscillation.
    pub fn eigenvalues(&self) -> Result<Vec<Complex<f64>>, Error> {
        self.shape()?;
        let mut values = crate::modal::eigenvalues_dynamic(&self.state_matrix)?;
        let scale = values.iter().map(|value| value.norm()).fold(0.0, f64::max);
        for value in values.iter_mut() {
            if value.norm() <= RIGID_BODY_TOLERANCE * scale {
                *value = Complex::new(0.0, 0.0);
            }
        }
        Ok(values)
    }

    /// The modes of `A`, sorted by natural frequency, each with its shape over the coordinates.
    ///
    /// The shape is the null vector of `A − λI` (the right singular vector of its smallest
    /// singular value), whose first `NQ` entries are the coordinates' amplitudes; for a
    /// repeated eigenvalue it is one vector of its eigenspace.
    ///
    /// # Errors
    ///
    /// As [`crate::modal::modal_analysis_dynamic`], and [`Error::NoConvergence`] if the singular value
    /// decomposition fails.
    pub fn modes(&self) -> Result<Vec<ModeShape>, Error> {
        self.modes_of(&self.eigenvalues()?)
    }

    /// [`LinearSystem::modes`] from eigenvalues already computed by
    /// [`LinearSystem::eigenvalues`], so that a caller needing both decomposes `A` once.
    ///
    /// # Errors
    ///
    /// As [`LinearSystem::modes`].
    pub fn modes_of(&self, eigenvalues: &[Complex<f64>]) -> Result<Vec<ModeShape>, Error> {
        let (dimension, n) = self.shape()?;
        modes_from_eigenvalues(eigenvalues)?
            .into_iter()
            .map(|mode| {
                let shifted = DMatrix::from_fn(dimension, dimension, |row, column| {
                    let entry = Complex::new(self.state_matrix[(row, column)], 0.0);
                    if row == column {
                        entry - mode.eigenvalue
                    } else {
                        entry
                    }
                });
                let svd = shifted.try_svd(false, true, f64::EPSILON, 0).ok_or(Error::NoConvergence)?;
                let v_t = svd.v_t.ok_or(Error::NoConvergence)?;
                let smallest = svd
                    .singular_values
                    .iter()
                    .enumerate()
                    .min_by(|left, right| left.1.total_cmp(right.1))
                    .map(|(index, _)| index)
                    .ok_or(Error::NoConvergence)?;
                // The rows of Vᴴ are conjugated right singular vectors.
                let vector: Vec<Complex<f64>> = (0..n).map(|i| v_t[(smallest, i)].conj()).collect();
                Ok(ModeShape { mode, shape: normalised(vector) })
            })
            .collect()
    }

    /// The frequency response `H(iω)`, coordinates × inputs: the steady amplitude of each
    /// coordinate per unit amplitude of each input at angular frequency `ω`, the coordinates'
    /// rows of `(iωI − A)⁻¹ B` (for an unconstrained model, `(K₀ − ω² M₀ + iω C₀)⁻¹ B₀`).
    ///
    /// # Errors
    ///
    /// [`Error::SingularMatrix`] at a resonance of an undamped system (or ω = 0 with a
    /// rigid-body mode), and [`Error::NonFinite`] for a non-finite frequency or result.
    pub fn frequency_response(&self, angular_frequency: f64) -> Result<DMatrix<Complex<f64>>, Error> {
        if !angular_frequency.is_finite() {
            return Err(Error::NonFinite { what: "the angular frequency" });
        }
        let (n, coordinates) = self.shape()?;
        if self.input_matrix.nrows() != n {
            return Err(Error::InvalidArgument(format!("B has {} rows for a state of {n}", self.input_matrix.nrows())));
        }
        let shifted = DMatrix::from_fn(n, n, |row, column| {
            let entry = Complex::new(-self.state_matrix[(row, column)], 0.0);
            if row == column {
                entry + Complex::new(0.0, angular_frequency)
            } else {
                entry
            }
        });
        let right = self.input_matrix.map(|value| Complex::new(value, 0.0));
        let states = solve_complex(&shifted, &right)?;
        Ok(states.rows(0, coordinates).into_owned())
    }
}

/// `vector` divided by its entry of largest magnitude (the first of equal ones, to rounding), so that entry
/// is exactly 1 and the shape does not depend on the eigenvector's arbitrary scale and phase.
fn normalised(vector: Vec<Complex<f64>>) -> Vec<Complex<f64>> {
    // The first entry as large as the largest to rounding, so that equal amplitudes (a
    // symmetric mode) always pick the same coordinate.
    let top = vector.iter().map(|value| value.norm()).fold(0.0, f64::max);
    let largest = vector.iter().position(|value| value.norm() >= top * (1.0 - 1e-9)).unwrap_or(0);
    let Some(&scale) = vector.get(largest).filter(|scale| scale.norm() > 0.0) else {
        return vector;
    };
    vector
        .iter()
        .enumerate()
        .map(|(index, &value)| if index == largest { Complex::new(1.0, 0.0) } else { value / scale })
        .collect()
}

/// Solves `A X = B` by LU with partial pivoting after scaling the rows of `A` to unit largest
/// entry (by powers of two), so that singularity is judged independently of the equations'
/// units.
fn solve_real(a: &DMatrix<f64>, b: &DMatrix<f64>) -> Result<DMatrix<f64>, Error> {
    let complex = |matrix: &DMatrix<f64>| matrix.map(|value| Complex::new(value, 0.0));
    Ok(solve_complex(&complex(a), &complex(b))?.map(|value| value.re))
}

fn solve_complex(a: &DMatrix<Complex<f64>>, b: &DMatrix<Complex<f64>>) -> Result<DMatrix<Complex<f64>>, Error> {
    if !a.iter().chain(b.iter()).all(|value| value.re.is_finite() && value.im.is_finite()) {
        return Err(Error::NonFinite { what: "a matrix" });
    }
    let (mut a, mut b) = (a.clone(), b.clone());
    for row in 0..a.nrows() {
        let largest = a.row(row).iter().map(|value| value.norm()).fold(0.0, f64::max);
        if largest == 0.0 {
            return Err(Error::SingularMatrix);
        }
        let scale = 2f64.powi(-crate::linear::binary_exponent(largest));
        a.row_mut(row).iter_mut().for_each(|value| *value *= scale);
        b.row_mut(row).iter_mut().for_each(|value| *value *= scale);
    }
    let lu = a.clone().full_piv_lu();
    // Pivots below n·ε of the (unit-scaled) rows count as zero.
    let u = lu.u();
    let level = a.nrows() as f64 * f64::EPSILON * 8.0;
    if (0..u.nrows()).any(|i| u[(i, i)].norm() <= level) {
        return Err(Error::SingularMatrix);
    }
    let solution = lu.solve(&b).ok_or(Error::SingularMatrix)?;
    if !solution.iter().all(|value| value.re.is_finite() && value.im.is_finite()) {
        return Err(Error::NonFinite { what: "the solution" });
    }
    Ok(solution)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two masses m on a spring k, free in space: a rigid-body mode (λ = 0, both masses alike,
    /// shape (1, 1)) and one elastic mode at ω² = 2k/m with the masses in opposition, shape
    /// (1, −1); the response of the first mass to a force on it is
    /// (k − mω²)/((k − mω²)² − k²) (from det(K − ω²M) with K = k[[1, −1], [−1, 1]]).
    #[test]
    fn free_masses_have_a_rigid_body_mode_and_an_opposed_elastic_one() {
        let (m, k) = (3.0, 12.0);
        let mass = DMatrix::from_row_slice(2, 2, &[m, 0.0, 0.0, m]);
        let stiffness = DMatrix::from_row_slice(2, 2, &[k, -k, -k, k]);
        let damping = DMatrix::zeros(2, 2);
        let input = DMatrix::from_row_slice(2, 1, &[1.0, 0.0]);
        let second_order = SecondOrderSystem {
            coordinates: vec!["x1", "x2"],
            mass: mass.clone(),
            damping: damping.clone(),
            stiffness: stiffness.clone(),
        };
        let state_matrix = second_order.state_matrix().unwrap();
        let mut input_matrix = DMatrix::zeros(4, 1);
        input_matrix[(2, 0)] = 1.0 / m;
        let system = LinearSystem {
            coordinates: vec!["x1", "x2"],
            inputs: vec!["f"],
            state_matrix,
            input_matrix,
            second_order: Some(SecondOrderForm { mass, damping, stiffness, input }),
        };
        let modes = system.modes().unwrap();
        assert_eq!(modes.len(), 3, "two real zero modes and one oscillatory: {modes:?}");
        for rigid in &modes[..2] {
            assert_eq!(rigid.mode.eigenvalue, Complex::new(0.0, 0.0));
            assert!((rigid.shape[0] - rigid.shape[1]).norm() < 1e-9, "{rigid:?}");
        }
        let elastic = &modes[2];
        assert!((elastic.mode.natural_frequency - (2.0 * k / m).sqrt()).abs() < 1e-12);
        assert_eq!(elastic.shape[0], Complex::new(1.0, 0.0));
        assert!((elastic.shape[1] + 1.0).norm() < 1e-9, "{elastic:?}");
        for omega in [0.5, 1.7, 3.1] {
            let h = system.frequency_response(omega).unwrap();
            let d = k - m * omega * omega;
            assert!((h[(0, 0)].re - d / (d * d - k * k)).abs() < 1e-12, "ω = {omega}: {}", h[(0, 0)]);
            assert!(h[(0, 0)].im.abs() < 1e-12);
        }
        // At the resonance of the undamped system the dynamic stiffness is singular.
        assert_eq!(system.frequency_response((2.0 * k / m).sqrt()), Err(Error::SingularMatrix));
    }

    #[test]
    fn named_values_and_parameter_names() {
        let named = named(&["a", "b"], &["x + y", "2*x"], &[1.0, 2.0]);
        assert_eq!(named[1], Named { name: "b", expression: "2*x", value: 2.0 });
    }
}
