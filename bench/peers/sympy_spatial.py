"""SymPy's sympy.physics.mechanics on the 3-D benchmark models, the peers of
`cargo xtask bench --spatial`, written from the same energies as `models/src/attitude.rs`:

- `gravity_gradient_attitude`: a rigid body's body-fixed 3-2-1 angles (yaw, pitch, roll) from
  the orbiting frame (x along track, z nadir, turning at −n about y), principal inertias A, B, C,
  and the gravity gradient (3n²/2) nadirᵀ I nadir;
- `etkin_satellite3d`: the same body with two slender rods hinged at ±a on its yaw axis, turning
  about its pitch axis (centres ℓ from the hinges, moment of inertia b_rod across, none along),
  positions from the system's mass centre, hinge friction c as torques, and the gravity gradient
  of every mass centre and inertia.

Each is derived by `LagrangesMethod`, its M and f shared by `cse`, and linearised about
alignment (every angle and rate zero), which is what `cargo xtask generate` does with these
models."""

import sympy as sm
import sympy.physics.mechanics as me

from common import arguments, peak_mib, timed



def operations(expressions):
    replacements, reduced = sm.cse(expressions)
    return sum(sm.count_ops(value) for _, value in replacements) + sum(sm.count_ops(expr) for expr in reduced)


def body_in_orbit(rate):
    """The inertial frame, the orbiting frame turning at −rate about its y, and the body's frame
    at 3-2-1 angles from it."""
    psi, theta, phi = me.dynamicsymbols("psi theta phi")
    inertial = me.ReferenceFrame("N")
    orbiting = inertial.orientnew("O", "Axis", [-rate * me.dynamicsymbols._t, inertial.y])
    body = orbiting.orientnew("B", "Body", [psi, theta, phi], "321")
    return [psi, theta, phi], inertial, orbiting, body


def gravity_gradient_attitude():
    a, b, c, n = sm.symbols("A B C n")
    q, inertial, orbiting, body = body_in_orbit(n)
    omega = body.ang_vel_in(inertial)
    inertia = me.inertia(body, a, b, c)
    nadir = orbiting.z
    kinetic = omega.dot(inertia.dot(omega)) / 2
    potential = 3 * n**2 / 2 * nadir.dot(inertia.dot(nadir))
    method = me.LagrangesMethod(sm.Matrix([kinetic - potential]), q)
    method.form_lagranges_equations()
    return method, q


def etkin_satellite3d():
    m_b, a_b, b_b, c_b, m_rod, b_rod, a, ell, c, n0 = sm.symbols("m_b a_b b_b c_b m_rod b_rod a ell c n0")
    q, inertial, orbiting, body = body_in_orbit(n0)
    alpha, beta = me.dynamicsymbols("alpha beta")
    q = q + [alpha, beta]
    omega = body.ang_vel_in(inertial)
    upper_axis = sm.sin(alpha) * body.x + sm.cos(alpha) * body.z
    lower_axis = -sm.sin(beta) * body.x - sm.cos(beta) * body.z
    upper_relative = a * body.z + ell * upper_axis
    lower_relative = -a * body.z + ell * lower_axis
    total_mass = m_b + 2 * m_rod
    centre = -(m_rod / total_mass) * (upper_relative + lower_relative)
    upper = centre + upper_relative
    lower = centre + lower_relative
    # Positions from the system's mass centre, which moves uniformly: velocities are their
    # derivatives in the inertial frame.
    velocity = {name: position.dt(inertial) for name, position in [("body", centre), ("upper", upper), ("lower", lower)]}
    upper_omega = omega + alpha.diff() * body.y
    lower_omega = omega + beta.diff() * body.y
    body_inertia = me.inertia(body, a_b, b_b, c_b)
    nadir = orbiting.z
    kinetic = (
        m_b / 2 * velocity["body"].dot(velocity["body"])
        + m_rod / 2 * (velocity["upper"].dot(velocity["upper"]) + velocity["lower"].dot(velocity["lower"]))
        + omega.dot(body_inertia.dot(omega)) / 2
        + b_rod / 2 * (upper_omega.dot(upper_omega) - upper_axis.dot(upper_omega) ** 2)
        + b_rod / 2 * (lower_omega.dot(lower_omega) - lower_axis.dot(lower_omega) ** 2)
    )
    potential = n0**2 / 2 * (
        m_b * (centre.dot(centre) - 3 * nadir.dot(centre) ** 2)
        + m_rod * (upper.dot(upper) - 3 * nadir.dot(upper) ** 2)
        + m_rod * (lower.dot(lower) - 3 * nadir.dot(lower) ** 2)
    ) + 3 * n0**2 / 2 * (
        nadir.dot(body_inertia.dot(nadir)) - b_rod * nadir.dot(upper_axis) ** 2 - b_rod * nadir.dot(lower_axis) ** 2
    )
    # Hinge friction, −c α̇ on a rod and its reaction on the body, as generalized forces.
    upper_rod = body.orientnew("U", "Axis", [alpha, body.y])
    lower_rod = body.orientnew("L", "Axis", [beta, body.y])
    forces = [
        (upper_rod, -c * alpha.diff() * body.y),
        (lower_rod, -c * beta.diff() * body.y),
        (body, c * (alpha.diff() + beta.diff()) * body.y),
    ]
    method = me.LagrangesMethod(sm.Matrix([kinetic - potential]), q, forcelist=forces, frame=inertial)
    method.form_lagranges_equations()
    return method, q


def linearize(method, q):
    rates = [angle.diff() for angle in q]
    point = {**{angle: 0 for angle in q}, **{rate: 0 for rate in rates}, **{rate.diff(): 0 for rate in rates}}
    return method.linearize(q_ind=q, qd_ind=rates, op_point=point, A_and_B=True, simplify=False)


def main():
    _, results, _ = arguments()
    for name, derive in [("gravity_gradient_attitude", gravity_gradient_attitude), ("etkin_satellite3d", etkin_satellite3d)]:
        (method, q), seconds = timed(derive)
        results.put(f"{name}.derive_s", seconds)
        count, seconds = timed(lambda: operations([method.mass_matrix, method.forcing]))
        results.put(f"{name}.emit_s", seconds)
        results.put(f"{name}.ops_after_cse", count)
        _, seconds = timed(lambda: linearize(method, q))
        results.put(f"{name}.linearize_s", seconds)
    results.put("peak_mib", peak_mib())


if __name__ == "__main__":
    main()
