"""The NumPy peer of `cargo xtask bench --paper-models`: Bainum's station derived with SymPy
from the same energies as models/src/station.rs, its linearisation about the steady spin
lambdified, then a plain loop of numpy.linalg.eig over the damping sweep (c, k1, k3) of the
reduced system (θ eliminated by its first integral), points per second; then the same for
Etkin's Table I grid, its M, C, K from the reference's Eq. 2.43 form (keys `etkin_*`)."""

import sys
import time

import numpy as np
import sympy as sm

from common import Results

points, results = int(sys.argv[1]), Results(sys.argv[2])
started = time.perf_counter()
l, theta, phi1, phi2 = sm.symbols("l theta phi1 phi2")
ld, thetad, phi1d, phi2d = sm.symbols("ld thetad phi1d phi2d")
omega, s, m1, m2, rho1, rho2, i1, i2, k, l0, c1, c2, k1, k2, k3 = parameters = sm.symbols("omega s m1 m2 rho1 rho2 i1 i2 k l0 c1 c2 k1 k2 k3")
mu = m1 * m2 / (m1 + m2)
gamma = omega + thetad
rate1, rate2 = gamma + phi1d, gamma + phi2d
along = ld - rate1 * rho1 * sm.sin(phi1) - rate2 * rho2 * sm.sin(phi2)
across = gamma * l + rate1 * rho1 * sm.cos(phi1) + rate2 * rho2 * sm.cos(phi2)
kinetic = i1 / 2 * rate1**2 + i2 / 2 * rate2**2 + mu / 2 * (along**2 + across**2)
potential = k / 2 * (l - l0) ** 2 + (c1 * phi1**2 + c2 * phi2**2) / 2
dissipation = (k1 * phi1d**2 + k2 * phi2d**2 + k3 * ld**2) / 2
q, qd = [l, theta, phi1, phi2], [ld, thetad, phi1d, phi2d]
mass = sm.hessian(kinetic, qd)
forcing = sm.Matrix([sm.diff(kinetic, q[i]) - sm.diff(potential, q[i]) - sm.diff(dissipation, qd[i]) - sum(sm.diff(kinetic, qd[i], q[j]) * qd[j] for j in range(4)) for i in range(4)])
l_eq = (k * l0 + mu * (rho1 + rho2) * (omega + s) ** 2) / (k - mu * (omega + s) ** 2)
point = {l: l_eq, theta: 0, phi1: 0, phi2: 0, ld: 0, thetad: s, phi1d: 0, phi2d: 0}
matrices = [mass.subs(point), -forcing.jacobian(qd).subs(point), -forcing.jacobian(q).subs(point)]
evaluate = sm.lambdify(parameters, matrices, "numpy")
results.put("derive_s", time.perf_counter() - started)

degree = np.pi / 180.0
side = max(2, round(points ** (1 / 3)))
grid = [(20000.0 * a / (side - 1), 1000.0 + 39000.0 * b / (side - 1), 5.0 + 295.0 * c / (side - 1)) for c in range(side) for b in range(side) for a in range(side)]
started = time.perf_counter()
slowest = []
for c, damping1, damping3 in grid:
    m, d, kk = (np.array(matrix, dtype=float) for matrix in evaluate(0.055 * degree, 32.0 * degree, 770.0, 430.0, 15.0, 9.0, 173250.0, 34830.0, 1000.0, 230.0, c, c, damping1, damping1, damping3))
    # Routh reduction of θ (index 1): its first integral held at zero.
    keep = [0, 2, 3]
    pivot = m[1, 1]
    mr = m[np.ix_(keep, keep)] - np.outer(m[keep, 1], m[1, keep]) / pivot
    cr = d[np.ix_(keep, keep)] - np.outer(m[keep, 1], d[1, keep]) / pivot - np.outer(d[keep, 1], m[1, keep]) / pivot
    kr = kk[np.ix_(keep, keep)] - np.outer(d[keep, 1], d[1, keep]) / pivot
    a = np.block([[np.zeros((3, 3)), np.eye(3)], [-np.linalg.solve(mr, kr), -np.linalg.solve(mr, cr)]])
    slowest.append(-np.linalg.eigvals(a).real.max())
seconds = time.perf_counter() - started
results.put("points", len(grid))
results.put("seconds", seconds)
results.put("points_per_second", len(grid) / seconds)

# Etkin's Table I grid (b/a × r, 108 points, repeated): M, C, K of the reference's Eq. 2.43 form
# (shared/reference/etkin-model.md §5–6, angles about +z, per unit B_b) as SymPy expressions,
# lambdified; the same parameters as `reports`' sweep_throughput.
m_b, a_b, b_b, c_b, m_rod, b_rod, arm, ell, friction, n0 = etkin_parameters = sm.symbols("m_b a_b b_b c_b m_rod b_rod arm ell friction n0")
total = m_b + 2 * m_rod
inertia = b_b + 2 * b_rod + 2 * m_rod * (arm + ell) ** 2
i1 = b_rod + m_rod * ell * (arm + ell)
i2 = b_rod + m_rod * ell**2 * (1 - m_rod / total)
i3 = m_rod**2 * ell**2 / total
i4 = (a_b - c_b) + 2 * b_rod + 2 * m_rod * (arm + ell) ** 2
etkin_matrices = [
    sm.Matrix([[inertia, i1, i1], [i1, i2, i3], [i1, i3, i2]]) / b_b,
    friction / n0 * sm.diag(0, 1, 1) / b_b,
    3 * sm.Matrix([[i4, i1, i1], [i1, i1, 0], [i1, 0, i1]]) / b_b,
]
etkin_evaluate = sm.lambdify(etkin_parameters, etkin_matrices, "numpy")
ratios = [1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 4.5, 5.0, 6.0, 8.0, 11.0]
dampings = [0.0, 0.05, 0.1, 0.15, 0.2, 0.4, 0.6, 0.8, 1.0]
etkin_grid = [(b, r) for b in ratios for r in dampings]
passes = 50
started = time.perf_counter()
for _ in range(passes):
    for b_over_a, r in etkin_grid:
        rod = 0.005 * b_over_a
        m, d, kk = (np.array(matrix, dtype=float) for matrix in etkin_evaluate(1.0, 0.6, 0.6, 0.6, rod, rod * b_over_a**2 / 3.0, 1.0, b_over_a, r * 0.6, 1.0))
        a = np.block([[np.zeros((3, 3)), np.eye(3)], [-np.linalg.solve(m, kk), -np.linalg.solve(m, d)]])
        slowest.append(-np.linalg.eigvals(a).real.max())
seconds = time.perf_counter() - started
results.put("etkin_points", passes * len(etkin_grid))
results.put("etkin_seconds", seconds)
results.put("etkin_points_per_second", passes * len(etkin_grid) / seconds)
