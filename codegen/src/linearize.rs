//! Linearisation about the model's operating point, with the checks that only the derivation
//! can make: the point is an equilibrium or steady motion, and `M₀` is positive definite.

use crate::cas::{from_atom, to_atom};
use crate::lagrange::{cas_symbol, simplify};
use crate::{DerivationError, Equations, Linear};
use lagrange_syntax::{Expr, Model, OperatingPoint, Symbol};
use symbolica::atom::{Atom, AtomCore};

/// Parameter samples for numeric checks: deterministic pseudo-random values in [0.5, 2), so the
/// outcome is reproducible. Physical parameters (masses, lengths, stiffnesses) are positive.
fn parameter_samples(count: usize) -> Vec<Vec<f64>> {
    let mut state: u64 = 0x9e37_79b9_7f4a_7c15;
    (0..3)
        .map(|_| {
            (0..count)
                .map(|_| {
                    state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                    0.5 + 1.5 * ((state >> 11) as f64 / (1u64 << 53) as f64)
                })
                .collect()
        })
        .collect()
}

/// Evaluates an expression in the parameters and the operating point's unknowns, whose
/// `solutions` are expressions in the parameters.
pub(crate) fn evaluate(expr: &Expr, parameters: &[f64], solutions: &[Expr]) -> f64 {
    expr.eval(&|symbol| match symbol {
        Symbol::Parameter(index) => parameters[index],
        Symbol::Unknown(index) => solutions.get(index).map_or(f64::NAN, |solution| evaluate(solution, parameters, &[])),
        // Residuals and matrices of models with an independent variable may depend on it.
        Symbol::Independent => 0.7,
        _ => f64::NAN,
    })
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
        let unsolvable = |reason: &str| DerivationError::UnknownNotSolvable { unknown: unknown.name.clone(), coordinate: coordinate.clone(), reason: reason.to_string() };
        if slope.is_zero() {
            return Err(unsolvable("the equation does not depend on it"));
        }
        if !slope.derivative(symbol).expand().is_zero() {
            return Err(unsolvable("the equation is not linear in it"));
        }
        let offset = (&residual - &slope * Atom::var(symbol)).expand();
        let solution = (-offset / slope).together().cancel();
        let solution = from_atom(&solution)?;
        if solution.symbols().iter().any(|symbol| !matches!(symbol, Symbol::Parameter(_) | Symbol::Pi)) {
            return Err(unsolvable("its equation involves other unknowns"));
        }
        solutions.push(solution);
    }
    Ok(solutions)
}

/// `M₀, C₀, K₀, B₀` about `model.operating_point`, exact in the parameters.
pub fn linearize(model: &Model, equations: &Equations) -> Result<Linear, DerivationError> {
    let count = model.coordinates.len();
    let inputs = model.inputs.len();
    let point = &model.operating_point;
    let operating_point = OperatingPoint {
        coordinates: point.coordinates.iter().map(|value| model.expand(value)).collect(),
        rates: point.rates.iter().map(|value| model.expand(value)).collect(),
        inputs: point.inputs.iter().map(|value| model.expand(value)).collect(),
        unknowns: point.unknowns.clone(),
    };
    let mut substitutions: Vec<(Atom, Atom)> = Vec::new();
    for i in 0..count {
        substitutions.push((Atom::var(cas_symbol(Symbol::Coordinate(i))), to_atom(&operating_point.coordinates[i])?));
        substitutions.push((Atom::var(cas_symbol(Symbol::Rate(i))), to_atom(&operating_point.rates[i])?));
    }
    for k in 0..inputs {
        substitutions.push((Atom::var(cas_symbol(Symbol::Input(k))), to_atom(&operating_point.inputs[k])?));
    }
    // The matrices and the operating point are taken at zero small parameter; its first-order
    // effect is the forcing.
    let small = model.analysis.small_parameter.map(|index| cas_symbol(Symbol::Parameter(index)));
    if let Some(small) = small {
        substitutions.push((Atom::var(small), Atom::num(0)));
    }
    // One simultaneous pass over each expression (the values are constants).
    let replacements: Vec<symbolica::id::Replacement> = substitutions.iter().map(|(symbol, value)| symbolica::id::Replacement::new(symbol.to_pattern(), value.clone())).collect();
    let at_point = |atom: &Atom| -> Result<Expr, DerivationError> {
        let value = atom.replace_multiple(&replacements);
        from_atom(&simplify(&value))
    };
    let samples = parameter_samples(model.parameters.len());

    let forcing: Vec<Atom> = equations.forcing.iter().map(to_atom).collect::<Result<_, _>>()?;
    let residual_atoms: Vec<Atom> = forcing
        .iter()
        .map(|force| force.replace_multiple(&replacements))
        .collect();
    let unknowns = solve_unknowns(model, &residual_atoms)?;
    let mut solved: Vec<(Atom, Atom)> = Vec::new();
    for (index, solution) in unknowns.iter().enumerate() {
        solved.push((Atom::var(cas_symbol(Symbol::Unknown(index))), to_atom(solution)?));
    }
    for (i, residual_atom) in residual_atoms.iter().enumerate() {
        let mut with_solutions = residual_atom.clone();
        for (symbol, replacement) in &solved {
            with_solutions = with_solutions.replace(symbol.clone()).with(replacement.clone());
        }
        if !solved.is_empty() {
            with_solutions = with_solutions.together().cancel();
        }
        let residual = from_atom(&simplify(&with_solutions))?;
        if residual.is_zero() {
            continue;
        }
        // Symbolica does not apply every identity (e.g. sin² + cos² = 1): decide numerically.
        // A sample where the solved unknowns are not finite (a denominator vanishes) says nothing.
        let largest = samples
            .iter()
            .map(|sample| evaluate(&residual, sample, &unknowns))
            .filter(|value| unknowns.is_empty() || value.is_finite())
            .map(f64::abs)
            .fold(0.0, f64::max);
        if !(largest < 1e-9) {
            return Err(DerivationError::NotAnOperatingPoint { coordinate: model.coordinates[i].name.clone(), residual: model.display(&residual).to_string() });
        }
    }

    let mut mass = vec![vec![Expr::zero(); count]; count];
    let mut damping = vec![vec![Expr::zero(); count]; count];
    let mut stiffness = vec![vec![Expr::zero(); count]; count];
    let mut input = vec![vec![Expr::zero(); inputs]; count];
    // ∂f/∂q at the point is ∂/∂q of f with the rates (and inputs) already at the point, and
    // likewise for ∂f/∂q̇: substituting the other variables first keeps the expressions small.
    let is_rate = |symbol: &Atom| (0..count).any(|j| *symbol == Atom::var(cas_symbol(Symbol::Rate(j))));
    let partial = |keep_rates: bool| -> Vec<symbolica::id::Replacement> {
        substitutions.iter().filter(|(symbol, _)| is_rate(symbol) != keep_rates).map(|(symbol, value)| symbolica::id::Replacement::new(symbol.to_pattern(), value.clone())).collect()
    };
    let (rates_at_point, coordinates_at_point) = (partial(false), partial(true));
    for i in 0..count {
        let with_rates_at_point = simplify(&forcing[i].replace_multiple(&rates_at_point));
        let with_coordinates_at_point = simplify(&forcing[i].replace_multiple(&coordinates_at_point));
        for j in 0..count {
            mass[i][j] = at_point(&to_atom(&equations.mass_matrix[i][j])?)?;
            stiffness[i][j] = at_point(&-with_rates_at_point.derivative(cas_symbol(Symbol::Coordinate(j))))?;
            damping[i][j] = at_point(&-with_coordinates_at_point.derivative(cas_symbol(Symbol::Rate(j))))?;
        }
        for k in 0..inputs {
            input[i][k] = at_point(&forcing[i].derivative(cas_symbol(Symbol::Input(k))))?;
        }
    }
    check_mass_matrix(model, &mass, &samples, &unknowns)?;
    // ∂f/∂ε at the operating point and ε = 0.
    let small_forcing = match small {
        Some(small) => forcing.iter().map(|force| at_point(&force.derivative(small))).collect::<Result<_, _>>()?,
        None => Vec::new(),
    };
    Ok(Linear { operating_point, unknowns, mass, damping, stiffness, input, forcing: small_forcing })
}

/// `M₀` must be positive definite: Cholesky at each parameter sample.
fn check_mass_matrix(model: &Model, mass: &[Vec<Expr>], samples: &[Vec<f64>], unknowns: &[Expr]) -> Result<(), DerivationError> {
    let count = mass.len();
    for sample in samples {
        let values: Vec<Vec<f64>> = mass.iter().map(|row| row.iter().map(|entry| evaluate(entry, sample, unknowns)).collect()).collect();
        if values.iter().flatten().any(|value| !value.is_finite()) {
            continue;
        }
        let scale = values.iter().flatten().fold(0.0f64, |largest, value| largest.max(value.abs()));
        let mut lower = vec![vec![0.0; count]; count];
        for i in 0..count {
            for j in 0..=i {
                let sum: f64 = (0..j).map(|k| lower[i][k] * lower[j][k]).sum();
                if i == j {
                    let pivot = values[i][i] - sum;
                    if !(pivot > 1e-12 * scale.max(f64::MIN_POSITIVE)) {
                        let shown = model.parameters.iter().zip(sample).map(|(parameter, value)| format!("{} = {value:.3}", parameter.name)).collect::<Vec<_>>().join(", ");
                        let determinant = (0..i).map(|k| lower[k][k] * lower[k][k]).product::<f64>() * pivot;
                        if pivot.abs() <= 1e-12 * scale.max(f64::MIN_POSITIVE) {
                            return Err(DerivationError::SingularMassMatrix { determinant: format!("{determinant:e} at {shown}") });
                        }
                        return Err(DerivationError::MassMatrixNotPositiveDefinite { sample: shown });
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
