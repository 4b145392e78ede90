"""Reference data transcribed from the papers (see README.md in this folder)."""

from __future__ import annotations

from importlib import resources
from pathlib import Path

import pandas as pd

__all__ = [
    "PAPER001_TABLES",
    "PAPER002_HRI_TABLES",
    "knee_exo_urdf",
    "paper001_table",
    "paper002_hri_table",
]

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
    df = _read(PAPER001_TABLES, name)
    if "jerk_index_mantissa" in df.columns:
        df["jerk_index"] = df["jerk_index_mantissa"] * 10.0 ** df["jerk_index_exp_magnitude"]
    return df


PAPER002_HRI_TABLES = {
    "table1": "hri_table1_position_error_cm.csv",
    "table2": "hri_table2_interaction_force_n.csv",
    "table3_4": "hri_table3_4_per_subject.csv",
}


def paper002_hri_table(name: str) -> pd.DataFrame:
    """One of paper 002's interaction tables: ``table1`` (position error, cm), ``table2``
    (interaction force, N), ``table3_4`` (average norms per subject)."""
    return _read(PAPER002_HRI_TABLES, name)


def _read(tables: dict[str, str], name: str) -> pd.DataFrame:
    try:
        filename = tables[name]
    except KeyError:
        known = ", ".join(tables)
        raise ValueError(f"name: unknown table {name!r}; known: {known}") from None
    with resources.files(__package__).joinpath(filename).open("r") as fh:
        return pd.read_csv(fh)


def knee_exo_urdf() -> Path:
    """The path of the one-joint knee exoskeleton URDF shipped with exoctl (``knee_exo.urdf``:
    thigh cuff as the base, the ``knee`` joint, the shank with a foot plate fixed at the
    ankle; human shank and foot included). ``exoctl.SerialArm.from_urdf(knee_exo_urdf(),
    base="thigh_cuff", tip="foot")`` reads it."""
    return Path(str(resources.files(__package__).joinpath("knee_exo.urdf")))
