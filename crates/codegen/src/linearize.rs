//! Linearisation about the model's operating point, with the checks that only the derivation
//! can make: the point is an equilibrium or steady motion, and `M₀` is positive definite.

use crate::cas::algebra::simplify;
use crate::cas::{cas_symbol, from_atom, to_atom, Atom, AtomCore, Substitution};
use crate::{DerivationError, Equations, Linear};
use lagrange_syntax::{parameter_samples, state_samples, Expr, Model, OperatingPoint, Sample, Symbol, SAMPLE_TIMES};

/// A residual as shown in an error: long ones are cut (a large polynomial prints kilobytes).
fn shortened(text: &str) -> String {
    const SHOWN: usize = 400;
    match text.char_indices().nth(SHOWN) {
        Some((end, _)) => format!("{} … ({} characters in all)", &text[..end], text.chars().count()),
        None => text.to_string(),
    }
}

/// Solves the operating point's unknowns, each from the equation of its own coordinate at the
/// operating point, which must be linear in it: `f = A u + B` gives `u = −B/A`.
fn solve_unknowns(model: &Model, residuals: &[Atom]) -> Result<Vec<Expr>, DerivationError> {
    let mut solutions = Vec::new();
    for (index, unknown) in model.operating_point.unknowns.iter().enumerate() {
        let symbol = cas_symbol(Symbol::Unknown(index));
        let residual = residuals[unknown.coordinate].expand();
        let slope = residual.derivative(symbol).expand();
        let coordinate = &model.coordinates[unknown.coordinate].name;
        let unsolvable = |reason: &str| DerivationError::UnknownNotSolvable {
            unknown: unknown.name.clone(),
            coordinate: coordinate.clone(),
            reason: reason.to_string(),
        };
        if slope.is_zero() {
            return Err(unsolvable("the equation does not depend on it"));
        }
        if !slope.derivative(symbol).expand().is_zero() {
            return Err(unsolvable("the equation is not linear in it"));
        }
        let offset = (&residual - &slope * Atom::var(symbol)).expand();
        let quotient = -offset / slope;
        let combined = if crate::cas::polynomial_safe(&quotient) { quotient.together() } else { quotient };
        if !crate::cas::polynomial_safe(&combined) {
            return Err(unsolvable("its value is infinite, undefined or has a power too high to simplify exactly"));
        }
        let Some(solution) = crate::cas::guarded(|| combined.cancel()) else {
            return Err(unsolvable("its value is infinite or undefined"));
        };
        let solution = from_atom(&solution)?;
        if solution.symbols().iter().any(|symbol| !matches!(symbol, Symbol::Parameter(_) | Symbol::Pi)) {
            return Err(unsolvable("its equation involves other unknowns"));
        }
        solutions.push(solution);
    }
    Ok(solutions)
}

/// The operating point's values of the coordinates, rates and inputs, and zero for the small
/// parameter: the matrices and the point are taken at zero small parameter, its first-order
/// effect is the forcing.
fn point_substitutions(model: &Model, point: &OperatingPoint) -> Result<Vec<(Atom, Atom)>, DerivationError> {
    let mut substitutions: Vec<(Atom, Atom)> = Vec::new();
    for (i, (coordinate, rate)) in point.coordinates.iter().zip(&point.rates).enumerate() {
        substitutions.push((Atom::var(cas_symbol(Symbol::Coordinate(i))), to_atom(coordinate)?));
        substitutions.push((Atom::var(cas_symbol(Symbol::Rate(i))), to_atom(rate)?));
    }
    for (k, input) in point.inputs.iter().enumerate() {
        substitutions.push((Atom::var(cas_symbol(Symbol::Input(k))), to_atom(input)?));
    }
    if let Some(index) = model.analysis.small_parameter {
        substitutions.push((Atom::var(cas_symbol(Symbol::Parameter(index))), Atom::num(0)));
    }
    Ok(substitutions)
}

/// `M₀, C₀, K₀, B₀` about `model.operating_point`, exact in the parameters.
pub fn linearize(model: &Model, equations: &Equations) -> Result<Linear, DerivationError> {
    crate::hold_symbolica_lock();
    if equations.shared.is_empty() {
        crate::lagrange::check_size_at_point(model)?;
    }
    let count = model.coordinates.len();
    let inputs = model.inputs.len();
    let point = &model.operating_point;
    let operating_point = OperatingPoint {
        coordinates: point.coordinates.iter().map(|value| model.expand(value)).collect(),
        rates: point.rates.iter().map(|value| model.expand(value)).collect(),
        inputs: point.inputs.iter().map(|value| model.expand(value)).collect(),
        unknowns: point.unknowns.clone(),
    };
    let substitutions = point_substitutions(model, &operating_point)?;
    let small = model.analysis.small_parameter.map(|index| cas_symbol(Symbol::Parameter(index)));
    // One simultaneous pass over each expression (the values are constants).
    let replacements = Substitution::new(substitutions.iter().cloned());
    let at_point = |atom: &Atom| -> Result<Expr, DerivationError> {
        let value = replacements.apply(atom);
        from_atom(&simplify(&value))
    };
    let samples = parameter_samples(model.parameters.len());

    // M and f may read as a textbook writes them (cos(θ₁ − θ₂)); the linearisation works on
    // their normal form, products of sines and cosines of single angles.
    let normal_atom = |expr: &Expr| to_atom(expr).map(|atom| crate::cas::trig::expand_angles(&atom));
    // Derived over the definitions, the equations name shared quantities: those are taken at
    // the point once, in order, and the matrices read from the residual's Jacobians there.
    let shared_point = if equations.shared.is_empty() {
        None
    } else {
        check_shared_numbers(model, equations, &operating_point)?;
        Some(SharedAtPoint::new(equations, &operating_point)?)
    };
    let forcing: Vec<Atom> = match &shared_point {
        Some(_) => Vec::new(),
        None => equations.forcing.iter().map(normal_atom).collect::<Result<_, _>>()?,
    };
    let residual_atoms: Vec<Atom> = match &shared_point {
        Some(point) => equations.forcing.iter().map(|force| point.atom(force)).collect::<Result<_, _>>()?,
        None => forcing.iter().map(|force| replacements.apply(force)).collect(),
    };
    let unknowns = solve_unknowns(model, &residual_atoms)?;
    let mut solved: Vec<(Atom, Atom)> = Vec::new();
    for (index, solution) in unknowns.iter().enumerate() {
        solved.push((Atom::var(cas_symbol(Symbol::Unknown(index))), to_atom(solution)?));
    }
    let periodic = model.analysis.period.is_some();
    let mut periodic_residual = Vec::new();
    for (i, residual_atom) in residual_atoms.iter().enumerate() {
        let mut with_solutions = residual_atom.clone();
        for (symbol, replacement) in &solved {
            with_solutions = with_solutions.replace(symbol.clone()).with(replacement.clone());
        }
        if !solved.is_empty() {
            with_solutions = crate::cas::algebra::rational(&with_solutions);
        }
        let residual = from_atom(&simplify(&with_solutions))?;
        if periodic {
            // With periodic coefficients the point is a reference motion, and what it leaves
            // of the equations is the linear system's forcing.
            periodic_residual.push(residual);
            continue;
        }
        if residual.is_zero() {
            continue;
        }
        // Symbolica does not apply every identity (and proving one can take very long on a
        // large residual); decide numerically with every symbol bound
        // (parameters, time, ν), relative to the size of the residual's terms. A value that is
        // not finite is a failure, never skipped.
        let terms: Vec<Expr> = match &residual {
            Expr::Add(terms) => terms.clone(),
            other => vec![other.clone()],
        };
        let not_zero = samples.iter().flat_map(|parameters| SAMPLE_TIMES.map(move |time| (parameters, time))).any(
            |(parameters, time)| {
                let sample =
                    Sample { parameters, solutions: &unknowns, time, coordinates: &[], rates: &[], inputs: &[] };
                let value = residual.evaluate_at(&sample);
                let scale: f64 = terms.iter().map(|term| term.evaluate_at(&sample).abs()).sum();
                !(value.is_finite() && scale.is_finite()) || value.abs() > 1e-9 * scale.max(1.0)
            },
        );
        if not_zero {
            return Err(DerivationError::NotAnOperatingPoint {
                coordinate: model.coordinates[i].name.clone(),
                residual: shortened(&model.display(&residual).to_string()),
            });
        }
    }

    let mut mass = vec![vec![Expr::zero(); count]; count];
    let mut damping = vec![vec![Expr::zero(); count]; count];
    let mut stiffness = vec![vec![Expr::zero(); count]; count];
    let mut input = vec![vec![Expr::zero(); inputs]; count];
    // ∂f/∂q at the point is ∂/∂q of f with the rates (and inputs) already at the point, and
    // likewise for ∂f/∂q̇: substituting the other variables first keeps the expressions small.
    let is_rate = |symbol: &Atom| (0..count).any(|j| *symbol == Atom::var(cas_symbol(Symbol::Rate(j))));
    let partial = |keep_rates: bool| {
        Substitution::new(substitutions.iter().filter(|(symbol, _)| is_rate(symbol) != keep_rates).cloned())
    };
    let (rates_at_point, coordinates_at_point) = (partial(false), partial(true));
    if let Some(point) = &shared_point {
        [mass, damping, stiffness, input] = point.matrices(equations)?;
    }
    for i in (0..count).filter(|_| shared_point.is_none()) {
        let with_rates_at_point = simplify(&rates_at_point.apply(&forcing[i]));
        let with_coordinates_at_point = simplify(&coordinates_at_point.apply(&forcing[i]));
        for j in 0..count {
            mass[i][j] = at_point(&normal_atom(&equations.mass_matrix[i][j])?)?;
            stiffness[i][j] = at_point(&-with_rates_at_point.derivative(cas_symbol(Symbol::Coordinate(j))))?;
            damping[i][j] = at_point(&-with_coordinates_at_point.derivative(cas_symbol(Symbol::Rate(j))))?;
        }
        for k in 0..inputs {
            input[i][k] = at_point(&forcing[i].derivative(cas_symbol(Symbol::Input(k))))?;
        }
    }
    if model.analysis.period.is_none() {
        check_constant_coefficients(
            model,
            &[("mass", &mass), ("damping", &damping), ("stiffness", &stiffness), ("input", &input)],
        )?;
    }
    check_mass_matrix_over_parameters(model.parameters.len(), "at the operating point", |parameters, _| {
        let sample = Sample { parameters, solutions: &unknowns, time: 0.0, coordinates: &[], rates: &[], inputs: &[] };
        (
            describe_parameters(model, parameters),
            mass.iter().map(|row| row.iter().map(|entry| entry.evaluate_at(&sample)).collect()).collect(),
        )
    })?;
    // ∂f/∂ε at the operating point and ε = 0.
    let small_forcing = match small {
        Some(small) => forcing.iter().map(|force| at_point(&force.derivative(small))).collect::<Result<_, _>>()?,
        None => Vec::new(),
    };
    Ok(Linear {
        operating_point,
        unknowns,
        mass,
        damping,
        stiffness,
        input,
        forcing: small_forcing,
        residual: periodic_residual,
    })
}

/// Equations derived over the definitions are not expanded, so the bound on their exact
/// numbers is taken where they are evaluated: every shared quantity, at the point and at
/// sampled parameters, must be finite in floating point (`2^(3·10⁹)` at `x = 2` is not, and
/// would be computed exactly otherwise).
fn check_shared_numbers(model: &Model, equations: &Equations, point: &OperatingPoint) -> Result<(), DerivationError> {
    let parameters = &parameter_samples(model.parameters.len())[0];
    let sample = Sample { parameters, solutions: &[], time: 0.0, coordinates: &[], rates: &[], inputs: &[] };
    let values = |exprs: &[Expr]| exprs.iter().map(|value| value.evaluate_at(&sample)).collect::<Vec<f64>>();
    let (coordinates, rates, inputs) = (values(&point.coordinates), values(&point.rates), values(&point.inputs));
    let sample = Sample { coordinates: &coordinates, rates: &rates, inputs: &inputs, ..sample };
    let shared = lagrange_syntax::shared_values(&equations.shared, &sample);
    match shared.iter().position(|value| value.is_infinite()) {
        Some(_) => Err(DerivationError::NumberTooLarge {
            what: "a quantity of the equations at the operating point".into(),
            bits: MAX_FLOATING_POINT_BITS,
        }),
        None => Ok(()),
    }
}

/// The bits beyond which a number is infinite in floating point.
const MAX_FLOATING_POINT_BITS: u128 = 1024;

/// The shared quantities of equations derived over the definitions, at an operating point:
/// each simplified once, in index order, with those before it already at the point.
pub(crate) struct SharedAtPoint {
    values: Vec<Expr>,
    point: OperatingPoint,
}

impl SharedAtPoint {
    pub(crate) fn new(equations: &Equations, point: &OperatingPoint) -> Result<SharedAtPoint, DerivationError> {
        let mut at = SharedAtPoint { values: Vec::with_capacity(equations.shared.len()), point: point.clone() };
        for value in &equations.shared {
            let value = at.expr(value)?;
            at.values.push(value);
        }
        Ok(at)
    }

    /// `expr` at the point (accelerations zero), simplified.
    pub(crate) fn atom(&self, expr: &Expr) -> Result<Atom, DerivationError> {
        let substituted = expr.map_symbols(&mut |symbol| {
            let value = match symbol {
                Symbol::Shared(index) => self.values.get(index),
                Symbol::Coordinate(index) => self.point.coordinates.get(index),
                Symbol::Rate(index) => self.point.rates.get(index),
                Symbol::Input(index) => self.point.inputs.get(index),
                Symbol::Acceleration(_) => return Expr::zero(),
                _ => None,
            };
            value.cloned().unwrap_or(Expr::Symbol(symbol))
        });
        Ok(simplify(&to_atom(&substituted)?))
    }

    fn expr(&self, expr: &Expr) -> Result<Expr, DerivationError> {
        from_atom(&self.atom(expr)?)
    }

    /// `M₀, C₀, K₀, B₀` from the residual `r = M q̈ − f`: K₀ = ∂r/∂q and C₀ = ∂r/∂q̇ at q̈ = 0,
    /// B₀ = −∂r/∂u.
    fn matrices(&self, equations: &Equations) -> Result<[Vec<Vec<Expr>>; 4], DerivationError> {
        let at = |rows: &[Vec<Expr>], sign: i64| -> Result<Vec<Vec<Expr>>, DerivationError> {
            rows.iter()
                .map(|row| row.iter().map(|entry| self.expr(&(Expr::integer(sign.into()) * entry.clone()))).collect())
                .collect()
        };
        let jacobians = &equations.jacobians;
        Ok([
            at(&equations.mass_matrix, 1)?,
            at(&jacobians.by_rates, 1)?,
            at(&jacobians.by_coordinates, 1)?,
            at(&jacobians.by_inputs, -1)?,
        ])
    }
}

/// The linear matrices must not depend on time or the independent variable: a linearisation
/// with periodic or time-varying coefficients is not an LTI system, and the generated
/// `Linearized` functions have no time argument.
fn check_constant_coefficients(model: &Model, matrices: &[(&str, &Vec<Vec<Expr>>)]) -> Result<(), DerivationError> {
    for (name, matrix) in matrices {
        for (row, entries) in matrix.iter().enumerate() {
            for (column, entry) in entries.iter().enumerate() {
                let variable = [Symbol::Time, Symbol::Independent].into_iter().find(|symbol| entry.contains(*symbol));
                if let Some(variable) = variable {
                    let variable = if variable == Symbol::Time { "t".to_string() } else { model.symbol_name(variable) };
                    return Err(DerivationError::TimeDependentLinearization {
                        entry: format!("{name}[{row}][{column}] = {}", model.display(entry)),
                        variable,
                    });
                }
            }
        }
    }
    Ok(())
}

pub(crate) fn describe_parameters(model: &Model, values: &[f64]) -> String {
    model
        .parameters
        .iter()
        .zip(values)
        .map(|(parameter, value)| format!("{} = {value:.3}", parameter.name))
        .collect::<Vec<_>>()
        .join(", ")
}

/// A model without an operating point still needs `M(q)` positive definite wherever the
/// equations are integrated: checked at sampled states, times, inputs and parameters.
pub(crate) fn check_mass_matrix_anywhere(model: &Model, equations: &Equations) -> Result<(), DerivationError> {
    let count = model.coordinates.len();
    check_mass_matrix_over_parameters(model.parameters.len(), "at a sampled state", |parameters, index| {
        let coordinates = state_samples(count, 17 + index as u64);
        let inputs = state_samples(model.inputs.len(), 91 + index as u64);
        let sample = Sample {
            parameters,
            solutions: &[],
            time: SAMPLE_TIMES[index % SAMPLE_TIMES.len()],
            coordinates: &coordinates,
            rates: &[],
            inputs: &inputs,
        };
        let shared = lagrange_syntax::shared_values(&equations.shared, &sample);
        let values = equations
            .mass_matrix
            .iter()
            .map(|row| row.iter().map(|entry| entry.evaluate_with_shared(&sample, &shared)).collect())
            .collect();
        let shown_state = model
            .coordinates
            .iter()
            .zip(&coordinates)
            .map(|(coordinate, value)| format!("{} = {value:.3}", coordinate.name))
            .collect::<Vec<_>>()
            .join(", ");
        (format!("{}; {shown_state}", describe_parameters(model, parameters)), values)
    })
}

/// [`check_mass_matrix`] at the parameter samples, `mass_at(parameters, sample index)` giving
/// each sample's description and `M`. Parameters of [0.5, 2) may lie outside their domain (an
/// eccentricity must be below 1, and `(1 − e²)³` in M changes sign at 1): the model passes if
/// M is positive definite at parameters that are all fractions, in [0.05, 0.95), instead; the
/// error reported is the first one's.
fn check_mass_matrix_over_parameters(
    count: usize,
    place: &str,
    mass_at: impl Fn(&[f64], usize) -> (String, Vec<Vec<f64>>),
) -> Result<(), DerivationError> {
    let samples = parameter_samples(count);
    let evaluated = |samples: &[Vec<f64>]| -> Vec<(String, Vec<Vec<f64>>)> {
        samples.iter().enumerate().map(|(index, parameters)| mass_at(parameters, index)).collect()
    };
    let Err(error) = check_mass_matrix(&evaluated(&samples), place) else { return Ok(()) };
    let fractions: Vec<Vec<f64>> =
        samples.iter().map(|parameters| parameters.iter().map(|value| 0.05 + 0.6 * (value - 0.5)).collect()).collect();
    check_mass_matrix(&evaluated(&fractions), place).map_err(|_| error)
}

/// `M` must be finite and positive definite: Cholesky at each sample `(description, values)`.
fn check_mass_matrix(samples: &[(String, Vec<Vec<f64>>)], place: &str) -> Result<(), DerivationError> {
    for (shown, values) in samples {
        let count = values.len();
        if values.iter().flatten().any(|value| !value.is_finite()) {
            return Err(DerivationError::MassMatrixNotPositiveDefinite {
                sample: format!("{shown}: an entry is not finite {place}"),
            });
        }
        let scale = values.iter().flatten().fold(0.0f64, |largest, value| largest.max(value.abs()));
        let mut lower = vec![vec![0.0; count]; count];
        for i in 0..count {
            for j in 0..=i {
                let sum: f64 = (0..j).map(|k| lower[i][k] * lower[j][k]).sum();
                if i == j {
                    let pivot = values[i][i] - sum;
                    // Negated so that a NaN pivot fails too.
                    #[allow(clippy::neg_cmp_op_on_partial_ord)]
                    if !(pivot > 1e-12 * scale.max(f64::MIN_POSITIVE)) {
                        let determinant = (0..i).map(|k| lower[k][k] * lower[k][k]).product::<f64>() * pivot;
                        if pivot.abs() <= 1e-12 * scale.max(f64::MIN_POSITIVE) {
                            return Err(DerivationError::SingularMassMatrix {
                                determinant: format!("{determinant:e} {place}, {shown}"),
                            });
                        }
                        return Err(DerivationError::MassMatrixNotPositiveDefinite {
                            sample: format!("{shown}, {place}"),
                        });
                    }
                    lower[i][i] = pivot.sqrt();
                } else {
                    lower[i][j] = (values[i][j] - sum) / lower[j][j];
                }
            }
        }
    }
    Ok(())
}
