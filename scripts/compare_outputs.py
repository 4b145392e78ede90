#!/usr/bin/env python3
"""Compare two `./scripts/reproduce` output folders table by table.

    python scripts/compare_outputs.py BEFORE_OUT AFTER_OUT [--rtol 1e-12]

Every CSV file present in both folders is read; numeric cells must agree to ``rtol``
(relative to the larger magnitude, absolute below 1) and every other cell must be equal.
Columns that measure the machine rather than the model (wall times, throughput) are left
out. Exit status 0 when every compared table agrees, 1 otherwise; a file in only one folder
is listed and counts as a difference.

Used to show that a restructuring leaves the reproduced numbers unchanged.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import pandas as pd

#: Column-name fragments of machine measurements (they change from run to run).
MACHINE_COLUMNS = ("_us_", "_us", "micros", "seconds", "wall", "time_s", "per_s", "throughput", "elapsed")


def _is_machine_column(name: str) -> bool:
    lowered = str(name).lower()
    return any(fragment in lowered for fragment in MACHINE_COLUMNS)


def _differs(a: object, b: object, rtol: float) -> float | None:
    """The relative difference of two cells if they disagree, else ``None``."""
    try:
        x, y = float(a), float(b)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        return None if str(a) == str(b) else math.inf
    if math.isnan(x) and math.isnan(y):
        return None
    if x == y:
        return None
    scale = max(1.0, abs(x), abs(y))
    rel = abs(x - y) / scale
    return rel if rel > rtol or math.isnan(rel) else None


def compare_tables(before: Path, after: Path, rtol: float) -> list[str]:
    """Differences between two CSV files, one line each."""
    a, b = pd.read_csv(before), pd.read_csv(after)
    problems: list[str] = []
    if list(a.columns) != list(b.columns):
        return [f"columns differ: {list(a.columns)} vs {list(b.columns)}"]
    if a.shape != b.shape:
        return [f"shape differs: {a.shape} vs {b.shape}"]
    for column in a.columns:
        if _is_machine_column(column):
            continue
        for row, (x, y) in enumerate(zip(a[column], b[column], strict=True)):
            rel = _differs(x, y, rtol)
            if rel is not None:
                problems.append(f"row {row}, column {column!r}: {x!r} vs {y!r} (rel {rel:.2e})")
    return problems


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("before", type=Path)
    parser.add_argument("after", type=Path)
    parser.add_argument("--rtol", type=float, default=1e-12)
    args = parser.parse_args(argv)
    before = {p.relative_to(args.before) for p in args.before.rglob("*.csv")}
    after = {p.relative_to(args.after) for p in args.after.rglob("*.csv")}
    failed = 0
    for missing in sorted(before ^ after):
        side = "before" if missing in before else "after"
        print(f"ONLY {side}: {missing}")
        failed += 1
    cells = 0
    for name in sorted(before & after):
        problems = compare_tables(args.before / name, args.after / name, args.rtol)
        cells += pd.read_csv(args.before / name).size
        if problems:
            failed += 1
            print(f"DIFFERS {name}: {len(problems)} cells")
            for line in problems[:5]:
                print(f"    {line}")
        else:
            print(f"same    {name}")
    print(
        f"{len(before & after)} tables ({cells} cells) compared at rtol {args.rtol:g}: "
        f"{failed} differ or are missing"
    )
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
