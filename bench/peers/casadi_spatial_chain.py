"""CasADi SX on the spatial chain of `cargo xtask bench --spatial`: the same kinematics as
`lagrange_families::spatial_chain_source` on SX (body-fixed 1-2-3 rotations composed link by
link, angular velocities by composition, centre velocities by the chain rule through the
coordinates), T and V of the rigid bodies, and (M, f) by algorithmic differentiation; the
function of (M, f) is then generated as C code (the emission step).

Then, as a second measurement, what `cargo lagrange generate` also emits for the chain: the
Jacobians of the residual `r = M q'' - f` in q and q' at given accelerations q'' beside M and
f (the chain has no inputs, whose Jacobian would be the third), derived by CasADi's
algorithmic differentiation and generated as C code (keys `jacobians_*`)."""

import os

import casadi as ca

from casadi_rotations import X, Y, Z, rotation, unit
from common import arguments, peak_mib, timed

n, results, directory = arguments()
os.chdir(directory)


def derive():
    q = ca.SX.sym("q", 3 * n)
    qd = ca.SX.sym("qd", 3 * n)
    qdd = ca.SX.sym("qdd", 3 * n)
    g = ca.SX.sym("g")
    parameters = [g]
    kinetic, potential = 0, 0
    attitude, omega, joint = ca.SX.eye(3), ca.SX.zeros(3), ca.SX.zeros(3)
    for k in range(n):
        m, l, ix, iy, iz = (ca.SX.sym(f"{name}{k + 1}") for name in ("m", "l", "ix", "iy", "iz"))
        parameters += [m, l, ix, iy, iz]
        a, b, c = q[3 * k], q[3 * k + 1], q[3 * k + 2]
        rx, ry, rz = rotation(X, a), rotation(Y, b), rotation(Z, c)
        relative = ca.mtimes([rx, ry, rz])
        own = qd[3 * k] * ca.mtimes(rz.T, ca.mtimes(ry.T, unit(X))) + qd[3 * k + 1] * ca.mtimes(rz.T, unit(Y)) + qd[3 * k + 2] * unit(Z)
        omega = ca.mtimes(relative.T, omega) + own
        attitude = ca.mtimes(attitude, relative)
        centre = joint + ca.mtimes(attitude, ca.vertcat(0, 0, -l / 2))
        velocity = ca.mtimes(ca.jacobian(centre, q), qd)
        kinetic += m / 2 * ca.dot(velocity, velocity) + (ix * omega[0] ** 2 + iy * omega[1] ** 2 + iz * omega[2] ** 2) / 2
        potential += m * g * centre[2]
        joint = joint + ca.mtimes(attitude, ca.vertcat(0, 0, -l))
    momenta = ca.gradient(kinetic, qd)
    mass = ca.jacobian(momenta, qd)
    forcing = ca.gradient(kinetic, q) - ca.gradient(potential, q) - ca.mtimes(ca.jacobian(momenta, q), qd)
    parameters = ca.vertcat(*parameters)
    function = ca.Function("mass_and_forcing", [ca.vertcat(q, qd), parameters], [mass, forcing])

    def with_jacobians():
        residual = ca.mtimes(mass, qdd) - forcing
        jacobians = [ca.jacobian(residual, x) for x in (q, qd)]
        return ca.Function("residual_jacobians", [ca.vertcat(q, qd, qdd), parameters], [mass, forcing, *jacobians])

    return function, with_jacobians


(function, with_jacobians), seconds = timed(derive)
results.put("derive_s", seconds)
source = f"casadi_spatial_chain{n}.c"
_, seconds = timed(lambda: function.generate(source, {"with_header": False}))
results.put("emit_s", seconds)
results.put("ops_after_cse", function.n_instructions())

# The derivation of M and f is not repeated: its time is derive_s, above.
jacobians, seconds = timed(with_jacobians)
results.put("jacobians_derive_s", seconds)
source = f"casadi_spatial_chain{n}_jacobians.c"
_, seconds = timed(lambda: jacobians.generate(source, {"with_header": False}))
results.put("jacobians_emit_s", seconds)
results.put("jacobians_ops", jacobians.n_instructions())
results.put("jacobians_file_mib", os.path.getsize(source) / (1024.0 * 1024.0))
results.put("peak_mib", peak_mib())
