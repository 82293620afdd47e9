"""An independent derivation of the rolling disc with SymPy's KanesMethod (the model of
SymPy's own "rolling disc" example: three angles, three body-rate speeds, the contact point's
velocity zero), linearised about steady upright rolling at spin rate s.

Prints, as JSON, the non-zero eigenvalues of the linearised upright rolling at s = 2, 5 and 10
rad/s for r = 0.5 m, m = 2 kg, g = 9.81 m/s², and the critical spin rate from the
characteristic polynomial. `tests/it/constrained.rs` compares the toolkit's run-time
linearisation of `RollingDisc` (five coordinates, two rolling constraints) against these.

Run: python3 tests/data/rolling_disc_kane.py   (needs sympy only)
"""
import json

import sympy as sp
from sympy.physics.mechanics import (KanesMethod, Point, ReferenceFrame, RigidBody,
                                     dynamicsymbols, inertia, dot)

q1, q2, q3 = dynamicsymbols('q1 q2 q3')  # yaw, lean, spin
q1d, q2d, q3d = dynamicsymbols('q1 q2 q3', 1)
u1, u2, u3 = dynamicsymbols('u1 u2 u3')
r, m, g = sp.symbols('r m g', positive=True)
s, lam = sp.symbols('s lambda')

N = ReferenceFrame('N')
Y = N.orientnew('Y', 'Axis', [q1, N.z])
L = Y.orientnew('L', 'Axis', [q2, Y.x])
R = L.orientnew('R', 'Axis', [q3, L.y])
w_R_N_qd = R.ang_vel_in(N)
R.set_ang_vel(N, u1 * L.x + u2 * L.y + u3 * L.z)
contact = Point('C')
contact.set_vel(N, 0)  # rolling without slipping: the disc's contact point is at rest
centre = contact.locatenew('D', r * L.z)
centre.v2pt_theory(contact, N, R)
disc = RigidBody('disc', centre, R, m, (inertia(L, m / 4 * r**2, m / 2 * r**2, m / 4 * r**2), centre))
kinematics = [dot(R.ang_vel_in(N) - w_R_N_qd, axis) for axis in L]
method = KanesMethod(N, q_ind=[q1, q2, q3], u_ind=[u1, u2, u3], kd_eqs=kinematics)
method.kanes_equations([disc], [(centre, -m * g * Y.z)])
# The full first-order system x' = F(x), x = (q1, q2, q3, u1, u2, u3).
states = [q1, q2, q3, u1, u2, u3]
rhs = method.mass_matrix_full.LUsolve(method.forcing_full)
point = {q1: 0, q2: 0, q3: 0, u1: 0, u2: s, u3: 0}
jacobian = rhs.jacobian(states).subs(point)
jacobian = sp.simplify(jacobian)
values = {r: sp.Rational(1, 2), m: 2, g: sp.Rational(981, 100)}
polynomial = sp.factor((lam * sp.eye(6) - jacobian.subs(values)).det())
eigenvalues = {}
for spin in (2, 5, 10):
    exact = sp.roots(sp.Poly((lam * sp.eye(6) - jacobian.subs(values).subs(s, spin)).det(), lam))
    nonzero = sorted((complex(root.evalf(30)) for root in exact if root != 0), key=lambda z: (z.real, z.imag))
    eigenvalues[str(spin)] = [[z.real, z.imag] for z in nonzero]
# Upright rolling is stable when the quadratic factor in λ² has both roots negative: its
# constant term changes sign at the critical spin rate.
quadratic = [factor for factor, _ in sp.factor_list(polynomial)[1] if sp.degree(factor, lam) == 2]
critical = [sp.nsimplify(root) for factor in quadratic for root in sp.solve(factor.subs(lam, 0), s) if root.is_positive]
print(json.dumps({
    "characteristic_polynomial": str(polynomial),
    "critical_spin_rate": [float(root) for root in critical],
    "critical_spin_rate_exact": [str(root) for root in critical],
    "eigenvalues": eigenvalues,
}, indent=1))
