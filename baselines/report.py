"""The baselines' results table and learning-curve plots, from baselines/results/*/seed*.json.

    python baselines/report.py

One row per (env, algorithm): the budget, the wall time a seed took, the success rate on
the fresh evaluation seeds and the mean return, each as mean +- standard deviation across
the training seeds. The table goes into baselines/README.md between the markers
`<!-- results:start -->` and `<!-- results:end -->`; each RhinoGym env gets a plot of
success rate against steps (mean and range over seeds), its panda-gym peer on the same axes,
in baselines/results/<env>.png.
"""
from __future__ import annotations

import json
from collections import defaultdict
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
RESULTS = HERE / "results"
README = HERE / "README.md"
START, END = "<!-- results:start -->", "<!-- results:end -->"


def collect(results: Path = RESULTS) -> dict[tuple[str, str], list[dict]]:
    """Every run's record, grouped by (env, algorithm), seeds in order."""
    groups: dict[tuple[str, str], list[dict]] = defaultdict(list)
    for path in sorted(results.glob("*/seed*.json")):
        try:
            record = json.loads(path.read_text())
        except json.JSONDecodeError:
            continue
        if "env" in record and "algo" in record:
            groups[(record["env"], record["algo"])].append(record)
    for records in groups.values():
        records.sort(key=lambda r: r["seed"])
    return dict(groups)


def order(groups: dict) -> list[tuple[str, str]]:
    """RhinoGym rows first (by env), each followed by its peer's with the same algorithm."""
    peers = {(r[0]["env"], r[0]["algo"]): r[0].get("peer_of") for r in groups.values()}
    ours = sorted(k for k, p in peers.items() if not p)
    rows = []
    for key in ours:
        rows.append(key)
        rows += sorted(k for k, p in peers.items() if p == key[0] and k[1] == key[1])
    rows += [k for k in sorted(groups) if k not in rows]
    return rows


def _duration(seconds: float) -> str:
    if seconds < 120:
        return f"{seconds:.0f} s"
    if seconds < 7200:
        return f"{seconds / 60:.0f} min"
    return f"{seconds / 3600:.1f} h"


def _pm(values: list[float], digits: int, percent: bool = False) -> str:
    a = np.array(values, dtype=float)
    if percent:
        return f"{a.mean():.0%} ± {a.std():.0%}"
    return f"{a.mean():.{digits}f} ± {a.std():.{digits}f}"


def table(groups: dict) -> str:
    """The results as a Markdown table."""
    lines = ["| env | algorithm | steps | wall time a seed | success (fresh seeds) | return | "
             "seeds | curve |", "|---|---|---|---|---|---|---|---|"]
    for key in order(groups):
        records = groups[key]
        env, algo = key
        evaluations = [r.get("evaluation") or {} for r in records]
        episodes = sorted({e.get("episodes", 0) for e in evaluations})
        steps = sorted({r["asked_timesteps"] for r in records})
        peer = records[0].get("peer_of")
        plot = plot_name(peer or env)
        lines.append(
            f"| `{env}`{' (peer)' if peer else ''} | {algo.upper()} | "
            f"{'/'.join(f'{s:,}' for s in steps)} | "
            f"{_duration(float(np.mean([r['wall_seconds'] for r in records])))} | "
            f"{_pm([e.get('success_rate', 0.0) for e in evaluations], 0, True)} "
            f"({'/'.join(map(str, episodes))} episodes) | "
            f"{_pm([e.get('mean_return', 0.0) for e in evaluations], 2)} | "
            f"{len(records)} | [plot](results/{plot}) |")
    if len(lines) == 2:
        lines.append("| (no results yet: run `python baselines/run.py --jobs 2`) |  |  |  |  |  "
                     "|  |  |")
    return "\n".join(lines)


def plot_name(env_id: str) -> str:
    return env_id.split("/")[-1].lower() + ".png"


def _band(records: list[dict], key: str = "success_rate"):
    """Steps, and the mean, min and max over seeds of `key` on a common grid."""
    curves = [r["curve"] for r in records if r.get("curve")]
    grid = np.unique(np.concatenate([[p["timesteps"] for p in c] for c in curves]))
    values = np.array([np.interp(grid, [p["timesteps"] for p in c], [p[key] for p in c])
                       for c in curves])
    return grid, values.mean(axis=0), values.min(axis=0), values.max(axis=0)


def plots(groups: dict, results: Path = RESULTS) -> list[Path]:
    """One PNG a RhinoGym env: success rate against steps, each algorithm and its peer."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    by_env: dict[str, list[tuple[str, str]]] = defaultdict(list)
    for key, records in groups.items():
        by_env[records[0].get("peer_of") or key[0]].append(key)
    written = []
    for env, keys in sorted(by_env.items()):
        fig, ax = plt.subplots(figsize=(6.4, 4), dpi=110)
        for key in sorted(keys, key=lambda k: (groups[k][0].get("peer_of") is not None, k)):
            records = [r for r in groups[key] if r.get("curve")]
            if not records:
                continue
            steps, mean, low, high = _band(records)
            label = f"{key[0]} {key[1].upper()} ({len(records)} seeds)"
            line, = ax.plot(steps, mean, label=label,
                            linestyle="--" if records[0].get("peer_of") else "-")
            ax.fill_between(steps, low, high, color=line.get_color(), alpha=0.2)
        ax.set_xlabel("training steps")
        ax.set_ylabel("success rate (fixed evaluation seeds)")
        ax.set_ylim(-0.03, 1.03)
        ax.set_title(f"{env}: mean and range over seeds")
        ax.legend(loc="best", fontsize=8)
        fig.tight_layout()
        path = results / plot_name(env)
        fig.savefig(path)
        plt.close(fig)
        written.append(path)
    return written


def write_report(results: Path = RESULTS, readme: Path = README) -> str:
    """Rebuild the table in the README (between the markers) and the plots; the table."""
    groups = collect(results)
    text = table(groups)
    if groups:
        for path in plots(groups, results):
            print(f"plot written to {path}")
    old = readme.read_text() if readme.is_file() else ""
    block = f"{START}\n{text}\n{END}"
    if START in old and END in old:
        head, rest = old.split(START, 1)
        new = head + block + rest.split(END, 1)[1]
    else:
        new = old.rstrip() + "\n\n" + block + "\n"
    readme.write_text(new)
    print(f"results table written to {readme}")
    return text


if __name__ == "__main__":
    print(write_report())
