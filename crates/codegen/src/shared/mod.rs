//! Lagrange's equations derived over the model's definitions as a DAG: each definition, and
//! each derivative of one, is a quantity computed once and named ([`Symbol::Shared`]), so the
//! derivation's size grows with the model rather than with how deeply its kinematics nest (a
//! chain's `R_k = R_{k−1} · rotation_123(…)` substituted and multiplied out grows
//! exponentially in k; kept shared, by a constant per link).
//!
//! The quantities form a tape in topological order (each in terms of those before it). The
//! momenta `p = ∂T/∂q̇` and the gradients of V, D and the power come from one reverse sweep each
//! (the adjoint of every quantity a new quantity); `M = ∂p/∂q̇`, the time derivative of `p` at
//! `q̈ = 0` and the residual's Jacobians come from forward sweeps, memoised per quantity and
//! direction. Every sweep is a loop over the tape, never a recursion through it.
//!
//! The expanded derivation of [`crate::lagrange`] gives the textbook's forms (sines of angle
//! sums, terms collected over the parameters) and remains the one for every model it can
//! expand; this one serves the models whose expansion the size limits refuse.

use crate::cas::{cas_symbol, from_atom, partials, to_atom, Atom, AtomView};
use crate::{DerivationError, Equations, ResidualJacobians, SizeUnit};
use lagrange_syntax::{parameter_samples, shared_values, state_samples, Expr, Model, Sample, Symbol};
use std::collections::{BTreeMap, HashMap};

mod constraints;

/// At most this many nodes in the CAS's form of one expression as the model writes it. The CAS
/// writes tan(a) as sin(a) cos(a)⁻¹, two copies of `a`, so tangents nested inline double at
/// each level (thirty would be 2³⁰ nodes, and took all the memory); through `let` definitions
/// each level is a quantity of its own and nothing doubles. The workspace's largest written
/// expression has a few thousand nodes.
pub const MAX_WRITTEN_ATOM_NODES: u128 = 2_000_000;

/// The nodes of `expr`'s atom ([`to_atom`]), saturating.
fn atom_nodes(expr: &Expr) -> u128 {
    match expr {
        Expr::Number(_) | Expr::Symbol(_) => 1,
        Expr::Add(items) | Expr::Mul(items) => {
            items.iter().fold(1u128, |total, item| total.saturating_add(atom_nodes(item)))
        }
        Expr::Pow(base, exponent) => atom_nodes(base).saturating_add(atom_nodes(exponent)).saturating_add(1),
        Expr::Call(lagrange_syntax::Function::Tan, argument) => {
            atom_nodes(argument).saturating_mul(2).saturating_add(3)
        }
        Expr::Call(_, argument) => atom_nodes(argument).saturating_add(1),
    }
}

/// At most this many shared quantities: the tape grows by a bounded factor of the model per
/// derivative taken, so a model past this is far beyond what generated code can hold.
pub const MAX_SHARED_QUANTITIES: u128 = 2_000_000;

/// Why a model cannot be derived over its definitions, when the expanded derivation refused it.
pub(crate) fn unsupported(model: &Model) -> Option<&'static str> {
    if !model.formulation.speeds.is_empty() || !model.formulation.state_layout.is_empty() {
        Some("generalized speeds")
    } else if model.independent.is_some() {
        Some("an independent variable")
    } else if !model.formulation.linear_in.is_empty() {
        Some("partial linearisation")
    } else if model.analysis.small_parameter.is_some() {
        Some("a small parameter")
    } else {
        None
    }
}

/// A set of the base variables a quantity depends on (coordinates, rates, accelerations,
/// inputs, time), as bits.
#[derive(Clone, Default, PartialEq, Eq)]
struct Bases(Vec<u64>);

impl Bases {
    fn insert(&mut self, bit: usize) {
        let word = bit / 64;
        if self.0.len() <= word {
            self.0.resize(word + 1, 0);
        }
        self.0[word] |= 1 << (bit % 64);
    }

    fn union(&mut self, other: &Bases) {
        if self.0.len() < other.0.len() {
            self.0.resize(other.0.len(), 0);
        }
        for (word, other) in self.0.iter_mut().zip(&other.0) {
            *word |= other;
        }
    }

    fn meets(&self, other: &Bases) -> bool {
        self.0.iter().zip(&other.0).any(|(a, b)| a & b != 0)
    }

    fn contains(&self, bit: usize) -> bool {
        self.0.get(bit / 64).is_some_and(|word| word & (1 << (bit % 64)) != 0)
    }
}

/// A value on the tape: an atom and the shared quantities it names.
#[derive(Clone)]
struct Value {
    atom: Atom,
    refs: Vec<usize>,
}

/// One shared quantity.
struct Entry {
    value: Value,
    /// The base variables its value names directly.
    direct: Bases,
    /// The base variables it depends on, directly or through the quantities it names.
    depends: Bases,
}

/// A direction of differentiation: `Σ ∂/∂x · rate_x` over base variables `x` (one variable
/// with rate 1 is a partial derivative; the coordinates with their rates, time with 1 and the
/// prescribed inputs with theirs is the time derivative).
struct Direction {
    rates: Vec<(usize, Atom)>,
    bases: Bases,
}

/// The tape of shared quantities and the derivatives taken along it.
struct Tape {
    entries: Vec<Entry>,
    /// The base variables, by bit.
    bases: Vec<Symbol>,
    bit_of: HashMap<Symbol, usize>,
    directions: Vec<Direction>,
    /// `(quantity, direction)` → its derivative (`None` where it is zero).
    derivatives: HashMap<(usize, usize), Option<Atom>>,
    /// Quantity → its value with every rate zero (for those that depend on a rate).
    at_rest: HashMap<usize, Atom>,
}

/// A partial derivative with what it is by: a slot of the bases asked for, or a quantity.
type Indexed = (usize, Atom);

fn variable_of(symbol: Symbol) -> Atom {
    Atom::var(cas_symbol(symbol))
}

impl Tape {
    fn new(model: &Model) -> Tape {
        let count = model.coordinates.len();
        let mut bases: Vec<Symbol> = Vec::new();
        bases.extend((0..count).map(Symbol::Coordinate));
        bases.extend((0..count).map(Symbol::Rate));
        bases.extend((0..count).map(Symbol::Acceleration));
        bases.extend((0..model.inputs.len()).map(Symbol::Input));
        bases.push(Symbol::Time);
        let bit_of = bases.iter().enumerate().map(|(bit, symbol)| (*symbol, bit)).collect();
        Tape {
            entries: Vec::new(),
            bases,
            bit_of,
            directions: Vec::new(),
            derivatives: HashMap::new(),
            at_rest: HashMap::new(),
        }
    }

    fn too_large(&self, what: &str) -> DerivationError {
        DerivationError::TooLarge {
            what: format!("{what}, derived over the definitions,"),
            size: self.entries.len() as u128,
            limit: MAX_SHARED_QUANTITIES,
            unit: SizeUnit::SharedQuantities,
        }
    }

    /// A value from an IR expression whose definitions are [`Symbol::Shared`] already: `what`
    /// the model writes (the kinetic energy, a definition), refused past
    /// [`MAX_WRITTEN_ATOM_NODES`].
    fn value(&self, expr: &Expr, what: &str) -> Result<Value, DerivationError> {
        let nodes = atom_nodes(expr);
        if nodes > MAX_WRITTEN_ATOM_NODES {
            return Err(DerivationError::TooLarge {
                what: format!("{what}, whose tangents nest inline,"),
                size: nodes,
                limit: MAX_WRITTEN_ATOM_NODES,
                unit: SizeUnit::Nodes,
            });
        }
        let mut refs: Vec<usize> = expr
            .symbols()
            .into_iter()
            .filter_map(|symbol| match symbol {
                Symbol::Shared(index) => Some(index),
                _ => None,
            })
            .collect();
        refs.sort_unstable();
        refs.dedup();
        // Only the derivation makes shared quantities; one in a model (built in code) names
        // nothing.
        if refs.last().is_some_and(|&last| last >= self.entries.len()) {
            return Err(DerivationError::Unsupported("a shared quantity written into the model".into()));
        }
        Ok(Value { atom: to_atom(expr)?, refs })
    }

    /// The shared quantities and the base variables an atom names, by one walk of it.
    fn names(&self, atom: &Atom) -> (Vec<usize>, Bases) {
        let mut refs = Vec::new();
        let mut direct = Bases::default();
        for symbol in crate::cas::symbols_in(atom) {
            match symbol {
                Symbol::Shared(index) => refs.push(index),
                other => {
                    if let Some(&bit) = self.bit_of.get(&other) {
                        direct.insert(bit);
                    }
                }
            }
        }
        refs.sort_unstable();
        (refs, direct)
    }

    /// The base variables an atom names.
    fn direct_bases(&self, atom: &Atom) -> Bases {
        self.names(atom).1
    }

    /// Appends `value` as the next shared quantity (the atom walked once for what it names
    /// directly, the rest from the quantities it names), and returns its index.
    fn push(&mut self, value: Value) -> usize {
        let direct = self.direct_bases(&value.atom);
        let mut depends = direct.clone();
        for &index in &value.refs {
            depends.union(&self.entries[index].depends);
        }
        self.entries.push(Entry { value, direct, depends });
        self.entries.len() - 1
    }

    /// `value` as an atom to use: itself if it is a number or one variable, else a new shared
    /// quantity holding it.
    fn intern(&mut self, value: Value) -> Result<Atom, DerivationError> {
        if value.refs.len() <= 1 && matches!(value.atom.as_view(), AtomView::Num(_) | AtomView::Var(_)) {
            return Ok(value.atom);
        }
        if self.entries.len() as u128 >= MAX_SHARED_QUANTITIES {
            return Err(self.too_large("the equations"));
        }
        let index = self.push(value);
        Ok(variable_of(Symbol::Shared(index)))
    }

    fn direction(&mut self, rates: Vec<(Symbol, Atom)>) -> usize {
        let mut bases = Bases::default();
        let rates: Vec<(usize, Atom)> = rates
            .into_iter()
            .filter_map(|(symbol, rate)| self.bit_of.get(&symbol).map(|&bit| (bit, rate)))
            .inspect(|(bit, _)| bases.insert(*bit))
            .collect();
        self.directions.push(Direction { rates, bases });
        self.directions.len() - 1
    }

    /// The derivative of `value` along `direction`, with the derivatives of the quantities it
    /// names taken first (in index order, without recursion).
    fn derivative(&mut self, value: &Value, direction: usize) -> Result<Value, DerivationError> {
        let needed: Vec<usize> = value
            .refs
            .iter()
            .copied()
            .filter(|&index| self.entries[index].depends.meets(&self.directions[direction].bases))
            .collect();
        for &index in &needed {
            self.entry_derivative(index, direction)?;
        }
        let direct = self.direct_bases(&value.atom);
        Ok(self.chain_rule(value, &direct, &needed, direction))
    }

    /// `Σ_x ∂value/∂x · rate_x + Σ_s ∂value/∂s · s'` with the named quantities' derivatives `s'`
    /// known.
    fn chain_rule(&self, value: &Value, direct: &Bases, named: &[usize], direction: usize) -> Value {
        let mut variables = Vec::new();
        let mut factors = Vec::new();
        for (bit, rate) in &self.directions[direction].rates {
            if direct.contains(*bit) {
                variables.push(cas_symbol(self.bases[*bit]));
                factors.push(rate);
            }
        }
        for &index in named {
            if let Some(Some(derivative)) = self.derivatives.get(&(index, direction)) {
                variables.push(cas_symbol(Symbol::Shared(index)));
                factors.push(derivative);
            }
        }
        let terms: Vec<Atom> = partials(&value.atom, &variables)
            .into_iter()
            .zip(factors)
            .map(|(partial, factor)| partial * factor)
            .collect();
        let atom = Atom::add_many(terms.iter());
        let (refs, _) = self.names(&atom);
        Value { atom, refs }
    }

    /// Memoises the derivative of quantity `index` along `direction`, and of every quantity it
    /// depends on through.
    fn entry_derivative(&mut self, index: usize, direction: usize) -> Result<(), DerivationError> {
        let mut stack = vec![index];
        while let Some(&top) = stack.last() {
            if self.derivatives.contains_key(&(top, direction)) {
                stack.pop();
                continue;
            }
            let bases = &self.directions[direction].bases;
            let pending: Vec<usize> = self.entries[top]
                .value
                .refs
                .iter()
                .copied()
                .filter(|&inner| {
                    self.entries[inner].depends.meets(bases) && !self.derivatives.contains_key(&(inner, direction))
                })
                .collect();
            if !pending.is_empty() {
                stack.extend(pending);
                continue;
            }
            stack.pop();
            let entry = &self.entries[top];
            let named: Vec<usize> =
                entry.value.refs.iter().copied().filter(|&inner| self.entries[inner].depends.meets(bases)).collect();
            let derivative = self.chain_rule(&entry.value.clone(), &entry.direct.clone(), &named, direction);
            let derivative = if derivative.atom.is_zero() { None } else { Some(self.intern(derivative)?) };
            self.derivatives.insert((top, direction), derivative);
        }
        Ok(())
    }

    /// `∂value/∂x` for each base variable `x` of `by`, in one reverse sweep: the adjoint of
    /// every quantity `value` depends on through is a new quantity.
    fn gradient(&mut self, value: &Value, by: &[Symbol]) -> Result<Vec<Value>, DerivationError> {
        let mut wanted = Bases::default();
        let bits: Vec<usize> = by.iter().map(|symbol| self.bit_of[symbol]).collect();
        for &bit in &bits {
            wanted.insert(bit);
        }
        let mut results: Vec<Vec<Atom>> = vec![Vec::new(); by.len()];
        let mut contributions: BTreeMap<usize, Vec<Atom>> = BTreeMap::new();
        let (by_bases, by_quantities) = self.partials_by(value, &self.direct_bases(&value.atom), &bits, &wanted);
        for (slot, partial) in by_bases {
            results[slot].push(partial);
        }
        for (index, partial) in by_quantities {
            contributions.entry(index).or_default().push(partial);
        }
        while let Some((index, terms)) = contributions.pop_last() {
            let sum = Atom::add_many(terms.iter());
            if sum.is_zero() {
                continue;
            }
            let refs = self.refs_of_new(&sum);
            let adjoint = self.intern(Value { atom: sum, refs })?;
            let (by_bases, by_quantities) =
                self.partials_by(&self.entries[index].value, &self.entries[index].direct, &bits, &wanted);
            for (slot, partial) in by_bases {
                results[slot].push(&adjoint * partial);
            }
            for (inner, partial) in by_quantities {
                contributions.entry(inner).or_default().push(&adjoint * partial);
            }
        }
        results
            .into_iter()
            .map(|terms| {
                let atom = Atom::add_many(terms.iter());
                let refs = self.refs_of_new(&atom);
                Ok(Value { atom, refs })
            })
            .collect()
    }

    /// The partials of one quantity in a reverse sweep: by the bases of `bits` it holds directly
    /// (`(slot in bits, ∂/∂base)`) and by the quantities it names that depend on one of `wanted`
    /// (`(quantity, ∂/∂quantity)`).
    fn partials_by(
        &self,
        value: &Value,
        direct: &Bases,
        bits: &[usize],
        wanted: &Bases,
    ) -> (Vec<Indexed>, Vec<Indexed>) {
        let slots: Vec<usize> = (0..bits.len()).filter(|&slot| direct.contains(bits[slot])).collect();
        let inner: Vec<usize> =
            value.refs.iter().copied().filter(|&index| self.entries[index].depends.meets(wanted)).collect();
        let variables: Vec<_> = slots
            .iter()
            .map(|&slot| cas_symbol(self.bases[bits[slot]]))
            .chain(inner.iter().map(|&index| cas_symbol(Symbol::Shared(index))))
            .collect();
        let mut found = partials(&value.atom, &variables).into_iter();
        let by_bases: Vec<Indexed> = slots.into_iter().zip(found.by_ref()).collect();
        let by_quantities: Vec<Indexed> = inner.into_iter().zip(found).collect();
        (by_bases, by_quantities)
    }

    /// The Jacobian of `entries` along `directions` (one column each), rows the entries.
    fn jacobian(&mut self, entries: &[Value], directions: &[usize]) -> Result<Vec<Vec<Expr>>, DerivationError> {
        entries
            .iter()
            .map(|entry| {
                directions.iter().map(|&direction| from_atom(&self.derivative(entry, direction)?.atom)).collect()
            })
            .collect()
    }

    /// `value` with every rate zero: each quantity it depends on through that holds a rate is
    /// taken at rest once (in index order, without recursion), as a new quantity.
    fn at_rest(&mut self, value: &Value) -> Result<Value, DerivationError> {
        let rates = self.rate_bases();
        let moving: Vec<usize> =
            value.refs.iter().copied().filter(|&index| self.entries[index].depends.meets(&rates)).collect();
        for &index in &moving {
            let mut stack = vec![index];
            while let Some(&top) = stack.last() {
                if self.at_rest.contains_key(&top) {
                    stack.pop();
                    continue;
                }
                let pending: Vec<usize> = self.entries[top]
                    .value
                    .refs
                    .iter()
                    .copied()
                    .filter(|&inner| self.entries[inner].depends.meets(&rates) && !self.at_rest.contains_key(&inner))
                    .collect();
                if !pending.is_empty() {
                    stack.extend(pending);
                    continue;
                }
                stack.pop();
                let still = self.substituted_at_rest(&self.entries[top].value.clone(), &rates);
                let atom = self.intern(still)?;
                self.at_rest.insert(top, atom);
            }
        }
        Ok(self.substituted_at_rest(value, &rates))
    }

    /// `value` with its rates zero and the moving quantities it names at rest (known).
    fn substituted_at_rest(&self, value: &Value, rates: &Bases) -> Value {
        let mut pairs: Vec<(Atom, Atom)> = (0..self.bases.len())
            .filter(|&bit| rates.contains(bit))
            .map(|bit| (variable_of(self.bases[bit]), Atom::num(0)))
            .collect();
        for &index in &value.refs {
            if let Some(rest) = self.at_rest.get(&index) {
                pairs.push((variable_of(Symbol::Shared(index)), rest.clone()));
            }
        }
        let atom = crate::cas::Substitution::new(pairs).apply(&value.atom);
        let (refs, _) = self.names(&atom);
        Value { atom, refs }
    }

    /// The bits of the rates.
    fn rate_bases(&self) -> Bases {
        let mut rates = Bases::default();
        for (bit, symbol) in self.bases.iter().enumerate() {
            if matches!(symbol, Symbol::Rate(_)) {
                rates.insert(bit);
            }
        }
        rates
    }

    /// The shared quantities a freshly built atom names.
    fn refs_of_new(&self, atom: &Atom) -> Vec<usize> {
        self.names(atom).0
    }

    /// A value interned as one quantity (if it is not a number or one variable already).
    fn interned(&mut self, value: Value) -> Result<Value, DerivationError> {
        let atom = self.intern(value)?;
        let refs = self.refs_of_new(&atom);
        Ok(Value { atom, refs })
    }
}

/// `expr` with the model's definitions named as the shared quantities of the same index.
fn with_shared_definitions(expr: &Expr) -> Expr {
    expr.map_symbols(&mut |symbol| match symbol {
        Symbol::Definition(index) => Expr::Symbol(Symbol::Shared(index)),
        other => Expr::Symbol(other),
    })
}

/// Derives `M(q, t) q̈ = f(q, q̇, t, u)` over the model's definitions, keeping every one of them
/// (and every derivative of one) a shared quantity: what [`crate::derive_equations`] does for
/// a model too large to expand. The equations are the same functions as the expanded ones,
/// written through [`Equations::shared`].
///
/// Models with generalized speeds, an independent variable, partial linearisation or a small
/// parameter are derived by expansion only.
pub fn derive_over_definitions(model: &Model) -> Result<Equations, DerivationError> {
    crate::hold_symbolica_lock();
    if let Some(what) = unsupported(model) {
        return Err(DerivationError::Unsupported(format!("{what} in a derivation over the definitions")));
    }
    derive_shared(model)
}

pub(crate) fn derive_shared(model: &Model) -> Result<Equations, DerivationError> {
    let count = model.coordinates.len();
    let mut tape = Tape::new(model);
    for definition in &model.definitions {
        let value =
            tape.value(&with_shared_definitions(&definition.value), &format!("the definition `{}`", definition.name))?;
        tape.push(value);
    }
    let read = |tape: &Tape, expr: &Expr, what: &str| tape.value(&with_shared_definitions(expr), what);
    let kinetic = read(&tape, &model.kinetic, "the kinetic energy")?;
    let potential = read(&tape, &model.potential, "the potential energy")?;
    let dissipation = read(&tape, &model.dissipation, "the dissipation function")?;
    let power = read(&tape, &model.formulation.power, "the power of the applied forces")?;
    let coordinates: Vec<Symbol> = (0..count).map(Symbol::Coordinate).collect();
    let rates: Vec<Symbol> = (0..count).map(Symbol::Rate).collect();
    let by_both: Vec<Symbol> = coordinates.iter().chain(&rates).copied().collect();
    let kinetic_gradient = tape.gradient(&kinetic, &by_both)?;
    let (kinetic_by_coordinates, momenta) = kinetic_gradient.split_at(count);
    let momenta: Vec<Value> =
        momenta.iter().cloned().map(|momentum| tape.interned(momentum)).collect::<Result<_, _>>()?;
    let potential_gradient = tape.gradient(&potential, &coordinates)?;
    let dissipation_gradient = tape.gradient(&dissipation, &rates)?;
    let generalized = if power.atom.is_zero() { None } else { Some(tape.gradient(&power, &rates)?) };

    // M = ∂p/∂q̇, the upper triangle (mixed partials commute).
    let rate_directions: Vec<usize> =
        (0..count).map(|j| tape.direction(vec![(Symbol::Rate(j), Atom::num(1))])).collect();
    let mut mass: Vec<Vec<Option<Value>>> = vec![vec![None; count]; count];
    for i in 0..count {
        for j in i..count {
            let entry = tape.derivative(&momenta[i], rate_directions[j])?;
            let entry = tape.interned(entry)?;
            mass[i][j] = Some(entry.clone());
            mass[j][i] = Some(entry);
        }
    }
    let mass: Vec<Vec<Value>> =
        mass.into_iter().map(|row| row.into_iter().map(|entry| entry.unwrap_or_else(zero)).collect()).collect();

    // f = Q + ∂T/∂q − ∂V/∂q − ∂D/∂q̇ − dp/dt|_{q̈ = 0}, the last the chain rule through q, t and
    // the prescribed inputs.
    let mut motion: Vec<(Symbol, Atom)> =
        (0..count).map(|j| (Symbol::Coordinate(j), variable_of(Symbol::Rate(j)))).collect();
    motion.push((Symbol::Time, Atom::num(1)));
    for index in 0..model.inputs.len() {
        if let Some(rate) = model.input_rate(index) {
            motion.push((Symbol::Input(index), to_atom(&model.expand(rate))?));
        }
    }
    let motion = tape.direction(motion);
    let mut forcing = Vec::with_capacity(count);
    for i in 0..count {
        let momentum_rate = tape.derivative(&momenta[i], motion)?;
        let mut terms = vec![
            tape.value(
                &with_shared_definitions(&model.forces[i]),
                &format!("the generalized force on `{}`", model.coordinates[i].name),
            )?
            .atom,
            kinetic_by_coordinates[i].atom.clone(),
            -&potential_gradient[i].atom,
            -&dissipation_gradient[i].atom,
            -&momentum_rate.atom,
        ];
        if let Some(generalized) = &generalized {
            terms.push(generalized[i].atom.clone());
        }
        let atom = Atom::add_many(terms.iter());
        let refs = tape.refs_of_new(&atom);
        forcing.push(tape.interned(Value { atom, refs })?);
    }

    // The residual r = M q̈ − f and its Jacobians by q, q̇ and u, with `M q̈` the derivative of
    // the momenta along q̈ (one sweep, where the n² entries of M each differentiated by every
    // coordinate would be n³ sweeps).
    let accelerating =
        tape.direction((0..count).map(|j| (Symbol::Rate(j), variable_of(Symbol::Acceleration(j)))).collect());
    let residual: Vec<Value> = (0..count)
        .map(|i| {
            let inertial = tape.derivative(&momenta[i], accelerating)?;
            let atom = &inertial.atom - &forcing[i].atom;
            let refs = tape.refs_of_new(&atom);
            Ok(Value { atom, refs })
        })
        .collect::<Result<_, DerivationError>>()?;
    let coordinate_directions: Vec<usize> =
        (0..count).map(|j| tape.direction(vec![(Symbol::Coordinate(j), Atom::num(1))])).collect();
    let input_directions: Vec<usize> =
        (0..model.inputs.len()).map(|k| tape.direction(vec![(Symbol::Input(k), Atom::num(1))])).collect();
    let jacobians = ResidualJacobians {
        by_coordinates: tape.jacobian(&residual, &coordinate_directions)?,
        by_rates: tape.jacobian(&residual, &rate_directions)?,
        by_inputs: tape.jacobian(&residual, &input_directions)?,
    };
    let directions = constraints::Directions {
        coordinates: &coordinate_directions,
        rates: &rate_directions,
        inputs: &input_directions,
        motion,
    };
    let constraints = constraints::constraint_equations(&mut tape, model, &forcing, &directions)?;
    let shared: Vec<Expr> = tape.entries.iter().map(|entry| from_atom(&entry.value.atom)).collect::<Result<_, _>>()?;
    let expr = |value: &Value| from_atom(&value.atom);
    let equations = Equations {
        mass_matrix: mass.iter().map(|row| row.iter().map(expr).collect::<Result<_, _>>()).collect::<Result<_, _>>()?,
        forcing: forcing.iter().map(expr).collect::<Result<_, _>>()?,
        kinetic: expr(&kinetic)?,
        potential: expr(&potential)?,
        dissipation: expr(&dissipation)?,
        outputs: model.outputs.iter().map(|output| with_shared_definitions(&output.value)).collect(),
        applied_forces: match &generalized {
            None => Vec::new(),
            Some(generalized) => (0..count)
                .map(|i| Ok(with_shared_definitions(&model.forces[i]) + from_atom(&generalized[i].atom)?))
                .collect::<Result<_, DerivationError>>()?,
        },
        first_order: None,
        speeds: None,
        constraints,
        jacobians,
        shared,
        momenta: momenta.iter().map(expr).collect::<Result<_, _>>()?,
    };
    check_rates(model, &equations)?;
    Ok(equations)
}

fn zero() -> Value {
    Value { atom: Atom::num(0), refs: Vec::new() }
}

/// `M` must not depend on the rates (T quadratic in them), nor the generalized forces of the
/// power (P linear in them): checked numerically at sampled states, two rate samples each,
/// since the quantities are not expanded.
fn check_rates(model: &Model, equations: &Equations) -> Result<(), DerivationError> {
    let count = model.coordinates.len();
    let parameters = parameter_samples(model.parameters.len());
    let coordinates = state_samples(count, 29);
    let inputs = state_samples(model.inputs.len(), 31);
    // The quantities come in order, each naming only earlier ones, so M and the applied forces
    // need those up to the last they name: not the residual's Jacobians, derived after them.
    let needed = equations
        .mass_matrix
        .iter()
        .flatten()
        .chain(&equations.applied_forces)
        .flat_map(Expr::symbols)
        .filter_map(|symbol| match symbol {
            Symbol::Shared(index) => Some(index + 1),
            _ => None,
        })
        .max()
        .unwrap_or(0)
        .min(equations.shared.len());
    let at = |rates: &[f64]| {
        let sample = Sample {
            parameters: &parameters[0],
            solutions: &[],
            time: 0.7,
            coordinates: &coordinates,
            rates,
            inputs: &inputs,
        };
        let shared = shared_values(&equations.shared[..needed], &sample);
        let mass: Vec<Vec<f64>> = equations
            .mass_matrix
            .iter()
            .map(|row| row.iter().map(|entry| entry.evaluate_with_shared(&sample, &shared)).collect())
            .collect();
        let applied: Vec<f64> =
            equations.applied_forces.iter().map(|force| force.evaluate_with_shared(&sample, &shared)).collect();
        (mass, applied)
    };
    let (first, second) = (state_samples(count, 37), state_samples(count, 41));
    let ((mass_first, applied_first), (mass_second, applied_second)) = (at(&first), at(&second));
    // A NaN differs from everything.
    let differs = |a: f64, b: f64| (a - b).abs().is_nan() || (a - b).abs() > 1e-9 * a.abs().max(b.abs()).max(1.0);
    for i in 0..count {
        for j in 0..count {
            if differs(mass_first[i][j], mass_second[i][j]) {
                return Err(DerivationError::NotQuadraticInRates {
                    entry: format!("M[{}][{}]", model.coordinates[i].name, model.coordinates[j].name),
                    rate: "the rates".into(),
                });
            }
        }
    }
    for i in 0..applied_first.len() {
        if differs(applied_first[i], applied_second[i]) {
            return Err(DerivationError::PowerNotLinearInRates {
                coordinate: model.coordinates[i].name.clone(),
                rate: "the rates".into(),
            });
        }
    }
    Ok(())
}
