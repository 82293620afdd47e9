//! Lagrange's equations from T, V, D and Q.
//!
//! With `p = ∂T/∂q̇`, `d/dt p_i = Σ_j (∂p_i/∂q̇_j) q̈_j + Σ_j (∂p_i/∂q_j) q̇_j + ∂p_i/∂t`, so
//! `d/dt(∂T/∂q̇) − ∂T/∂q + ∂V/∂q + ∂D/∂q̇ = Q` becomes `M q̈ = f` with `M_ij = ∂p_i/∂q̇_j` and
//! `f_i = Q_i + ∂T/∂q_i − ∂V/∂q_i − ∂D/∂q̇_i − Σ_j (∂p_i/∂q_j) q̇_j − ∂p_i/∂t`.

use crate::cas::{from_atom, is_zero, symbol_name, to_atom};
use crate::{DerivationError, Equations};
use lagrange_syntax::{Model, Symbol};
use symbolica::atom::{Atom, AtomCore};

/// The Symbolica symbol of a model symbol.
pub(crate) fn cas_symbol(symbol: Symbol) -> symbolica::atom::Symbol {
    symbolica::symbol!(&symbol_name(symbol))
}

/// Expands `atom`, then rewrites `sin(x)^2` as `1 − cos(x)^2` and expands again, so that the
/// Pythagorean identity cancels (a rigid link's `l²(sin² + cos²)` becomes `l²`).
pub(crate) fn simplify(atom: &Atom) -> Atom {
    let expanded = atom.expand();
    let rewritten = expanded.replace(symbolica::parse!("sin(x_)^2")).with(symbolica::parse!("1 - cos(x_)^2"));
    rewritten.expand()
}

/// Models with more coordinates than this keep Symbolica's structural form: expanding products
/// of sums grows the n-link chain's equations like n⁴, while the unexpanded form grows like n³
/// and shares far more in the emitted code. Smaller models are expanded and simplified, which
/// reads better (a rigid link's `l²(sin² + cos²)` becomes `l²`).
pub const STRUCTURAL_ABOVE: usize = 4;

/// Derives `M(q, t) q̈ = f(q, q̇, t, u)` from the model's energies, exactly.
pub fn derive_equations(model: &Model) -> Result<Equations, DerivationError> {
    let count = model.coordinates.len();
    let structural = count > STRUCTURAL_ABOVE;
    let tidy = |atom: &Atom| if structural { atom.clone() } else { simplify(atom) };
    let kinetic = to_atom(&model.expand(&model.kinetic))?;
    let potential = to_atom(&model.expand(&model.potential))?;
    let dissipation = to_atom(&model.expand(&model.dissipation))?;
    let coordinates: Vec<_> = (0..count).map(|i| cas_symbol(Symbol::Coordinate(i))).collect();
    let rates: Vec<_> = (0..count).map(|i| cas_symbol(Symbol::Rate(i))).collect();
    let rate_atoms: Vec<Atom> = rates.iter().map(|rate| Atom::var(*rate)).collect();
    let time = cas_symbol(Symbol::Time);
    let independent_rate = match &model.independent {
        Some(independent) => Some(to_atom(&model.expand(&independent.rate))?),
        None => None,
    };

    let momenta: Vec<Atom> = rates.iter().map(|rate| kinetic.derivative(*rate)).collect();
    let mut mass_atoms = vec![vec![Atom::num(0); count]; count];
    for i in 0..count {
        for j in 0..count {
            // Mixed partials commute, so in structural form the lower triangle is the upper's
            // mirror (the expanded form checks it instead).
            mass_atoms[i][j] = if structural && j < i { mass_atoms[j][i].clone() } else { tidy(&momenta[i].derivative(rates[j])) };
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
                return Err(DerivationError::AsymmetricMassMatrix { entry: format!("({}, {})", model.coordinates[i].name, model.coordinates[j].name) });
            }
        }
    }
    let mut forcing = Vec::with_capacity(count);
    for i in 0..count {
        let mut force = to_atom(&model.expand(&model.forces[i]))?;
        force = force + kinetic.derivative(coordinates[i]) - potential.derivative(coordinates[i]) - dissipation.derivative(rates[i]);
        for j in 0..count {
            force = force - momenta[i].derivative(coordinates[j]) * &rate_atoms[j];
        }
        force = force - momenta[i].derivative(time);
        if let Some(rate) = &independent_rate {
            // The explicit time dependence through ν(t): ∂p/∂ν ν̇.
            force = force - momenta[i].derivative(cas_symbol(Symbol::Independent)) * rate;
        }
        forcing.push(tidy(&force));
    }
    let (mut kinetic, mut dissipation) = (kinetic, dissipation);
    if let Some(rate) = &independent_rate {
        // ν becomes the independent variable: q̇ = ν̇ q', q̈ = ν̇² q'' + ν̇ (dν̇/dν) q', so
        // M q̈ = f becomes (ν̇² M) q'' = f(q, ν̇ q', ν) − ν̇ (dν̇/dν) M q'. The rate symbols now mean q'.
        let slope = rate.derivative(cas_symbol(Symbol::Independent));
        let to_new_rates = |atom: &Atom| -> Atom {
            let mut value = atom.clone();
            let staged: Vec<Atom> = (0..count).map(|j| Atom::var(symbolica::symbol!(&format!("staged{j}")))).collect();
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
                transformed = transformed - rate * &slope * &mass_atoms[i][j] * &rate_atoms[j];
            }
            forcing[i] = tidy(&transformed);
        }
        for row in mass_atoms.iter_mut() {
            for entry in row.iter_mut() {
                *entry = tidy(&(&*entry * rate * rate));
            }
        }
        kinetic = to_new_rates(&kinetic).expand();
        dissipation = to_new_rates(&dissipation).expand();
    }
    let mass_matrix = mass_atoms.iter().map(|row| row.iter().map(from_atom).collect::<Result<Vec<_>, _>>()).collect::<Result<Vec<_>, _>>()?;
    Ok(Equations {
        mass_matrix,
        forcing: forcing.iter().map(from_atom).collect::<Result<_, _>>()?,
        kinetic: from_atom(&kinetic)?,
        potential: from_atom(&potential)?,
        dissipation: from_atom(&dissipation)?,
    })
}
