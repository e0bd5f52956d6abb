"""The service's tables, read instead of spelled: the body of GET /api/schema (web/API_SHAPES.md),
from a running server when $GRANULAR_URL is set (with $GRANULAR_TOKEN if it needs one), else
from `granular schema --json` (the same function). Parameters with their sweep-file defaults,
statistics with units and meanings, run and campaign statuses, the sweep file's keys and example.
Standard library only."""
import functools
import json
import os
import subprocess
import urllib.request

import peers


@functools.lru_cache(maxsize=None)
def load():
    url = os.environ.get("GRANULAR_URL")
    if url:
        request = urllib.request.Request(url.rstrip("/") + "/api/schema")
        if os.environ.get("GRANULAR_TOKEN"):
            request.add_header("Authorization", "Bearer " + os.environ["GRANULAR_TOKEN"])
        with urllib.request.urlopen(request, timeout=30) as answer:
            return json.load(answer)
    out = subprocess.run([peers.GRANULAR, "schema", "--json"], capture_output=True, text=True, check=True)
    return json.loads(out.stdout)


def sweep_defaults():
    """{"system": {...}, "convergence": {...}, "measure": {...}}: what a sweep file's sections get
    for the keys it leaves out, in the file's own spelling (sweeps/sweep_file.hpp)."""
    return json.loads(json.dumps(load()["sweep_file"]["defaults"]))


def statuses(**flags):
    """The run status names whose flags (terminal, finished, measured, failure) have these values,
    in the table's order, e.g. statuses(measured=True)."""
    return tuple(row["name"] for row in load()["run_statuses"] if all(row[k] == v for k, v in flags.items()))


def statistic(key):
    """A statistic's row {key, unit, meaning, reducer, series, with_error}; KeyError for a key the table lacks."""
    for row in load()["statistics"]:
        if row["key"] == key:
            return row
    raise KeyError(key)
