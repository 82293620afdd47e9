//! A model whose module is hostile to generated code: it holds items named like the model's
//! parameters, coordinates and definitions, like the prelude's types and variants and like the
//! primitive `f64`. The generated file is included here and must compile regardless: its struct
//! names everything by full paths, and its impls live in a child module that sees none of this.

#![allow(dead_code, unused_imports, non_camel_case_types, non_upper_case_globals)]

use lagrange_runtime::model;

/// Named like the parameter `m`: `let m = self.m;` in this module would be a pattern.
const m: core::primitive::f64 = 1.0;
/// Named like the coordinate `x`.
static x: core::primitive::f64 = 2.0;
/// Named like the non-ASCII coordinate `ψ`.
static ψ: core::primitive::f64 = 3.0;
/// Named like the definition `G`.
const G: core::primitive::f64 = 4.0;
/// A `Result` that takes one parameter, so that `Result<T, E>` does not compile here.
type Result<T> = core::result::Result<T, ()>;
/// Named like the prelude's variants.
struct Ok;
struct None;
/// Named like the primitive type: in this module `f64` is this unit struct.
struct f64;
/// A variant imported by `use`, named like the parameter `g`.
enum Letter {
    g,
}
use Letter::g;

model! {
    /// A cart on a spring beside a pendulum (uncoupled), written to break careless generated
    /// code: a parameter that is a keyword (`r#type`), a non-ASCII coordinate (`ψ`), an input
    /// named like a prelude variant (`Some`), a definition named like a constant of this module
    /// (`G`), functions of constants (`sqrt(2)`, `sin(pi / 6)`), a power beyond `i32` and
    /// negative constants raised to powers in the operating point.
    pub struct Hostile;
    coordinates {
        /// Cart displacement from the spring's rest length, m.
        x,
        /// Pendulum angle from the downward vertical, rad.
        ψ,
    }
    parameters {
        /// Mass of the cart, and of the pendulum's bob, kg.
        m,
        /// Spring stiffness divided by √2, N/m.
        r#type,
        /// Gravitational acceleration, m/s².
        g,
        /// Pendulum length, m.
        l,
        /// Weight of the potential `eps x^3000000000`, which vanishes for |x| < 1 (and so do
        /// its derivatives, to the last bit).
        eps,
    }
    inputs {
        /// Force on the cart, N.
        Some,
    }
    /// The pendulum's weight times its length.
    let G = m * g * l;
    kinetic = m / 2 * (x.dot().powi(2) + (l * ψ.dot()).powi(2));
    potential = r#type / 2 * sqrt(2) * x.powi(2) + 2 * sin(pi / 6) * G * (1 - cos(ψ)) + eps * x.powi(3000000000);
    forces { x: Some }
    // Both 0, but only if the power binds tighter than the minus: -(1⁴) - 1 would be -2.
    operating_point { x = 0, ψ = (-1).powi(4) - 1, Some = (-2).powi(4) - 16 }
}
