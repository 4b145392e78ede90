"""Tables the studies write: Markdown next to CSV (no optional pandas dependency)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

__all__ = [
    "as_verdict",
    "DOES_NOT_HOLD",
    "HOLDS",
    "UNDECIDED",
    "count_verdicts",
    "header",
    "markdown_table",
    "ratio",
    "tie_or",
    "verdict",
    "write_table",
]

# The one vocabulary every report uses for a paper's claim.
HOLDS = "holds"
DOES_NOT_HOLD = "does not hold"
UNDECIDED = "undecided"


def verdict(holds: bool | None, reason: str = "") -> str:
    """The report's word for a claim: ``holds`` / ``does not hold`` / ``undecided``.

    ``holds=None`` means the numbers cannot decide the claim (a margin below the numerical
    error, an unconverged run, a tie); give the reason, which is appended in parentheses.
    """
    word = UNDECIDED if holds is None else (HOLDS if holds else DOES_NOT_HOLD)
    return f"{word} ({reason})" if reason else word


def as_verdict(value: object, reason: str = "") -> str:
    """A claim's value as a report word: a bool through :func:`verdict`, ``None`` (or NaN) as
    undecided with ``reason`` (default: a tie), a string (already a verdict) unchanged."""
    if isinstance(value, str):
        return value
    if value is None or (isinstance(value, float) and np.isnan(value)):
        return verdict(None, reason or "a tie")
    return verdict(bool(value), reason)


def count_verdicts(markdown: str) -> dict[str, int]:
    """How many verdicts a Markdown report gives, per word (``holds``, ``does not hold``,
    ``undecided``): table cells that are a verdict (optionally followed by its reason in
    parentheses), and list items that start with one (``- holds: the claim``)."""
    counts = {HOLDS: 0, DOES_NOT_HOLD: 0, UNDECIDED: 0}
    for line in markdown.splitlines():
        text = line.strip()
        if text.startswith("|"):
            for cell in text.strip("|").split("|"):
                word = cell.strip().split(" (", 1)[0]
                if word in counts:
                    counts[word] += 1
        elif text.startswith(("- ", "* ")):
            item = text[2:]
            for word in counts:
                if item.startswith((f"{word}:", f"{word} (")):
                    counts[word] += 1
                    break
    return counts


def ratio(ours: float, paper: float) -> float:
    """``ours / paper``, NaN when the paper's value is zero or missing."""
    return ours / paper if paper not in (0.0,) and np.isfinite(paper) else float("nan")


def tie_or(smaller: float, larger: float, tolerance: float = 0.01) -> bool | None:
    """Whether ``smaller < larger`` with ties called ties: ``None`` when the two differ by
    less than ``tolerance`` relative to the larger magnitude (a ratio of 0.9997 is a tie, not
    a win), else ``smaller < larger``."""
    scale = max(abs(smaller), abs(larger))
    if scale == 0.0 or abs(larger - smaller) < tolerance * scale:
        return None
    return bool(smaller < larger)


#: Column-name suffixes of the studies' tables and the unit each stands for.
_UNIT_SUFFIXES = (
    ("_rad2_s2", "rad^2/s^2"),
    ("_rad2", "rad^2"),
    ("_mm_s", "mm/s"),
    ("_deg", "deg"),
    ("_nm", "N m"),
    ("_cm", "cm"),
    ("_hz", "Hz"),
    ("_ms", "ms"),
    ("_us", "us"),
    ("_rad", "rad"),
    ("_n", "N"),
    ("_j", "J"),
    ("_w", "W"),
    ("_s", "s"),
)


def header(column: object) -> str:
    """A table header for a column name: ``rms_knee_deg`` -> ``rms knee [deg]``. Names with a
    space or a bracket are taken as already written for reading and left alone."""
    name = str(column)
    if " " in name or "[" in name:
        return name
    unit = ""
    for suffix, u in _UNIT_SUFFIXES:
        if name.endswith(suffix) and len(name) > len(suffix):
            name, unit = name[: -len(suffix)], f" [{u}]"
            break
    return name.replace("_", " ") + unit


def markdown_table(df: pd.DataFrame, floatfmt: str = ".4g", index: bool = False) -> str:
    """A Markdown table of ``df``: headers through :func:`header` (units in brackets), floats
    formatted with ``floatfmt``, booleans as yes / no (facts; a paper's claim gets
    :func:`verdict`), complex numbers as ``a + bj``. ``index=True`` makes the index the first
    column."""
    if index:
        df = df.reset_index()
    cols = list(df.columns)
    lines = ["| " + " | ".join(header(c) for c in cols) + " |", "|" + "---|" * len(cols)]
    for row in df.itertuples(index=False):
        cells = []
        for v in row:
            if isinstance(v, (bool, np.bool_)):
                cells.append("yes" if v else "no")
            elif isinstance(v, (float, np.floating)):
                cells.append(format(float(v), floatfmt))
            elif isinstance(v, complex | np.complexfloating):
                cells.append(f"{v.real:.3f} {'+' if v.imag >= 0 else '-'} {abs(v.imag):.2f}j")
            else:
                cells.append(str(v))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def write_table(df: pd.DataFrame, path: Path, floatfmt: str = ".4g") -> list[Path]:
    """Write ``df`` as ``path.csv`` and ``path.md``; returns both paths."""
    csv, md = path.with_suffix(".csv"), path.with_suffix(".md")
    df.to_csv(csv, index=False)
    md.write_text(markdown_table(df, floatfmt))
    return [csv, md]
