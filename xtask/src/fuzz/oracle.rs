//! The fuzzer's independent oracle: an interpreter of the model IR over hyper-dual numbers
//! (num-dual), which give exact first and second partial derivatives without any computer
//! algebra. From a [`Model`]'s T, V, D and Q it computes Lagrange's equations numerically:
//!
//! `M_ij = ∂²T/∂q̇_i∂q̇_j`,
//! `f_i = Q_i + ∂T/∂q_i − ∂V/∂q_i − ∂D/∂q̇_i − Σ_j ∂²T/∂q̇_i∂q_j q̇_j − ∂²T/∂q̇_i∂t`,
//! `q̈ = M⁻¹ f` (Gaussian elimination with partial pivoting), or with constraints the
//! saddle-point solve `[M Cᵀ; C 0] [q̈; λ] = [f; γ]` with `C` and `γ` from the constraints'
//! own derivatives ([`constraint_rows`]),
//!
//! and a magnitude against which a generated right-hand side is compared (see [`Reference`]).
//! Definitions are evaluated once per point, in order (what `Model::expand` substitutes, without
//! the exponential growth of expanding a long `let` chain), and the recursion is bounded.

use lagrange_syntax::{Expr, Function, Model, Rational, Symbol};
use num_dual::{DualNum, HyperDual64};

/// The deepest expression the interpreter follows (the stack is 256 MiB; a frame is small).
const MAX_DEPTH: usize = 20_000;

/// A point of evaluation: parameter values, state `(q, q̇)`, inputs and time.
#[derive(Clone, Debug)]
pub struct Sample {
    pub parameters: Vec<f64>,
    pub state: Vec<f64>,
    pub inputs: Vec<f64>,
    pub time: f64,
}

/// The oracle's accelerations at a sample and the scale of their rounding errors.
#[derive(Clone, Debug)]
pub struct Reference {
    pub accelerations: Vec<f64>,
    /// `‖M⁻¹‖∞ (‖F‖∞ + ‖M‖∞ ‖q̈‖∞)` where `F_i` sums the absolute values of the six
    /// contributions to `f_i`: to first order, the change in `q̈ = M⁻¹f` when every contribution to
    /// `f` and every entry of `M` is perturbed by a relative amount δ is at most δ times this.
    /// Two correct evaluations in `f64` (the generated code, simplified and reordered, and this
    /// interpreter) differ by rounding errors of that form with δ a modest multiple of 1e-16, so
    /// a difference above 1e-9 of it is a wrong equation, not rounding.
    pub scale: f64,
    /// `‖M‖∞ ‖M⁻¹‖∞`.
    pub condition: f64,
}

/// Why the oracle has no answer at a sample.
#[derive(Clone, Debug)]
pub enum Skip {
    /// Something non-finite (a logarithm of a negative number, an overflow, a pole).
    NonFinite,
    /// `M` is singular or too ill-conditioned to compare (condition above 1e10).
    IllConditioned,
    /// A symbol the oracle does not interpret (it appears only in analysis sections).
    Unsupported(String),
    /// The expression is deeper than [`MAX_DEPTH`].
    TooDeep,
}

/// Which variables carry the two infinitesimal parts: `Some((kind, index))`.
#[derive(Clone, Copy, PartialEq)]
enum Variable {
    Coordinate(usize),
    Rate(usize),
    Time,
}

struct Interpreter<'a> {
    model: &'a Model,
    sample: &'a Sample,
    first: Option<Variable>,
    second: Option<Variable>,
    definitions: Vec<Option<HyperDual64>>,
    depth: usize,
}

impl Interpreter<'_> {
    fn variable(&self, variable: Variable, value: f64) -> HyperDual64 {
        let eps1 = if self.first == Some(variable) { 1.0 } else { 0.0 };
        let eps2 = if self.second == Some(variable) { 1.0 } else { 0.0 };
        HyperDual64::new(value, eps1, eps2, 0.0)
    }

    fn constant(value: f64) -> HyperDual64 {
        HyperDual64::new(value, 0.0, 0.0, 0.0)
    }

    fn eval(&mut self, expr: &Expr) -> Result<HyperDual64, Skip> {
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            return Err(Skip::TooDeep);
        }
        let result = self.eval_inner(expr);
        self.depth -= 1;
        result
    }

    fn eval_inner(&mut self, expr: &Expr) -> Result<HyperDual64, Skip> {
        let n = self.model.coordinates.len();
        Ok(match expr {
            Expr::Number(value) => Self::constant(value.to_f64()),
            Expr::Symbol(symbol) => match *symbol {
                Symbol::Coordinate(i) => self.variable(Variable::Coordinate(i), self.sample.state[i]),
                Symbol::Rate(i) => self.variable(Variable::Rate(i), self.sample.state[n + i]),
                Symbol::Time => self.variable(Variable::Time, self.sample.time),
                Symbol::Parameter(i) => Self::constant(self.sample.parameters[i]),
                Symbol::Input(i) => Self::constant(self.sample.inputs[i]),
                Symbol::Pi => Self::constant(std::f64::consts::PI),
                Symbol::Definition(i) => {
                    if let Some(value) = self.definitions[i] {
                        return Ok(value);
                    }
                    let definition = &self.model.definitions[i].value;
                    let value = self.eval(definition)?;
                    self.definitions[i] = Some(value);
                    value
                }
                other => return Err(Skip::Unsupported(format!("{other:?}"))),
            },
            Expr::Add(terms) => {
                let mut sum = Self::constant(0.0);
                for term in terms {
                    sum += self.eval(term)?;
                }
                sum
            }
            Expr::Mul(factors) => {
                let mut product = Self::constant(1.0);
                for factor in factors {
                    product *= self.eval(factor)?;
                }
                product
            }
            Expr::Pow(base, exponent) => {
                let base = self.eval(base)?;
                match &**exponent {
                    // An integer beyond `i128` saturates: its power is 0, 1 or ∞ in `f64` either way.
                    Expr::Number(number) if number.is_integer() => integer_power(
                        base,
                        number.to_integer().unwrap_or(if number.is_negative() { i128::MIN } else { i128::MAX }),
                    ),
                    Expr::Number(number) if Rational::new(1, 2).as_ref() == Some(number) => base.sqrt(),
                    Expr::Number(number) => base.powf(number.to_f64()),
                    _ => {
                        let exponent = self.eval(exponent)?;
                        base.powd(exponent)
                    }
                }
            }
            Expr::Call(function, argument) => {
                let argument = self.eval(argument)?;
                match function {
                    Function::Sin => argument.sin(),
                    Function::Cos => argument.cos(),
                    Function::Tan => argument.tan(),
                    Function::Exp => argument.exp(),
                    Function::Ln => argument.ln(),
                }
            }
        })
    }
}

/// `base^n` by repeated squaring of hyper-dual numbers (exact derivatives, no `n (n − 1)`
/// overflow), or by `powf` past 2^16, of the magnitude with the sign of the exponent's parity
/// (a negative base has no real logarithm, and `n as f64` loses the parity past 2^53).
fn integer_power(base: HyperDual64, n: i128) -> HyperDual64 {
    if n.unsigned_abs() > 1 << 16 {
        let negative = base.re < 0.0;
        let magnitude = if negative { -base } else { base };
        let sign = if negative && n % 2 != 0 { -1.0 } else { 1.0 };
        return magnitude.powf(n as f64) * sign;
    }
    let mut result = HyperDual64::new(1.0, 0.0, 0.0, 0.0);
    let mut square = base;
    let mut remaining = n.unsigned_abs();
    while remaining > 0 {
        if remaining & 1 == 1 {
            result *= square;
        }
        remaining >>= 1;
        if remaining > 0 {
            square = square * square;
        }
    }
    if n < 0 {
        result.recip()
    } else {
        result
    }
}

/// `expr` at `sample` with the infinitesimal parts on `first` and `second`.
fn evaluate(
    model: &Model,
    sample: &Sample,
    expr: &Expr,
    first: Option<Variable>,
    second: Option<Variable>,
) -> Result<HyperDual64, Skip> {
    let mut interpreter =
        Interpreter { model, sample, first, second, definitions: vec![None; model.definitions.len()], depth: 0 };
    interpreter.eval(expr)
}

/// The oracle's accelerations at `sample`.
pub fn reference(model: &Model, sample: &Sample) -> Result<Reference, Skip> {
    let n = model.coordinates.len();
    let mut mass = vec![vec![0.0; n]; n];
    let mut forcing = vec![0.0; n];
    let mut magnitude = vec![0.0; n];
    for i in 0..n {
        let rate = Some(Variable::Rate(i));
        let mut contributions = Vec::new();
        for j in 0..n {
            mass[i][j] = evaluate(model, sample, &model.kinetic, rate, Some(Variable::Rate(j)))?.eps1eps2;
            // ∂²T/∂q̇_i∂q_j q̇_j, and ∂T/∂q_i from the pair (q̇_i, q_i).
            let mixed = evaluate(model, sample, &model.kinetic, rate, Some(Variable::Coordinate(j)))?;
            contributions.push(-mixed.eps1eps2 * sample.state[n + j]);
            if j == i {
                contributions.push(mixed.eps2);
            }
        }
        contributions.push(-evaluate(model, sample, &model.kinetic, rate, Some(Variable::Time))?.eps1eps2);
        contributions.push(-evaluate(model, sample, &model.potential, Some(Variable::Coordinate(i)), None)?.eps1);
        contributions.push(-evaluate(model, sample, &model.dissipation, rate, None)?.eps1);
        contributions.push(evaluate(model, sample, &model.forces[i], None, None)?.re);
        if contributions.iter().any(|value| !value.is_finite()) {
            return Err(Skip::NonFinite);
        }
        forcing[i] = contributions.iter().sum();
        magnitude[i] = contributions.iter().map(|value| value.abs()).sum();
    }
    if mass.iter().flatten().any(|value| !value.is_finite()) {
        return Err(Skip::NonFinite);
    }
    // With constraints, the saddle-point system [M Cᵀ; C 0] [q̈; λ] = [f; γ] in place of M q̈ = f.
    let (rows, gamma, gamma_magnitude) = constraint_rows(model, sample)?;
    let nc = rows.len();
    let (mass, forcing, magnitude) = if nc == 0 {
        (mass, forcing, magnitude)
    } else {
        let mut augmented = vec![vec![0.0; n + nc]; n + nc];
        for i in 0..n {
            augmented[i][..n].copy_from_slice(&mass[i]);
        }
        for (j, row) in rows.iter().enumerate() {
            for k in 0..n {
                augmented[n + j][k] = row[k];
                augmented[k][n + j] = row[k];
            }
        }
        (augmented, forcing.into_iter().chain(gamma).collect(), magnitude.into_iter().chain(gamma_magnitude).collect())
    };
    let inverse = invert(&mass).ok_or(Skip::IllConditioned)?;
    let norm = |matrix: &[Vec<f64>]| {
        matrix.iter().map(|row| row.iter().map(|value| value.abs()).sum::<f64>()).fold(0.0, f64::max)
    };
    let condition = norm(&mass) * norm(&inverse);
    if !condition.is_finite() || condition > 1e10 {
        return Err(Skip::IllConditioned);
    }
    let mut accelerations = solve(&mass, &forcing).ok_or(Skip::IllConditioned)?;
    let infinity = |vector: &[f64]| vector.iter().map(|value| value.abs()).fold(0.0, f64::max);
    let scale = norm(&inverse) * (infinity(&magnitude) + norm(&mass) * infinity(&accelerations));
    if !scale.is_finite() || accelerations.iter().any(|value| !value.is_finite()) {
        return Err(Skip::NonFinite);
    }
    // The multipliers are not compared (the generated rhs does not return them).
    accelerations.truncate(n);
    Ok(Reference { accelerations, scale, condition })
}

/// The constraints' rows `C`, their acceleration terms `γ` (`C q̈ = γ`) and the sums of the
/// absolute values of `γ`'s contributions, at `sample`, from the IR alone:
///
/// - holonomic `Φ(q, t)`: `C = ∂Φ/∂q`, `γ = −(Σ_ik ∂²Φ/∂q_i∂q_k q̇_i q̇_k + 2 Σ_i ∂²Φ/∂q_i∂t q̇_i + ∂²Φ/∂t²)`;
/// - rolling `g = A(q, t) q̇ + a(q, t)`: `C = ∂g/∂q̇`, `γ = −(Σ_k ∂g/∂q_k q̇_k + ∂g/∂t)`,
///
/// which is `C q̈ = γ` from differentiating `Φ` twice, or `g` once, along the motion.
#[allow(clippy::type_complexity)]
fn constraint_rows(model: &Model, sample: &Sample) -> Result<(Vec<Vec<f64>>, Vec<f64>, Vec<f64>), Skip> {
    let n = model.coordinates.len();
    let rate = |i: usize| sample.state[n + i];
    let (mut rows, mut gamma, mut magnitudes) = (Vec::new(), Vec::new(), Vec::new());
    for constraint in &model.formulation.constraints {
        let value = &constraint.value;
        let mut contributions = Vec::new();
        let row: Vec<f64> = match constraint.kind {
            lagrange_syntax::ConstraintKind::Holonomic => {
                let mut row = Vec::with_capacity(n);
                for i in 0..n {
                    let by_q = Some(Variable::Coordinate(i));
                    for k in 0..n {
                        let second = evaluate(model, sample, value, by_q, Some(Variable::Coordinate(k)))?;
                        contributions.push(-second.eps1eps2 * rate(i) * rate(k));
                        if k == i {
                            row.push(second.eps1);
                        }
                    }
                    contributions
                        .push(-2.0 * evaluate(model, sample, value, by_q, Some(Variable::Time))?.eps1eps2 * rate(i));
                }
                let time = Some(Variable::Time);
                contributions.push(-evaluate(model, sample, value, time, time)?.eps1eps2);
                row
            }
            lagrange_syntax::ConstraintKind::Rolling => {
                let mut row = Vec::with_capacity(n);
                for k in 0..n {
                    let pair = evaluate(model, sample, value, Some(Variable::Rate(k)), Some(Variable::Coordinate(k)))?;
                    row.push(pair.eps1);
                    contributions.push(-pair.eps2 * rate(k));
                }
                contributions.push(-evaluate(model, sample, value, Some(Variable::Time), None)?.eps1);
                row
            }
        };
        if row.iter().chain(&contributions).any(|value| !value.is_finite()) {
            return Err(Skip::NonFinite);
        }
        rows.push(row);
        gamma.push(contributions.iter().sum());
        magnitudes.push(contributions.iter().map(|value| value.abs()).sum());
    }
    Ok((rows, gamma, magnitudes))
}

/// Solves `A x = b` by Gaussian elimination with partial pivoting; `None` when singular.
fn solve(matrix: &[Vec<f64>], rhs: &[f64]) -> Option<Vec<f64>> {
    let n = rhs.len();
    let mut a: Vec<Vec<f64>> =
        matrix.iter().zip(rhs).map(|(row, b)| row.iter().copied().chain([*b]).collect()).collect();
    for column in 0..n {
        let pivot = (column..n).max_by(|&x, &y| a[x][column].abs().total_cmp(&a[y][column].abs()))?;
        if a[pivot][column] == 0.0 || !a[pivot][column].is_finite() {
            return None;
        }
        a.swap(column, pivot);
        for row in column + 1..n {
            let factor = a[row][column] / a[column][column];
            for k in column..=n {
                a[row][k] -= factor * a[column][k];
            }
        }
    }
    let mut x = vec![0.0; n];
    for row in (0..n).rev() {
        let tail: f64 = (row + 1..n).map(|k| a[row][k] * x[k]).sum();
        x[row] = (a[row][n] - tail) / a[row][row];
    }
    Some(x)
}

fn invert(matrix: &[Vec<f64>]) -> Option<Vec<Vec<f64>>> {
    let n = matrix.len();
    let columns: Option<Vec<Vec<f64>>> =
        (0..n).map(|j| solve(matrix, &(0..n).map(|i| if i == j { 1.0 } else { 0.0 }).collect::<Vec<_>>())).collect();
    let columns = columns?;
    Some((0..n).map(|i| (0..n).map(|j| columns[j][i]).collect()).collect())
}

/// The result of comparing a generated right-hand side with the oracle at one sample.
#[derive(Debug)]
pub enum Comparison {
    Agree,
    Skipped(Skip),
    /// The largest difference, relative to [`Reference::scale`], and a description.
    Mismatch(String),
}

/// Compares the generated `ẋ = (q̇, q̈)` (or its error text) with the oracle.
pub fn compare(model: &Model, sample: &Sample, generated: &Result<Vec<f64>, String>) -> Comparison {
    let reference = match reference(model, sample) {
        Ok(reference) => reference,
        Err(skip) => return Comparison::Skipped(skip),
    };
    let n = model.coordinates.len();
    let generated = match generated {
        Ok(values) => values,
        Err(error) => {
            return Comparison::Mismatch(format!(
                "the generated rhs failed ({error}) where the reference is finite: q̈ = {:?} (condition {:.1e})",
                reference.accelerations, reference.condition
            ))
        }
    };
    if generated.len() != 2 * n {
        return Comparison::Mismatch(format!("the generated rhs has {} entries, expected {}", generated.len(), 2 * n));
    }
    for i in 0..n {
        if generated[i] != sample.state[n + i] {
            return Comparison::Mismatch(format!("ẋ[{i}] = {} is not q̇[{i}] = {}", generated[i], sample.state[n + i]));
        }
    }
    let mut worst = 0.0f64;
    let mut at = 0;
    for i in 0..n {
        let difference = (generated[n + i] - reference.accelerations[i]).abs();
        let relative = if difference == 0.0 { 0.0 } else { difference / reference.scale.max(f64::MIN_POSITIVE) };
        let relative = if relative.is_nan() { f64::INFINITY } else { relative };
        if relative > worst {
            worst = relative;
            at = i;
        }
    }
    if worst > 1e-9 {
        Comparison::Mismatch(format!(
            "q̈[{at}] generated {:e}, reference {:e}: difference {:.2e} of the scale {:.3e} (tolerance 1e-9); generated q̈ {:?}, reference {:?}",
            generated[n + at],
            reference.accelerations[at],
            worst,
            reference.scale,
            &generated[n..],
            reference.accelerations
        ))
    } else {
        Comparison::Agree
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn model(source: &str) -> Model {
        let tokens: proc_macro2::TokenStream = source.parse().unwrap();
        lagrange_syntax::parse_model(tokens).unwrap()
    }

    #[test]
    fn pendulum_accelerations() {
        let pendulum = model("pub struct P; coordinates { th } parameters { m, l, g, c } inputs { u } kinetic = m / 2 * (l * th.dot()).powi(2); potential = -m * g * l * cos(th); dissipation = c / 2 * th.dot().powi(2); forces { th: u }");
        let sample =
            Sample { parameters: vec![1.5, 0.8, 9.81, 0.3], state: vec![0.4, -0.7], inputs: vec![0.25], time: 0.0 };
        let reference = reference(&pendulum, &sample).unwrap();
        let (m, l, g, c, u) = (1.5, 0.8, 9.81, 0.3, 0.25);
        let expected = (u - m * g * l * 0.4f64.sin() - c * -0.7) / (m * l * l);
        assert!((reference.accelerations[0] - expected).abs() < 1e-14, "{reference:?} vs {expected}");
    }

    /// The Cartesian pendulum, `x² + y² = l²`: at a consistent state its accelerations are the
    /// pendulum's, θ̈ = −(g/l) sin θ, ẍ = l (cos θ θ̈ − sin θ θ̇²), ÿ = l (sin θ θ̈ + cos θ θ̇²).
    #[test]
    fn holonomic_constraint_accelerations() {
        let model = model("pub struct C; coordinates { x, y } parameters { m, l, g } kinetic = m / 2 * (x.dot().powi(2) + y.dot().powi(2)); potential = m * g * y; constraints { rod: x.powi(2) + y.powi(2) - l.powi(2) } operating_point { x = 0, y = -l }");
        let (m, l, g, theta, rate) = (1.3, 0.7, 9.81, 0.4f64, -1.1);
        let (x, y) = (l * theta.sin(), -l * theta.cos());
        let (vx, vy) = (l * theta.cos() * rate, l * theta.sin() * rate);
        let sample = Sample { parameters: vec![m, l, g], state: vec![x, y, vx, vy], inputs: vec![], time: 0.0 };
        let reference = reference(&model, &sample).unwrap();
        let angular = -g / l * theta.sin();
        let expected = [
            l * (theta.cos() * angular - theta.sin() * rate * rate),
            l * (theta.sin() * angular + theta.cos() * rate * rate),
        ];
        for i in 0..2 {
            assert!((reference.accelerations[i] - expected[i]).abs() < 1e-12, "{reference:?} vs {expected:?}");
        }
    }

    /// A wheel rolling down an incline, `ẋ = r θ̇`: ẍ = m g sin α / (m + I/r²) and θ̈ = ẍ/r.
    #[test]
    fn rolling_constraint_accelerations() {
        let model = model("pub struct W; coordinates { x, th } parameters { m, i, r, g, alpha } kinetic = m / 2 * x.dot().powi(2) + i / 2 * th.dot().powi(2); potential = -m * g * sin(alpha) * x; rolling { grip: x.dot() - r * th.dot() } operating_point { none }");
        let (m, inertia, r, g, alpha) = (2.0, 0.3, 0.4, 9.81, 0.2f64);
        let sample = Sample {
            parameters: vec![m, inertia, r, g, alpha],
            state: vec![0.5, -0.2, 0.8, 2.0],
            inputs: vec![],
            time: 0.3,
        };
        let reference = reference(&model, &sample).unwrap();
        let along = m * g * alpha.sin() / (m + inertia / (r * r));
        assert!((reference.accelerations[0] - along).abs() < 1e-12, "{reference:?}");
        assert!((reference.accelerations[1] - along / r).abs() < 1e-12, "{reference:?}");
    }

    #[test]
    fn time_dependent_kinetic_energy() {
        // T = ½ m (2 + cos t) ẋ²: d/dt(∂T/∂ẋ) = m(2 + cos t)ẍ − m sin t ẋ, so ẍ = sin t ẋ/(2 + cos t).
        let model = model("pub struct P; coordinates { x } parameters { m } kinetic = m * (2 + cos(t)) / 2 * x.dot().powi(2); operating_point { none }");
        let sample = Sample { parameters: vec![1.3], state: vec![0.1, 0.6], inputs: vec![], time: 0.7 };
        let reference = reference(&model, &sample).unwrap();
        let expected = 0.7f64.sin() * 0.6 / (2.0 + 0.7f64.cos());
        assert!((reference.accelerations[0] - expected).abs() < 1e-14);
    }

    #[test]
    fn double_pendulum_coupling() {
        let model = model("pub struct D; coordinates { a, b } parameters { m, l } kinetic = m / 2 * (2 * a.dot().powi(2) + b.dot().powi(2) + 2 * a.dot() * b.dot() * cos(a - b)) * l.powi(2); potential = 0;");
        let sample = Sample { parameters: vec![1.0, 1.0], state: vec![0.3, -0.2, 0.5, 0.9], inputs: vec![], time: 0.0 };
        let reference = reference(&model, &sample).unwrap();
        // M = [[2, cos(a−b)], [cos(a−b), 1]]; f = [−sin(a−b) ḃ², sin(a−b) ȧ²].
        let (s, c) = (0.5f64.sin(), 0.5f64.cos());
        let f = [-s * 0.81, s * 0.25];
        let det = 2.0 - c * c;
        let expected = [(f[0] - c * f[1]) / det, (2.0 * f[1] - c * f[0]) / det];
        for i in 0..2 {
            assert!(
                (reference.accelerations[i] - expected[i]).abs() < 1e-14,
                "{:?} vs {expected:?}",
                reference.accelerations
            );
        }
    }
}
