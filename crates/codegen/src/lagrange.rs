//! Lagrange's equations from T, V, D and Q.
//!
//! With `p = ∂T/∂q̇`, `d/dt p_i = Σ_j (∂p_i/∂q̇_j) q̈_j + Σ_j (∂p_i/∂q_j) q̇_j + ∂p_i/∂t`, so
//! `d/dt(∂T/∂q̇) − ∂T/∂q + ∂V/∂q + ∂D/∂q̇ = Q` becomes `M q̈ = f` with `M_ij = ∂p_i/∂q̇_j` and
//! `f_i = Q_i + ∂T/∂q_i − ∂V/∂q_i − ∂D/∂q̇_i − Σ_j (∂p_i/∂q_j) q̇_j − ∂p_i/∂t`.

use crate::cas::algebra::simplify;
use crate::cas::{cas_symbol, from_atom, is_zero, to_atom, Atom, AtomCore, Substitution, Variable};
use crate::{DerivationError, Equations, SizeUnit};
use lagrange_syntax::{Expr, Model, Symbol};

/// Models with more coordinates than this keep Symbolica's structural form: expanding products
/// of sums grows the n-link chain's equations like n⁴, while the unexpanded form grows like n³
/// and shares far more in the emitted code. Smaller models are expanded and simplified, which
/// reads better (a rigid link's `l²(sin² + cos²)` becomes `l²`).
pub const STRUCTURAL_ABOVE: usize = 4;

/// The most terms an energy, force or power may have once its powers and products of sums are
/// multiplied out (the derivation expands them): far above the workspace's largest models, far
/// below what would exhaust memory or time.
pub const MAX_EXPANDED_TERMS: u128 = 2_000_000;

/// The most nodes an expression may have with its definitions substituted (chained definitions
/// that each use the previous one twice double at each step).
pub const MAX_SUBSTITUTED_NODES: u128 = 20_000_000;

/// The deepest an expression may be with its definitions substituted: the language limits
/// nesting within one expression, but a chain of definitions each wrapping the previous one
/// (`let a2 = sin(a1);`) nests once per definition, and differentiation recurses that deep.
pub const MAX_SUBSTITUTED_DEPTH: u128 = 2_000;

/// The most nodes the second derivatives of an energy, force or power may have multiplied out
/// (estimated as their terms times the nodes of the largest term): 27 times the workspace's
/// largest (the elastic satellite's power, 3.8·10⁸, derived in 0.3 s). Nested functions reach
/// it quickly, since each term holds the whole argument: nine nested tangents are 1.1·10⁹ and
/// derive in 1.3 s, ten are 8.6·10⁹ and take 8 s and 2.4 GB, twelve would take minutes and
/// more than 14 GB.
pub const MAX_EXPANDED_NODES: u128 = 10_000_000_000;

/// The largest exact number, in bits, that an expression may make the derivation compute
/// (`2^3000000000` is exact in Symbolica and would take hours): far above the 128 bits an
/// emitted constant may have, far below what takes measurable time.
pub const MAX_CONSTANT_BITS: u128 = 4096;

/// The size of an expression with its definitions substituted and everything multiplied out.
#[derive(Clone, Copy)]
struct Measure {
    nodes: u128,
    terms: u128,
    /// The most nodes of one of those terms.
    term_nodes: u128,
    /// The terms of its derivatives by the variables of the first differentiation, multiplied
    /// out and summed over the variables.
    first_derivative_terms: u128,
    /// The same by any variable (coordinates, rates, time, inputs).
    derivative_terms: u128,
    /// The terms of its second derivatives, by a variable of the first kind and then any,
    /// summed over the pairs.
    second_derivative_terms: u128,
    depth: u128,
    /// An upper bound on the bits of the exact numbers its expansion holds (`log₂` of the
    /// largest numerator or denominator, 0 for 0 and ±1).
    bits: u128,
    /// Its value, when it is a constant (numbers and bound symbols only).
    value: Option<f64>,
}

impl Measure {
    /// A symbol's.
    const LEAF: Measure = Measure {
        nodes: 1,
        terms: 1,
        term_nodes: 1,
        first_derivative_terms: 0,
        derivative_terms: 0,
        second_derivative_terms: 0,
        depth: 1,
        bits: 0,
        value: None,
    };

    /// A node's, from its children's, the terms of its expansion and derivatives, its bits and
    /// its value.
    fn node(children: &[Measure], expansion: Expansion, bits: u128, value: Option<f64>) -> Measure {
        Measure {
            nodes: children.iter().fold(1u128, |nodes, child| nodes.saturating_add(child.nodes)),
            // Set by the caller where it differs.
            term_nodes: 1,
            terms: expansion.terms,
            first_derivative_terms: expansion.first_a,
            derivative_terms: expansion.first_b,
            second_derivative_terms: expansion.second,
            depth: 1 + children.iter().map(|child| child.depth).max().unwrap_or(0),
            bits,
            value,
        }
    }

    /// The nodes of its expansion.
    fn expanded_nodes(&self) -> u128 {
        self.terms.saturating_mul(self.term_nodes)
    }
}

/// `log₂` of the larger of a rational's numerator and denominator, rounded down.
fn bits_of(value: &lagrange_syntax::Rational) -> u128 {
    u128::from(value.bits()).saturating_sub(1)
}

/// A positive integer's value, saturating at `u128::MAX`; `None` for other numbers.
fn positive_integer(value: &lagrange_syntax::Rational) -> Option<u128> {
    (value.is_integer() && value.is_positive()).then(|| value.to_integer().map_or(u128::MAX, i128::unsigned_abs))
}

/// How many times an exponent multiplies its base's bits: `⌈|e|⌉`, saturating.
fn exponent_multiplier(exponent: &Measure) -> u128 {
    match exponent.value {
        Some(value) if value.is_finite() => value.abs().ceil().min(u128::MAX as f64) as u128,
        Some(_) => u128::MAX,
        // A symbolic exponent stays symbolic: `2^k` is never computed.
        None => 1,
    }
}

/// Sizes of expressions without building them, memoised per definition and saturating, so that
/// a chain of definitions is measured in linear time however large its expansion would be.
struct Size<'a> {
    model: &'a Model,
    /// Symbols that stand for known expressions (the operating point's values).
    bound: std::collections::HashMap<Symbol, Measure>,
    /// Whether the first derivatives counted are by the rates only (the kinetic energy, the
    /// dissipation and the power are differentiated by the rates first), or by any variable.
    first_by_rates: bool,
    definitions: Vec<Option<Measure>>,
    /// Every definition before this one is measured.
    measured: usize,
}

impl Size<'_> {
    fn of(&mut self, expr: &Expr) -> Measure {
        match expr {
            Expr::Number(value) => Measure { bits: bits_of(value), value: Some(value.to_f64()), ..Measure::LEAF },
            Expr::Symbol(Symbol::Definition(index)) => {
                if let Some(Some(measure)) = self.definitions.get(*index) {
                    return *measure;
                }
                // Definitions refer only to earlier ones, so this recursion is as deep as the
                // expression, not the chain: measure them in order first.
                while self.measured < *index && self.measured < self.model.definitions.len() {
                    let earlier = self.measured;
                    self.measured += 1;
                    if self.definitions[earlier].is_none() {
                        let model = self.model;
                        let measure = self.of(&model.definitions[earlier].value);
                        self.definitions[earlier] = Some(measure);
                    }
                }
                let model = self.model;
                let measure = match model.definitions.get(*index) {
                    Some(definition) => self.of(&definition.value),
                    None => Measure::LEAF,
                };
                if let Some(slot) = self.definitions.get_mut(*index) {
                    *slot = Some(measure);
                }
                measure
            }
            Expr::Symbol(symbol) => match self.bound.get(symbol) {
                Some(measure) => *measure,
                // The variables of the derivation's derivatives.
                None if matches!(
                    symbol,
                    Symbol::Coordinate(_) | Symbol::Rate(_) | Symbol::Time | Symbol::Independent | Symbol::Input(_)
                ) =>
                {
                    let first = !self.first_by_rates || matches!(symbol, Symbol::Rate(_));
                    Measure { first_derivative_terms: u128::from(first), derivative_terms: 1, ..Measure::LEAF }
                }
                None => Measure::LEAF,
            },
            Expr::Add(items) => {
                let children: Vec<Measure> = items.iter().map(|item| self.of(item)).collect();
                let expansion = children.iter().fold(Expansion::ZERO, |sum, child| sum.plus(Expansion::of(child)));
                // A sum of numbers carries at most one bit per doubling of its terms.
                let bits = children
                    .iter()
                    .map(|child| child.bits)
                    .max()
                    .unwrap_or(0)
                    .saturating_add(log2_ceil(expansion.terms));
                let value = children.iter().map(|child| child.value).sum();
                let term_nodes = children.iter().map(|child| child.term_nodes).max().unwrap_or(1);
                Measure { term_nodes, ..Measure::node(&children, expansion, bits, value) }
            }
            Expr::Mul(items) => {
                let children: Vec<Measure> = items.iter().map(|item| self.of(item)).collect();
                let expansion =
                    children.iter().fold(Expansion::ONE, |product, child| product.times(Expansion::of(child)));
                let bits = children.iter().fold(0u128, |bits, child| bits.saturating_add(child.bits));
                let value = children.iter().map(|child| child.value).product();
                // A term of the product is a term of each factor.
                let term_nodes = children.iter().fold(1u128, |nodes, child| nodes.saturating_add(child.term_nodes));
                Measure { term_nodes, ..Measure::node(&children, expansion, bits, value) }
            }
            Expr::Pow(base, exponent) => self.power(base, exponent),
            Expr::Call(function, argument) => self.call(*function, argument),
        }
    }

    /// `base^exponent`'s.
    fn power(&mut self, base: &Expr, exponent: &Expr) -> Measure {
        let children = [self.of(base), self.of(exponent)];
        let (b, e) = (Expansion::of(&children[0]), Expansion::of(&children[1]));
        let expansion = match exponent {
            // (t terms)^n multiplies out into C(t + n − 1, n) terms, and its derivative
            // n b^(n−1) b' into C(t + n − 2, n − 1) times b''s.
            Expr::Number(value) if positive_integer(value).is_some() => {
                let n = positive_integer(value).unwrap_or(u128::MAX);
                let power = |k: u128| if b.terms <= 1 || k == 0 { 1 } else { multichoose(b.terms, k) };
                let squared = if n >= 2 { power(n - 2).saturating_mul(b.first_a.saturating_mul(b.first_b)) } else { 0 };
                Expansion {
                    terms: power(n),
                    first_a: power(n - 1).saturating_mul(b.first_a),
                    first_b: power(n - 1).saturating_mul(b.first_b),
                    second: squared.saturating_add(power(n - 1).saturating_mul(b.second)),
                }
            }
            // b^n stays one factor: n b^(n−1) b', then n (n−1) b^(n−2) b'^2 + n b^(n−1) b''.
            Expr::Number(_) => Expansion {
                terms: 1,
                first_a: b.first_a,
                first_b: b.first_b,
                second: b.first_a.saturating_mul(b.first_b).saturating_add(b.second),
            },
            // b^e (e' ln b + e b'/b).
            _ => {
                let first_a = e.first_a.saturating_add(e.terms.saturating_mul(b.first_a));
                let first_b = e.first_b.saturating_add(e.terms.saturating_mul(b.first_b));
                let second = first_a
                    .saturating_mul(first_b)
                    .saturating_add(e.second)
                    .saturating_add(e.terms.saturating_mul(b.second))
                    .saturating_add(e.first_a.saturating_mul(b.first_b))
                    .saturating_add(e.first_b.saturating_mul(b.first_a));
                Expansion { terms: 1, first_a, first_b, second }
            }
        };
        // (p/q)^n is exact: n times the bits, plus the multinomial coefficients'.
        let multiplier = exponent_multiplier(&children[1]);
        let bits = children[0]
            .bits
            .saturating_add(log2_ceil(children[0].terms))
            .saturating_mul(multiplier)
            .max(children[1].bits);
        let value = match (children[0].value, children[1].value) {
            (Some(base), Some(exponent)) => Some(base.powf(exponent)),
            _ => None,
        };
        let term_nodes = match exponent {
            // A product of n terms of the base.
            Expr::Number(value) if positive_integer(value).is_some() && children[0].terms > 1 => {
                children[0].term_nodes.saturating_mul(positive_integer(value).unwrap_or(u128::MAX))
            }
            _ => children[0].expanded_nodes().saturating_add(children[1].expanded_nodes()).saturating_add(1),
        };
        Measure { term_nodes, ..Measure::node(&children, expansion, bits, value) }
    }

    /// `function(argument)`'s.
    fn call(&mut self, function: lagrange_syntax::Function, argument: &Expr) -> Measure {
        let argument = self.of(argument);
        let value = argument.value.map(|argument| function.apply(argument));
        // f(a)' = f'(a) a', f(a)'' = f''(a) a'^2 + f'(a) a''.
        let a = Expansion::of(&argument);
        let call = Expansion {
            terms: 1,
            first_a: a.first_a,
            first_b: a.first_b,
            second: a.first_a.saturating_mul(a.first_b).saturating_add(a.second),
        };
        if function == lagrange_syntax::Function::Tan {
            // The CAS writes tan(a) as sin(a) cos(a)^-1, two copies of `a` (atoms are
            // trees): nested tangents double at each level.
            let mut measure = Measure::node(&[argument, argument], call.times(call), argument.bits, value);
            measure.depth += 1;
            measure.term_nodes = argument.expanded_nodes().saturating_mul(2).saturating_add(3);
            measure
        } else {
            // The argument, multiplied out, whole in each term.
            Measure {
                term_nodes: argument.expanded_nodes().saturating_add(1),
                ..Measure::node(&[argument], call, argument.bits, value)
            }
        }
    }
}

/// The terms of an expression, of its derivative and of its second derivative (by any one
/// symbol), multiplied out: the derivation expands all three, and the product rule multiplies
/// them (`tan(tan(…(x)))`'s second derivative has about 4ⁿ terms).
#[derive(Clone, Copy)]
struct Expansion {
    terms: u128,
    /// By the variables of the first differentiation.
    first_a: u128,
    /// By any variable.
    first_b: u128,
    second: u128,
}

impl Expansion {
    const ZERO: Expansion = Expansion { terms: 0, first_a: 0, first_b: 0, second: 0 };
    const ONE: Expansion = Expansion { terms: 1, first_a: 0, first_b: 0, second: 0 };

    fn of(measure: &Measure) -> Expansion {
        Expansion {
            terms: measure.terms,
            first_a: measure.first_derivative_terms,
            first_b: measure.derivative_terms,
            second: measure.second_derivative_terms,
        }
    }

    fn plus(self, other: Expansion) -> Expansion {
        Expansion {
            terms: self.terms.saturating_add(other.terms),
            first_a: self.first_a.saturating_add(other.first_a),
            first_b: self.first_b.saturating_add(other.first_b),
            second: self.second.saturating_add(other.second),
        }
    }

    /// The product rule: (fg)_x = f_x g + f g_x, (fg)_xy = f_xy g + f_x g_y + f_y g_x + f g_xy.
    fn times(self, other: Expansion) -> Expansion {
        Expansion {
            terms: self.terms.saturating_mul(other.terms),
            first_a: self.first_a.saturating_mul(other.terms).saturating_add(self.terms.saturating_mul(other.first_a)),
            first_b: self.first_b.saturating_mul(other.terms).saturating_add(self.terms.saturating_mul(other.first_b)),
            second: self
                .second
                .saturating_mul(other.terms)
                .saturating_add(self.first_a.saturating_mul(other.first_b))
                .saturating_add(self.first_b.saturating_mul(other.first_a))
                .saturating_add(self.terms.saturating_mul(other.second)),
        }
    }
}

/// `⌈log₂ n⌉` (0 for n ≤ 1).
fn log2_ceil(n: u128) -> u128 {
    if n <= 1 {
        0
    } else {
        128 - (n - 1).leading_zeros() as u128
    }
}

/// `C(t + n − 1, n)`, saturating.
fn multichoose(t: u128, n: u128) -> u128 {
    if t > u64::MAX as u128 || n > u64::MAX as u128 {
        return u128::MAX;
    }
    let k = n.min(t - 1);
    let mut result: u128 = 1;
    for i in 1..=k {
        // C(m, i) = C(m, i − 1) (m − i + 1) / i stays an integer at every step.
        let Some(next) = result.checked_mul(t + n - i) else { return u128::MAX };
        result = next / i;
        if result > MAX_EXPANDED_TERMS * 1000 {
            return u128::MAX;
        }
    }
    result
}

/// Rejects a model whose energies or forces would be too large to substitute or expand.
pub(crate) fn check_size(model: &Model) -> Result<(), DerivationError> {
    check_parts(model, std::collections::HashMap::new(), "")
}

/// Past this many expanded terms in T, V or D (whose second derivatives M, f and their
/// Jacobians take), a model is derived over its definitions instead of by expansion: the
/// expanded derivation's time grows with the product of those terms and their size (a
/// three-link spatial chain's T has 57,796 terms and took a minute, four links two million
/// terms), while the workspace's largest expanded energies have under 20,000 and derive in
/// seconds, in the textbook's forms only expansion gives.
pub const MAX_EXPANDED_ENERGY_TERMS: u128 = 50_000;

/// Past this many nodes of an energy's expanded second derivatives (their terms times the
/// nodes of the largest, as [`MAX_EXPANDED_NODES`] counts them) per node of the energy as
/// written (its own and those of the definitions it uses, each once), a model is derived over
/// its definitions: the expansion is then multiplying out nested kinematics, which the
/// derivation over the definitions keeps shared. Measured on the workspace's models: planar
/// chains, the gravity-gradient attitude and the station stay under 70 (the 12-link pendulum
/// chain 56, whose expanded equations are a third the size of the shared ones), while nested
/// rotations are far past it (the two-link spatial chain 807, Etkin's 3-D satellite 4,747),
/// and derived over their definitions take a fifteenth to a twentieth of the time, with fewer
/// operations in M and f.
pub const MAX_EXPANSION_PER_WRITTEN_NODE: u128 = 300;

/// Whether the model's energies are large enough expanded that it is derived over its
/// definitions ([`MAX_EXPANDED_ENERGY_TERMS`], [`MAX_EXPANSION_PER_WRITTEN_NODE`]).
fn expands_past_limit(model: &Model) -> bool {
    let size = |first_by_rates: bool| Size {
        model,
        bound: std::collections::HashMap::new(),
        first_by_rates,
        definitions: vec![None; model.definitions.len()],
        measured: 0,
    };
    let (mut by_rates, mut by_any) = (size(true), size(false));
    let energies = [(&model.kinetic, true), (&model.potential, false), (&model.dissipation, true)];
    energies.into_iter().any(|(energy, first_by_rates)| {
        let measure = if first_by_rates { by_rates.of(energy) } else { by_any.of(energy) };
        let expanded = measure.second_derivative_terms.saturating_mul(measure.term_nodes);
        measure.terms > MAX_EXPANDED_ENERGY_TERMS
            || expanded > MAX_EXPANSION_PER_WRITTEN_NODE.saturating_mul(written_nodes(model, energy))
    })
}

/// The nodes of `expr` as written, and of every definition it uses (directly or through
/// others), each counted once.
fn written_nodes(model: &Model, expr: &Expr) -> u128 {
    fn own(expr: &Expr, used: &mut Vec<usize>) -> u128 {
        match expr {
            Expr::Number(_) => 1,
            Expr::Symbol(symbol) => {
                if let Symbol::Definition(index) = symbol {
                    used.push(*index);
                }
                1
            }
            Expr::Add(items) | Expr::Mul(items) => 1 + items.iter().map(|item| own(item, used)).sum::<u128>(),
            Expr::Pow(base, exponent) => 1 + own(base, used) + own(exponent, used),
            Expr::Call(_, argument) => 1 + own(argument, used),
        }
    }
    let mut used = Vec::new();
    let mut total = own(expr, &mut used);
    let mut seen = vec![false; model.definitions.len()];
    while let Some(index) = used.pop() {
        if let Some(definition) = model.definitions.get(index).filter(|_| !seen[index]) {
            seen[index] = true;
            total += own(&definition.value, &mut used);
        }
    }
    total
}

/// Rejects an operating point at which the energies or forces would hold exact numbers too
/// large to compute (`x^3000000000` at `x = 2`).
pub(crate) fn check_size_at_point(model: &Model) -> Result<(), DerivationError> {
    let point = &model.operating_point;
    let mut values: Vec<(Symbol, &Expr)> = Vec::new();
    for (i, (coordinate, rate)) in point.coordinates.iter().zip(&point.rates).enumerate() {
        values.push((Symbol::Coordinate(i), coordinate));
        values.push((Symbol::Rate(i), rate));
    }
    values.extend(point.inputs.iter().enumerate().map(|(k, input)| (Symbol::Input(k), input)));
    let mut size = Size {
        model,
        bound: std::collections::HashMap::new(),
        first_by_rates: false,
        definitions: vec![None; model.definitions.len()],
        measured: 0,
    };
    let bound = values.into_iter().map(|(symbol, value)| (symbol, size.of(value))).collect();
    check_parts(model, bound, " at the operating point")
}

fn check_parts(
    model: &Model,
    bound: std::collections::HashMap<Symbol, Measure>,
    place: &str,
) -> Result<(), DerivationError> {
    let size = |first_by_rates: bool| Size {
        model,
        bound: bound.clone(),
        first_by_rates,
        definitions: vec![None; model.definitions.len()],
        measured: 0,
    };
    // T, D and P are differentiated by the rates first (M, ∂D/∂q̇, Q = ∂P/∂q̇), V and the forces
    // by anything.
    let (mut by_rates, mut by_any) = (size(true), size(false));
    let mut parts: Vec<(String, &Expr, bool)> = vec![
        ("the kinetic energy".into(), &model.kinetic, true),
        ("the potential energy".into(), &model.potential, false),
        ("the dissipation function".into(), &model.dissipation, true),
        ("the power of the applied forces".into(), &model.formulation.power, true),
    ];
    for (coordinate, force) in model.coordinates.iter().zip(&model.forces) {
        parts.push((format!("the generalized force on `{}`", coordinate.name), force, false));
    }
    for constraint in &model.formulation.constraints {
        parts.push((format!("the constraint `{}`", constraint.name), &constraint.value, false));
    }
    for output in &model.outputs {
        parts.push((format!("the output `{}`", output.name), &output.value, false));
    }
    for (what, expr, first_by_rates) in parts {
        let measure = if first_by_rates { by_rates.of(expr) } else { by_any.of(expr) };
        let what = format!("{what}{place}");
        if measure.depth > MAX_SUBSTITUTED_DEPTH {
            return Err(DerivationError::TooDeep { what, depth: measure.depth });
        }
        let too_large = |what: String, size: u128, unit: SizeUnit, limit: u128| DerivationError::TooLarge {
            what,
            size,
            limit,
            unit,
        };
        if measure.nodes > MAX_SUBSTITUTED_NODES {
            return Err(too_large(
                format!("{what}, with its definitions substituted,"),
                measure.nodes,
                SizeUnit::Nodes,
                MAX_SUBSTITUTED_NODES,
            ));
        }
        if measure.terms > MAX_EXPANDED_TERMS {
            return Err(too_large(what, measure.terms, SizeUnit::Terms, MAX_EXPANDED_TERMS));
        }
        // Its second derivatives are what the mass and stiffness matrices expand: their terms
        // times the size of one (a term of nested functions is large).
        let work = measure.second_derivative_terms.saturating_mul(measure.term_nodes);
        if work > MAX_EXPANDED_NODES {
            return Err(too_large(format!("{what}'s second derivatives"), work, SizeUnit::Nodes, MAX_EXPANDED_NODES));
        }
        if measure.bits > MAX_CONSTANT_BITS {
            return Err(DerivationError::NumberTooLarge { what, bits: measure.bits });
        }
    }
    Ok(())
}

/// The equations of a model too large to expand, derived over its definitions instead where
/// its formulation allows, or the expansion's refusal; `None` for a model to expand.
fn derived_over_definitions(model: &Model) -> Option<Result<Equations, DerivationError>> {
    let supported = crate::shared::unsupported(model).is_none();
    if expands_past_limit(model) && supported {
        return Some(crate::shared::derive_shared(model));
    }
    let error = check_size(model).err()?;
    // Unexpanded, `(1 + x)^n` holds no binomial coefficients: its exact numbers are bounded
    // where it is evaluated (`linearize`).
    let expansion = matches!(error, DerivationError::TooLarge { .. } | DerivationError::TooDeep { .. });
    Some(if expansion && supported { crate::shared::derive_shared(model) } else { Err(error) })
}

/// Derives `M(q, t) q̈ = f(q, q̇, t, u)` from the model's energies, exactly.
pub fn derive_equations(model: &Model) -> Result<Equations, DerivationError> {
    crate::hold_symbolica_lock();
    if let Some(equations) = derived_over_definitions(model) {
        return equations;
    }
    expanded(model)
}

/// Derives the equations by expansion whichever derivation [`derive_equations`] would choose:
/// the definitions substituted and the energies multiplied out before differentiation, within
/// the expansion's size limits. The derivation independent of
/// [`derive_over_definitions`](crate::derive_over_definitions), to check one against the other.
pub fn derive_by_expansion(model: &Model) -> Result<Equations, DerivationError> {
    crate::hold_symbolica_lock();
    check_size(model)?;
    expanded(model)
}

fn expanded(model: &Model) -> Result<Equations, DerivationError> {
    let count = model.coordinates.len();
    let truncation = Truncation::new(model);
    let structural = count > STRUCTURAL_ABOVE;
    let tidy = |atom: &Atom| if structural { atom.clone() } else { simplify(atom) };
    // With partial linearisation the energies stay exact and M, f are split afterwards: the
    // deformation's accelerations need not be small (gravity drives them at zero deformation),
    // so M's first-order part multiplies O(1) accelerations and needs T's third-order terms.
    let kinetic = to_atom(&model.expand(&model.kinetic))?;
    let potential = to_atom(&model.expand(&model.potential))?;
    let dissipation = to_atom(&model.expand(&model.dissipation))?;
    let power = to_atom(&model.expand(&model.formulation.power))?;
    let coordinates: Vec<_> = (0..count).map(|i| cas_symbol(Symbol::Coordinate(i))).collect();
    let rates: Vec<_> = (0..count).map(|i| cas_symbol(Symbol::Rate(i))).collect();
    let input_rates: Vec<(Variable, Atom)> = (0..model.inputs.len())
        .filter_map(|index| model.input_rate(index).map(|rate| (index, rate)))
        .map(|(index, rate)| Ok((cas_symbol(Symbol::Input(index)), to_atom(&model.expand(rate))?)))
        .collect::<Result<_, DerivationError>>()?;
    let rate_atoms: Vec<Atom> = rates.iter().map(|rate| Atom::var(*rate)).collect();
    let time = cas_symbol(Symbol::Time);
    let independent_rate = match &model.independent {
        Some(independent) => Some(to_atom(&model.expand(&independent.rate))?),
        None => None,
    };

    let momenta: Vec<Atom> = rates.iter().map(|rate| kinetic.derivative(*rate)).collect();
    let mut mass_atoms = mass_matrix(model, &momenta, &rates, structural, &tidy)?;
    let parameters: std::collections::BTreeSet<Variable> =
        (0..model.parameters.len()).map(|i| cas_symbol(Symbol::Parameter(i))).collect();
    let is_parameter = |symbol: Variable| parameters.contains(&symbol);
    // The mass matrix is often small even multiplied out (an n-link chain's entries have O(n)
    // terms, while its forcing grows like n⁴), so larger models get its textbook form too,
    // `(m2 + … + m12) l1 l2 cos(θ1 − θ2)`, wherever that is not longer than the structural one.
    let textbook_mass = structural && with_textbook_mass_matrix(&mut mass_atoms, &is_parameter)?;
    // When all of M took its textbook form, T's parts by degree in the rates,
    // T = ½ q̇ᵀ M q̇ + bᵀ q̇ + T₀, give f in terms of that M: its velocity-quadratic part is
    // −Σ_jk Γ_ijk q̇_j q̇_k with the Christoffel symbols Γ_ijk = ∂M_ij/∂q_k − ½ ∂M_jk/∂q_i, so f
    // shares M's sines, cosines and mass sums instead of differentiating T's kinematics. Where
    // M stays structural (its multiplied-out form is longer, as for chained 3-D rotations), the
    // derivatives of T share more, and f comes from them as for every other model.
    let split_kinetic = if textbook_mass { Some(KineticParts::of(&kinetic, &momenta, &rate_atoms)) } else { None };
    let explicit_rate = |atom: &Atom| -> Atom {
        // ∂/∂t, and through prescribed inputs u(t) and the independent variable ν(t).
        let mut derivative = if atom.contains_symbol(time) { atom.derivative(time) } else { Atom::num(0) };
        for (input, rate) in &input_rates {
            if atom.contains_symbol(*input) {
                derivative += atom.derivative(*input) * rate;
            }
        }
        if let Some(rate) = &independent_rate {
            let independent = cas_symbol(Symbol::Independent);
            if atom.contains_symbol(independent) {
                derivative += atom.derivative(independent) * rate;
            }
        }
        derivative
    };
    let mut forcing = Vec::with_capacity(count);
    let mut applied = Vec::with_capacity(count);
    for i in 0..count {
        let mut force = to_atom(&model.expand(&model.forces[i]))?;
        if !power.is_zero() {
            // Q_i = ∂P/∂q̇_i: the measure numbers of the forces times their partial velocities,
            // valid when the forces do not depend on the rates, i.e. P is linear in them.
            let generalized = power.derivative(rates[i]);
            if let Some(rate) = rates
                .iter()
                .find(|rate| generalized.contains_symbol(**rate) && !is_zero(&generalized.derivative(**rate).expand()))
            {
                let name = (0..count)
                    .find(|&j| rates[j] == *rate)
                    .map_or_else(String::new, |j| format!("{}.dot()", model.coordinates[j].name));
                return Err(DerivationError::PowerNotLinearInRates {
                    coordinate: model.coordinates[i].name.clone(),
                    rate: name,
                });
            }
            force += generalized;
        }
        applied.push(force.clone());
        force = force - potential.derivative(coordinates[i]) - dissipation.derivative(rates[i]);
        if let Some(parts) = &split_kinetic {
            // Multiplied out and gathered, the Christoffel terms often collapse (the chain's
            // `θ̇_i θ̇_j` terms cancel, leaving `Σ_j μ l_i l_j sin(θ_i − θ_j) θ̇_j²`): kept where
            // that is shorter.
            // The applied, potential and dissipative part likewise (gravity on a chain becomes
            // `g l_i (m_i + … + m_n) sin θ_i`).
            let inertial = parts.forcing(i, &mass_atoms, &coordinates, &rate_atoms, &explicit_rate);
            forcing.push(textbook_if_shorter(&force, &is_parameter)? + textbook_if_shorter(&inertial, &is_parameter)?);
            continue;
        }
        force += kinetic.derivative(coordinates[i]);
        for j in 0..count {
            force -= momenta[i].derivative(coordinates[j]) * &rate_atoms[j];
        }
        // The explicit time dependence of the momentum: ∂p/∂t, ∂p/∂u u̇ for a prescribed input
        // u(t) in T, ∂p/∂ν ν̇ through ν(t).
        force -= explicit_rate(&momenta[i]);
        forcing.push(tidy(&force));
    }
    let (mut kinetic, mut dissipation) = (kinetic, dissipation);
    if let Some(rate) = &independent_rate {
        let energies = [&mut kinetic, &mut dissipation];
        with_independent_variable(rate, &rate_atoms, &mut mass_atoms, &mut forcing, energies, &tidy);
    }
    let first_order = match &truncation {
        Some(truncation) => Some(truncation.first_order_parts(model, &mut mass_atoms, &mut forcing)?),
        None => None,
    };
    let speeds = speed_kinematics(model, &input_rates)?;
    // Expanded M and f read as a textbook writes them: products of sines and cosines gathered
    // into sines and cosines of sums and differences, terms collected over the parameters.
    let textbook =
        |atom: &Atom| if structural { atom.clone() } else { crate::cas::trig::combine_angles(atom, &is_parameter) };
    let present = |atom: &Atom| -> Result<Expr, DerivationError> { from_atom(&textbook(atom)) };
    let (mass_shown, forcing_shown): (Vec<Vec<Atom>>, Vec<Atom>) = (
        mass_atoms.iter().map(|row| row.iter().map(textbook).collect()).collect(),
        forcing.iter().map(textbook).collect(),
    );
    // Differentiated as shown: `cos(θ1 − θ2)` gives `sin(θ1 − θ2)`, not four products.
    let jacobians = residual_jacobians(model, &mass_shown, &forcing_shown)?;
    let mass_matrix = mass_shown
        .iter()
        .map(|row| row.iter().map(from_atom).collect::<Result<Vec<_>, _>>())
        .collect::<Result<Vec<_>, _>>()?;
    let constraints = crate::constraints::constraint_equations(model, &forcing, &tidy, &present)?;
    Ok(Equations {
        jacobians,
        constraints,
        applied_forces: if power.is_zero() {
            Vec::new()
        } else {
            applied.iter().map(|force| from_atom(&tidy(force))).collect::<Result<_, _>>()?
        },
        first_order,
        speeds,
        mass_matrix,
        forcing: forcing_shown.iter().map(from_atom).collect::<Result<_, _>>()?,
        kinetic: from_atom(&kinetic)?,
        potential: from_atom(&potential)?,
        dissipation: from_atom(&dissipation)?,
        outputs: derived_outputs(model, &tidy)?,
        shared: Vec::new(),
        momenta: Vec::new(),
    })
}

/// The model's outputs through the CAS, definitions expanded and put in the derivation's form.
fn derived_outputs(model: &Model, tidy: &dyn Fn(&Atom) -> Atom) -> Result<Vec<Expr>, DerivationError> {
    model.outputs.iter().map(|output| from_atom(&tidy(&to_atom(&model.expand(&output.value))?))).collect()
}

/// The Jacobians of the residual `r = M q̈ − f` by `q`, `q̇` and `u`, the accelerations the
/// symbols [`Symbol::Acceleration`]. Each entry is Symbolica's derivative, not simplified
/// further: the residual's entries are already in the derivation's form (expanded for small
/// models, structural for large ones), and differentiation keeps each entry within a small
/// factor of the size of the entries it comes from, so the Jacobians of the largest models stay
/// bounded by their equations (no `M⁻¹` is ever formed symbolically).
fn residual_jacobians(
    model: &Model,
    mass: &[Vec<Atom>],
    forcing: &[Atom],
) -> Result<crate::ResidualJacobians, DerivationError> {
    let count = model.coordinates.len();
    let residual: Vec<Atom> = (0..count)
        .map(|i| {
            let mut terms: Vec<Atom> = (0..count)
                .filter(|&j| !mass[i][j].is_zero())
                .map(|j| &mass[i][j] * Atom::var(cas_symbol(Symbol::Acceleration(j))))
                .collect();
            terms.push(-&forcing[i]);
            Atom::add_many(terms.iter())
        })
        .collect();
    let jacobian = |by: &[Symbol]| -> Result<Vec<Vec<Expr>>, DerivationError> {
        residual
            .iter()
            .map(|entry| {
                by.iter()
                    .map(|symbol| {
                        let variable = cas_symbol(*symbol);
                        if entry.contains_symbol(variable) {
                            from_atom(&entry.derivative(variable))
                        } else {
                            Ok(Expr::zero())
                        }
                    })
                    .collect()
            })
            .collect()
    };
    let coordinates: Vec<Symbol> = (0..count).map(Symbol::Coordinate).collect();
    let rates: Vec<Symbol> = (0..count).map(Symbol::Rate).collect();
    let inputs: Vec<Symbol> = (0..model.inputs.len()).map(Symbol::Input).collect();
    Ok(crate::ResidualJacobians {
        by_coordinates: jacobian(&coordinates)?,
        by_rates: jacobian(&rates)?,
        by_inputs: jacobian(&inputs)?,
    })
}

/// `atom` multiplied out and gathered as a textbook writes it (sines and cosines of sums,
/// terms collected over the parameters), and how its operations compare with `atom`'s.
fn textbook_form(
    atom: &Atom,
    is_parameter: &dyn Fn(Variable) -> bool,
) -> Result<(Atom, std::cmp::Ordering), DerivationError> {
    let textbook = crate::cas::trig::combine_angles(&simplify(atom), is_parameter);
    let length = from_atom(&textbook)?.operations().cmp(&from_atom(atom)?.operations());
    Ok((textbook, length))
}

/// The textbook form of `atom` if it has fewer operations, else `atom`.
fn textbook_if_shorter(atom: &Atom, is_parameter: &dyn Fn(Variable) -> bool) -> Result<Atom, DerivationError> {
    let (textbook, length) = textbook_form(atom, is_parameter)?;
    Ok(if length.is_lt() { textbook } else { atom.clone() })
}

/// `M_ij = ∂p_i/∂q̇_j` from the momenta `p = ∂T/∂q̇`, `tidy`-simplified, checked to be free of
/// the rates (T quadratic in them) and, in expanded form, symmetric. In structural form the
/// lower triangle is the upper's mirror: mixed partials commute.
fn mass_matrix(
    model: &Model,
    momenta: &[Atom],
    rates: &[Variable],
    structural: bool,
    tidy: &dyn Fn(&Atom) -> Atom,
) -> Result<Vec<Vec<Atom>>, DerivationError> {
    let count = momenta.len();
    let mut mass_atoms = vec![vec![Atom::num(0); count]; count];
    for i in 0..count {
        for j in 0..count {
            // Mixed partials commute, so in structural form the lower triangle is the upper's
            // mirror (the expanded form checks it instead).
            mass_atoms[i][j] =
                if structural && j < i { mass_atoms[j][i].clone() } else { tidy(&momenta[i].derivative(rates[j])) };
        }
    }
    for i in 0..count {
        for j in 0..count {
            for (k, rate) in rates.iter().enumerate() {
                if mass_atoms[i][j].contains_symbol(*rate) && !is_zero(&mass_atoms[i][j].derivative(*rate).expand()) {
                    return Err(DerivationError::NotQuadraticInRates {
                        entry: format!("M[{}][{}]", model.coordinates[i].name, model.coordinates[j].name),
                        rate: format!("{}.dot()", model.coordinates[k].name),
                    });
                }
            }
            if !structural && j > i && !is_zero(&(&mass_atoms[i][j] - &mass_atoms[j][i]).expand()) {
                return Err(DerivationError::AsymmetricMassMatrix {
                    entry: format!("({}, {})", model.coordinates[i].name, model.coordinates[j].name),
                });
            }
        }
    }
    Ok(mass_atoms)
}

/// Each entry of a structural mass matrix in its textbook form wherever that is not longer,
/// the matrix kept symmetric. Returns whether every entry took it.
fn with_textbook_mass_matrix(
    mass_atoms: &mut [Vec<Atom>],
    is_parameter: &dyn Fn(Variable) -> bool,
) -> Result<bool, DerivationError> {
    let count = mass_atoms.len();
    let mut textbook_mass = true;
    for i in 0..count {
        for j in i..count {
            let (textbook, length) = textbook_form(&mass_atoms[i][j], is_parameter)?;
            if length.is_le() {
                mass_atoms[i][j] = textbook;
            } else {
                textbook_mass = false;
            }
            mass_atoms[j][i] = mass_atoms[i][j].clone();
        }
    }
    Ok(textbook_mass)
}

/// The equations in the independent variable ν, whose rate is `rate`: q̇ = ν̇ q',
/// q̈ = ν̇² q'' + ν̇ (dν̇/dν) q', so M q̈ = f becomes (ν̇² M) q'' = f(q, ν̇ q', ν) − ν̇ (dν̇/dν) M q'.
/// The rate symbols now mean q', in M, f and the `energies` (T and D).
fn with_independent_variable(
    rate: &Atom,
    rate_atoms: &[Atom],
    mass_atoms: &mut [Vec<Atom>],
    forcing: &mut [Atom],
    energies: [&mut Atom; 2],
    tidy: &dyn Fn(&Atom) -> Atom,
) {
    let count = rate_atoms.len();
    let slope = rate.derivative(cas_symbol(Symbol::Independent));
    let to_new_rates = |atom: &Atom| -> Atom {
        let mut value = atom.clone();
        let staged: Vec<Atom> = (0..count).map(|j| Atom::var(crate::cas::variable(&format!("staged{j}")))).collect();
        for j in 0..count {
            value = value.replace(rate_atoms[j].clone()).with(&staged[j] * rate);
        }
        for j in 0..count {
            value = value.replace(staged[j].clone()).with(rate_atoms[j].clone());
        }
        value
    };
    for i in 0..count {
        let mut transformed = to_new_rates(&forcing[i]);
        for j in 0..count {
            transformed -= rate * &slope * &mass_atoms[i][j] * &rate_atoms[j];
        }
        forcing[i] = tidy(&transformed);
    }
    for row in mass_atoms.iter_mut() {
        for entry in row.iter_mut() {
            *entry = tidy(&(&*entry * rate * rate));
        }
    }
    for energy in energies {
        *energy = to_new_rates(energy).expand();
    }
}

/// The kinetic energy by degree in the rates, `T = ½ q̇ᵀ M q̇ + bᵀ q̇ + T₀`, for forcing in terms of
/// a given `M`.
struct KineticParts {
    /// `b_i = ∂T/∂q̇_i` at zero rates.
    linear: Vec<Atom>,
    /// `T₀`, T at zero rates.
    rest: Atom,
}

impl KineticParts {
    fn of(kinetic: &Atom, momenta: &[Atom], rates: &[Atom]) -> KineticParts {
        let at_rest = Substitution::new(rates.iter().map(|rate| (rate.clone(), Atom::num(0))));
        KineticParts {
            linear: momenta.iter().map(|momentum| at_rest.apply(momentum)).collect(),
            rest: at_rest.apply(kinetic),
        }
    }

    /// `∂T/∂q_i − d/dt ∂T/∂q̇_i` without the accelerations: the Christoffel terms of `M`,
    /// `−Σ_jk (∂M_ij/∂q_k − ½ ∂M_jk/∂q_i) q̇_j q̇_k − Σ_j (∂M_ij/∂t)ₑ q̇_j`, the gyroscopic
    /// terms of b, `Σ_j (∂b_j/∂q_i − ∂b_i/∂q_j) q̇_j − (∂b_i/∂t)ₑ`, and `∂T₀/∂q_i`, where
    /// `(∂/∂t)ₑ` is the explicit time derivative (through t, prescribed inputs and ν).
    fn forcing(
        &self,
        i: usize,
        mass: &[Vec<Atom>],
        coordinates: &[Variable],
        rates: &[Atom],
        explicit_rate: &dyn Fn(&Atom) -> Atom,
    ) -> Atom {
        let count = coordinates.len();
        let half = Atom::num((1, 2));
        let mut terms: Vec<Atom> = Vec::new();
        for j in 0..count {
            for k in 0..count {
                let mut christoffel = Atom::num(0);
                if mass[i][j].contains_symbol(coordinates[k]) {
                    christoffel += mass[i][j].derivative(coordinates[k]);
                }
                if mass[j][k].contains_symbol(coordinates[i]) {
                    christoffel -= &half * mass[j][k].derivative(coordinates[i]);
                }
                if !christoffel.is_zero() {
                    terms.push(-christoffel * &rates[j] * &rates[k]);
                }
            }
            let moving = explicit_rate(&mass[i][j]);
            if !moving.is_zero() {
                terms.push(-moving * &rates[j]);
            }
            let mut gyroscopic = Atom::num(0);
            if self.linear[j].contains_symbol(coordinates[i]) {
                gyroscopic += self.linear[j].derivative(coordinates[i]);
            }
            if self.linear[i].contains_symbol(coordinates[j]) {
                gyroscopic -= self.linear[i].derivative(coordinates[j]);
            }
            if !gyroscopic.is_zero() {
                terms.push(gyroscopic * &rates[j]);
            }
        }
        terms.push(-explicit_rate(&self.linear[i]));
        terms.push(self.rest.derivative(coordinates[i]));
        terms.retain(|term| !term.is_zero());
        if terms.is_empty() {
            Atom::num(0)
        } else {
            Atom::add_many(terms.iter())
        }
    }
}

/// The partial linearisation of [`lagrange_syntax::Formulation::linear_in`]: the deformation
/// coordinates and their rates scaled by ε, expressions taken as series in ε.
struct Truncation {
    scaled: Substitution,
    epsilon: Variable,
}

/// `expr` to first order in the given coordinates and their rates (the value at zero plus the
/// linear part), e.g. a gravity torque linearised in a small relative rotation.
pub fn first_order_in(
    model: &Model,
    expr: &lagrange_syntax::Expr,
    coordinates: &[usize],
) -> Result<lagrange_syntax::Expr, DerivationError> {
    crate::hold_symbolica_lock();
    let truncation = Truncation::over(coordinates);
    let (zeroth, first) = truncation.split(&to_atom(&model.expand(expr))?);
    from_atom(&simplify(&(zeroth + first)))
}

impl Truncation {
    fn new(model: &Model) -> Option<Truncation> {
        if model.formulation.linear_in.is_empty() {
            return None;
        }
        Some(Truncation::over(&model.formulation.linear_in))
    }

    fn over(coordinates: &[usize]) -> Truncation {
        let epsilon = crate::cas::variable("lagrange_deformation_scale");
        let scaled = Substitution::new(
            coordinates.iter().flat_map(|&index| [Symbol::Coordinate(index), Symbol::Rate(index)]).map(|symbol| {
                let variable = Atom::var(cas_symbol(symbol));
                (variable.clone(), Atom::var(epsilon) * &variable)
            }),
        );
        Truncation { scaled, epsilon }
    }

    /// The Taylor coefficients `[f(0), f'(0), …]` of `f(ε) = atom(ε x)` up to `order`.
    fn coefficients(&self, atom: &Atom, order: usize) -> Vec<Atom> {
        let mut derivative = self.scaled.apply(atom);
        let mut coefficients = Vec::with_capacity(order + 1);
        let mut factorial = 1i64;
        for n in 0..=order {
            if n > 0 {
                derivative = derivative.derivative(self.epsilon);
                factorial *= n as i64;
            }
            let at_zero = derivative.replace(Atom::var(self.epsilon).to_pattern()).with(Atom::num(0));
            coefficients.push(simplify(&(at_zero / Atom::num(factorial))));
        }
        coefficients
    }

    /// `(zeroth, first)`: `atom` at zero deformation and its part linear in the deformation.
    fn split(&self, atom: &Atom) -> (Atom, Atom) {
        let mut coefficients = self.coefficients(atom, 1).into_iter();
        let zeroth = coefficients.next().unwrap_or_else(|| Atom::num(0));
        let first = coefficients.next().unwrap_or_else(|| Atom::num(0));
        (zeroth, first)
    }

    /// `M = M₀ + M₁` and `f = f₀ + f₁`, `M₁` and `f₁` linear in the deformation: `M` and `f`
    /// become `M₀` and `f₀`, and `M₁`, `f₁` are returned.
    fn first_order_parts(
        &self,
        model: &Model,
        mass_atoms: &mut [Vec<Atom>],
        forcing: &mut [Atom],
    ) -> Result<crate::FirstOrder, DerivationError> {
        let count = mass_atoms.len();
        let mut mass_first = vec![vec![Atom::num(0); count]; count];
        for i in 0..count {
            for j in 0..count {
                let (zeroth, first) = self.split(&mass_atoms[i][j]);
                mass_atoms[i][j] = zeroth;
                mass_first[i][j] = first;
            }
        }
        let mut forcing_first = Vec::with_capacity(count);
        for force in forcing.iter_mut() {
            let (zeroth, first) = self.split(force);
            *force = zeroth;
            forcing_first.push(first);
        }
        Ok(crate::FirstOrder {
            jacobians: residual_jacobians(model, &mass_first, &forcing_first)?,
            mass_matrix: mass_first
                .iter()
                .map(|row| row.iter().map(from_atom).collect::<Result<Vec<_>, _>>())
                .collect::<Result<Vec<_>, _>>()?,
            forcing: forcing_first.iter().map(from_atom).collect::<Result<_, _>>()?,
        })
    }
}

/// The kinematics of the generalized speeds: `u = W q̇_r + Z` over the rates `q̇_r` they replace,
/// and `u̇ = W q̈_r + b` with `b = du/dt` at `q̈ = 0`.
fn speed_kinematics(
    model: &Model,
    input_rates: &[(Variable, Atom)],
) -> Result<Option<crate::SpeedKinematics>, DerivationError> {
    let speeds = &model.formulation.speeds;
    if speeds.is_empty() {
        return Ok(None);
    }
    let count = model.coordinates.len();
    let values: Vec<Atom> =
        speeds.iter().map(|speed| to_atom(&model.expand(&speed.value))).collect::<Result<_, _>>()?;
    let replaced: Vec<usize> =
        (0..count).filter(|&j| values.iter().any(|value| value.contains_symbol(cas_symbol(Symbol::Rate(j))))).collect();
    let zero_rates =
        Substitution::new(replaced.iter().map(|&j| (Atom::var(cas_symbol(Symbol::Rate(j))), Atom::num(0))));
    let mut matrix = Vec::with_capacity(speeds.len());
    let mut offset = Vec::with_capacity(speeds.len());
    let mut rate = Vec::with_capacity(speeds.len());
    for (speed, value) in speeds.iter().zip(&values) {
        let row: Vec<Atom> =
            replaced.iter().map(|&j| simplify(&value.derivative(cas_symbol(Symbol::Rate(j))))).collect();
        for (entry, &j) in row.iter().zip(&replaced) {
            if replaced.iter().any(|&k| {
                entry.contains_symbol(cas_symbol(Symbol::Rate(k)))
                    && !is_zero(&entry.derivative(cas_symbol(Symbol::Rate(k))).expand())
            }) {
                return Err(DerivationError::Unsupported(format!(
                    "the speed `{}` is not linear in `{}.dot()`",
                    speed.name, model.coordinates[j].name
                )));
            }
        }
        offset.push(simplify(&zero_rates.apply(value)));
        // du/dt at q̈ = 0: Σ ∂u/∂q q̇ + Σ ∂u/∂(prescribed input) u̇ + ∂u/∂t.
        let mut derivative = value.derivative(cas_symbol(Symbol::Time));
        for j in 0..count {
            derivative += value.derivative(cas_symbol(Symbol::Coordinate(j))) * Atom::var(cas_symbol(Symbol::Rate(j)));
        }
        for (index, input) in model.inputs.iter().enumerate() {
            let symbol = cas_symbol(Symbol::Input(index));
            if !value.contains_symbol(symbol) {
                continue;
            }
            let Some((_, input_rate)) = input_rates.iter().find(|(candidate, _)| *candidate == symbol) else {
                return Err(DerivationError::Unsupported(format!(
                    "the speed `{}` depends on the input `{}`, which has no declared rate",
                    speed.name, input.name
                )));
            };
            derivative += value.derivative(symbol) * input_rate;
        }
        rate.push(simplify(&derivative));
        matrix.push(row);
    }
    let convert = |atoms: &[Atom]| atoms.iter().map(from_atom).collect::<Result<Vec<_>, _>>();
    Ok(Some(crate::SpeedKinematics {
        replaced,
        matrix: matrix.iter().map(|row| convert(row)).collect::<Result<_, _>>()?,
        offset: convert(&offset)?,
        rate_at_rest: convert(&rate)?,
    }))
}
