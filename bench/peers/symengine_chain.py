"""A hand-written symengine derivation of the n-link chain, the fastest Python CAS route:
T, V, D by hand, M = ∂²T/∂q̇², f by the chain rule, then A about the hanging equilibrium by a
symbolic linear solve with M₀ (the step that stalls at large n)."""

import symengine as se

from common import arguments, peak_mib, timed

n, results, _ = arguments()

q = se.symbols(f"q1:{n + 1}")
qd = se.symbols(f"u1:{n + 1}")
g = se.Symbol("g")
m = se.symbols(f"m1:{n + 1}")
l = se.symbols(f"l1:{n + 1}")
c = se.symbols(f"c1:{n + 1}")


def derive():
    x = y = xd = yd = 0
    kinetic = potential = dissipation = 0
    for i in range(n):
        x += l[i] * se.sin(q[i])
        y -= l[i] * se.cos(q[i])
        xd += l[i] * se.cos(q[i]) * qd[i]
        yd += l[i] * se.sin(q[i]) * qd[i]
        kinetic += m[i] * (xd**2 + yd**2) / 2
        potential += m[i] * g * y
        relative = qd[i] - (qd[i - 1] if i > 0 else 0)
        dissipation += c[i] * relative**2 / 2
    momenta = [se.diff(kinetic, rate) for rate in qd]
    mass = se.Matrix([[se.expand(se.diff(momenta[i], qd[j])) for j in range(n)] for i in range(n)])
    forcing = se.Matrix([se.expand(se.diff(kinetic, q[i]) - se.diff(potential, q[i]) - se.diff(dissipation, qd[i]) - sum(se.diff(momenta[i], q[j]) * qd[j] for j in range(n))) for i in range(n)])
    return mass, forcing


(mass, forcing), seconds = timed(derive)
results.put("derive_s", seconds)
entries = list(mass) + list(forcing)
(replacements, reduced), seconds = timed(lambda: se.cse(entries))
results.put("emit_s", seconds)
results.put("ops_after_cse", sum(se.count_ops(value) for _, value in replacements) + sum(se.count_ops(expr) for expr in reduced))
results.put("ops_before_cse", sum(se.count_ops(expr) for expr in entries))
results.put("peak_mib", peak_mib())


def linearize():
    point = {symbol: 0 for symbol in list(q) + list(qd)}
    stiffness = se.Matrix([[se.diff(forcing[i], q[j]).subs(point) for j in range(n)] for i in range(n)])
    damping = se.Matrix([[se.diff(forcing[i], qd[j]).subs(point) for j in range(n)] for i in range(n)])
    mass0 = mass.subs(point)
    return mass0.LUsolve(stiffness), mass0.LUsolve(damping)


_, seconds = timed(linearize)
results.put("linearize_s", seconds)
results.put("peak_mib", peak_mib())
