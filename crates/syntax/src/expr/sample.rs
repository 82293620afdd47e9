//! Numeric evaluation of an expression at a sample point, and the deterministic sample points
//! of the derivation's numeric checks (an operating point's residual, a constraint at the
//! operating point, a mass matrix's definiteness).

use super::{Expr, Symbol};

/// Values for every symbol a numeric check may meet: one sample of the parameters, time, the
/// independent variable and (for checks away from the operating point) the state and inputs.
#[derive(Clone, Copy, Debug)]
pub struct Sample<'a> {
    /// The parameters' values, in declaration order.
    pub parameters: &'a [f64],
    /// The operating point's unknowns, as expressions in the parameters.
    pub solutions: &'a [Expr],
    /// The time, and the independent variable's value.
    pub time: f64,
    /// The coordinates' values; empty where they have been substituted already.
    pub coordinates: &'a [f64],
    /// The rates' values; empty where they have been substituted already.
    pub rates: &'a [f64],
    /// The inputs' values; empty where they have been substituted already.
    pub inputs: &'a [f64],
}

impl Expr {
    /// Evaluates the expression with every symbol bound by `sample`; a symbol the sample does
    /// not bind (which a correct caller never leaves in) evaluates to NaN, which every check
    /// treats as a failure, never as a pass.
    pub fn evaluate_at(&self, sample: &Sample) -> f64 {
        self.evaluate_with_shared(sample, &[])
    }

    /// [`Expr::evaluate_at`] where [`Symbol::Shared`] quantities stand in the expression, with
    /// `shared` their values (NaN for one it does not hold).
    pub fn evaluate_with_shared(&self, sample: &Sample, shared: &[f64]) -> f64 {
        let at = |values: &[f64], index: usize| values.get(index).copied().unwrap_or(f64::NAN);
        self.eval(&|symbol| match symbol {
            Symbol::Parameter(index) => at(sample.parameters, index),
            Symbol::Unknown(index) => sample
                .solutions
                .get(index)
                .map_or(f64::NAN, |solution| solution.evaluate_at(&Sample { solutions: &[], ..*sample })),
            Symbol::Time | Symbol::Independent => sample.time,
            Symbol::Pi => std::f64::consts::PI,
            Symbol::Coordinate(index) => at(sample.coordinates, index),
            Symbol::Rate(index) => at(sample.rates, index),
            Symbol::Input(index) => at(sample.inputs, index),
            Symbol::Shared(index) => at(shared, index),
            Symbol::Definition(_)
            | Symbol::Group(_)
            | Symbol::Coefficient(_)
            | Symbol::Entry(..)
            | Symbol::Acceleration(_) => f64::NAN,
        })
    }
}

/// The values at `sample` of shared quantities (`shared[k]` in terms of those before it, as
/// [`Symbol::Shared`]), in one pass in index order.
pub fn shared_values(shared: &[Expr], sample: &Sample) -> Vec<f64> {
    let mut values = Vec::with_capacity(shared.len());
    for value in shared {
        let next = value.evaluate_with_shared(sample, &values);
        values.push(next);
    }
    values
}

/// Times at which time-dependent residuals are sampled (a forcing `cos(w t)` vanishes at
/// isolated times only).
pub const SAMPLE_TIMES: [f64; 3] = [0.0, 0.7, 1.9];

/// Three parameter samples for numeric checks, `count` values each: deterministic
/// pseudo-random values in [0.5, 2), so the outcome is reproducible. Physical parameters
/// (masses, lengths, stiffnesses) are positive.
pub fn parameter_samples(count: usize) -> Vec<Vec<f64>> {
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

/// `count` deterministic pseudo-random values in [−1, 1) for coordinates, rates and inputs,
/// one sequence per `seed`.
pub fn state_samples(count: usize, seed: u64) -> Vec<f64> {
    let mut state = seed;
    (0..count)
        .map(|_| {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            2.0 * ((state >> 11) as f64 / (1u64 << 53) as f64) - 1.0
        })
        .collect()
}

/// A symbol's value at sample point `point`, for the lowering's checks of what a model writes
/// (which sample before every symbol is declared, so by symbol, not by count): irregular, in
/// [0.3, 1.3), different for every symbol and point (a SplitMix64 hash of them); NaN for the
/// symbols that have no value of their own (accelerations, matrix entries).
pub(crate) fn symbol_sample(symbol: Symbol, point: usize) -> f64 {
    let (kind, index) = match symbol {
        Symbol::Coordinate(index) => (1, index),
        Symbol::Rate(index) => (2, index),
        Symbol::Parameter(index) => (3, index),
        Symbol::Input(index) => (4, index),
        Symbol::Unknown(index) => (5, index),
        Symbol::Group(index) => (6, index),
        Symbol::Coefficient(index) => (7, index),
        Symbol::Time => (8, 0),
        Symbol::Independent => (9, 0),
        _ => return f64::NAN,
    };
    let mut z = ((kind as u64) << 56 ^ (index as u64) << 8 ^ point as u64).wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^= z >> 31;
    0.3 + (z >> 11) as f64 / (1u64 << 53) as f64
}
