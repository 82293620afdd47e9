"""CasADi SX on the n-link chain: (M, f) by algorithmic differentiation of T, V, D on an
expression graph (no simplification), A by a Jacobian of the right-hand side, and the
right-hand side x' = (q', M⁻¹ f) generated as C, compiled with gcc -O3 and timed through a small
C harness (median ns per call, the state varied every call)."""

import os
import subprocess
import time

import casadi as ca

from common import arguments, peak_mib, timed

n, results, scratch = arguments()

q = ca.SX.sym("q", n)
qd = ca.SX.sym("qd", n)
g = ca.SX.sym("g")
m = ca.SX.sym("m", n)
l = ca.SX.sym("l", n)
c = ca.SX.sym("c", n)
parameters = ca.vertcat(g, m, l, c)


def derive():
    x = y = xd = yd = 0
    kinetic = potential = dissipation = 0
    for i in range(n):
        x += l[i] * ca.sin(q[i])
        y -= l[i] * ca.cos(q[i])
        xd += l[i] * ca.cos(q[i]) * qd[i]
        yd += l[i] * ca.sin(q[i]) * qd[i]
        kinetic += m[i] * (xd**2 + yd**2) / 2
        potential += m[i] * g * y
        relative = qd[i] - (qd[i - 1] if i > 0 else 0)
        dissipation += c[i] * relative**2 / 2
    momenta = ca.gradient(kinetic, qd)
    mass = ca.jacobian(momenta, qd)
    forcing = ca.gradient(kinetic, q) - ca.gradient(potential, q) - ca.gradient(dissipation, qd) - ca.mtimes(ca.jacobian(momenta, q), qd)
    return mass, forcing


(mass, forcing), seconds = timed(derive)
results.put("derive_s", seconds)
state = ca.vertcat(q, qd)
rhs = ca.vertcat(qd, ca.solve(mass, forcing))


def linearize():
    a = ca.jacobian(rhs, state)
    function = ca.Function("a", [state, parameters], [ca.substitute(a, state, ca.DM.zeros(2 * n))])
    return function


_, seconds = timed(linearize)
results.put("linearize_s", seconds)
mass_and_forcing = ca.Function("mf", [state, parameters], [mass, forcing])
results.put("ops_after_cse", mass_and_forcing.n_instructions())
results.put("peak_mib", peak_mib())

# C code of the right-hand side, compiled and timed.
function = ca.Function("rhs", [state, parameters], [rhs])
os.makedirs(scratch, exist_ok=True)
started = time.perf_counter()
source = os.path.join(scratch, f"casadi_rhs{n}.c")
generator = ca.CodeGenerator(f"casadi_rhs{n}.c", {"with_header": False})
generator.add(function)
generator.generate(scratch + os.sep)
results.put("emit_s", time.perf_counter() - started)
harness = os.path.join(scratch, f"casadi_harness{n}.c")
with open(harness, "w", encoding="utf-8") as out:
    out.write(f"""
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
typedef double casadi_real;
typedef long long int casadi_int;
int rhs(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
int rhs_work(casadi_int* sz_arg, casadi_int* sz_res, casadi_int* sz_iw, casadi_int* sz_w);
static int compare(const void* a, const void* b) {{ double x = *(const double*)a, y = *(const double*)b; return (x > y) - (x < y); }}
int main(void) {{
    casadi_int sz_arg, sz_res, sz_iw, sz_w;
    rhs_work(&sz_arg, &sz_res, &sz_iw, &sz_w);
    casadi_int* iw = malloc(sizeof(casadi_int) * (sz_iw + 1));
    casadi_real* w = malloc(sizeof(casadi_real) * (sz_w + 1));
    double state[{2 * n}], parameters[{3 * n + 1}], out[{2 * n}];
    for (int i = 0; i < {2 * n}; i++) state[i] = 0.1 + 0.01 * i;
    parameters[0] = 9.81;
    for (int i = 0; i < {n}; i++) {{ parameters[1 + i] = 1.0 + 0.1 * (i + 1); parameters[1 + {n} + i] = 0.5 + 0.05 * (i + 1); parameters[1 + {2 * n} + i] = 0.01 * (i + 1); }}
    const casadi_real* arg[2] = {{state, parameters}};
    casadi_real* res[1] = {{out}};
    unsigned long long seed = 0x2545f4914f6cdd1dULL;
    long calls = 2000000 / ({n} * {n}); if (calls < 2000) calls = 2000;
    double batches[31], checksum = 0.0;
    for (int b = 0; b < 31; b++) {{
        struct timespec start, stop;
        clock_gettime(CLOCK_MONOTONIC, &start);
        for (long k = 0; k < calls; k++) {{
            seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
            state[(seed >> 33) % {2 * n}] = (double)(seed >> 11) / (double)(1ULL << 53) - 0.5;
            rhs(arg, res, iw, w, 0);
            checksum += out[{2 * n - 1}];
        }}
        clock_gettime(CLOCK_MONOTONIC, &stop);
        batches[b] = ((stop.tv_sec - start.tv_sec) * 1e9 + (stop.tv_nsec - start.tv_nsec)) / calls;
    }}
    qsort(batches, 31, sizeof(double), compare);
    printf("%f %f\\n", batches[15], checksum);
    return 0;
}}
""")
binary = os.path.join(scratch, f"casadi_harness{n}")
started = time.perf_counter()
subprocess.run(["gcc", "-O3", "-o", binary, source, harness, "-lm"], check=True)
results.put("compile_s", time.perf_counter() - started)
output = subprocess.run([binary], check=True, capture_output=True, text=True).stdout
results.put("rhs_ns", float(output.split()[0]))
