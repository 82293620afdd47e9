"""Reads Parquet files with pyarrow and writes what it finds as JSON.

usage: pyarrow_check.py OUT.json FILE.parquet ...

Writes {FILE: {"columns": [...], "types": [...], "rows": N, "metadata": {...},
"first": {column: value}, "last": {column: value}}} for each file.
"""

import json
import sys

import pyarrow.parquet as pq

report = {}
for path in sys.argv[2:]:
    table = pq.read_table(path)
    metadata = {key.decode(): value.decode() for key, value in (table.schema.metadata or {}).items()}
    rows = table.to_pylist()
    report[path] = {
        "columns": table.column_names,
        "types": [str(field.type) for field in table.schema],
        "rows": table.num_rows,
        "metadata": metadata,
        "first": rows[0] if rows else None,
        "last": rows[-1] if rows else None,
    }
with open(sys.argv[1], "w") as file:
    json.dump(report, file)
