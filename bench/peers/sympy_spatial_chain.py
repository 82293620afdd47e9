"""SymPy's sympy.physics.mechanics on the spatial chain of `cargo xtask bench --spatial`, written
as `lagrange_families::spatial_chain_source` writes it: link k turns relative to link k − 1 by
body-fixed 1-2-3 angles (`orient_body_fixed`, "123"), its joint at the end of link k − 1, its
centre l_k / 2 below its joint on its own z axis, mass m_k and principal moments ix_k, iy_k,
iz_k about it, gravity g along −z. `LagrangesMethod` derives (M, f) from the Lagrangian of the
rigid bodies; `cse` shares their subexpressions (the emission step).
`sympy_spatial_chain_jacobians.py` adds the residual's Jacobians to the same derivation."""

import sympy as sm
import sympy.physics.mechanics as me

from common import arguments, peak_mib, timed


def derive(n):
    """(M, f, q) of the n-link chain."""
    angles = [me.dynamicsymbols(f"a{k} b{k} c{k}") for k in range(1, n + 1)]
    q = [angle for link in angles for angle in link]
    g = sm.Symbol("g")
    inertial = me.ReferenceFrame("N")
    origin = me.Point("O")
    origin.set_vel(inertial, 0)
    bodies = []
    previous_frame, joint = inertial, origin
    for k in range(1, n + 1):
        m, l, ix, iy, iz = sm.symbols(f"m{k} l{k} ix{k} iy{k} iz{k}")
        frame = me.ReferenceFrame(f"R{k}")
        frame.orient_body_fixed(previous_frame, angles[k - 1], "123")
        centre = joint.locatenew(f"P{k}", -l / 2 * frame.z)
        centre.set_vel(inertial, centre.pos_from(origin).dt(inertial))
        body = me.RigidBody(f"B{k}", centre, frame, m, (me.inertia(frame, ix, iy, iz), centre))
        body.potential_energy = m * g * centre.pos_from(origin).dot(inertial.z)
        bodies.append(body)
        joint = joint.locatenew(f"O{k + 1}", -l * frame.z)
        previous_frame = frame
    lagrangian = me.Lagrangian(inertial, *bodies)
    method = me.LagrangesMethod(lagrangian, q, frame=inertial)
    method.form_lagranges_equations()
    return method.mass_matrix, method.forcing, q


def operations(replacements_and_reduced):
    """The operations of a `cse` result: its replacements' and its reduced expressions'."""
    replacements, reduced = replacements_and_reduced
    return sum(sm.count_ops(value) for _, value in replacements) + sum(sm.count_ops(expr) for expr in reduced)


def derived_and_shared(n, results):
    """(M, f, q) of the n-link chain, with the times of their derivation (`derive_s`) and of
    their `cse` (`emit_s`) and the operations after it written to `results`."""
    (mass, forcing, q), seconds = timed(lambda: derive(n))
    results.put("derive_s", seconds)
    shared, seconds = timed(lambda: sm.cse([mass, forcing]))
    results.put("emit_s", seconds)
    results.put("ops_after_cse", operations(shared))
    return mass, forcing, q


if __name__ == "__main__":
    n, results, _ = arguments()
    derived_and_shared(n, results)
    results.put("peak_mib", peak_mib())
