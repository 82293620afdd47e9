//! The paper's printed Appendix, read from `papers/data/bainum_printed.json`: the coefficients
//! `a1 … a18` and the nondimensional groups as Bainum et al. print them, with the reference's
//! verdict on each. These are the paper's texts, wrong ones included; they are compared with
//! the derived ones, never used to compute anything.

use std::collections::BTreeMap;
use std::sync::OnceLock;

use serde::{Deserialize, Serialize};

/// One coefficient of the paper's Appendix.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PrintedCoefficient {
    /// `a1` … `a18`.
    pub name: &'static str,
    /// The formula as printed.
    pub printed: &'static str,
    /// Whether the printed formula is the correct one (after the OCR slip of a4 is read as meant).
    pub correct: bool,
    /// What the reference says about it, empty when it is simply right.
    pub note: &'static str,
}

/// The data file.
#[derive(Deserialize)]
struct Printed {
    coefficients: Vec<PrintedCoefficient>,
    #[serde(borrow)]
    groups: BTreeMap<&'static str, &'static str>,
}

fn printed() -> &'static Printed {
    static PRINTED: OnceLock<Printed> = OnceLock::new();
    PRINTED.get_or_init(|| {
        let text = include_str!("../data/bainum_printed.json");
        serde_json::from_str(text).expect("papers/data/bainum_printed.json is well-formed")
    })
}

/// The paper's Appendix coefficients, in order.
pub fn printed_coefficients() -> &'static [PrintedCoefficient] {
    &printed().coefficients
}

/// The paper's definition of a nondimensional group, by the name the generated code gives it;
/// `None` for a group the paper does not define (k̄3) or for a name it does not use.
pub fn printed_group_definition(name: &str) -> Option<&'static str> {
    printed().groups.get(name).copied()
}

/// Numbers the paper prints for the nonsymmetric nominal case ("Numerical Results").
pub mod paper_numbers {
    /// The criterion `k > μ(ω+s)²` "is calculated to be k > 86.94 lb/ft".
    pub const MU_OMEGA_S_SQUARED: f64 = 86.94;
    /// "a tensile force of 25,000 lb in the cable is required", lb.
    pub const TENSION: f64 = 25_000.0;
    /// "L = 275 ft is the separation distance between the mass centers" (printed "k = 275 ft").
    pub const SEPARATION: f64 = 275.0;
}
