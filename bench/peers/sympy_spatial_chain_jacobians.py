"""Like for like with `cargo xtask generate`'s derivation and emission (without its
linearisation and analysis): SymPy's M and f of the spatial chain, as `sympy_spatial_chain.py`
derives them and with their `cse`, then the Jacobians of the residual `M q̈ − f` in q and q̇,
which `generate` emits too, and their `cse`."""

import sympy as sm
import sympy.physics.mechanics as me

from common import arguments, peak_mib, timed
from sympy_spatial_chain import derived_and_shared, operations

n, results, _ = arguments()
mass, forcing, q = derived_and_shared(n, results)


def jacobians():
    accelerations = sm.Matrix(sm.symbols(f"qdd0:{len(q)}"))
    residual = mass * accelerations - forcing
    rates = [coordinate.diff(me.dynamicsymbols._t) for coordinate in q]
    return residual.jacobian(q), residual.jacobian(rates)


(by_coordinates, by_rates), seconds = timed(jacobians)
results.put("jacobians_derive_s", seconds)
shared, seconds = timed(lambda: sm.cse([mass, forcing, by_coordinates, by_rates]))
results.put("jacobians_emit_s", seconds)
results.put("jacobians_ops", operations(shared))
results.put("peak_mib", peak_mib())
