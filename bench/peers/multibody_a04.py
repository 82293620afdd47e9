"""The peer of `cargo xtask bench --multibody` on A04 of the IFToMM multibody benchmark
library, Bricard's mechanism: five rods of 1 kg and 1 m with a 0.1 m square section in a loop
of six revolute joints (axes y, z, x, y, z at the rods' joints and x at the second fixed
pivot), released at rest under g = 9.81 along −y, for 10 s at 1000 output steps.

SymPy's `sympy.physics.mechanics` builds the same open chain of five joint angles from its own
frames (`orient_axis`), points (`v2pt_theory`) and rigid bodies, and `LagrangesMethod` the
multiplier form with the five loop rows (`hol_coneqs`: the fifth rod's end on the second pivot,
its x axis along x). The rows have rank four everywhere on the mechanism's path, so the
multiplier form's matrix is singular; its equations are consistent, and a least-squares solve
(`numpy.linalg.lstsq`) gives the unique accelerations. SciPy's `solve_ivp` (DOP853) integrates
them, with an event where the first joint comes to rest (half a swing). Ours (the CSV files the
`multibody_a04` example wrote) is compared with it point by point: P3, the joint between the
second and third rods, the benchmark's reference point.

`multibody_a04.py RESULTS DIRECTORY` writes `key value` lines."""

import sys
import time

import numpy as np
import scipy.integrate
import sympy as sm
import sympy.physics.mechanics as me

results = open(sys.argv[1], "a", encoding="utf-8")
directory = sys.argv[2]


def put(key, value):
    results.write(f"{key} {value}\n")
    results.flush()


MASS, L, C, G, SPAN, STEP = 1.0, 1.0, 0.1, 9.81, 10.0, 0.01
RTOL, ATOL = 1e-10, 1e-12
times = np.linspace(0.0, SPAN, int(round(SPAN / STEP)) + 1)

started = time.perf_counter()
q = me.dynamicsymbols("q1:6")
u = me.dynamicsymbols("q1:6", 1)
ground = me.ReferenceFrame("N")
origin = me.Point("O")
origin.set_vel(ground, 0)
along, across = MASS * 2 * C**2 / 12, MASS * (L**2 + C**2) / 12
# Each joint's axis on the previous frame's axes, and each rod on its own frame's.
axes = ["y", "z", "x", "y", "z"]
rods = [(L, 0, 0), (0, -L, 0), (0, 0, L), (-L, 0, 0), (0, L, 0)]
parent, joint = ground, origin
bodies, points = [], []
for k in range(5):
    frame = me.ReferenceFrame(f"R{k + 1}")
    frame.orient_axis(parent, getattr(parent, axes[k]), q[k])
    rod = rods[k][0] * frame.x + rods[k][1] * frame.y + rods[k][2] * frame.z
    centre = joint.locatenew(f"G{k + 1}", rod / 2)
    centre.v2pt_theory(joint, ground, frame)
    end = joint.locatenew(f"P{k + 1}", rod)
    end.v2pt_theory(joint, ground, frame)
    # The inertia is `along` about the rod's own axis, `across` about the other two.
    diagonal = [along if rods[k][i] != 0 else across for i in range(3)]
    inertia = me.inertia(frame, *diagonal)
    body = me.RigidBody(f"B{k + 1}", centre, frame, MASS, (inertia, centre))
    body.potential_energy = MASS * G * centre.pos_from(origin).dot(ground.y)
    bodies.append(body)
    points.append(end)
    parent, joint = frame, end
tip = points[4].pos_from(origin)
constraints = [tip.dot(ground.x), tip.dot(ground.y), tip.dot(ground.z) - L, parent.x.dot(ground.y), parent.x.dot(ground.z)]
lagrangian = me.Lagrangian(ground, *bodies)
method = me.LagrangesMethod(lagrangian, q, hol_coneqs=constraints)
method.form_lagranges_equations()
mass_full = sm.lambdify((q, u), method.mass_matrix_full, "numpy", cse=True)
forcing_full = sm.lambdify((q, u), method.forcing_full, "numpy", cse=True)
p3 = sm.lambdify([q], [points[1].pos_from(origin).dot(axis) for axis in (ground.x, ground.y, ground.z)], "numpy", cse=True)
put("a04_sympy_derive_seconds", time.perf_counter() - started)


def mechanism(_t, state):
    matrix = mass_full(state[:5], state[5:])
    forcing = np.asarray(forcing_full(state[:5], state[5:]), dtype=float).ravel()
    solution = np.linalg.lstsq(matrix, forcing, rcond=1e-12)[0]
    return solution[:10]


def at_rest(_t, state):
    return state[5]


at_rest.direction = -1.0

started = time.perf_counter()
solution = scipy.integrate.solve_ivp(
    mechanism, (0.0, SPAN), np.zeros(10), method="DOP853", t_eval=times, rtol=RTOL, atol=ATOL, events=at_rest
)
put("a04_sympy_dop853_seconds", time.perf_counter() - started)
put("a04_sympy_dop853_rhs", solution.nfev)
if not solution.success or solution.t.size != times.size:
    put("a04_sympy_dop853_failed", 1)
    put("a04_sympy_dop853_note", f"SymPy + DOP853 stopped after t = {solution.t[-1]:.3f}: {solution.message}")
    sys.exit(0)
theirs = np.array([p3(state) for state in solution.y[:5].T])
put("a04_sympy_dop853_half_swing", float(solution.t_events[0][0]))
energy = sm.lambdify((q, u), sum(body.kinetic_energy(ground) + body.potential_energy for body in bodies), "numpy", cse=True)
totals = np.array([energy(state[:5], state[5:]) for state in solution.y.T])
put("a04_sympy_dop853_energy_drift", float(np.max(np.abs(totals - totals[0]))))

# Ours, as the example wrote them (a formulation that failed wrote none), against SymPy's.
for formulation in ["multipliers", "augmented"]:
    try:
        data = np.loadtxt(f"{directory}/a04_{formulation}.csv", delimiter=",", skiprows=1)
    except OSError:
        continue
    if data.shape[0] != times.size:
        continue
    put(f"a04_{formulation}_difference", float(np.max(np.abs(data[:, 1:4] - theirs))))
