"""The peer of `cargo xtask bench --multibody` on A05 of the IFToMM multibody benchmark
library, the stiff flyball governor: a shaft (1 m × 0.01 m × 0.01 m) turning freely about the
vertical z axis (gravity 9.81 along −z) at 2π rad/s, two rods of the same section pinned at its
top 0.1 m apart, each with a 5 kg ball at its end, 30° below the horizontal, and a slider cube
of 0.1 m at s = 0.5 m on the shaft (density 3000 kg/m³ throughout), joined to the rods' centres
by spring–dampers of 8e5 N/m, 4e4 N s/m and 0.5 m rest length, for 10 s at 1000 output steps.

SymPy's `KanesMethod` derives the equations from its own frames, points, rigid bodies and
particles and the couplers as forces along their lines, `k (d − d0) + c ḋ` (Newton's route:
no energies, no dissipation function), lambdified; SciPy's `solve_ivp` integrates them by Radau
(stiff) at the benchmark's tolerance, and again by Radau at 1e-12 as the reference every other
trajectory, ours (the CSV files the `multibody_a05` example wrote) and theirs (SciPy's, and
CasADi's CVODES on SymPy's equations), is compared with:
the slider's height s, the benchmark's reference quantity. `--reference` prints that reference
at t = 1, 2, …, 10 s (for the workspace's test) instead.

`multibody_a05.py RESULTS DIRECTORY` writes `key value` lines."""

import sys
import time

import numpy as np
import scipy.integrate
import sympy as sm
import sympy.physics.mechanics as me

RHO, BALL, K, CD, REST, G, SPAN, STEP = 3000.0, 5.0, 8e5, 4e4, 0.5, 9.81, 10.0, 0.01
RTOL, ATOL = 1e-8, 1e-10
times = np.linspace(0.0, SPAN, int(round(SPAN / STEP)) + 1)

started = time.perf_counter()
phi, s, a1, a2 = q = me.dynamicsymbols("phi s a1 a2")
w, v, b1, b2 = u = me.dynamicsymbols("w v b1 b2")
ground = me.ReferenceFrame("N")
origin = me.Point("O")
origin.set_vel(ground, 0)
rod_mass, slider_mass = RHO * 1.0 * 0.01 * 0.01, RHO * 0.1**3
rod_across, rod_along = rod_mass * (1.0 + 0.01**2) / 12, rod_mass * 2 * 0.01**2 / 12
shaft = ground.orientnew("S", "Axis", (phi, ground.z))
shaft.set_ang_vel(ground, w * ground.z)
# Each rod's frame: x along the rod, outwards and down at its angle below the horizontal.
rod1 = shaft.orientnew("R1", "Axis", (a1, shaft.y))
rod1.set_ang_vel(shaft, b1 * shaft.y)
rod2 = shaft.orientnew("R2", "Axis", (-a2, shaft.y))
rod2.set_ang_vel(shaft, -b2 * shaft.y)
slider = origin.locatenew("slider", s * ground.z)
slider.set_vel(ground, v * ground.z)
bodies, loads = [], []
shaft_centre = origin.locatenew("shaft", 0.5 * ground.z)
shaft_centre.set_vel(ground, 0)
bodies.append(me.RigidBody("shaft", shaft_centre, shaft, rod_mass, (me.inertia(shaft, rod_across, rod_across, rod_along), shaft_centre)))
slider_inertia = slider_mass * 2 * 0.1**2 / 12
bodies.append(me.RigidBody("slider", slider, shaft, slider_mass, (me.inertia(shaft, *[slider_inertia] * 3), slider)))
loads.append((slider, -slider_mass * G * ground.z))
for side, frame in [(1, rod1), (-1, rod2)]:
    pin = origin.locatenew("pin", side * 0.05 * shaft.x + 1.0 * ground.z)
    pin.set_vel(ground, pin.pos_from(origin).dt(ground))
    outward = side * frame.x
    centre = pin.locatenew("centre", 0.5 * outward)
    centre.v2pt_theory(pin, ground, frame)
    ball = pin.locatenew("ball", 1.0 * outward)
    ball.v2pt_theory(pin, ground, frame)
    bodies.append(me.RigidBody("rod", centre, frame, rod_mass, (me.inertia(frame, rod_along, rod_across, rod_across), centre)))
    bodies.append(me.Particle("ball", ball, BALL))
    loads += [(centre, -rod_mass * G * ground.z), (ball, -BALL * G * ground.z)]
    anchor = slider.locatenew("anchor", side * 0.05 * shaft.x)
    anchor.v2pt_theory(slider, ground, shaft)
    span = centre.pos_from(anchor)
    length = span.magnitude()
    direction = span / length
    stretch_rate = (centre.vel(ground) - anchor.vel(ground)).dot(direction)
    tension = K * (length - REST) + CD * stretch_rate
    loads += [(centre, -tension * direction), (anchor, tension * direction)]
kane = me.KanesMethod(ground, q_ind=list(q), u_ind=list(u), kd_eqs=[qi.diff() - ui for qi, ui in zip(q, u)])
kane.kanes_equations(bodies, loads)
mass_full = sm.lambdify((q, u), kane.mass_matrix_full, "numpy", cse=True)
forcing_full = sm.lambdify((q, u), kane.forcing_full, "numpy", cse=True)
derive_seconds = time.perf_counter() - started


def governor(_t, state):
    return np.linalg.solve(mass_full(state[:4], state[4:]), np.asarray(forcing_full(state[:4], state[4:]), dtype=float).ravel())


initial = np.array([0.0, 0.5, np.pi / 6, np.pi / 6, 2 * np.pi, 0.0, 0.0, 0.0])
reference = scipy.integrate.solve_ivp(governor, (0.0, SPAN), initial, method="Radau", t_eval=times, rtol=1e-12, atol=1e-14)
assert reference.success, reference.message
if "--reference" in sys.argv:
    for k in range(1, 11):
        print(f"{times[100 * k]:.0f} {reference.y[1][100 * k]:.12f}")
    sys.exit(0)

results = open(sys.argv[1], "a", encoding="utf-8")
directory = sys.argv[2]


def put(key, value):
    results.write(f"{key} {value}\n")
    results.flush()


put("a05_sympy_derive_seconds", derive_seconds)
for name, method in [("radau", "Radau"), ("dop853", "DOP853")]:
    started = time.perf_counter()
    solution = scipy.integrate.solve_ivp(governor, (0.0, SPAN), initial, method=method, t_eval=times, rtol=RTOL, atol=ATOL)
    put(f"a05_sympy_{name}_seconds", time.perf_counter() - started)
    put(f"a05_sympy_{name}_rhs", solution.nfev)
    if solution.success and solution.t.size == times.size:
        put(f"a05_sympy_{name}_jacobians", solution.njev)
        put(f"a05_sympy_{name}_error", float(np.max(np.abs(solution.y[1] - reference.y[1]))))
    else:
        put(f"a05_sympy_{name}_failed", 1)
        put(f"a05_sympy_{name}_note", f"SymPy + {method} stopped: {solution.message}")

# CasADi: SymPy's equations as CasADi expressions, integrated by CVODES (BDF, Newton with
# CasADi's exact Jacobian) on the output grid.
try:
    import casadi as ca

    state = ca.SX.sym("x", 8)
    functions = {"sin": ca.sin, "cos": ca.cos, "sqrt": ca.sqrt, "Abs": ca.fabs}
    to_casadi = lambda matrix: sm.lambdify((q, u), matrix.tolist(), modules=[functions, "math"])  # noqa: E731
    arguments = ([state[i] for i in range(4)], [state[4 + i] for i in range(4)])
    mass = to_casadi(kane.mass_matrix_full)(*arguments)
    forcing = to_casadi(kane.forcing_full)(*arguments)
    mass = ca.vertcat(*[ca.horzcat(*row) for row in mass])
    forcing = ca.vertcat(*[row[0] for row in forcing])
    ode = ca.solve(mass, forcing)
    integrator = ca.integrator("F", "cvodes", {"x": state, "ode": ode}, 0.0, times[1:], {"reltol": RTOL, "abstol": ATOL})
    started = time.perf_counter()
    result = integrator(x0=initial)
    put("a05_casadi_cvodes_seconds", time.perf_counter() - started)
    statistics = integrator.stats()
    put("a05_casadi_cvodes_steps", statistics.get("nsteps", float("nan")))
    put("a05_casadi_cvodes_rhs", statistics.get("nfevals", float("nan")))
    # CVODES refreshes its Newton matrix at each linear-solver setup.
    put("a05_casadi_cvodes_jacobians", statistics.get("nlinsetups", float("nan")))
    heights = np.concatenate([[initial[1]], np.array(result["xf"])[1]])
    put("a05_casadi_cvodes_error", float(np.max(np.abs(heights - reference.y[1]))))
except Exception as error:  # noqa: BLE001 — a peer that fails is reported, not fatal
    put("a05_casadi_cvodes_failed", 1)
    put("a05_casadi_cvodes_note", f"CasADi failed: {error}")

# Ours, as the example wrote them (a method that failed wrote none).
for method in ["automatic", "radau", "explicit"]:
    try:
        data = np.loadtxt(f"{directory}/a05_{method}.csv", delimiter=",", skiprows=1)
    except OSError:
        continue
    if data.shape[0] != times.size:
        continue
    put(f"a05_{method}_error", float(np.max(np.abs(data[:, 1] - reference.y[1]))))
