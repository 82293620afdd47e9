//! Three-dimensional kinematics and central-field gravity as expressions, for
//! [`crate::ModelBuilder`]: vectors and matrices of [`Expr`] that expand to scalars, rotation
//! matrices of body-fixed angle sequences, angular velocity from angle rates, inertia tensors,
//! and the gravity force, torque and potential of a rigid body near a point-mass planet to first
//! order in its distance from the system's mass centre.
//!
//! Conventions: a direction-cosine matrix `C` of frame `b` relative to frame `a` has
//! `C_ij = a_i · b_j`, so `v|a = C v|b`. A body-fixed sequence `(1, 2, 3)` with angles `ψ` gives
//! `C = R₁(ψ₁) R₂(ψ₂) R₃(ψ₃)`.
//!
//! ```
//! use lagrange_syntax::space::{self, Axis};
//! use lagrange_syntax::{Expr, ModelBuilder};
//! // A free rigid body: T = ½ ωᵀIω with ω from 1-2-3 angle rates.
//! let mut builder = ModelBuilder::new("FreeBody", "A rigid body, attitude by 1-2-3 angles.");
//! let angles = ["psi1", "psi2", "psi3"].map(|name| builder.coordinate(name, "Attitude angle, rad."));
//! let inertia = space::diagonal(["a", "b", "c"].map(|name| builder.parameter(name, "Principal moment, kg m².")));
//! let omega = space::angular_velocity(space::XYZ, &angles.map(|angle| angle.value()), &angles.map(|angle| angle.rate()));
//! builder.kinetic(space::half() * space::quadratic_form(&omega, &inertia));
//! assert!(builder.build().is_ok());
//! ```

use crate::Expr;

/// A 3-vector of expressions: components on a frame.
pub type Vector = [Expr; 3];

/// A 3×3 matrix of expressions, rows first.
pub type Matrix = [[Expr; 3]; 3];

/// A coordinate axis of a frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Axis {
    /// The first axis.
    X,
    /// The second axis.
    Y,
    /// The third axis.
    Z,
}

impl Axis {
    fn index(self) -> usize {
        match self {
            Axis::X => 0,
            Axis::Y => 1,
            Axis::Z => 2,
        }
    }
}

/// The body-fixed sequence 1-2-3 (about the first axis, then the new second, then the new third).
pub const XYZ: [Axis; 3] = [Axis::X, Axis::Y, Axis::Z];

/// The body-fixed sequence 3-2-1 (yaw, pitch, roll).
pub const ZYX: [Axis; 3] = [Axis::Z, Axis::Y, Axis::X];

/// `1/2`.
pub fn half() -> Expr {
    Expr::from(1) / Expr::from(2)
}

/// The zero vector.
pub fn zero() -> Vector {
    [Expr::zero(), Expr::zero(), Expr::zero()]
}

/// The unit vector along `axis`.
pub fn unit(axis: Axis) -> Vector {
    let mut vector = zero();
    vector[axis.index()] = Expr::one();
    vector
}

/// `left + right`.
pub fn add(left: &Vector, right: &Vector) -> Vector {
    [0, 1, 2].map(|i| left[i].clone() + right[i].clone())
}

/// `left − right`.
pub fn sub(left: &Vector, right: &Vector) -> Vector {
    [0, 1, 2].map(|i| left[i].clone() - right[i].clone())
}

/// `factor · vector`.
pub fn scale(factor: &Expr, vector: &Vector) -> Vector {
    [0, 1, 2].map(|i| factor.clone() * vector[i].clone())
}

/// `left · right`.
pub fn dot(left: &Vector, right: &Vector) -> Expr {
    Expr::sum([0, 1, 2].map(|i| left[i].clone() * right[i].clone()))
}

/// `left × right`.
pub fn cross(left: &Vector, right: &Vector) -> Vector {
    let term = |i: usize, j: usize| left[i].clone() * right[j].clone() - left[j].clone() * right[i].clone();
    [term(1, 2), term(2, 0), term(0, 1)]
}

/// `matrix · vector`.
pub fn apply(matrix: &Matrix, vector: &Vector) -> Vector {
    [0, 1, 2].map(|i| dot(&matrix[i], vector))
}

/// `matrixᵀ · vector`.
pub fn apply_transpose(matrix: &Matrix, vector: &Vector) -> Vector {
    apply(&transpose(matrix), vector)
}

/// `matrixᵀ`.
pub fn transpose(matrix: &Matrix) -> Matrix {
    [0, 1, 2].map(|i| [0, 1, 2].map(|j| matrix[j][i].clone()))
}

/// `left · right`.
pub fn multiply(left: &Matrix, right: &Matrix) -> Matrix {
    [0, 1, 2].map(|i| [0, 1, 2].map(|j| Expr::sum([0, 1, 2].map(|k| left[i][k].clone() * right[k][j].clone()))))
}

/// `diag(entries)`: the inertia tensor of a body on its principal axes, say.
pub fn diagonal(entries: [Expr; 3]) -> Matrix {
    let [a, b, c] = entries;
    [[a, Expr::zero(), Expr::zero()], [Expr::zero(), b, Expr::zero()], [Expr::zero(), Expr::zero(), c]]
}

/// `vᵀ M v`.
pub fn quadratic_form(vector: &Vector, matrix: &Matrix) -> Expr {
    dot(vector, &apply(matrix, vector))
}

/// The direction cosines of a frame turned by `angle` about `axis` of the reference frame:
/// `C_ij = a_i · b_j` (for `X`: rows `(1, 0, 0)`, `(0, c, −s)`, `(0, s, c)`).
pub fn rotation(axis: Axis, angle: &Expr) -> Matrix {
    let (c, s) = (angle.clone().cos(), angle.clone().sin());
    let (i, j, k) = match axis {
        Axis::X => (0, 1, 2),
        Axis::Y => (1, 2, 0),
        Axis::Z => (2, 0, 1),
    };
    let mut matrix = diagonal([Expr::one(), Expr::one(), Expr::one()]);
    matrix[i][i] = Expr::one();
    matrix[j][j] = c.clone();
    matrix[k][k] = c;
    matrix[j][k] = -s.clone();
    matrix[k][j] = s;
    matrix
}

/// The direction cosines of a turn by `angle` about the unit vector `axis` (Rodrigues'
/// formula, `C = 1 + sin θ [k×] + (1 − cos θ) [k×]²`); `axis` must have unit length.
pub fn rotation_about(axis: &Vector, angle: &Expr) -> Matrix {
    let [x, y, z] = axis.clone();
    let skew = [[Expr::zero(), -z.clone(), y.clone()], [z, Expr::zero(), -x.clone()], [-y, x, Expr::zero()]];
    let squared = multiply(&skew, &skew);
    let (s, versine) = (angle.clone().sin(), Expr::one() - angle.clone().cos());
    let mut matrix = diagonal([Expr::one(), Expr::one(), Expr::one()]);
    for i in 0..3 {
        for j in 0..3 {
            matrix[i][j] =
                matrix[i][j].clone() + s.clone() * skew[i][j].clone() + versine.clone() * squared[i][j].clone();
        }
    }
    matrix
}

/// The vector of a skew-symmetric matrix, `[ω×] ↦ ω`: `(m₃₂, m₁₃, m₂₁)`.
pub fn vee(matrix: &Matrix) -> Vector {
    [matrix[2][1].clone(), matrix[0][2].clone(), matrix[1][0].clone()]
}

/// The direction cosines of a body-fixed sequence: `C = R(a₁, θ₁) R(a₂, θ₂) R(a₃, θ₃)`,
/// `C_ij = (reference frame)_i · (body frame)_j`.
pub fn body_fixed(sequence: [Axis; 3], angles: &[Expr; 3]) -> Matrix {
    let first = rotation(sequence[0], &angles[0]);
    let second = rotation(sequence[1], &angles[1]);
    let third = rotation(sequence[2], &angles[2]);
    multiply(&multiply(&first, &second), &third)
}

/// The direction cosines of a small rotation `θ` to first order, `1 + [θ×]` (rows
/// `(1, −θ₃, θ₂)`, `(θ₃, 1, −θ₁)`, `(−θ₂, θ₁, 1)`), `θ_k` about axis k: every body-fixed sequence agrees
/// with it to first order, each angle matched to its axis.
pub fn small_rotation(angles: &[Expr; 3]) -> Matrix {
    let [a, b, c] = angles.clone();
    [[Expr::one(), -c.clone(), b.clone()], [c, Expr::one(), -a.clone()], [-b, a, Expr::one()]]
}

/// The angular velocity of the body of [`body_fixed`] relative to the reference frame, on the
/// body's axes: `ω = R₃ᵀR₂ᵀ e(a₁) θ̇₁ + R₃ᵀ e(a₂) θ̇₂ + e(a₃) θ̇₃`.
pub fn angular_velocity(sequence: [Axis; 3], angles: &[Expr; 3], rates: &[Expr; 3]) -> Vector {
    let second = rotation(sequence[1], &angles[1]);
    let third = rotation(sequence[2], &angles[2]);
    let first_axis = apply_transpose(&third, &apply_transpose(&second, &unit(sequence[0])));
    let second_axis = apply_transpose(&third, &unit(sequence[1]));
    let third_axis = unit(sequence[2]);
    add(&add(&scale(&rates[0], &first_axis), &scale(&rates[1], &second_axis)), &scale(&rates[2], &third_axis))
}

/// The gravity force of a point-mass planet on a body of mass `mass` whose mass centre is at
/// `offset` from the system's mass centre P\*, P\* at distance `radius` (`R`) from the planet,
/// `vertical` the unit vector from the planet to P\*, `gm` the planet's `GM`; all vectors on one
/// frame. Returns `(mean, tidal)`: the force `−(GM m/R²) n₁` on a mass at P\*, and the rest of
/// `F = −GM m d/|d|³` (`d = R n₁ + r`) to first order in `|r|/R`: `−(GM m/R³)(r − 3(n₁·r) n₁)`.
pub fn central_gravity_force(
    gm: &Expr,
    radius: &Expr,
    vertical: &Vector,
    offset: &Vector,
    mass: &Expr,
) -> (Vector, Vector) {
    let mean = scale(&-(gm.clone() * mass.clone() / radius.clone().powi(2)), vertical);
    let tidal = scale(
        &-(gm.clone() * mass.clone() / radius.clone().powi(3)),
        &sub(offset, &scale(&(Expr::from(3) * dot(vertical, offset)), vertical)),
    );
    (mean, tidal)
}

/// The gravity torque about the mass centre of a body with inertia tensor `inertia` (about its
/// mass centre), placed as in [`central_gravity_force`]: `T = 3GM d×I d/|d|⁵` to first order in
/// `e = r/R`, `(3GM/R³)[(1 − 5 n₁·e) n₁×I n₁ + n₁×I e + e×I n₁]`.
pub fn central_gravity_torque(
    gm: &Expr,
    radius: &Expr,
    vertical: &Vector,
    offset: &Vector,
    inertia: &Matrix,
) -> Vector {
    let relative = scale(&(Expr::one() / radius.clone()), offset);
    let along = dot(vertical, &relative);
    let inertia_vertical = apply(inertia, vertical);
    let leading = scale(&(Expr::one() - Expr::from(5) * along), &cross(vertical, &inertia_vertical));
    let correction = add(&cross(vertical, &apply(inertia, &relative)), &cross(&relative, &inertia_vertical));
    scale(&(Expr::from(3) * gm.clone() / radius.clone().powi(3)), &add(&leading, &correction))
}

/// The gravity potential of the same body, to the same order: the point-mass term
/// `−(GM m/R)[1 − n₁·e + (3(n₁·e)² − e·e)/2]` (second order in `e = r/R`, the order of its
/// leading tidal part) and MacCullagh's term
/// `(3GM/2R³)[(1 − 5 n₁·e) n₁·I n₁ + 2 n₁·I e] − (GM/2R³)(1 − 3 n₁·e) tr I`
/// (first order in `e`), the whole without the constant `−GM m/R`.
pub fn central_gravity_potential(
    gm: &Expr,
    radius: &Expr,
    vertical: &Vector,
    offset: &Vector,
    mass: &Expr,
    inertia: &Matrix,
) -> Expr {
    let relative = scale(&(Expr::one() / radius.clone()), offset);
    let along = dot(vertical, &relative);
    let point = -(gm.clone() * mass.clone() / radius.clone())
        * (-along.clone() + half() * (Expr::from(3) * along.clone().powi(2) - dot(&relative, &relative)));
    let tidal = gm.clone() / radius.clone().powi(3);
    let trace = inertia[0][0].clone() + inertia[1][1].clone() + inertia[2][2].clone();
    let maccullagh = Expr::from(3) / Expr::from(2)
        * tidal.clone()
        * ((Expr::one() - Expr::from(5) * along.clone()) * quadratic_form(vertical, inertia)
            + Expr::from(2) * dot(vertical, &apply(inertia, &relative)))
        - half() * tidal * (Expr::one() - Expr::from(3) * along) * trace;
    point + maccullagh
}
