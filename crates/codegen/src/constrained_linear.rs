//! The constrained linearisation in closed form, where the operating point is known: Kane's
//! second-order form `M δv̇ + C δv + K δq_I = B δu` over the independent speeds `v` and
//! coordinates `q_I`, exact in the parameters. The same steps as the run time's numeric
//! `lagrange_runtime::constrained::linearize_constrained` (SymPy's `Linearizer`), on atoms:
//!
//! - `δq = P δq_I` on the holonomic constraints' tangent, `δq̇ = V [δq_I; δv]` from
//!   `∂h/∂q δq + C δq̇ = 0`;
//! - the multipliers of the steady state from `f + Cᵀλ = 0` on the dependent rows;
//! - the linearised dynamics `M δq̈ − Cᵀ δλ = (∂f/∂q + Σ λⱼ ∂Cⱼᵀ/∂q) δq + ∂f/∂q̇ δq̇ + ∂f/∂u δu`
//!   with `C δq̈ = ∂γ/∂q δq + ∂γ/∂q̇ δq̇`, written `δq̈ = Vᵥ δv̇ + W` and premultiplied by `Vᵥᵀ`
//!   (`C Vᵥ = 0` drops `δλ`): `Vᵥᵀ M Vᵥ δv̇ = Vᵥᵀ (right side − M W)`, the same as solving the
//!   saddle-point system `[M −Cᵀ; C 0]` for the speeds' rows of `A` and `B` and multiplying
//!   them by the mass, with only the dependent block of `C` eliminated (in rational normal
//!   form);
//! - `M = Vᵥᵀ M Vᵥ`, and `C`, `K`, `B` from that right side.
//!
//! Only for `cargo lagrange show`: generated code linearises at run time, about any point.

use crate::cas::algebra::rational;
use crate::cas::{from_atom, to_atom, Atom, Substitution};
use crate::{DerivationError, Equations};
use lagrange_syntax::{parameter_samples, Expr, Model, OperatingPoint, Sample, Symbol};

/// The largest entry (in terms) the elimination may build before the closed form is given up.
const MAX_TERMS: usize = 5_000;

/// The largest model (coordinates plus constraints) put in closed form: its products and
/// eliminations are ~n³ rational normal forms each.
const MAX_SYSTEM: usize = 16;

/// A constrained linearisation's second-order form in closed form.
#[derive(Clone, Debug, PartialEq)]
pub struct ConstrainedSecondOrder {
    /// The independent coordinates `q_I`, by index.
    pub coordinates: Vec<usize>,
    /// The coordinates whose rates are the independent speeds `v`, by index.
    pub speeds: Vec<usize>,
    /// `M`, speeds × speeds.
    pub mass: Vec<Vec<Expr>>,
    /// `C`, speeds × speeds.
    pub damping: Vec<Vec<Expr>>,
    /// `K`, speeds × coordinates.
    pub stiffness: Vec<Vec<Expr>>,
    /// `B`, speeds × inputs.
    pub input: Vec<Vec<Expr>>,
}

type Matrix = Vec<Vec<Atom>>;

/// Kane's second-order form of a constrained model's linearisation at its declared operating
/// point, or `None` where it has no closed form here: no constraints or no declared point,
/// more than sixteen coordinates and constraints, a point with solved unknowns, a partition
/// the constraints cannot take at sampled parameters, or an elimination that grows past its
/// bound. Equations derived over the definitions are taken at the point through their shared
/// quantities.
pub fn constrained_second_order(
    model: &Model,
    equations: &Equations,
) -> Result<Option<ConstrainedSecondOrder>, DerivationError> {
    crate::hold_symbolica_lock();
    let Some(constraints) = &equations.constraints else { return Ok(None) };
    let point = &model.operating_point;
    if model.formulation.without_operating_point || !point.unknowns.is_empty() {
        return Ok(None);
    }
    let (nq, nc, nu) = (model.coordinates.len(), constraints.matrix.len(), model.inputs.len());
    if nq + nc > MAX_SYSTEM {
        return Ok(None);
    }
    let holonomic = model.formulation.holonomic_count();
    let mut pairs: Vec<(Atom, Atom)> = Vec::new();
    for i in 0..nq {
        pairs.push((to_atom(&Expr::symbol(Symbol::Coordinate(i)))?, to_atom(&model.expand(&point.coordinates[i]))?));
        pairs.push((to_atom(&Expr::symbol(Symbol::Rate(i)))?, to_atom(&model.expand(&point.rates[i]))?));
    }
    for k in 0..nu {
        pairs.push((to_atom(&Expr::symbol(Symbol::Input(k)))?, to_atom(&model.expand(&point.inputs[k]))?));
    }
    let at_point = Substitution::new(pairs);
    // Derived over the definitions, the entries name shared quantities: each is taken at the
    // point once, and the entries there are as small as the expanded ones.
    let shared_point = if equations.shared.is_empty() {
        None
    } else {
        let expanded = |values: &[Expr]| values.iter().map(|value| model.expand(value)).collect();
        let expanded = OperatingPoint {
            coordinates: expanded(&point.coordinates),
            rates: expanded(&point.rates),
            inputs: expanded(&point.inputs),
            unknowns: Vec::new(),
        };
        Some(crate::linearize::SharedAtPoint::new(equations, &expanded)?)
    };
    let at = |expr: &Expr| -> Result<Atom, DerivationError> {
        Ok(rational(&match &shared_point {
            Some(shared) => shared.atom(expr)?,
            None => at_point.apply(&to_atom(expr)?),
        }))
    };
    let block = |rows: &[Vec<Expr>]| -> Result<Matrix, DerivationError> {
        rows.iter().map(|row| row.iter().map(at).collect()).collect()
    };
    let rows = block(&constraints.matrix)?;
    let Some((dependent_coordinates, dependent_rates)) = partition(model, &rows) else { return Ok(None) };
    let coordinates: Vec<usize> = (0..nq).filter(|i| !dependent_coordinates.contains(i)).collect();
    let speeds: Vec<usize> =
        (0..nq).filter(|i| !dependent_coordinates.contains(i) && !dependent_rates.contains(i)).collect();
    let dependent: Vec<usize> = dependent_coordinates.iter().chain(&dependent_rates).copied().collect();
    let (ni, ns) = (coordinates.len(), speeds.len());
    let mass = block(&equations.mass_matrix)?;
    let forcing: Vec<Atom> = equations.forcing.iter().map(at).collect::<Result<_, _>>()?;

    // λ from f + Cᵀλ = 0 on the dependent rows.
    let transposed: Matrix = dependent.iter().map(|&i| (0..nc).map(|j| rows[j][i].clone()).collect()).collect();
    let negated: Matrix = dependent.iter().map(|&i| vec![-&forcing[i]]).collect();
    let Some(multipliers) = solve(&transposed, &negated) else { return Ok(None) };

    // δq = P δq_I.
    let mut position = vec![vec![Atom::num(0); ni]; nq];
    for (k, &i) in coordinates.iter().enumerate() {
        position[i][k] = Atom::num(1);
    }
    if holonomic > 0 {
        let square = select(&rows[..holonomic], &dependent_coordinates);
        let right = negate(&select(&rows[..holonomic], &coordinates));
        let Some(solved) = solve(&square, &right) else { return Ok(None) };
        for (row, &i) in dependent_coordinates.iter().enumerate() {
            position[i] = solved[row].clone();
        }
    }
    // δq̇ = V [δq_I; δv]: C_D δq̇_D = −∂h/∂q P δq_I − C_v δv.
    let velocity_jacobian = multiply(&block(&constraints.velocity_jacobian)?, &position);
    let right: Matrix = (0..nc)
        .map(|j| {
            let mut row: Vec<Atom> = velocity_jacobian[j].iter().map(|entry| -entry).collect();
            row.extend(speeds.iter().map(|&i| -&rows[j][i]));
            row
        })
        .collect();
    let Some(solved) = solve(&select(&rows, &dependent), &right) else { return Ok(None) };
    let mut rates = vec![vec![Atom::num(0); ni + ns]; nq];
    for (k, &i) in speeds.iter().enumerate() {
        rates[i][ni + k] = Atom::num(1);
    }
    for (row, &i) in dependent.iter().enumerate() {
        rates[i] = solved[row].clone();
    }
    let state_position: Matrix =
        position.iter().map(|row| row.iter().cloned().chain((0..ns).map(|_| Atom::num(0))).collect()).collect();

    // The linearised dynamics' and kinematics' right sides.
    let mut stiffness = block(&constraints.forcing_by_coordinates)?;
    for (weight, hessian) in multipliers.iter().zip(&constraints.hessians) {
        let hessian = block(hessian)?;
        for (row, hessian_row) in stiffness.iter_mut().zip(&hessian) {
            for (entry, term) in row.iter_mut().zip(hessian_row) {
                *entry = rational(&(&*entry + &weight[0] * term));
            }
        }
    }
    let dynamics =
        add(&multiply(&stiffness, &state_position), &multiply(&block(&constraints.forcing_by_rates)?, &rates));
    let kinematics = add(
        &multiply(&block(&constraints.acceleration_by_coordinates)?, &state_position),
        &multiply(&block(&constraints.acceleration_by_rates)?, &rates),
    );
    // δq̈ = Vᵥ δv̇ + W, with W the dependent accelerations that C δq̈ = kinematics asks at
    // δv̇ = 0; premultiplied by Vᵥᵀ, which annihilates the multipliers' Cᵀ δλ, the dynamics are
    // M_r δv̇ = Vᵥᵀ (dynamics − M W). Only the dependent block of C is solved, never the
    // saddle-point system, whose elimination in the parameters takes minutes for a vehicle.
    let Some(particular) = solve(&select(&rows, &dependent), &kinematics) else { return Ok(None) };
    let mut dependent_accelerations = vec![vec![Atom::num(0); ni + ns + nu]; nq];
    for (row, &i) in dependent.iter().enumerate() {
        dependent_accelerations[i][..ni + ns].clone_from_slice(&particular[row]);
    }
    let inputs = block(&constraints.forcing_by_inputs)?;
    let perturbed: Matrix =
        dynamics.iter().zip(&inputs).map(|(row, inputs)| row.iter().chain(inputs).cloned().collect()).collect();
    let right = subtract(&perturbed, &multiply(&mass, &dependent_accelerations));

    // M = Vᵥᵀ M Vᵥ, and C, K, B from the speeds' rows.
    let speed_columns: Matrix = rates.iter().map(|row| row[ni..].to_vec()).collect();
    let reduced = multiply(&transpose(&multiply(&mass, &speed_columns)), &speed_columns);
    let product = multiply(&transpose(&speed_columns), &right);
    let part = |columns: std::ops::Range<usize>, sign: i64| -> Result<Vec<Vec<Expr>>, DerivationError> {
        product
            .iter()
            .map(|row| {
                row[columns.clone()].iter().map(|entry| from_atom(&rational(&(entry * Atom::num(sign))))).collect()
            })
            .collect()
    };
    let shown = |matrix: &Matrix| -> Result<Vec<Vec<Expr>>, DerivationError> {
        matrix.iter().map(|row| row.iter().map(from_atom).collect()).collect()
    };
    Ok(Some(ConstrainedSecondOrder {
        mass: shown(&reduced)?,
        damping: part(ni..ni + ns, -1)?,
        stiffness: part(0..ni, -1)?,
        input: part(ni + ns..ni + ns + nu, 1)?,
        coordinates,
        speeds,
    }))
}

/// The model's declared dependent coordinates and rates, else one per constraint (holonomic
/// rows first) by elimination at the first parameter sample where the rows are finite.
fn partition(model: &Model, rows: &Matrix) -> Option<(Vec<usize>, Vec<usize>)> {
    let formulation = &model.formulation;
    if !formulation.dependent_coordinates.is_empty() || !formulation.dependent_rates.is_empty() {
        return Some((formulation.dependent_coordinates.clone(), formulation.dependent_rates.clone()));
    }
    let (nc, nq, holonomic) = (rows.len(), model.coordinates.len(), formulation.holonomic_count());
    let exprs: Vec<Vec<Expr>> = rows
        .iter()
        .map(|row| row.iter().map(|entry| from_atom(entry).ok()).collect::<Option<Vec<Expr>>>())
        .collect::<Option<_>>()?;
    let samples = parameter_samples(model.parameters.len());
    let mut work: Vec<Vec<f64>> = samples.iter().find_map(|parameters| {
        let sample = Sample { parameters, solutions: &[], time: 0.0, coordinates: &[], rates: &[], inputs: &[] };
        let values: Vec<Vec<f64>> =
            exprs.iter().map(|row| row.iter().map(|entry| entry.evaluate_at(&sample)).collect()).collect();
        values.iter().flatten().all(|value| value.is_finite()).then_some(values)
    })?;
    // Row by row, the first coordinate (in the model's order) the reduced row can determine:
    // what is printed does not depend on the parameter sample, only on where entries vanish.
    let mut pivot_columns: Vec<usize> = Vec::new();
    for row in 0..nc {
        let scale = work[row].iter().fold(0.0f64, |largest, value| largest.max(value.abs()));
        let column = (0..nq)
            .filter(|column| !pivot_columns.contains(column))
            .find(|&column| work[row][column].abs() > 1e-9 * scale.max(f64::MIN_POSITIVE))?;
        let pivot: Vec<f64> = work[row].clone();
        for other in row + 1..nc {
            let factor = work[other][column] / pivot[column];
            work[other].iter_mut().zip(&pivot).for_each(|(entry, pivot)| *entry -= pivot * factor);
        }
        pivot_columns.push(column);
    }
    Some((pivot_columns[..holonomic].to_vec(), pivot_columns[holonomic..].to_vec()))
}

/// `X` with `A X = B` by Gaussian elimination in rational normal form (pivots the shortest
/// non-zero entry), or `None` if `A` is singular or an entry grows past [`MAX_TERMS`].
fn solve(a: &Matrix, b: &Matrix) -> Option<Matrix> {
    let size = a.len();
    let width = b.first().map_or(0, Vec::len);
    let mut rows: Matrix =
        a.iter().zip(b).map(|(left, right)| left.iter().chain(right).map(rational).collect()).collect();
    for k in 0..size {
        let pivot = (k..size).filter(|&i| !rows[i][k].is_zero()).min_by_key(|&i| rows[i][k].nterms())?;
        rows.swap(pivot, k);
        let inverse = rational(&(Atom::num(1) / &rows[k][k]));
        for j in k..size + width {
            rows[k][j] = rational(&(&rows[k][j] * &inverse));
        }
        for i in (0..size).filter(|&i| i != k) {
            if rows[i][k].is_zero() {
                continue;
            }
            let factor = rows[i][k].clone();
            for j in k..size + width {
                let updated = rational(&(&rows[i][j] - &factor * &rows[k][j]));
                if updated.nterms() > MAX_TERMS {
                    return None;
                }
                rows[i][j] = updated;
            }
        }
    }
    Some(rows.into_iter().map(|row| row[size..].to_vec()).collect())
}

fn select(rows: &[Vec<Atom>], columns: &[usize]) -> Matrix {
    rows.iter().map(|row| columns.iter().map(|&column| row[column].clone()).collect()).collect()
}

fn negate(matrix: &Matrix) -> Matrix {
    matrix.iter().map(|row| row.iter().map(|entry| -entry).collect()).collect()
}

fn transpose(matrix: &Matrix) -> Matrix {
    let columns = matrix.first().map_or(0, Vec::len);
    (0..columns).map(|j| matrix.iter().map(|row| row[j].clone()).collect()).collect()
}

fn multiply(left: &Matrix, right: &Matrix) -> Matrix {
    let columns = right.first().map_or(0, Vec::len);
    left.iter()
        .map(|row| {
            (0..columns)
                .map(|j| {
                    let terms: Vec<Atom> = row
                        .iter()
                        .zip(right)
                        .filter(|(entry, other)| !entry.is_zero() && !other[j].is_zero())
                        .map(|(entry, other)| entry * &other[j])
                        .collect();
                    rational(&Atom::add_many(terms.iter()))
                })
                .collect()
        })
        .collect()
}

fn add(left: &Matrix, right: &Matrix) -> Matrix {
    left.iter().zip(right).map(|(a, b)| a.iter().zip(b).map(|(a, b)| rational(&(a + b))).collect()).collect()
}

fn subtract(left: &Matrix, right: &Matrix) -> Matrix {
    left.iter().zip(right).map(|(a, b)| a.iter().zip(b).map(|(a, b)| rational(&(a - b))).collect()).collect()
}
