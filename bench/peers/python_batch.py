"""`cargo xtask bench --python`: the generated Python package's right-hand side against a SymPy
`lambdify` of the same model (the double pendulum, derived here by Lagrange's equations in
SymPy), per evaluation, vectorised and point by point; the two agree to rounding first.

usage: python_batch.py RESULTS MODULE
Writes `key value` lines to RESULTS.
"""

import importlib
import sys
import time

import numpy as np
import sympy as sp

results, module = sys.argv[1], sys.argv[2]
models = importlib.import_module(module)
PARAMETERS = dict(m1=1.0, m2=0.7, l1=1.0, l2=0.6, g=9.81)


def derive():
    """M(q) and f(q, q') of the double pendulum (point masses, angles from the downward vertical)."""
    t = sp.symbols("t")
    m1, m2, l1, l2, g = sp.symbols("m1 m2 l1 l2 g")
    q = [sp.Function("theta1")(t), sp.Function("theta2")(t)]
    first = sp.Matrix([l1 * sp.sin(q[0]), -l1 * sp.cos(q[0])])
    second = first + sp.Matrix([l2 * sp.sin(q[1]), -l2 * sp.cos(q[1])])
    v1, v2 = first.diff(t), second.diff(t)
    lagrangian = m1 / 2 * v1.dot(v1) + m2 / 2 * v2.dot(v2) - g * (m1 * first[1] + m2 * second[1])
    rates = [coordinate.diff(t) for coordinate in q]
    accelerations = [coordinate.diff(t, 2) for coordinate in q]
    equations = [lagrangian.diff(rates[i]).diff(t) - lagrangian.diff(q[i]) for i in range(2)]
    mass = sp.Matrix(2, 2, lambda i, j: sp.expand(equations[i]).coeff(accelerations[j]))
    forcing = sp.Matrix([-equations[i].subs({accelerations[0]: 0, accelerations[1]: 0}) for i in range(2)])
    state = sp.symbols("theta1 theta2 w1 w2")
    plain = {rates[0]: state[2], rates[1]: state[3]}
    plain_q = {q[0]: state[0], q[1]: state[1]}
    values = {m1: PARAMETERS["m1"], m2: PARAMETERS["m2"], l1: PARAMETERS["l1"], l2: PARAMETERS["l2"], g: PARAMETERS["g"]}
    mass = sp.simplify(mass.subs(plain).subs(plain_q).subs(values))
    forcing = sp.simplify(forcing.subs(plain).subs(plain_q).subs(values))
    return state, mass, forcing


state, mass, forcing = derive()
# One function per entry: a constant entry stays a number, which NumPy broadcasts.
mass_entries = [[sp.lambdify([state], mass[i, j], "numpy") for j in range(2)] for i in range(2)]
forcing_entries = [sp.lambdify([state], forcing[i], "numpy") for i in range(2)]
mass_function = sp.lambdify([state], mass, "numpy")
forcing_function = sp.lambdify([state], forcing, "numpy")


def sympy_rhs_vectorised(x):
    """The right-hand side at every row of x, NumPy-vectorised: M and f entry-wise, one batched solve."""
    columns = x.T
    n = x.shape[0]
    m = np.empty((n, 2, 2))
    for i in range(2):
        for j in range(2):
            m[:, i, j] = np.broadcast_to(mass_entries[i][j](columns), (n,))
    f = np.stack([np.broadcast_to(entry(columns), (n,)) for entry in forcing_entries], axis=1)
    accelerations = np.linalg.solve(m, f[:, :, None])[:, :, 0]
    return np.concatenate([x[:, 2:], accelerations], axis=1)


def sympy_rhs_point(x):
    m = np.array(mass_function(x), dtype=float)
    f = np.array(forcing_function(x), dtype=float).ravel()
    return np.concatenate([x[2:], np.linalg.solve(m, f)])


model = models.DoublePendulum(**PARAMETERS)
generator = np.random.default_rng(1)
batch = generator.uniform(-2.0, 2.0, (200_000, 4))
points = batch[:20_000]


def best(function, repeats=5):
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return min(times)


ours = model.rhs_batch(0.0, batch)
theirs = sympy_rhs_vectorised(batch)
difference = float(np.max(np.abs(ours - theirs)) / max(1.0, float(np.max(np.abs(theirs)))))
for row in range(100):
    difference = max(difference, float(np.max(np.abs(model.rhs(0.0, points[row]) - sympy_rhs_point(points[row])))))

figures = {
    "agreement": difference,
    "ours_batch_ns": best(lambda: model.rhs_batch(0.0, batch)) / len(batch) * 1e9,
    "ours_point_ns": best(lambda: [model.rhs(0.0, x) for x in points], 3) / len(points) * 1e9,
    "sympy_vectorised_ns": best(lambda: sympy_rhs_vectorised(batch)) / len(batch) * 1e9,
    "sympy_point_ns": best(lambda: [sympy_rhs_point(x) for x in points], 3) / len(points) * 1e9,
    "states": len(batch),
}
with open(results, "w") as file:
    for key, value in figures.items():
        file.write(f"{key} {value}\n")
