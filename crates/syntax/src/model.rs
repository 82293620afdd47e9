//! The model IR: what `model!` declares and what `ModelBuilder` builds.

use crate::expr::{Expr, Symbol};
use std::fmt::{self, Write};

/// A declared name (coordinate, parameter or input) with its documentation.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Declaration {
    /// The identifier, as written.
    pub name: String,
    /// The doc comment, lines joined with `\n`; empty when undocumented.
    pub docs: String,
}

/// A named auxiliary definition, `let name = value;`, reusable in later expressions.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Definition {
    /// The name.
    pub name: String,
    /// The doc comment.
    pub docs: String,
    /// The value; it may refer only to earlier definitions.
    pub value: Expr,
}

/// The point to linearise about: coordinate values and constant coordinate rates (non-zero for
/// a steady motion such as a spin), and input values.
///
/// Invariant: each vector has one entry per coordinate (or input), and the entries depend on
/// parameters, definitions of parameters and constants only.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct OperatingPoint {
    /// `q₀`.
    pub coordinates: Vec<Expr>,
    /// `q̇₀`.
    pub rates: Vec<Expr>,
    /// `u₀`.
    pub inputs: Vec<Expr>,
    /// Values left unknown (`l = solve(l_eq)`), solved from the equations of motion at the
    /// operating point; they appear in `coordinates` as [`Symbol::Unknown`].
    pub unknowns: Vec<Unknown>,
}

/// An operating-point coordinate value to be solved for: a steady motion's equilibrium length,
/// say. It is solved from the equation of its own coordinate, which must be linear in it.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Unknown {
    /// The name the model gives the value (`l_eq`).
    pub name: String,
    /// The coordinate whose operating-point value it is, and whose equation determines it.
    pub coordinate: usize,
}

/// How to make the linear equations nondimensional: `τ = rate · t`, `q_i = q_i₀ + scale_i q̄_i`,
/// and every equation multiplied by `scale_i / energy`, which keeps `M` symmetric.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Nondimensional {
    /// The rate in `τ = rate · t` (the inverse of the time unit).
    pub time_rate: Expr,
    /// The energy unit.
    pub energy: Expr,
    /// One scale per coordinate (1 when not declared).
    pub coordinate_scales: Vec<Expr>,
}

/// A prescribed independent variable ν(t) with rate `ν̇ = rate(ν)`: the equations of motion are
/// written with ν as the independent variable (`q̇ = ν̇ q'`, `q̈ = ν̇² q'' + ν̇ (dν̇/dν) q'`), and
/// in the generated code the time argument `t` is ν and the rates are `d/dν`.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Independent {
    /// Its name (`nu`).
    pub name: String,
    /// Its documentation.
    pub docs: String,
    /// `ν̇` as an expression in ν ([`Symbol::Independent`]) and the parameters.
    pub rate: Expr,
}

/// What the model asks of the analysis of its linear equations: nondimensional form, named
/// parameter groups and named coefficients. Empty for most models.
#[derive(Clone, Debug, Default, PartialEq, Eq, Hash)]
pub struct Analysis {
    /// The nondimensionalisation, if declared.
    pub nondimensional: Option<Nondimensional>,
    /// Named groups, in order; a value refers to parameters, definitions, unknowns and earlier
    /// groups. The linear equations are rewritten in them.
    pub groups: Vec<Definition>,
    /// Named coefficients, in order; a value refers to [`Symbol::Entry`], groups and earlier
    /// coefficients.
    pub coefficients: Vec<Definition>,
    /// A small parameter (by parameter index): the linearisation is first order in it and in the
    /// state jointly, products dropped, so that it appears as a forcing `ε g(t)` with the
    /// matrices taken at ε = 0.
    pub small_parameter: Option<usize>,
    /// The period of a linearisation with periodic coefficients (`period = 2 * pi / w;`, in
    /// time, or in the independent variable ν): the linear matrices are then generated as
    /// functions of time, for a Floquet analysis. A constant.
    pub period: Option<Expr>,
}

/// One entry of a first-order state layout: a coordinate, a coordinate's rate, or a
/// generalized speed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum StateEntry {
    /// `q_i`.
    Coordinate(usize),
    /// `q̇_i`.
    Rate(usize),
    /// The generalized speed `u_k` of [`Formulation::speeds`].
    Speed(usize),
}

/// Whether a constraint restricts the configuration or only the motion.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ConstraintKind {
    /// `Φ(q, t) = 0`: a closed loop, a Cartesian pendulum's rod.
    Holonomic,
    /// `Σ_j A_j(q, t) q̇_j + a(q, t) = 0`, linear in the rates: rolling without slipping.
    Rolling,
}

/// A constraint equation `value = 0`, named (its Lagrange multiplier carries the name).
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Constraint {
    /// The name, as written.
    pub name: String,
    /// The doc comment.
    pub docs: String,
    /// Holonomic or rolling.
    pub kind: ConstraintKind,
    /// The expression that must stay zero.
    pub value: Expr,
}

/// How the equations are formulated beyond Lagrange's equations in coordinate rates: the rates
/// of prescribed inputs, the virtual power of applied forces, partial linearisation and
/// generalized speeds. Empty (the default) for most models.
#[derive(Clone, Debug, Default, PartialEq, Eq, Hash)]
pub struct Formulation {
    /// At most one entry per input (missing entries are `None`): the rate of a prescribed input (a signal such as an orbit rate
    /// `Ω(t)`), in the coordinates, parameters and inputs, or `None`. An input with a rate may
    /// appear in T, V and D: `d/dt` of the momenta then includes `∂p/∂u · u̇`.
    pub input_rates: Vec<Option<Expr>>,
    /// The power of applied forces that do not depend on the rates, `P = Σ F·v + T·ω`: it adds
    /// `∂P/∂q̇_i` (the forces' measure numbers times the partial velocities) to `Q_i`, and must be
    /// linear in the rates.
    pub power: Expr,
    /// Coordinates in which the equations are taken to first order (jointly with their rates),
    /// the others staying exact: the equations are derived exactly, then `M = M₀ + M₁`,
    /// `f = f₀ + f₁` and the accelerations `M₀⁻¹f₀ + M₀⁻¹(f₁ − M₁M₀⁻¹f₀)`.
    pub linear_in: Vec<usize>,
    /// Generalized speeds `u_k = Σ_j W_kj(q, t) q̇_j + Z_k(q, t)`, each replacing one coordinate
    /// rate in the first-order state.
    pub speeds: Vec<Definition>,
    /// The first-order state in the order the model wants it (empty: `(q, q̇)`).
    pub state_layout: Vec<StateEntry>,
    /// The model has no operating point: no linearisation and no analysis is generated.
    pub without_operating_point: bool,
    /// Constraints, holonomic ones first: the equations become `M q̈ = f + Cᵀ λ` with the
    /// constraints' rows `C` (`∂Φ/∂q` for holonomic ones, `∂(A q̇ + a)/∂q̇` for rolling ones).
    pub constraints: Vec<Constraint>,
    /// The coordinates the holonomic constraints determine, one per holonomic constraint, if
    /// the model chooses them (`dependent { y }`); empty: chosen at run time by pivoting.
    pub dependent_coordinates: Vec<usize>,
    /// The rates the rolling constraints determine, one per rolling constraint, if the model
    /// chooses them (`dependent { x.dot() }`).
    pub dependent_rates: Vec<usize>,
}

impl Formulation {
    /// Whether the model uses any of it (models without keep their fingerprints).
    pub fn is_empty(&self) -> bool {
        self.input_rates.iter().all(Option::is_none)
            && self.power.is_zero()
            && self.linear_in.is_empty()
            && self.speeds.is_empty()
            && self.state_layout.is_empty()
            && !self.without_operating_point
            && self.constraints.is_empty()
            && self.dependent_coordinates.is_empty()
            && self.dependent_rates.is_empty()
    }

    /// The number of holonomic constraints, which come first in [`Formulation::constraints`].
    pub fn holonomic_count(&self) -> usize {
        self.constraints.iter().filter(|constraint| constraint.kind == ConstraintKind::Holonomic).count()
    }
}

/// A mechanical model given by its energies.
///
/// Invariant (checked by [`crate::parse_model`] and [`crate::ModelBuilder::build`]): names are
/// unique; every symbol index is in range; T and D contain no inputs, V no rates; `forces` has one
/// entry per coordinate.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Model {
    /// The type name, in `CamelCase`.
    pub name: String,
    /// The model's doc comment.
    pub docs: String,
    /// The generalized coordinates `q`.
    pub coordinates: Vec<Declaration>,
    /// The real constant parameters.
    pub parameters: Vec<Declaration>,
    /// The inputs `u`.
    pub inputs: Vec<Declaration>,
    /// Auxiliary definitions, in order.
    pub definitions: Vec<Definition>,
    /// The kinetic energy `T(q, q̇, t)`.
    pub kinetic: Expr,
    /// The potential energy `V(q, t)`.
    pub potential: Expr,
    /// The Rayleigh dissipation function `D(q, q̇, t)`.
    pub dissipation: Expr,
    /// The generalized non-conservative forces `Q_i(q, q̇, t, u)`, one per coordinate.
    pub forces: Vec<Expr>,
    /// The operating point for linearisation.
    pub operating_point: OperatingPoint,
    /// Nondimensionalisation, groups and named coefficients of the linear equations.
    pub analysis: Analysis,
    /// The prescribed independent variable, if the equations are to be written in one.
    pub independent: Option<Independent>,
    /// Input rates, virtual power, partial linearisation and generalized speeds.
    pub formulation: Formulation,
    /// Named scalar functions of the state (`q`, `q̇`, `u`, `t`) recorded beside it.
    pub outputs: Vec<Definition>,
}

impl Model {
    /// The file name stem of the generated code: the type name in `snake_case`.
    pub fn file_stem(&self) -> String {
        file_stem_of(&self.name)
    }

    /// The name of a symbol as the model writes it (`theta`, `theta.dot()`, `m`).
    pub fn symbol_name(&self, symbol: Symbol) -> String {
        match symbol {
            Symbol::Coordinate(i) => self.coordinates[i].name.clone(),
            Symbol::Rate(i) => format!("{}.dot()", self.coordinates[i].name),
            Symbol::Parameter(i) => self.parameters[i].name.clone(),
            Symbol::Input(i) => self.inputs[i].name.clone(),
            Symbol::Definition(i) => self.definitions[i].name.clone(),
            Symbol::Time => "t".into(),
            Symbol::Pi => "pi".into(),
            Symbol::Unknown(i) => self.operating_point.unknowns[i].name.clone(),
            Symbol::Group(i) => self.analysis.groups[i].name.clone(),
            Symbol::Coefficient(i) => self.analysis.coefficients[i].name.clone(),
            Symbol::Entry(matrix, row, column) => {
                format!("{}({}, {})", matrix.name(), self.coordinates[row].name, self.coordinates[column].name)
            }
            Symbol::Independent => {
                self.independent.as_ref().map_or_else(|| "nu".to_string(), |independent| independent.name.clone())
            }
            Symbol::Acceleration(i) => format!("{}.ddot()", self.coordinates[i].name),
            // The first shared quantities of a derivation over the definitions are the definitions.
            Symbol::Shared(i) => match self.definitions.get(i) {
                Some(definition) => definition.name.clone(),
                None => format!("s{i}"),
            },
        }
    }

    /// The declared rate of input `index`, if it is a prescribed signal.
    pub fn input_rate(&self, index: usize) -> Option<&Expr> {
        self.formulation.input_rates.get(index).and_then(Option::as_ref)
    }

    /// The name of a state entry (`theta`, `theta.dot()`, `w1`).
    pub fn state_entry_name(&self, entry: StateEntry) -> String {
        match entry {
            StateEntry::Coordinate(i) => self.coordinates[i].name.clone(),
            StateEntry::Rate(i) => format!("{}.dot()", self.coordinates[i].name),
            StateEntry::Speed(k) => self.formulation.speeds[k].name.clone(),
        }
    }

    /// Formats an expression of this model with its own names.
    pub fn display<'a>(&'a self, expr: &'a Expr) -> impl fmt::Display + 'a {
        struct Shown<'a>(&'a Model, &'a Expr);
        impl fmt::Display for Shown<'_> {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                let name = |symbol| self.0.symbol_name(symbol);
                let shown = self.1.display(&name).to_string();
                f.write_str(&shown)
            }
        }
        Shown(self, expr)
    }

    /// The expression with every definition replaced by its value, recursively.
    pub fn expand(&self, expr: &Expr) -> Expr {
        expr.map_symbols(&mut |symbol| match symbol {
            Symbol::Definition(index) => self.expand(&self.definitions[index].value),
            other => Expr::Symbol(other),
        })
    }

    /// The expression with every group replaced by its value, then every definition expanded.
    pub fn expand_groups(&self, expr: &Expr) -> Expr {
        let groups_replaced = expr.map_symbols(&mut |symbol| match symbol {
            Symbol::Group(index) => self.expand_groups(&self.analysis.groups[index].value),
            other => Expr::Symbol(other),
        });
        self.expand(&groups_replaced)
    }

    /// The canonical text of the model: every declaration, definition, energy, force and the
    /// operating point, in a fixed order. It is the input of [`crate::fingerprint`] and the
    /// readable `ir` snapshot.
    pub fn canonical_text(&self) -> String {
        let mut out = String::new();
        self.write_declarations(&mut out);
        self.write_operating_point(&mut out);
        self.write_analysis(&mut out);
        self.write_formulation(&mut out);
        self.write_analysis_definitions(&mut out);
        // Written only when present, so that a model without outputs keeps its fingerprint.
        if !self.outputs.is_empty() {
            let _ = writeln!(out, "outputs:");
            for output in &self.outputs {
                write_docs(&mut out, &output.docs);
                let _ = writeln!(out, "  {} = {}", output.name, self.display(&output.value));
            }
        }
        out
    }

    /// The canonical text's name, docs, declarations, definitions, energies and forces.
    fn write_declarations(&self, out: &mut String) {
        let _ = writeln!(out, "model {}", self.name);
        for line in self.docs.lines() {
            let _ = writeln!(out, "/// {line}");
        }
        for (heading, list) in
            [("coordinates", &self.coordinates), ("parameters", &self.parameters), ("inputs", &self.inputs)]
        {
            let _ = writeln!(out, "{heading}:");
            for declaration in list {
                write_docs(out, &declaration.docs);
                let _ = writeln!(out, "  {}", declaration.name);
            }
        }
        let _ = writeln!(out, "definitions:");
        for definition in &self.definitions {
            write_docs(out, &definition.docs);
            let _ = writeln!(out, "  {} = {}", definition.name, self.display(&definition.value));
        }
        let _ = writeln!(out, "kinetic = {}", self.display(&self.kinetic));
        let _ = writeln!(out, "potential = {}", self.display(&self.potential));
        let _ = writeln!(out, "dissipation = {}", self.display(&self.dissipation));
        let _ = writeln!(out, "forces:");
        for (coordinate, force) in self.coordinates.iter().zip(&self.forces) {
            let _ = writeln!(out, "  {}: {}", coordinate.name, self.display(force));
        }
    }

    /// The canonical text's operating point.
    fn write_operating_point(&self, out: &mut String) {
        let _ = writeln!(out, "operating point:");
        for (coordinate, (value, rate)) in
            self.coordinates.iter().zip(self.operating_point.coordinates.iter().zip(&self.operating_point.rates))
        {
            let _ = writeln!(
                out,
                "  {} = {}, {}.dot() = {}",
                coordinate.name,
                self.display(value),
                coordinate.name,
                self.display(rate)
            );
        }
        for (input, value) in self.inputs.iter().zip(&self.operating_point.inputs) {
            let _ = writeln!(out, "  {} = {}", input.name, self.display(value));
        }
        // Written only when present, so that models without them keep their fingerprints.
        for unknown in &self.operating_point.unknowns {
            let _ = writeln!(
                out,
                "  {} solved from the equation of {}",
                unknown.name, self.coordinates[unknown.coordinate].name
            );
        }
    }

    /// The canonical text's nondimensional form, independent variable, small parameter and
    /// period.
    fn write_analysis(&self, out: &mut String) {
        if let Some(nondimensional) = &self.analysis.nondimensional {
            let _ = writeln!(out, "nondimensional:");
            let _ = writeln!(out, "  tau = ({})*t", self.display(&nondimensional.time_rate));
            let _ = writeln!(out, "  energy = {}", self.display(&nondimensional.energy));
            for (coordinate, scale) in self.coordinates.iter().zip(&nondimensional.coordinate_scales) {
                let _ = writeln!(out, "  {} scaled by {}", coordinate.name, self.display(scale));
            }
        }
        if let Some(independent) = &self.independent {
            write_docs(out, &independent.docs);
            let _ = writeln!(
                out,
                "independent variable {} with rate {}",
                independent.name,
                self.display(&independent.rate)
            );
        }
        if let Some(small) = self.analysis.small_parameter {
            let _ = writeln!(out, "small parameter {}", self.parameters[small].name);
        }
        if let Some(period) = &self.analysis.period {
            let _ = writeln!(out, "period {}", self.display(period));
        }
    }

    /// The canonical text's formulation, when it is not empty.
    fn write_formulation(&self, out: &mut String) {
        let formulation = &self.formulation;
        if !formulation.is_empty() {
            let _ = writeln!(out, "formulation:");
            for (input, rate) in self.inputs.iter().zip(&formulation.input_rates) {
                if let Some(rate) = rate {
                    let _ = writeln!(out, "  {}.dot() = {}", input.name, self.display(rate));
                }
            }
            if !formulation.power.is_zero() {
                let _ = writeln!(out, "  power = {}", self.display(&formulation.power));
            }
            if !formulation.linear_in.is_empty() {
                let names: Vec<&str> =
                    formulation.linear_in.iter().map(|&i| self.coordinates[i].name.as_str()).collect();
                let _ = writeln!(out, "  first order in {}", names.join(", "));
            }
            for speed in &formulation.speeds {
                write_docs(out, &speed.docs);
                let _ = writeln!(out, "  speed {} = {}", speed.name, self.display(&speed.value));
            }
            if !formulation.state_layout.is_empty() {
                let names: Vec<String> =
                    formulation.state_layout.iter().map(|&entry| self.state_entry_name(entry)).collect();
                let _ = writeln!(out, "  state ({})", names.join(", "));
            }
            if formulation.without_operating_point {
                let _ = writeln!(out, "  no operating point");
            }
            for constraint in &formulation.constraints {
                write_docs(out, &constraint.docs);
                let kind = match constraint.kind {
                    ConstraintKind::Holonomic => "holonomic",
                    ConstraintKind::Rolling => "rolling",
                };
                let _ =
                    writeln!(out, "  {kind} constraint {}: {} = 0", constraint.name, self.display(&constraint.value));
            }
            let dependent: Vec<String> = formulation
                .dependent_coordinates
                .iter()
                .map(|&i| self.coordinates[i].name.clone())
                .chain(formulation.dependent_rates.iter().map(|&i| format!("{}.dot()", self.coordinates[i].name)))
                .collect();
            if !dependent.is_empty() {
                let _ = writeln!(out, "  dependent {}", dependent.join(", "));
            }
        }
    }

    /// The canonical text's groups and coefficients.
    fn write_analysis_definitions(&self, out: &mut String) {
        for (heading, list) in [("groups", &self.analysis.groups), ("coefficients", &self.analysis.coefficients)] {
            if list.is_empty() {
                continue;
            }
            let _ = writeln!(out, "{heading}:");
            for definition in list {
                write_docs(out, &definition.docs);
                let _ = writeln!(out, "  {} = {}", definition.name, self.display(&definition.value));
            }
        }
    }
}

/// An item's doc lines in the canonical text, indented under its heading.
fn write_docs(out: &mut String, docs: &str) {
    for line in docs.lines() {
        let _ = writeln!(out, "  /// {line}");
    }
}

/// The file name stem of a model named `name`: `snake_case`, without a raw identifier's `r#`.
pub(crate) fn file_stem_of(name: &str) -> String {
    let name = name.strip_prefix("r#").unwrap_or(name);
    let mut stem = String::new();
    let characters: Vec<char> = name.chars().collect();
    for (index, character) in characters.iter().enumerate() {
        if character.is_uppercase() {
            let previous_lower =
                index > 0 && (characters[index - 1].is_lowercase() || characters[index - 1].is_ascii_digit());
            let next_lower = characters.get(index + 1).is_some_and(|next| next.is_lowercase());
            if index > 0 && (previous_lower || next_lower) && !stem.ends_with('_') {
                stem.push('_');
            }
            stem.extend(character.to_lowercase());
        } else {
            stem.push(*character);
        }
    }
    stem
}
