"""Shared by the peers of `cargo xtask bench`: the same n-link pendulum chain as
`lagrange_syntax::families::pendulum_chain` (point masses m_i on massless links l_i, absolute
angles q_i from the downward vertical, gravity g, viscous damping c_i on the relative joint
rates through a Rayleigh function), and the results file, written line by line as each step
finishes so that a run stopped at its time bound still reports the steps it finished."""

import sys
import time


class Results:
    """`key value` lines, flushed as they come."""

    def __init__(self, path):
        self.file = open(path, "w", encoding="utf-8")

    def put(self, key, value):
        self.file.write(f"{key} {value}\n")
        self.file.flush()

    def note(self, text):
        self.put("note", text)


def arguments():
    """(n, results, scratch directory) from the command line."""
    n = int(sys.argv[1])
    return n, Results(sys.argv[2]), sys.argv[3] if len(sys.argv) > 3 else "."


def timed(function):
    started = time.perf_counter()
    value = function()
    return value, time.perf_counter() - started


def peak_mib():
    """This process's peak resident memory (VmHWM), MiB."""
    with open("/proc/self/status", encoding="utf-8") as status:
        for line in status:
            if line.startswith("VmHWM:"):
                return float(line.split()[1]) / 1024.0
    return float("nan")
