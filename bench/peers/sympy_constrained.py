"""SymPy's sympy.physics.mechanics on the constrained benchmark models, the peers of
`cargo xtask bench --constrained`: the four-bar linkage by `LagrangesMethod` with holonomic
constraints (three absolute link angles, the crank independent) and the rolling disc by
`KanesMethod` (SymPy's own minimal formulation: three angles, three body-rate speeds, the
contact point's velocity zero). Each is derived, its common subexpressions shared, and
linearised as functions of the state (no operating point substituted), which is what
`cargo xtask generate` writes for a constrained model: the Jacobians of the equations and
constraints as functions of the state, for linearising at run time about any point."""

import sympy as sm
import sympy.physics.mechanics as me

from common import arguments, peak_mib, timed

_, results, _ = arguments()


def operations(expressions):
    replacements, reduced = sm.cse(expressions)
    return sum(sm.count_ops(value) for _, value in replacements) + sum(sm.count_ops(expr) for expr in reduced)


def four_bar():
    q = me.dynamicsymbols("q1:4")
    qd = [angle.diff() for angle in q]
    l1, l2, l3, d, m1, m2, m3, g = sm.symbols("l1 l2 l3 d m1 m2 m3 g")
    frame = me.ReferenceFrame("N")
    origin = me.Point("O")
    origin.set_vel(frame, 0)
    links = [frame.orientnew(f"A{i + 1}", "Axis", (q[i], frame.z)) for i in range(3)]
    crank_end = origin.locatenew("E", l1 * links[0].x)
    crank_end.v2pt_theory(origin, frame, links[0])
    rocker_pivot = origin.locatenew("R", d * frame.x)
    rocker_pivot.set_vel(frame, 0)
    bodies = []
    for i, (start, length, mass) in enumerate([(origin, l1, m1), (crank_end, l2, m2), (rocker_pivot, l3, m3)]):
        centre = start.locatenew(f"C{i + 1}", length / 2 * links[i].x)
        centre.v2pt_theory(start, frame, links[i])
        body = me.RigidBody(f"B{i + 1}", centre, links[i], mass, (me.inertia(links[i], 0, 0, mass * length**2 / 12), centre))
        body.potential_energy = mass * g * centre.pos_from(origin).dot(frame.y)
        bodies.append(body)
    closure = crank_end.pos_from(origin) + l2 * links[1].x - rocker_pivot.pos_from(origin) - l3 * links[2].x
    method = me.LagrangesMethod(me.Lagrangian(frame, *bodies), q, hol_coneqs=[closure.dot(frame.x), closure.dot(frame.y)], frame=frame)
    method.form_lagranges_equations()
    return method, q, qd


def four_bar_linearize(method, q, qd):
    return method.linearize(q_ind=q[:1], qd_ind=qd[:1], q_dep=q[1:], qd_dep=qd[1:], A_and_B=True, simplify=False)


def rolling_disc():
    q1, q2, q3 = me.dynamicsymbols("q1 q2 q3")
    u1, u2, u3 = me.dynamicsymbols("u1 u2 u3")
    r, m, g = sm.symbols("r m g")
    frame = me.ReferenceFrame("N")
    yaw = frame.orientnew("Y", "Axis", [q1, frame.z])
    lean = yaw.orientnew("L", "Axis", [q2, yaw.x])
    disc_frame = lean.orientnew("R", "Axis", [q3, lean.y])
    from_rates = disc_frame.ang_vel_in(frame)
    disc_frame.set_ang_vel(frame, u1 * lean.x + u2 * lean.y + u3 * lean.z)
    contact = me.Point("C")
    contact.set_vel(frame, 0)
    centre = contact.locatenew("D", r * lean.z)
    centre.v2pt_theory(contact, frame, disc_frame)
    disc = me.RigidBody("disc", centre, disc_frame, m, (me.inertia(lean, m / 4 * r**2, m / 2 * r**2, m / 4 * r**2), centre))
    kinematics = [me.dot(disc_frame.ang_vel_in(frame) - from_rates, axis) for axis in lean]
    method = me.KanesMethod(frame, q_ind=[q1, q2, q3], u_ind=[u1, u2, u3], kd_eqs=kinematics)
    method.kanes_equations([disc], [(centre, -m * g * yaw.z)])
    return method


for name, derive, linearize, matrices in [
    ("four_bar", four_bar, lambda derived: four_bar_linearize(*derived), lambda derived: [derived[0].mass_matrix_full, derived[0].forcing_full]),
    ("rolling_disc", rolling_disc, lambda method: method.linearize(A_and_B=True), lambda method: [method.mass_matrix_full, method.forcing_full]),
]:
    derived, seconds = timed(derive)
    results.put(f"{name}.derive_s", seconds)
    count, seconds = timed(lambda: operations(matrices(derived)))
    results.put(f"{name}.emit_s", seconds)
    results.put(f"{name}.ops_after_cse", count)
    _, seconds = timed(lambda: linearize(derived))
    results.put(f"{name}.linearize_s", seconds)
results.put("peak_mib", peak_mib())
