"""Validates an FMU with FMPy and simulates it through Model Exchange and Co-Simulation.

usage: fmpy_check.py MODEL.fmu STOP_TIME INTERVAL TOLERANCE OUT.json [NAME=VALUE ...]

Writes {"problems": [...], "names": [...], "model_exchange": [[t, ...], ...],
"co_simulation": [[t, ...], ...]} with the FMU's outputs (in the model description's order)
at every output interval, the NAME=VALUE start values applied to both runs.
"""

import json
import sys

import fmpy
from fmpy.validation import validate_fmu

path, stop, interval, tolerance, out = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4]), sys.argv[5]
start_values = {name: float(value) for name, value in (item.split("=", 1) for item in sys.argv[6:])}
description = fmpy.read_model_description(path)
outputs = [variable.name for variable in description.modelVariables if variable.causality == "output"]
report = {"problems": validate_fmu(path), "names": outputs}
for key, kind in [("model_exchange", "ModelExchange"), ("co_simulation", "CoSimulation")]:
    result = fmpy.simulate_fmu(
        path,
        fmi_type=kind,
        stop_time=stop,
        output_interval=interval,
        relative_tolerance=tolerance,
        start_values=start_values,
        output=outputs,
    )
    report[key] = [[float(row[0])] + [float(row[name]) for name in outputs] for row in result]
with open(out, "w") as file:
    json.dump(report, file)
