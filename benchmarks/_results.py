"""What every benchmark script does at the end: write its figures to JSON and say where.

A helper of the scripts here, not of the library (it stays out of the wheel). A script run
as `python benchmarks/X.py` has this folder on sys.path, so `from _results import
write_results` finds it; the tests load a script the same way (conftest.module_of).
"""
from __future__ import annotations

import json
from pathlib import Path


def write_results(result: dict, out: Path) -> dict:
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(result, indent=2) + "\n")
    print(f"results written to {out}")
    return result
