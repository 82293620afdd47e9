//! Numeric rigid-body kinematics of body-fixed 1-2-3 (x-y-z) angles: the direction cosines and
//! the angular velocity from the angles' rates (the numeric twins of `syntax::space`).

use nalgebra::{Matrix3, Vector3};

/// The direction cosines of body-fixed 1-2-3 angles, `C = Rx(a1) Ry(a2) Rz(a3)`: column `j` is
/// the rotated frame's axis `j` on the original frame.
pub fn rotation_123(angles: [f64; 3]) -> Matrix3<f64> {
    let [x, y, z] = angles;
    let (cx, sx, cy, sy, cz, sz) = (x.cos(), x.sin(), y.cos(), y.sin(), z.cos(), z.sin());
    #[rustfmt::skip]
    let rx = Matrix3::new(
        1.0, 0.0, 0.0,
        0.0, cx,  -sx,
        0.0, sx,  cx,
    );
    #[rustfmt::skip]
    let ry = Matrix3::new(
        cy,  0.0, sy,
        0.0, 1.0, 0.0,
        -sy, 0.0, cy,
    );
    #[rustfmt::skip]
    let rz = Matrix3::new(
        cz,  -sz, 0.0,
        sz,  cz,  0.0,
        0.0, 0.0, 1.0,
    );
    rx * ry * rz
}

/// `E(a) ȧ`, the angular velocity of body-fixed 1-2-3 angles `a` with rates `ȧ`, on the rotated
/// frame: `[ω×] = Cᵀ Ċ` with `C` of [`rotation_123`].
pub fn angle_rates_123(angles: [f64; 3], rates: [f64; 3]) -> Vector3<f64> {
    let [_, y, z] = angles;
    let (cy, sy, cz, sz) = (y.cos(), y.sin(), z.cos(), z.sin());
    Vector3::new(cy * cz * rates[0] + sz * rates[1], -cy * sz * rates[0] + cz * rates[1], sy * rates[0] + rates[2])
}
