"""Tables the studies write: Markdown next to CSV (no optional pandas dependency)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

__all__ = ["HOLDS", "DOES_NOT_HOLD", "UNDECIDED", "markdown_table", "verdict", "write_table"]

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


def markdown_table(df: pd.DataFrame, floatfmt: str = ".4g") -> str:
    """A Markdown table of ``df`` (floats formatted with ``floatfmt``, complex as a +- bj)."""
    cols = list(df.columns)
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for _, row in df.iterrows():
        cells = []
        for c in cols:
            v = row[c]
            if isinstance(v, (float, np.floating)):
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
