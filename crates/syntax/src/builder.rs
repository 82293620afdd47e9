//! Building a [`Model`] from Rust code, for families of models (an n-link chain for any n).

use crate::check::{self, NameError, Names};
use crate::expr::{Expr, Symbol};
use crate::model::{Declaration, Definition, Model, OperatingPoint};
use std::fmt;

/// A coordinate declared through [`ModelBuilder::coordinate`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CoordinateHandle {
    index: usize,
}

impl CoordinateHandle {
    /// The coordinate `q`.
    pub fn value(self) -> Expr {
        Expr::Symbol(Symbol::Coordinate(self.index))
    }

    /// Its rate `q̇`.
    pub fn rate(self) -> Expr {
        Expr::Symbol(Symbol::Rate(self.index))
    }

    /// Its position in the model's coordinate list.
    pub fn index(self) -> usize {
        self.index
    }
}

/// The problems [`ModelBuilder::build`] found, all of them.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BuildError {
    /// One message per problem.
    pub messages: Vec<String>,
}

impl fmt::Display for BuildError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.messages.join("; "))
    }
}

impl std::error::Error for BuildError {}

/// Builds a [`Model`] step by step; [`ModelBuilder::build`] runs the same checks as the parser.
///
/// ```
/// use lagrange_syntax::{Expr, ModelBuilder};
/// let mut builder = ModelBuilder::new("Oscillator", "A mass on a spring.");
/// let x = builder.coordinate("x", "Extension, m.");
/// let m = builder.parameter("m", "Mass, kg.");
/// let k = builder.parameter("k", "Stiffness, N/m.");
/// builder.kinetic(Expr::from(1) / Expr::from(2) * m * x.rate().powi(2));
/// builder.potential(Expr::from(1) / Expr::from(2) * k * x.value().powi(2));
/// let model = builder.build().unwrap();
/// assert_eq!(model.coordinates.len(), 1);
/// ```
#[derive(Clone, Debug)]
pub struct ModelBuilder {
    name: String,
    docs: String,
    coordinates: Vec<Declaration>,
    parameters: Vec<Declaration>,
    inputs: Vec<Declaration>,
    definitions: Vec<Definition>,
    kinetic: Option<Expr>,
    potential: Option<Expr>,
    dissipation: Option<Expr>,
    forces: Vec<(usize, Expr)>,
    outputs: Vec<Definition>,
    operating_point: Vec<(usize, Expr, Expr)>,
    operating_inputs: Vec<(usize, Expr)>,
    analysis: crate::model::Analysis,
    independent: Option<crate::model::Independent>,
    formulation: crate::Formulation,
}

impl ModelBuilder {
    /// A new, empty model named `name` (the generated type's name, `CamelCase`).
    pub fn new(name: &str, docs: &str) -> ModelBuilder {
        ModelBuilder {
            name: name.into(),
            docs: docs.into(),
            coordinates: Vec::new(),
            parameters: Vec::new(),
            inputs: Vec::new(),
            definitions: Vec::new(),
            kinetic: None,
            potential: None,
            dissipation: None,
            forces: Vec::new(),
            outputs: Vec::new(),
            operating_point: Vec::new(),
            operating_inputs: Vec::new(),
            analysis: crate::model::Analysis::default(),
            independent: None,
            formulation: crate::Formulation::default(),
        }
    }

    /// Declares `input` (a value [`ModelBuilder::input`] returned) a prescribed signal with the
    /// given rate, so that it may appear in T, V and D. See [`crate::Formulation::input_rates`].
    pub fn input_rate(&mut self, input: &Expr, rate: Expr) -> &mut Self {
        if let Expr::Symbol(Symbol::Input(index)) = input {
            let rates = &mut self.formulation.input_rates;
            if rates.len() <= *index {
                rates.resize(*index + 1, None);
            }
            rates[*index] = Some(rate);
        }
        self
    }

    /// Adds the power `Σ F·v + T·ω` of applied, rate-independent forces; their generalized
    /// forces are its partial derivatives in the rates. See [`crate::Formulation::power`].
    pub fn power(&mut self, value: Expr) -> &mut Self {
        let previous = std::mem::take(&mut self.formulation.power);
        self.formulation.power = if previous.is_zero() { value } else { previous + value };
        self
    }

    /// Takes the equations to first order in these coordinates and their rates, the others
    /// staying exact. See [`crate::Formulation::linear_in`].
    pub fn linear_in(&mut self, coordinates: &[CoordinateHandle]) -> &mut Self {
        self.formulation.linear_in = coordinates.iter().map(|coordinate| coordinate.index).collect();
        self
    }

    /// Declares a generalized speed, linear in some coordinate rates, which it replaces in the
    /// first-order state; returns its state entry.
    pub fn speed(&mut self, name: &str, docs: &str, value: Expr) -> crate::StateEntry {
        self.formulation.speeds.push(Definition { name: name.into(), docs: docs.into(), value });
        crate::StateEntry::Speed(self.formulation.speeds.len() - 1)
    }

    /// Sets the order of the first-order state (every coordinate, every speed and every rate no
    /// speed replaces, once each).
    pub fn state_layout(&mut self, entries: Vec<crate::StateEntry>) -> &mut Self {
        self.formulation.state_layout = entries;
        self
    }

    /// Declares that the model has no operating point: it is not linearised.
    pub fn without_operating_point(&mut self) -> &mut Self {
        self.formulation.without_operating_point = true;
        self
    }

    /// Declares the prescribed independent variable ν and returns it; its rate `ν̇(ν)` is given
    /// with [`ModelBuilder::independent_rate`]. See [`crate::Independent`].
    pub fn independent_variable(&mut self, name: &str, docs: &str) -> Expr {
        self.independent = Some(crate::model::Independent { name: name.into(), docs: docs.into(), rate: Expr::zero() });
        Expr::Symbol(Symbol::Independent)
    }

    /// Sets `ν̇` as an expression in ν and the parameters.
    pub fn independent_rate(&mut self, rate: Expr) -> &mut Self {
        if let Some(independent) = &mut self.independent {
            independent.rate = rate;
        }
        self
    }

    /// Declares `parameter` (a value [`ModelBuilder::parameter`] returned) the small parameter of
    /// the linearisation.
    pub fn small_parameter(&mut self, parameter: &Expr) -> &mut Self {
        if let Expr::Symbol(Symbol::Parameter(index)) = parameter {
            self.analysis.small_parameter = Some(*index);
        }
        self
    }

    /// Declares the period of a linearisation with periodic coefficients (see
    /// [`crate::Analysis::period`]).
    pub fn period(&mut self, period: Expr) -> &mut Self {
        self.analysis.period = Some(period);
        self
    }

    /// Analyses the linear equations in `τ = time_rate · t` with `energy` as the unit (every
    /// coordinate unscaled); see [`crate::Nondimensional`].
    pub fn nondimensional(&mut self, time_rate: Expr, energy: Expr) -> &mut Self {
        let scales = vec![Expr::one(); self.coordinates.len()];
        self.analysis.nondimensional = Some(crate::Nondimensional { time_rate, energy, coordinate_scales: scales });
        self
    }

    /// An entry of the analysed linear equations, for [`ModelBuilder::coefficient`].
    pub fn entry(&self, matrix: crate::Matrix, row: CoordinateHandle, column: CoordinateHandle) -> Expr {
        Expr::Symbol(Symbol::Entry(matrix, row.index, column.index))
    }

    /// Names a coefficient of the analysed linear equations and returns it.
    pub fn coefficient(&mut self, name: &str, docs: &str, value: Expr) -> Expr {
        self.analysis.coefficients.push(Definition { name: name.into(), docs: docs.into(), value });
        Expr::Symbol(Symbol::Coefficient(self.analysis.coefficients.len() - 1))
    }

    /// Declares a generalized coordinate.
    pub fn coordinate(&mut self, name: &str, docs: &str) -> CoordinateHandle {
        self.coordinates.push(Declaration { name: name.into(), docs: docs.into() });
        CoordinateHandle { index: self.coordinates.len() - 1 }
    }

    /// Declares a parameter and returns it as an expression.
    pub fn parameter(&mut self, name: &str, docs: &str) -> Expr {
        self.parameters.push(Declaration { name: name.into(), docs: docs.into() });
        Expr::Symbol(Symbol::Parameter(self.parameters.len() - 1))
    }

    /// Declares an input and returns it as an expression.
    pub fn input(&mut self, name: &str, docs: &str) -> Expr {
        self.inputs.push(Declaration { name: name.into(), docs: docs.into() });
        Expr::Symbol(Symbol::Input(self.inputs.len() - 1))
    }

    /// Adds a named definition and returns a reference to it.
    pub fn define(&mut self, name: &str, docs: &str, value: Expr) -> Expr {
        self.definitions.push(Definition { name: name.into(), docs: docs.into(), value });
        Expr::Symbol(Symbol::Definition(self.definitions.len() - 1))
    }

    /// Sets the kinetic energy T.
    pub fn kinetic(&mut self, value: Expr) -> &mut Self {
        self.kinetic = Some(value);
        self
    }

    /// Sets the potential energy V.
    pub fn potential(&mut self, value: Expr) -> &mut Self {
        self.potential = Some(value);
        self
    }

    /// Sets the Rayleigh dissipation function D.
    pub fn dissipation(&mut self, value: Expr) -> &mut Self {
        self.dissipation = Some(value);
        self
    }

    /// Adds an output: a named scalar function of the state, recorded beside it by a simulation.
    pub fn output(&mut self, name: &str, docs: &str, value: Expr) -> &mut Self {
        self.outputs.push(Definition { name: name.into(), docs: docs.into(), value });
        self
    }

    /// Sets the generalized force on `coordinate`.
    pub fn force(&mut self, coordinate: CoordinateHandle, value: Expr) -> &mut Self {
        self.forces.push((coordinate.index, value));
        self
    }

    /// Sets the operating-point value and rate of `coordinate` (both default to zero).
    pub fn operating_point(&mut self, coordinate: CoordinateHandle, value: Expr, rate: Expr) -> &mut Self {
        self.operating_point.push((coordinate.index, value, rate));
        self
    }

    /// Sets the operating-point value of the input `input` (a value [`ModelBuilder::input`] returned).
    pub fn operating_input(&mut self, input: &Expr, value: Expr) -> &mut Self {
        if let Expr::Symbol(Symbol::Input(index)) = input {
            self.operating_inputs.push((*index, value));
        }
        self
    }

    /// Checks the model and returns it, or every problem found.
    pub fn build(self) -> Result<Model, BuildError> {
        let mut messages = Vec::new();
        let mut names = Names::default();
        let all_names = self
            .coordinates
            .iter()
            .chain(&self.parameters)
            .chain(&self.inputs)
            .map(|declaration| &declaration.name)
            .chain(self.definitions.iter().map(|definition| &definition.name))
            .chain(self.analysis.coefficients.iter().map(|coefficient| &coefficient.name))
            .chain(self.formulation.speeds.iter().map(|speed| &speed.name))
            .chain(self.independent.iter().map(|independent| &independent.name));
        for name in all_names {
            if !check::is_identifier(name) {
                messages.push(format!("`{name}` is not a valid identifier"));
                continue;
            }
            match names.declare(name, ()) {
                Ok(()) => {}
                Err(NameError::Reserved) => {
                    messages.push(format!("`{name}` is reserved in model expressions"));
                }
                Err(NameError::Duplicate(())) => {
                    messages.push(format!("duplicate name `{name}`"));
                }
            }
        }
        if !check::is_identifier(&self.name) {
            messages.push(format!("model name `{}` is not a valid identifier", self.name));
        }
        if self.coordinates.is_empty() {
            messages.push(format!("model `{}` declares no generalized coordinates", self.name));
        }
        if self.kinetic.is_none() {
            messages.push(format!("model `{}` has no kinetic energy", self.name));
        }
        let count = self.coordinates.len();
        let mut forces = vec![Expr::zero(); count];
        // A handle from another builder can be out of range: report it, never index past the end.
        let mut place = |what: &str, index: usize| -> bool {
            if index < count {
                true
            } else {
                messages.push(format!("{what} refers to coordinate {index}, but the model has {count}"));
                false
            }
        };
        for (index, value) in self.forces {
            if place("a force", index) {
                forces[index] = value;
            }
        }
        let mut operating_point = OperatingPoint {
            coordinates: vec![Expr::zero(); count],
            rates: vec![Expr::zero(); count],
            inputs: vec![Expr::zero(); self.inputs.len()],
            unknowns: Vec::new(),
        };
        for (index, value, rate) in self.operating_point {
            if place("an operating-point value", index) {
                operating_point.coordinates[index] = value;
                operating_point.rates[index] = rate;
            }
        }
        for (index, value) in self.operating_inputs {
            if index < self.inputs.len() {
                operating_point.inputs[index] = value;
            } else {
                messages.push(format!(
                    "an operating-point input refers to input {index}, but the model has {}",
                    self.inputs.len()
                ));
            }
        }
        let model = Model {
            name: self.name,
            docs: self.docs,
            coordinates: self.coordinates,
            parameters: self.parameters,
            inputs: self.inputs,
            definitions: self.definitions,
            kinetic: self.kinetic.unwrap_or_else(Expr::zero),
            potential: self.potential.unwrap_or_else(Expr::zero),
            dissipation: self.dissipation.unwrap_or_else(Expr::zero),
            forces,
            operating_point,
            analysis: self.analysis,
            independent: self.independent,
            formulation: self.formulation,
            outputs: self.outputs,
        };
        check_places(&model, &mut messages);
        check_formulation(&model, &mut messages);
        if messages.is_empty() {
            Ok(model)
        } else {
            Err(BuildError { messages })
        }
    }
}

/// The checks on where symbols may appear, on the expanded expressions.
fn check_places(model: &Model, messages: &mut Vec<String>) {
    if let Some(independent) = model.independent.as_ref().filter(|independent| independent.rate.is_zero()) {
        messages.push(format!(
            "the independent variable `{}` has no rate; set it with `independent_rate`",
            independent.name
        ));
    }
    let mut check = |what: &str, expr: &Expr, forbidden: &dyn Fn(Symbol) -> bool| {
        let expanded = model.expand(expr);
        if let Some(symbol) = expanded.symbols().into_iter().find(|symbol| forbidden(*symbol)) {
            messages.push(format!("{what} cannot depend on `{}`", model.symbol_name(symbol)));
        }
    };
    if model.independent.is_some() {
        for (what, expr) in [
            ("the kinetic energy", &model.kinetic),
            ("the potential energy", &model.potential),
            ("the dissipation function", &model.dissipation),
        ] {
            check(&format!("{what} of a model with an independent variable"), expr, &|symbol| symbol == Symbol::Time);
        }
        if let Some(independent) = &model.independent {
            check("the independent variable's rate", &independent.rate, &|symbol| {
                !matches!(symbol, Symbol::Independent | Symbol::Parameter(_) | Symbol::Pi | Symbol::Definition(_))
            });
        }
    }
    // Only prescribed inputs (with a declared rate) may enter the energies, whose time
    // derivatives Lagrange's equations take.
    let is_unprescribed_input = |symbol| matches!(symbol, Symbol::Input(index) if model.input_rate(index).is_none());
    check("the kinetic energy", &model.kinetic, &is_unprescribed_input);
    for output in &model.outputs {
        check(&format!("the output `{}`", output.name), &output.value, &|symbol| {
            matches!(
                symbol,
                Symbol::Acceleration(_)
                    | Symbol::Shared(_)
                    | Symbol::Unknown(_)
                    | Symbol::Group(_)
                    | Symbol::Coefficient(_)
                    | Symbol::Entry(..)
            )
        });
    }
    check("the dissipation function", &model.dissipation, &is_unprescribed_input);
    check("the potential energy", &model.potential, &|symbol| {
        is_unprescribed_input(symbol) || matches!(symbol, Symbol::Rate(_))
    });
    let point = &model.operating_point;
    for value in point.coordinates.iter().chain(&point.rates).chain(&point.inputs) {
        check("an operating-point value", value, &|symbol| {
            matches!(symbol, Symbol::Coordinate(_) | Symbol::Rate(_) | Symbol::Input(_) | Symbol::Time)
        });
    }
}

/// The checks on [`crate::Formulation`]: input rates, linear coordinates, speeds and the layout.
pub(crate) fn check_formulation(model: &Model, messages: &mut Vec<String>) {
    check_input_rates(model, messages);
    check::check_layout(model, messages);
}

/// The rates of prescribed inputs depend on parameters, inputs and time only.
fn check_input_rates(model: &Model, messages: &mut Vec<String>) {
    let formulation = &model.formulation;
    if formulation.input_rates.len() > model.inputs.len() {
        messages.push(format!(
            "an input rate refers to input {}, but the model has {}",
            formulation.input_rates.len() - 1,
            model.inputs.len()
        ));
    }
    for (index, rate) in formulation.input_rates.iter().enumerate() {
        if let Some(symbol) =
            rate.as_ref().and_then(|rate| {
                model.expand(rate).symbols().into_iter().find(|symbol| {
                    !matches!(symbol, Symbol::Parameter(_) | Symbol::Input(_) | Symbol::Time | Symbol::Pi)
                })
            })
        {
            messages.push(format!(
                "the rate of input `{}` cannot depend on `{}`",
                model.inputs.get(index).map_or("?", |input| input.name.as_str()),
                model.symbol_name(symbol)
            ));
        }
    }
}
