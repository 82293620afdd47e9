"""The peers of `cargo xtask bench --multibody` on A01 of the IFToMM multibody benchmark
library (a 1 kg mass on a massless 1 m link under g = 9.81, released at rest with the link
horizontal, x = +1, for 2000 s, 4000 output steps): SymPy's `sympy.physics.mechanics`
(`LagrangesMethod`, lambdified) integrated by SciPy's `solve_ivp` (DOP853, and Radau, the
stiff one), CasADi's CVODES integrator, and MuJoCo (a hinge, its fixed-step RK4). Every
trajectory, ours (the CSV files the `multibody_a01` example wrote) and theirs, is compared with
the closed form
sin(θ/2) = k sn(K − ωt, k²) from SciPy's `ellipj` (k = sin(θ₀/2), ω = √(g/l)).

`multibody_a01.py RESULTS DIRECTORY` writes `key value` lines."""

import sys
import time

import numpy as np
import scipy.integrate
import scipy.special
import sympy as sm
import sympy.physics.mechanics as me

results = open(sys.argv[1], "a", encoding="utf-8")
directory = sys.argv[2]


def put(key, value):
    results.write(f"{key} {value}\n")
    results.flush()


L, G, SPAN, STEP = 1.0, 9.81, 2000.0, 0.5
RTOL, ATOL = 1e-10, 1e-12
times = np.arange(0.0, SPAN + STEP / 2, STEP)


def closed_form(t):
    m = np.sin(np.pi / 4) ** 2
    quarter = scipy.special.ellipk(m)
    sn, _, _, _ = scipy.special.ellipj(quarter - np.sqrt(G / L) * t, m)
    s = np.sqrt(m) * sn
    return 2 * L * s * np.sqrt(1 - s * s), -L * (1 - 2 * s * s)


exact_x, exact_y = closed_form(times)


def position_error(x, y):
    return float(max(np.max(np.abs(x - exact_x)), np.max(np.abs(y - exact_y))))


# Ours, as the example wrote them.
for formulation in ["angle", "natural"]:
    for method in ["explicit", "radau"]:
        data = np.loadtxt(f"{directory}/{formulation}_{method}.csv", delimiter=",", skiprows=1)
        put(f"{formulation}_{method}_error", position_error(data[:, 1], data[:, 2]))

# SymPy: derived, lambdified, integrated.
started = time.perf_counter()
theta = me.dynamicsymbols("theta")
m, l, g = sm.symbols("m l g")
frame = me.ReferenceFrame("N")
pivot = me.Point("O")
pivot.set_vel(frame, 0)
bob = pivot.locatenew("P", l * sm.sin(theta) * frame.x - l * sm.cos(theta) * frame.y)
bob.set_vel(frame, bob.pos_from(pivot).dt(frame))
particle = me.Particle("P", bob, m)
particle.potential_energy = m * g * bob.pos_from(pivot).dot(frame.y)
method = me.LagrangesMethod(me.Lagrangian(frame, particle), [theta])
method.form_lagranges_equations()
rhs = method.rhs()
rhs_function = sm.lambdify((theta, theta.diff(), m, l, g), list(rhs), "math")
put("sympy_derive_seconds", time.perf_counter() - started)


def pendulum(_t, state):
    return rhs_function(state[0], state[1], 1.0, L, G)


for solver in ["DOP853", "Radau"]:
    started = time.perf_counter()
    solution = scipy.integrate.solve_ivp(
        pendulum, (0.0, SPAN), [np.pi / 2, 0.0], method=solver, t_eval=times, rtol=RTOL, atol=ATOL
    )
    seconds = time.perf_counter() - started
    key = f"sympy_{solver.lower()}"
    put(f"{key}_seconds", seconds)
    put(f"{key}_rhs", solution.nfev)
    put(f"{key}_error", position_error(L * np.sin(solution.y[0]), -L * np.cos(solution.y[0])))

# CasADi: the same equation, CVODES on the output grid.
try:
    import casadi as ca

    state = ca.SX.sym("x", 2)
    ode = ca.vertcat(state[1], -G / L * ca.sin(state[0]))
    integrator = ca.integrator("F", "cvodes", {"x": state, "ode": ode}, 0.0, times[1:], {"reltol": RTOL, "abstol": ATOL})
    started = time.perf_counter()
    result = integrator(x0=[np.pi / 2, 0.0])
    seconds = time.perf_counter() - started
    trajectory = np.hstack([np.array([[np.pi / 2], [0.0]]), np.array(result["xf"])])
    put("casadi_cvodes_seconds", seconds)
    statistics = integrator.stats()
    put("casadi_cvodes_steps", statistics.get("nsteps", float("nan")))
    put("casadi_cvodes_rhs", statistics.get("nfevals", float("nan")))
    put("casadi_cvodes_error", position_error(L * np.sin(trajectory[0]), -L * np.cos(trajectory[0])))
except Exception as error:  # noqa: BLE001 — a peer that fails is reported, not fatal
    put("note", f"casadi failed: {error}")

# MuJoCo: the pendulum as a hinge carrying the mass (a vanishing inertia of its own), MuJoCo's
# fixed-step RK4 at 1 ms (it has no error control; 0.1 ms takes ten times as long for the same
# error, the error being the formulation's: MuJoCo works in its own minimal coordinates).
try:
    import mujoco

    STEP_SIZE = 1e-3
    xml = f"""<mujoco><option gravity="0 0 -{G}" timestep="{STEP_SIZE}" integrator="RK4"/>
    <worldbody><body><joint type="hinge" axis="0 1 0"/>
    <inertial pos="{L} 0 0" mass="1" diaginertia="1e-10 1e-10 1e-10"/></body></worldbody></mujoco>"""
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    per_output = int(round(STEP / STEP_SIZE))
    started = time.perf_counter()
    angles = [data.qpos[0]]
    for _ in range(times.size - 1):
        mujoco.mj_step(model, data, nstep=per_output)
        angles.append(data.qpos[0])
    put("mujoco_rk4_seconds", time.perf_counter() - started)
    steps = per_output * (times.size - 1)
    put("mujoco_rk4_steps", steps)
    put("mujoco_rk4_rhs", 4 * steps)
    # A turn about +y takes the mass at +x to (cos q, 0, −sin q): x, and height −sin q.
    angles = np.array(angles)
    put("mujoco_rk4_error", position_error(L * np.cos(angles), -L * np.sin(angles)))
except Exception as error:  # noqa: BLE001 — a peer that fails is reported, not fatal
    put("note", f"mujoco failed: {error}")
