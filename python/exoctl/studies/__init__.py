"""The papers' studies: each runs its experiments and writes tables, figures and a report.

``python -m exoctl reproduce`` runs them all; each module's docstring lists what it writes.
"""

from __future__ import annotations

__all__ = [
    "paper000",
    "paper000_ilc",
    "paper001",
    "paper001_convergence",
    "paper001_tables",
    "paper001_tuning",
    "paper002",
    "paper002_hri",
]
