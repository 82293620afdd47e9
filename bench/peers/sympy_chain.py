"""SymPy's sympy.physics.mechanics LagrangesMethod on the n-link chain: derive (M, f),
linearise about the hanging equilibrium (A), and share common subexpressions of (M, f)."""

import sympy as sm
import sympy.physics.mechanics as me

from common import arguments, peak_mib, timed

n, results, _ = arguments()


def derive():
    q = me.dynamicsymbols(f"q1:{n + 1}")
    qd = [angle.diff() for angle in q]
    g = sm.Symbol("g")
    m = sm.symbols(f"m1:{n + 1}")
    l = sm.symbols(f"l1:{n + 1}")
    c = sm.symbols(f"c1:{n + 1}")
    frame = me.ReferenceFrame("N")
    origin = me.Point("O")
    origin.set_vel(frame, 0)
    particles, frames, loads = [], [], []
    previous = origin
    for i in range(n):
        link = frame.orientnew(f"A{i + 1}", "Axis", (q[i], frame.z))
        point = previous.locatenew(f"P{i + 1}", l[i] * link.y * -1)
        point.v2pt_theory(previous, frame, link)
        particles.append(me.Particle(f"B{i + 1}", point, m[i]))
        particles[-1].potential_energy = m[i] * g * point.pos_from(origin).dot(frame.y)
        frames.append(link)
        previous = point
    # Joint damping on the relative rates: the Rayleigh function's generalized forces.
    for i in range(n):
        relative = qd[i] - (qd[i - 1] if i > 0 else 0)
        loads.append((frames[i], -c[i] * relative * frame.z))
        if i > 0:
            loads.append((frames[i - 1], c[i] * relative * frame.z))
    lagrangian = me.Lagrangian(frame, *particles)
    method = me.LagrangesMethod(lagrangian, q, forcelist=loads, frame=frame)
    method.form_lagranges_equations()
    return method, q, qd, method.mass_matrix, method.forcing


(method, q, qd, mass, forcing), seconds = timed(derive)
results.put("derive_s", seconds)

replacements_and_reduced, seconds = timed(lambda: sm.cse([mass, forcing]))
replacements, reduced = replacements_and_reduced
operations = sum(sm.count_ops(value) for _, value in replacements) + sum(sm.count_ops(expr) for expr in reduced)
results.put("emit_s", seconds)
results.put("ops_after_cse", operations)
results.put("ops_before_cse", sm.count_ops(mass) + sm.count_ops(forcing))


def linearize():
    point = {angle: 0 for angle in q}
    point.update({rate: 0 for rate in qd})
    point.update({rate.diff(): 0 for rate in qd})
    return method.linearize(q_ind=q, qd_ind=qd, op_point=point, A_and_B=True)


_, seconds = timed(linearize)
results.put("linearize_s", seconds)
results.put("peak_mib", peak_mib())
