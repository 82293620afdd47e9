//! What comes after linearisation: cyclic coordinates and Routh reduction by their first
//! integrals, the nondimensional form rewritten in the model's named groups, its named
//! coefficients, and the characteristic polynomial.
//!
//! The analysed system is the nondimensional one when the model declares `nondimensional`
//! (`τ = r t`, `q_i = q_i₀ + σ_i q̄_i`, equation `i` multiplied by `σ_i / E`, so `M̄` stays
//! symmetric), and the dimensional `M₀, C₀, K₀` otherwise.

use crate::cas::algebra::{
    determinant, factors_in, has_sine_or_cosine, normal, polynomial_coefficients, rational, readable, simplify,
    without_sine_powers,
};
use crate::cas::{cas_symbol, from_atom, to_atom, Atom, AtomCore};
use crate::{DerivationError, Equations, Linear};
use lagrange_syntax::{Expr, Matrix, Model, Symbol};

/// The first integral of a cyclic coordinate's linear equation:
/// `δp = Σ_j rates[j] q̄_j' + Σ_j coordinates[j] q̄_j`, constant (zero for the perturbations the
/// reduction keeps).
#[derive(Clone, Debug, PartialEq)]
pub struct FirstIntegral {
    /// The cyclic coordinate.
    pub coordinate: usize,
    /// Coefficients of the rates.
    pub rates: Vec<Expr>,
    /// Coefficients of the coordinates.
    pub coordinates: Vec<Expr>,
    /// The momentum `∂T/∂q̇` itself at the operating point (the steady motion's first integral),
    /// in the analysed units, i.e. divided by `energy / (scale · rate)`.
    pub steady: Expr,
}

/// A linear system `M q'' + C q' + K q = 0` over a subset of the coordinates.
#[derive(Clone, Debug, PartialEq)]
pub struct System {
    /// The model's indices of the coordinates, in order.
    pub coordinates: Vec<usize>,
    /// `M`.
    pub mass: Vec<Vec<Expr>>,
    /// `C`.
    pub damping: Vec<Vec<Expr>>,
    /// `K`.
    pub stiffness: Vec<Vec<Expr>>,
}

/// The analysis of a model's linear equations.
#[derive(Clone, Debug, PartialEq)]
pub struct LinearAnalysis {
    /// Coordinates absent from T, V, D and the forces, with rates absent from D and the forces.
    pub cyclic: Vec<usize>,
    /// Whether `system` is the nondimensional form.
    pub nondimensional: bool,
    /// The analysed system over all coordinates, in the groups when the model declares them.
    pub system: System,
    /// One per cyclic coordinate, in the analysed variables.
    pub first_integrals: Vec<FirstIntegral>,
    /// The system with every cyclic coordinate eliminated by its first integral (`δp = 0`);
    /// `None` without cyclic coordinates.
    pub reduced: Option<System>,
    /// The model's named coefficients, in its groups.
    pub coefficients: Vec<Expr>,
    /// The coefficients of `det(Mλ² + Cλ + K) / λ^(2c)` of the full analysed system, `c` the
    /// number of cyclic coordinates, ascending in λ. With one cyclic coordinate `θ` it equals
    /// `M_θθ · det(M_r λ² + C_r λ + K_r)` of the reduced system.
    pub characteristic_polynomial: Vec<Expr>,
    /// With a small parameter ε: the forcing per unit ε of the analysed equations as
    /// `(cos part, sin part)` of a first harmonic in the independent variable (or time).
    pub forcing: Option<(Vec<Expr>, Vec<Expr>)>,
    /// The characteristic polynomial's factors over the rationals that contain λ, ascending
    /// coefficients each, lowest degree first; their product is the polynomial (the constant
    /// factor is folded into the first).
    pub characteristic_factors: Vec<Vec<Expr>>,
    /// Groups that eliminate no parameter (defined by other groups, like `L̄ = 1 + ρ̄1 + ρ̄2`);
    /// results are written with them where that makes them shorter.
    pub derived_groups: Vec<usize>,
}

impl LinearAnalysis {
    /// Whether there is anything to report beyond the plain linearisation.
    pub fn is_trivial(&self, model: &Model) -> bool {
        !asks_for_analysis(model, &self.cyclic)
    }
}

/// Whether the model asks for more than the plain linearisation: an unknown, an analysis
/// section, an independent variable, or a cyclic coordinate.
fn asks_for_analysis(model: &Model, cyclic: &[usize]) -> bool {
    !cyclic.is_empty()
        || !model.operating_point.unknowns.is_empty()
        || model.analysis != Default::default()
        || model.independent.is_some()
}

/// Largest system whose characteristic polynomial is expanded symbolically (by fraction-free
/// elimination, which also bounds the size of its entries).
const MAX_CHARACTERISTIC_SIZE: usize = 12;

fn atoms(matrix: &[Vec<Expr>]) -> Result<Vec<Vec<Atom>>, DerivationError> {
    matrix.iter().map(|row| row.iter().map(to_atom).collect()).collect()
}

/// A matrix for the reader: each entry in its shortest form under `sin² + cos² = 1`.
fn exprs(matrix: &[Vec<Atom>]) -> Result<Vec<Vec<Expr>>, DerivationError> {
    matrix.iter().map(|row| row.iter().map(|entry| from_atom(&readable(entry))).collect()).collect()
}

/// The rational normal form after `sin² → 1 − cos²`, so that Pythagorean factors cancel
/// between numerator and denominator (a reduced stiffness over `M_φφ = m l² sin²θ₀`).
fn pythagorean_normal(atom: &Atom) -> Atom {
    if has_sine_or_cosine(atom) {
        normal(&without_sine_powers(atom))
    } else {
        normal(atom)
    }
}

/// Coordinates the Lagrangian, D and the forces do not contain, whose rates D and the forces
/// do not contain either, and on which no generalized force acts: their momenta are first
/// integrals.
pub fn cyclic_coordinates(model: &Model, equations: &Equations) -> Vec<usize> {
    // The forces and the power name the model's definitions, the energies the equations'
    // shared quantities (if any): both are followed through, never expanded. Each quantity's
    // symbols are listed once and each symbol's tables built from the lists, where every
    // coordinate and rate used to walk every quantity again.
    let definition_symbols: Vec<Vec<Symbol>> = model.definitions.iter().map(|d| d.value.symbols()).collect();
    let shared_symbols: Vec<Vec<Symbol>> = equations.shared.iter().map(Expr::symbols).collect();
    let through = |lists: &[Vec<Symbol>], named: fn(Symbol) -> Option<usize>, symbol: Symbol| {
        let mut containing: Vec<bool> = Vec::with_capacity(lists.len());
        for symbols in lists {
            let found = symbols.iter().any(|&inner| {
                inner == symbol || named(inner).is_some_and(|index| containing.get(index).copied().unwrap_or(false))
            });
            containing.push(found);
        }
        containing
    };
    let containing = |symbol: Symbol| {
        let definition = |inner: Symbol| match inner {
            Symbol::Definition(index) => Some(index),
            _ => None,
        };
        let shared = |inner: Symbol| match inner {
            Symbol::Shared(index) => Some(index),
            _ => None,
        };
        let through_definitions = through(&definition_symbols, definition, symbol);
        let through_shared = through(&shared_symbols, shared, symbol);
        move |expr: &Expr| {
            expr.symbols().into_iter().any(|inner| match inner {
                Symbol::Definition(index) => through_definitions.get(index).copied().unwrap_or(false),
                Symbol::Shared(index) => through_shared.get(index).copied().unwrap_or(false),
                other => other == symbol,
            })
        }
    };
    (0..model.coordinates.len())
        .filter(|&index| {
            let by_coordinate = containing(Symbol::Coordinate(index));
            let by_rate = std::cell::OnceCell::new();
            let has_rate = |expr: &Expr| by_rate.get_or_init(|| containing(Symbol::Rate(index)))(expr);
            !by_coordinate(&equations.kinetic)
                && !by_coordinate(&equations.potential)
                && !by_coordinate(&equations.dissipation)
                && !has_rate(&equations.dissipation)
                && model.forces.iter().all(|force| !by_coordinate(force) && !has_rate(force))
                && model.forces[index].is_zero()
                && !by_coordinate(&model.formulation.power)
                && !has_rate(&model.formulation.power)
                && equations.applied_forces.get(index).is_none_or(Expr::is_zero)
        })
        .collect()
}

/// How a group's value eliminates a parameter: `parameter = value` in the groups and the kept
/// scale quantities.
struct Elimination {
    parameter: Atom,
    value: Atom,
}

/// For each group that is linear in a parameter not used by the scales, the parameter in terms
/// of the group; groups that eliminate nothing are derived ones.
fn eliminations(model: &Model) -> Result<(Vec<Elimination>, Vec<usize>), DerivationError> {
    let mut kept = vec![false; model.parameters.len()];
    if let Some(nondimensional) = &model.analysis.nondimensional {
        let scales = std::iter::once(&nondimensional.time_rate)
            .chain(std::iter::once(&nondimensional.energy))
            .chain(&nondimensional.coordinate_scales);
        for scale in scales {
            let expanded = model.expand(scale);
            for (index, kept) in kept.iter_mut().enumerate() {
                *kept |= expanded.contains(Symbol::Parameter(index));
            }
        }
    }
    let mut eliminated = vec![false; model.parameters.len()];
    let mut result: Vec<Elimination> = Vec::new();
    let mut derived = Vec::new();
    for (group_index, group) in model.analysis.groups.iter().enumerate() {
        let value = model.expand_groups(&group.value);
        // The group in terms of the parameters not yet eliminated (and the earlier groups).
        let mut atom = to_atom(&value)?;
        for earlier in &result {
            atom = atom.replace(earlier.parameter.clone()).with(earlier.value.clone());
        }
        let atom = rational(&atom);
        let mut found = None;
        for parameter in 0..model.parameters.len() {
            let symbol = cas_symbol(Symbol::Parameter(parameter));
            if kept[parameter] || eliminated[parameter] || !atom.contains_symbol(symbol) {
                continue;
            }
            let slope = rational(&atom.derivative(symbol));
            if rational(&slope.derivative(symbol)).is_zero() && !slope.is_zero() {
                let offset = &atom - &slope * Atom::var(symbol);
                let solution = (Atom::var(cas_symbol(Symbol::Group(group_index))) - offset) / slope;
                found = Some(Elimination { parameter: Atom::var(symbol), value: rational(&solution) });
                eliminated[parameter] = true;
                break;
            }
        }
        match found {
            Some(elimination) => result.push(elimination),
            None => derived.push(group_index),
        }
    }
    Ok((result, derived))
}

/// `entry` rewritten in the groups; an error names what is left over.
fn in_groups(model: &Model, entry: &Atom, eliminations: &[Elimination], name: &str) -> Result<Atom, DerivationError> {
    let mut value = entry.clone();
    for elimination in eliminations {
        value = value.replace(elimination.parameter.clone()).with(elimination.value.clone());
    }
    let value = normal(&value);
    let expr = from_atom(&value)?;
    let left_over: Vec<String> = expr
        .symbols()
        .into_iter()
        .filter(|symbol| !matches!(symbol, Symbol::Group(_) | Symbol::Pi))
        .map(|symbol| model.symbol_name(symbol))
        .collect();
    if !left_over.is_empty() {
        return Err(DerivationError::NotInGroups {
            entry: name.to_string(),
            remainder: format!("{} (still depends on {})", model.display(&expr), left_over.join(", ")),
        });
    }
    Ok(value)
}

/// Writes `atom` (a polynomial in the groups) with a derived group where that gives fewer
/// terms: `L̄² + Ī1 + Ī2` rather than its eight-term expansion. Exact by construction.
pub(crate) fn collapse(model: &Model, atom: &Atom, derived_groups: &[usize]) -> Result<Atom, DerivationError> {
    let mut best = atom.expand();
    for &derived in derived_groups {
        let definition = &model.analysis.groups[derived].value;
        let definition_atom = to_atom(definition)?;
        let derived_atom = Atom::var(cas_symbol(Symbol::Group(derived)));
        let mut improved = best.clone();
        for symbol in definition.symbols() {
            let Symbol::Group(base) = symbol else { continue };
            let base_symbol = cas_symbol(Symbol::Group(base));
            let slope = definition_atom.derivative(base_symbol).expand();
            if slope.is_zero() || !slope.derivative(base_symbol).expand().is_zero() {
                continue;
            }
            let offset = (&definition_atom - &slope * Atom::var(base_symbol)).expand();
            let base_value = (&derived_atom - offset) / slope;
            let candidate = best.replace(Atom::var(base_symbol)).with(base_value).expand();
            if candidate.nterms() < improved.nterms() {
                improved = candidate;
            }
        }
        best = improved;
    }
    Ok(best)
}

/// Eliminates each cyclic coordinate by its first integral set to zero.
fn reduce(
    system: &[Vec<Vec<Atom>>; 3],
    coordinates: &[usize],
    cyclic: &[usize],
    model: &Model,
) -> Result<(Vec<FirstIntegral>, System), DerivationError> {
    let [mut mass, mut damping, mut stiffness] = system.clone();
    let mut remaining: Vec<usize> = coordinates.to_vec();
    let mut integrals = Vec::new();
    for &coordinate in cyclic {
        let c = remaining
            .iter()
            .position(|&index| index == coordinate)
            .ok_or_else(|| DerivationError::Analysis("cyclic coordinate lost in the reduction".into()))?;
        let name = &model.coordinates[coordinate].name;
        let count = remaining.len();
        // A cyclic coordinate's linear equation is d/dτ of its momentum: no stiffness in its row
        // or column, and no damping on itself.
        let nonzero = |atom: &Atom| !rational(atom).is_zero();
        if (0..count).any(|j| nonzero(&stiffness[c][j]) || nonzero(&stiffness[j][c])) || nonzero(&damping[c][c]) {
            return Err(DerivationError::Analysis(format!(
                "the linear equation of the cyclic coordinate `{name}` is not the derivative of a first integral"
            )));
        }
        let pivot = mass[c][c].clone();
        integrals.push(FirstIntegral {
            coordinate,
            rates: remaining
                .iter()
                .enumerate()
                .map(|(j, _)| from_atom(&readable(&normal(&mass[c][j]))))
                .collect::<Result<_, _>>()?,
            coordinates: remaining
                .iter()
                .enumerate()
                .map(|(j, _)| from_atom(&readable(&normal(&damping[c][j]))))
                .collect::<Result<_, _>>()?,
            steady: Expr::zero(),
        });
        let keep: Vec<usize> = (0..count).filter(|&j| j != c).collect();
        let entry = |i: usize, j: usize| -> [Atom; 3] {
            let m = &mass[i][j] - &mass[i][c] * &mass[c][j] / &pivot;
            let d = &damping[i][j] - &mass[i][c] * &damping[c][j] / &pivot - &damping[i][c] * &mass[c][j] / &pivot;
            let k = &stiffness[i][j] - &damping[i][c] * &damping[c][j] / &pivot;
            [pythagorean_normal(&m), pythagorean_normal(&d), pythagorean_normal(&k)]
        };
        let mut next = [Vec::new(), Vec::new(), Vec::new()];
        for &i in &keep {
            let mut rows = [Vec::new(), Vec::new(), Vec::new()];
            for &j in &keep {
                let [m, d, k] = entry(i, j);
                rows[0].push(m);
                rows[1].push(d);
                rows[2].push(k);
            }
            for (target, row) in next.iter_mut().zip(rows) {
                target.push(row);
            }
        }
        [mass, damping, stiffness] = next;
        remaining.remove(c);
    }
    Ok((
        integrals,
        System {
            coordinates: remaining,
            mass: exprs(&mass)?,
            damping: exprs(&damping)?,
            stiffness: exprs(&stiffness)?,
        },
    ))
}

/// Analyses the linear equations as the model asks.
pub fn analyze(model: &Model, equations: &Equations, linear: &Linear) -> Result<LinearAnalysis, DerivationError> {
    crate::hold_symbolica_lock();
    let count = model.coordinates.len();
    let cyclic = cyclic_coordinates(model, equations);
    let mut mass = atoms(&linear.mass)?;
    let mut damping = atoms(&linear.damping)?;
    let mut stiffness = atoms(&linear.stiffness)?;
    let nondimensional = model.analysis.nondimensional.is_some();
    if let Some(form) = &model.analysis.nondimensional {
        let rate = to_atom(&model.expand(&form.time_rate))?;
        let energy = to_atom(&model.expand(&form.energy))?;
        let scales: Vec<Atom> =
            form.coordinate_scales.iter().map(|scale| to_atom(&model.expand(scale))).collect::<Result<_, _>>()?;
        for i in 0..count {
            for j in 0..count {
                let congruence = &scales[i] * &scales[j] / &energy;
                mass[i][j] = normal(&(&mass[i][j] * &congruence * &rate * &rate));
                damping[i][j] = normal(&(&damping[i][j] * &congruence * &rate));
                stiffness[i][j] = normal(&(&stiffness[i][j] * &congruence));
            }
        }
    }
    let (eliminations, derived_groups) = eliminations(model)?;
    if !model.analysis.groups.is_empty() {
        for (matrix, atoms) in
            [(Matrix::Mass, &mut mass), (Matrix::Damping, &mut damping), (Matrix::Stiffness, &mut stiffness)]
        {
            for i in 0..count {
                for j in 0..count {
                    let name = model.symbol_name(Symbol::Entry(matrix, i, j));
                    atoms[i][j] =
                        collapse(model, &in_groups(model, &atoms[i][j], &eliminations, &name)?, &derived_groups)?;
                }
            }
        }
    }

    let system = System {
        coordinates: (0..count).collect(),
        mass: exprs(&mass)?,
        damping: exprs(&damping)?,
        stiffness: exprs(&stiffness)?,
    };
    let mut coefficients: Vec<Expr> = Vec::new();
    for definition in &model.analysis.coefficients {
        let substituted = definition.value.map_symbols(&mut |symbol| match symbol {
            Symbol::Entry(Matrix::Mass, i, j) => system.mass[i][j].clone(),
            Symbol::Entry(Matrix::Damping, i, j) => system.damping[i][j].clone(),
            Symbol::Entry(Matrix::Stiffness, i, j) => system.stiffness[i][j].clone(),
            Symbol::Coefficient(index) => coefficients[index].clone(),
            other => Expr::Symbol(other),
        });
        let value = normal(&to_atom(&model.expand(&substituted))?);
        coefficients.push(from_atom(&readable(&collapse(model, &value, &derived_groups)?))?);
    }

    let mut characteristic_polynomial = Vec::new();
    let mut characteristic_factors = Vec::new();
    // Only an analysis the model asks for (or a cyclic coordinate) is worth a symbolic
    // determinant and its factorisation; a determinant too large to expand is left out.
    let lam_symbol = crate::cas::variable("lam");
    let lam = Atom::var(lam_symbol);
    let pencil = || -> Vec<Vec<Atom>> {
        (0..count)
            .map(|i| (0..count).map(|j| &mass[i][j] * &lam * &lam + &damping[i][j] * &lam + &stiffness[i][j]).collect())
            .collect()
    };
    let characteristic = if asks_for_analysis(model, &cyclic) && count <= MAX_CHARACTERISTIC_SIZE {
        determinant(&pencil())
    } else {
        None
    };
    if let Some(characteristic) = characteristic {
        let full = polynomial_coefficients(&characteristic, lam_symbol, 2 * count)?;
        let zero_roots = 2 * cyclic.len();
        if full[..zero_roots].iter().any(|coefficient| !rational(coefficient).is_zero()) {
            return Err(DerivationError::Analysis(
                "the characteristic polynomial lacks the zero roots of the cyclic coordinates".into(),
            ));
        }
        let mut polynomial = Atom::num(0);
        for (power, coefficient) in full[zero_roots..].iter().enumerate() {
            characteristic_polynomial.push(from_atom(&readable(&collapse(
                model,
                &pythagorean_normal(coefficient),
                &derived_groups,
            )?))?);
            polynomial += coefficient * lam.pow(Atom::num(power as i64));
        }
        characteristic_factors = factors_in(&rational(&polynomial), lam_symbol, 2 * (count - cyclic.len()))?
            .iter()
            .map(|factor| {
                factor
                    .iter()
                    .map(|coefficient| {
                        from_atom(&readable(&collapse(model, &pythagorean_normal(coefficient), &derived_groups)?))
                    })
                    .collect::<Result<Vec<_>, _>>()
            })
            .collect::<Result<_, _>>()?;
    }
    let forcing = match model.analysis.small_parameter {
        None => None,
        Some(_) => Some(harmonic_forcing(model, linear, &eliminations, &derived_groups)?),
    };

    let system_atoms = [mass.clone(), damping.clone(), stiffness.clone()];
    let all: Vec<usize> = (0..count).collect();
    let (mut first_integrals, reduced) = if cyclic.is_empty() {
        (Vec::new(), None)
    } else {
        let (integrals, reduced) = reduce(&system_atoms, &all, &cyclic, model)?;
        (integrals, Some(reduced))
    };
    steady_momenta(model, equations, linear, &mut first_integrals, &eliminations, &derived_groups)?;
    Ok(LinearAnalysis {
        cyclic,
        nondimensional,
        system,
        first_integrals,
        reduced,
        coefficients,
        characteristic_polynomial,
        forcing,
        characteristic_factors,
        derived_groups,
    })
}

/// Each first integral's steady value: the momentum `∂T/∂q̇` of its cyclic coordinate at the
/// operating point, in the analysed units and the model's groups.
fn steady_momenta(
    model: &Model,
    equations: &Equations,
    linear: &Linear,
    first_integrals: &mut [FirstIntegral],
    eliminations: &[Elimination],
    derived_groups: &[usize],
) -> Result<(), DerivationError> {
    let count = model.coordinates.len();
    if first_integrals.is_empty() {
        return Ok(());
    }
    // Derived over the definitions, the momenta are through the shared quantities, each taken
    // at the point once; expanded, they are T's derivatives.
    let shared_point = if equations.shared.is_empty() {
        None
    } else {
        Some(crate::linearize::SharedAtPoint::new(equations, &linear.operating_point)?)
    };
    let kinetic = if shared_point.is_none() { to_atom(&equations.kinetic)? } else { Atom::num(0) };
    for integral in first_integrals {
        let mut momentum = match (&shared_point, equations.momenta.get(integral.coordinate)) {
            (Some(point), Some(momentum)) => point.atom(momentum)?,
            (Some(_), None) => {
                return Err(DerivationError::Analysis("the derivation over the definitions gave no momenta".into()))
            }
            (None, _) => kinetic.derivative(cas_symbol(Symbol::Rate(integral.coordinate))),
        };
        for i in (0..count).filter(|_| shared_point.is_none()) {
            momentum = momentum
                .replace(Atom::var(cas_symbol(Symbol::Coordinate(i))))
                .with(to_atom(&linear.operating_point.coordinates[i])?);
            momentum = momentum
                .replace(Atom::var(cas_symbol(Symbol::Rate(i))))
                .with(to_atom(&linear.operating_point.rates[i])?);
        }
        if let Some(form) = &model.analysis.nondimensional {
            let unit = to_atom(&model.expand(&form.coordinate_scales[integral.coordinate]))?
                * to_atom(&model.expand(&form.time_rate))?
                / to_atom(&model.expand(&form.energy))?;
            momentum *= unit;
        }
        let mut steady = normal(&simplify(&momentum));
        if !model.analysis.groups.is_empty() {
            let name = format!("the steady momentum of {}", model.coordinates[integral.coordinate].name);
            steady = in_groups(model, &steady, eliminations, &name)?;
        }
        integral.steady = from_atom(&readable(&collapse(model, &steady, derived_groups)?))?;
    }
    Ok(())
}

/// The forcing per unit small parameter in the analysed units, split as `a cos ν + b sin ν`
/// (`a` its value at 0, `b` its slope there), checked to be exactly that.
fn harmonic_forcing(
    model: &Model,
    linear: &Linear,
    eliminations: &[Elimination],
    derived_groups: &[usize],
) -> Result<(Vec<Expr>, Vec<Expr>), DerivationError> {
    let variable = if model.independent.is_some() { Symbol::Independent } else { Symbol::Time };
    let symbol = cas_symbol(variable);
    let (mut cosine, mut sine) = (Vec::new(), Vec::new());
    for (row, force) in linear.forcing.iter().enumerate() {
        let mut atom = to_atom(force)?;
        if let Some(form) = &model.analysis.nondimensional {
            atom = atom * to_atom(&model.expand(&form.coordinate_scales[row]))? / to_atom(&model.expand(&form.energy))?;
        }
        let at_zero = |value: &Atom| value.replace(Atom::var(symbol)).with(Atom::num(0));
        let cos_part = normal(&at_zero(&atom));
        let sin_part = normal(&at_zero(&atom.derivative(symbol)));
        let variable_atom = Atom::var(symbol);
        let remainder = &atom - &cos_part * variable_atom.cos() - &sin_part * variable_atom.sin();
        if !normal(&simplify(&remainder)).is_zero() {
            return Err(DerivationError::Analysis(format!(
                "the small parameter's forcing on `{}` is not a first harmonic a cos + b sin of {}",
                model.coordinates[row].name,
                model.symbol_name(variable)
            )));
        }
        let name = format!("the forcing on {}", model.coordinates[row].name);
        let finish = |part: Atom| -> Result<Expr, DerivationError> {
            let part =
                if model.analysis.groups.is_empty() { part } else { in_groups(model, &part, eliminations, &name)? };
            from_atom(&collapse(model, &part, derived_groups)?)
        };
        cosine.push(finish(cos_part)?);
        sine.push(finish(sin_part)?);
    }
    Ok((cosine, sine))
}

/// Whether two expressions are equal as rational functions of their symbols.
pub fn symbolically_equal(left: &Expr, right: &Expr) -> Result<bool, DerivationError> {
    crate::hold_symbolica_lock();
    let difference = rational(&crate::cas::trig::expand_angles(&(to_atom(left)? - to_atom(right)?)));
    let reduced = difference.expand();
    if reduced.is_zero() {
        return Ok(true);
    }
    Ok(rational(&crate::cas::algebra::without_sine_powers(&reduced)).expand().is_zero())
}
