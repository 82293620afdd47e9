//! The paper's printed Appendix: the coefficients `a1 … a18` and the nondimensional groups as
//! Bainum et al. print them (in the notation of `shared/reference/bainum-coefficients.md`,
//! Ī_i for the paper's Ī_yi), with the reference's verdict on each (§3 and §6 there).
//!
//! These are the paper's texts, wrong ones included; they are compared with the derived ones,
//! never used to compute anything.

use serde::Serialize;

/// One coefficient of the paper's Appendix.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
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

/// The paper's Appendix coefficients, in order.
pub const PRINTED_COEFFICIENTS: [PrintedCoefficient; 18] = [
    printed("a1", "Ī1 + Ī2 + (1 + ρ̄1 + ρ̄2)²", true, ""),
    printed(
        "a2",
        "Ī1",
        false,
        "wrong: Ī1 + ρ̄1L̄ (= a10); the paper drops μL ρ1 φ̈1 from Eq. (17) (reference §6 B2)",
    ),
    printed(
        "a3",
        "Ī2",
        false,
        "wrong: Ī2 + ρ̄2L̄ (= a16); the paper drops μL ρ2 φ̈2 from Eq. (17) (reference §6 B2)",
    ),
    printed(
        "a4",
        "2(ω/8 + 1)(1 + ρ̄1 + ρ̄2)",
        true,
        "OCR slip: ω/8 is ω/s, so a4 = 2ΓL̄ (reference §6 A3)",
    ),
    printed(
        "a5",
        "k̄3",
        true,
        "k̄3 = k3/(μs) is not defined in the Appendix (reference §2)",
    ),
    printed("a6", "−(ω/s + 1)²", true, ""),
    printed("a7", "Ī1 + ρ̄1²", true, ""),
    printed(
        "a8",
        "k̄1",
        true,
        "printed k̄1 = k1/(μ l_eq s) lacks a power of l_eq (reference §2)",
    ),
    printed(
        "a9",
        "ρ̄1(ω/s + 1)²(1 + ρ̄2) + c̄1",
        true,
        "printed c̄1 = c1/(μ l_eq s²) lacks a power of l_eq (reference §2)",
    ),
    printed("a10", "Ī1 + ρ̄1(1 + ρ̄1 + ρ̄2)", true, ""),
    printed("a11", "2(ω/s + 1)ρ̄1", true, ""),
    printed("a12", "ρ̄1ρ̄2", true, ""),
    printed("a13", "Ī2 + ρ̄2²", true, ""),
    printed(
        "a14",
        "k̄2",
        true,
        "printed k̄2 = k2/(μ l_eq s) lacks a power of l_eq (reference §2)",
    ),
    printed(
        "a15",
        "ρ̄2(ω/s + 1)²(1 + ρ̄1) + c̄2",
        true,
        "printed c̄2 = c2/(μ l_eq s²) lacks a power of l_eq (reference §2)",
    ),
    printed("a16", "Ī2 + ρ̄2(1 + ρ̄1 + ρ̄2)", true, ""),
    printed("a17", "2(ω/s + 1)ρ̄2", true, ""),
    printed("a18", "k̄", true, ""),
];

/// One printed coefficient (a `const fn` so that the table reads as one line per coefficient).
const fn printed(
    name: &'static str,
    printed: &'static str,
    correct: bool,
    note: &'static str,
) -> PrintedCoefficient {
    PrintedCoefficient {
        name,
        printed,
        correct,
        note,
    }
}

/// The paper's definition of a nondimensional group, by the name the generated code gives it;
/// `None` for a group the paper does not define (k̄3) or for a name it does not use.
pub fn printed_group_definition(name: &str) -> Option<&'static str> {
    Some(match name {
        "i1_bar" => "Ī_y1 = I_y1/μ l_eq²",
        "i2_bar" => "Ī_y2 = I_y2/μ l_eq²",
        "rho1_bar" => "ρ̄1 = ρ1/l_eq",
        "rho2_bar" => "ρ̄2 = ρ2/l_eq",
        "l_bar" => "L̄ = 1 + ρ̄1 + ρ̄2",
        "gamma" => "Γ = (ω/s) + 1",
        "k_bar" => "k̄ = k/μ s²",
        "k1_bar" => "k̄1 = k1/μ l_eq s (dimensionally wrong)",
        "k2_bar" => "k̄2 = k2/μ l_eq s (dimensionally wrong)",
        "c1_bar" => "c̄1 = c1/μ l_eq·s² (dimensionally wrong)",
        "c2_bar" => "c̄2 = c2/μ l_eq·s² (dimensionally wrong)",
        _ => return None,
    })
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
