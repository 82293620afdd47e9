//! [`Reference`]: a hand implementation of the corrected normalized equations (2.87)–(2.98) of
//! `shared/reference/robe-kane-model.md` §6.2, with the paper's gravity of §5 ((2.63)–(2.65) in
//! their compact vector forms) and, optionally, the first-order kinematic term of §6.4.
//!
//! It shares no code with the generated models or with [`super::invariants`], so it is the
//! oracle they are compared with. The equations are transcribed term by term, in the
//! normalized variables `τ = ω̄t`, `P = p/L`, `W = ω/ω̄`, and converted back to dimensional time.

use anyhow::{bail, Result};
use lagrange_runtime::nalgebra::{Matrix3, Vector3, Vector6};

use lagrange_runtime::nalgebra::SVector;
use lagrange_runtime::traits::SpeedState;

use super::{Orbit, RobeKaneParameters, State};

/// The paper's linear equations (2.87)–(2.98), corrected (§6.2, §7).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Reference {
    /// Whether to add §6.4's kinematic term to θ̈: `θ̈ ← θ̈ − E1(θ)θ̈⁰ = θ̈ − (θ3θ̈⁰2, −θ3θ̈⁰1, θ2θ̈⁰1)`,
    /// first order in x: `θ̈⁰` is the paper's θ̈ at `x = ẋ = 0` (the same ω, ψ and orbit), which
    /// is zero without gravity, so the term is too.
    pub kinematic_term: bool,
}

/// The contact forces and the paper's gravity at one state (§4, §5): the file's `intermediates`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Loads {
    /// `k = ((B−C)/A, (C−A)/B, (A−B)/C)`.
    pub k: [f64; 3],
    /// `F1^C`, the connector's force on `R1` at `P1`, on `a0, b0, c0`.
    pub f1c: Vector3<f64>,
    /// `T1^C`, the connector's couple on `R1`, on `a1, b1, c1`.
    pub t1c: Vector3<f64>,
    /// `F0^C = −F1^C`.
    pub f0c: Vector3<f64>,
    /// `T0^C = −T1^C − L b0 × F1^C`, on `a0, b0, c0` (the matrix [T] of (2.37)).
    pub t0c: Vector3<f64>,
    /// `F1^G = F1 + (GMm/R²) n1`, on `a0, b0, c0`.
    pub f1g: Vector3<f64>,
    /// `T0^G`, the gravity torque on `R0`, on `a0, b0, c0`.
    pub t0g: Vector3<f64>,
    /// `T1^G`, the gravity torque on `R1`, on `a1, b1, c1`, linear in θ.
    pub t1g: Vector3<f64>,
}

/// The normalized derivatives of (2.87)–(2.98): the file's `normalized` entry.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Normalized {
    /// `P'' = p''/L`.
    pub p_over_l_pp: [f64; 3],
    /// `W' = ω'/ω̄`.
    pub omega_over_wbar_p: [f64; 3],
    /// `θ''`.
    pub theta_pp: [f64; 3],
    /// `ψ'`.
    pub psi_p: [f64; 3],
}

impl Reference {
    /// The paper's equations as printed in §6.2.
    pub const PAPER: Reference = Reference { kinematic_term: false };
    /// The paper's equations plus the kinematic term (= the energy route with the paper's
    /// gravity, linearized in x, §6.4).
    pub const WITH_KINEMATIC_TERM: Reference = Reference { kinematic_term: true };

    /// The contact forces (§4) and the paper's gravity (§5) at `state`.
    pub fn loads(parameters: &RobeKaneParameters, orbit: &Orbit, state: &State) -> Loads {
        let RobeKaneParameters { m, a, b, c, l, gm, s } = *parameters;
        let inertia = Matrix3::from_diagonal(&Vector3::new(a, b, c));
        let x = Vector6::new(state.p[0], state.p[1], state.p[2], state.theta[0], state.theta[1], state.theta[2]);
        let stiffness = lagrange_runtime::nalgebra::Matrix6::from_fn(|i, j| s[i][j]);
        let contact = -(stiffness * x);
        let f1c = Vector3::new(contact[0], contact[1], contact[2]);
        let t1c = Vector3::new(contact[3], contact[4], contact[5]);
        let e2 = Vector3::new(0.0, 1.0, 0.0);
        let t0c = -t1c - (l * e2).cross(&f1c);

        let (mut f1g, mut t0g, mut t1g) = (Vector3::zeros(), Vector3::zeros(), Vector3::zeros());
        if gm != 0.0 {
            let g = gm / orbit.radius.powi(3);
            let lambda = l / orbit.radius;
            let [_, psi2, psi3] = state.psi;
            let (c2, s2, c3, s3) = (psi2.cos(), psi2.sin(), psi3.cos(), psi3.sin());
            // n1 on a0, b0, c0: the first row of C(ψ); β = n1·b0.
            let u = Vector3::new(c2 * c3, -c2 * s3, s2);
            let beta = u[1];
            f1g = (g * m * l / 2.0) * (3.0 * beta * u - e2);
            t0g = 3.0
                * g
                * ((1.0 + 2.5 * lambda * beta) * u.cross(&(inertia * u))
                    - (lambda / 2.0) * (u.cross(&(inertia * e2)) + e2.cross(&(inertia * u))));
            // n1 and b0 on a1, b1, c1, to first order in θ: C(θ)ᵀv ≈ v − θ×v.
            let theta = Vector3::from(state.theta);
            let du = -theta.cross(&u);
            let db = -theta.cross(&e2);
            // The bilinear `x × I y`, and the first-order parts of the two brackets.
            let product = |x: &Vector3<f64>, y: &Vector3<f64>| x.cross(&(inertia * y));
            let quadratic = product(&u, &u) + product(&du, &u) + product(&u, &du);
            let mixed = product(&u, &e2)
                + product(&e2, &u)
                + product(&du, &e2)
                + product(&u, &db)
                + product(&db, &u)
                + product(&e2, &du);
            t1g = 3.0 * g * ((1.0 - 2.5 * lambda * beta) * quadratic + (lambda / 2.0) * mixed);
        }
        Loads { k: [(b - c) / a, (c - a) / b, (a - b) / c], f1c, t1c, f0c: -f1c, t0c, f1g, t0g, t1g }
    }

    /// (2.87)–(2.98) in `τ = ω̄t`, plus the kinematic term if asked.
    ///
    /// # Errors
    ///
    /// When `cos ψ2 = 0` or an input or a result is not finite.
    pub fn normalized(
        &self,
        parameters: &RobeKaneParameters,
        orbit: &Orbit,
        y: &[f64; 18],
        omega_bar: f64,
    ) -> Result<Normalized> {
        let RobeKaneParameters { m, a, b, c, l, .. } = *parameters;
        if y.iter().any(|value| !value.is_finite()) {
            bail!("the state is not finite: {y:?}");
        }
        let state = State::from_vector(y);
        let loads = Reference::loads(parameters, orbit, &state);
        let [k1, k2, k3] = loads.k;
        let w2 = omega_bar * omega_bar;
        let (aw, bw, cw) = (a * w2, b * w2, c * w2);
        let mu = 2.0 / (m * l * w2);
        let p = state.p.map(|value| value / l);
        let pp = state.p_dot.map(|value| value / (l * omega_bar));
        let w = state.omega.map(|value| value / omega_bar);
        let th = state.theta;
        let thp = state.theta_dot.map(|value| value / omega_bar);
        let (f, t, g, g0, g1) = (loads.f1c, loads.t1c, loads.f1g, loads.t0g, loads.t1g);
        let (p1, p2, p3) = (p[0], p[1], p[2]);
        let (w1, ww2, w3) = (w[0], w[1], w[2]);

        // (2.87)–(2.89).
        let p1pp = (ww2 * ww2 + w3 * w3) * p1 - (1.0 - k3) * w1 * ww2 * (1.0 + p2) - (1.0 + k2) * w1 * w3 * p3
            + 2.0 * w3 * pp[1]
            - 2.0 * ww2 * pp[2]
            + mu * f[0]
            - (t[2] - l * f[0]) / cw
            + mu * g[0]
            - g0[1] * p3 / bw
            + g0[2] * (1.0 + p2) / cw;
        let p2pp = (w3 * w3 + w1 * w1) * (1.0 + p2) - (1.0 - k1) * ww2 * w3 * p3 - (1.0 + k3) * ww2 * w1 * p1
            + 2.0 * w1 * pp[2]
            - 2.0 * w3 * pp[0]
            + mu * f[1]
            + mu * g[1]
            - g0[2] * p1 / cw
            + g0[0] * p3 / aw;
        let p3pp = (w1 * w1 + ww2 * ww2) * p3 - (1.0 - k2) * w3 * w1 * p1 - (1.0 + k1) * w3 * ww2 * (1.0 + p2)
            + 2.0 * ww2 * pp[0]
            - 2.0 * w1 * pp[1]
            + mu * f[2]
            + (t[0] + l * f[2]) / aw
            + mu * g[2]
            - g0[0] * (1.0 + p2) / aw
            + g0[1] * p1 / bw;
        // (2.90)–(2.92).
        let w1p = k1 * ww2 * w3 - (t[0] + l * f[2] - g0[0]) / aw;
        let w2p = k2 * w3 * w1 - (t[1] - g0[1]) / bw;
        let w3p = k3 * w1 * ww2 - (t[2] - l * f[0] - g0[2]) / cw;
        // (2.93)–(2.95).
        let mut th1pp = k1 * (w3 * w3 - ww2 * ww2) * th[0]
            + (1.0 + k1) * w3 * thp[1]
            + (k1 - 1.0) * ww2 * thp[2]
            + (k1 + k3) * ww2 * w1 * th[1]
            - (k1 + k2) * w1 * w3 * th[2]
            + (2.0 * t[0] + l * f[2]) / aw
            + (g1[0] - g0[0]) / aw
            - g0[1] * th[2] / bw
            + g0[2] * th[1] / cw;
        let mut th2pp = k2 * (w1 * w1 - w3 * w3) * th[1]
            + (1.0 + k2) * w1 * thp[2]
            + (k2 - 1.0) * w3 * thp[0]
            + (k2 + k1) * ww2 * w3 * th[2]
            - (k2 + k3) * ww2 * w1 * th[0]
            + 2.0 * t[1] / bw
            + (g1[1] - g0[1]) / bw
            - g0[2] * th[0] / cw
            + g0[0] * th[2] / aw;
        let mut th3pp = k3 * (ww2 * ww2 - w1 * w1) * th[2]
            + (1.0 + k3) * ww2 * thp[0]
            + (k3 - 1.0) * w1 * thp[1]
            + (k3 + k2) * w1 * w3 * th[0]
            - (k3 + k1) * w3 * ww2 * th[1]
            + (2.0 * t[2] - l * f[0]) / cw
            + (g1[2] - g0[2]) / cw
            - g0[0] * th[1] / aw
            + g0[1] * th[0] / bw;
        if self.kinematic_term {
            // −E1(θ)θ'' with E1(θ)a = (θ3a2, −θ3a1, θ2a1), to first order in x (§6.4): θ'' here is
            // the paper's at x = ẋ = 0 (the same ω and ψ), so the term vanishes when GM = 0.
            let mut rigid = *y;
            for index in [0, 1, 2, 3, 4, 5, 9, 10, 11, 12, 13, 14] {
                rigid[index] = 0.0;
            }
            let [q1, q2, _] = Reference::PAPER.normalized(parameters, orbit, &rigid, omega_bar)?.theta_pp;
            th1pp -= th[2] * q2;
            th2pp += th[2] * q1;
            th3pp -= th[1] * q1;
        }
        // (2.96)–(2.98).
        let [psi1, psi2, psi3] = state.psi;
        let (c1, s1, c2, c3, s3) = (psi1.cos(), psi1.sin(), psi2.cos(), psi3.cos(), psi3.sin());
        if c2 == 0.0 {
            bail!("the 1-2-3 attitude ψ is singular: cos ψ2 = 0");
        }
        let rate = orbit.omega / omega_bar;
        let transverse = w1 * c3 - ww2 * s3;
        let psi_p = [
            transverse / c2 + rate * c1 * psi2.tan(),
            w1 * s3 + ww2 * c3 - rate * s1,
            w3 - psi2.tan() * transverse - rate * c1 / c2,
        ];
        let normalized = Normalized {
            p_over_l_pp: [p1pp, p2pp, p3pp],
            omega_over_wbar_p: [w1p, w2p, w3p],
            theta_pp: [th1pp, th2pp, th3pp],
            psi_p,
        };
        let all = [normalized.p_over_l_pp, normalized.omega_over_wbar_p, normalized.theta_pp, normalized.psi_p];
        if all.iter().flatten().any(|value| !value.is_finite()) {
            bail!("the equations are not finite at this state: {normalized:?}");
        }
        Ok(normalized)
    }
}

impl Reference {
    /// `dy/dt` at `state`, in dimensional time, in the layout of the state `(p, ṗ, ω, θ, θ̇, ψ)`
    /// (§1).
    ///
    /// # Errors
    ///
    /// At the kinematic singularity `cos ψ2 = 0` of the 1-2-3 angles, or where the equations
    /// are not finite.
    pub fn derivative(&self, parameters: &RobeKaneParameters, orbit: &Orbit, state: &[f64; 18]) -> Result<[f64; 18]> {
        // With ω̄ = 1 the normalized derivatives are the dimensional ones, p̈ = L P'' apart.
        let normalized = self.normalized(parameters, orbit, state, 1.0)?;
        let named = State::from_vector(state);
        Ok(State {
            p: named.p_dot,
            p_dot: normalized.p_over_l_pp.map(|value| parameters.l * value),
            omega: normalized.omega_over_wbar_p,
            theta: named.theta_dot,
            theta_dot: normalized.theta_pp,
            psi: normalized.psi_p,
        }
        .to_vector())
    }

    /// These equations with `parameters`: a model like the generated ones.
    pub fn model(self, parameters: RobeKaneParameters) -> ReferenceModel {
        ReferenceModel { equations: self, parameters }
    }
}

/// [`Reference`] with its parameters, as a [`SpeedState`] of the generated models' state and
/// inputs `(Ω, R, Ṙ)`, so that the report code runs on the oracle as it runs on them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReferenceModel {
    /// The equations.
    pub equations: Reference,
    /// The parameters.
    pub parameters: RobeKaneParameters,
}

impl SpeedState<18, 3> for ReferenceModel {
    fn speed_state_names() -> &'static [&'static str] {
        &[
            "p1",
            "p2",
            "p3",
            "p1.dot()",
            "p2.dot()",
            "p3.dot()",
            "w1",
            "w2",
            "w3",
            "th1",
            "th2",
            "th3",
            "th1.dot()",
            "th2.dot()",
            "th3.dot()",
            "psi1",
            "psi2",
            "psi3",
        ]
    }

    fn speed_state_rhs(
        &self,
        _t: f64,
        y: &SVector<f64, 18>,
        u: &SVector<f64, 3>,
    ) -> Result<SVector<f64, 18>, lagrange_runtime::Error> {
        let orbit = Orbit { omega: u[0], radius: u[1], radius_rate: u[2] };
        self.equations
            .derivative(&self.parameters, &orbit, &(*y).into())
            .map(SVector::from)
            // The oracle's failures (a singular attitude, a non-finite result) carry their text.
            .map_err(|error| lagrange_runtime::Error::InvalidArgument(error.to_string()))
    }
}
