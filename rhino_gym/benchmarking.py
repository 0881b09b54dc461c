"""What every benchmark script does at the end: write its figures to JSON and say where."""
from __future__ import annotations

import json
from pathlib import Path


def write_results(result: dict, out: Path) -> dict:
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(result, indent=2) + "\n")
    print(f"results written to {out}")
    return result
