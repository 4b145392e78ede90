"""Reference data transcribed from the papers (see README.md in this folder)."""

from __future__ import annotations

from importlib import resources

import pandas as pd

__all__ = ["paper001_table", "PAPER001_TABLES"]

PAPER001_TABLES = {
    "table2": "table2_sea_leg_params.csv",
    "table4": "table4_pso_gains.csv",
    "table5": "table5_ideal.csv",
    "table6": "table6_nonideal.csv",
    "table7": "table7_experimental.csv",
}


def paper001_table(name: str) -> pd.DataFrame:
    """One of paper 001's transcribed tables: ``table2``, ``table4``, ``table5``, ``table6``,
    ``table7``. For the metric tables a ``jerk_index`` column is added, reading the exponent
    as a positive power of ten (see README.md: the printed sign was lost)."""
    try:
        filename = PAPER001_TABLES[name]
    except KeyError:
        known = ", ".join(PAPER001_TABLES)
        raise ValueError(f"name: unknown table {name!r}; known: {known}") from None
    with resources.files(__package__).joinpath(filename).open("r") as fh:
        df = pd.read_csv(fh)
    if "jerk_index_mantissa" in df.columns:
        df["jerk_index"] = df["jerk_index_mantissa"] * 10.0 ** df["jerk_index_exp_magnitude"]
    return df
