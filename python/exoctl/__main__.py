"""Command line: ``python -m exoctl reproduce --out out`` (or the ``exoctl`` script).

Each command runs studies and writes tables, figures and Markdown reports under ``--out``.
The terminal gets progress and a short summary (what was written where, how many of the
papers' claims hold); the full text stays in the report files.
"""

from __future__ import annotations

import argparse
import sys
import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

#: ``--quick``: sit-to-stand trials (paper 000), NN-ILC iterations (the report needs 10: the
#: paper's reduction "by iteration 10"), PD+G gait cycles and the length of each paper-001
#: table run (s). The files are all written; the numbers are not the study's.
QUICK_TRIALS = 2
QUICK_ILC_ITERATIONS = 10
QUICK_CYCLES = 2
QUICK_DURATION = 0.2

DESCRIPTION = (
    "Reproduce the studies of exoctl's three papers (tables, figures and reports under --out)."
)
EPILOG = (
    "Examples: 'python -m exoctl reproduce' (everything, a few minutes), "
    "'python -m exoctl paper001 --out results', 'python -m exoctl tune --particles 20 "
    "--iterations 10' (a small PSO budget). 'python -m exoctl COMMAND --help' lists a "
    "command's options."
)


@dataclass(frozen=True)
class _Stage:
    """One step of a command: a label and a function of (out, progress, quick) -> files."""

    label: str
    run: Callable[[Path, bool, bool], list[Path]]
    #: The reports this step writes (relative to out), summarised at the end.
    reports: tuple[str, ...]


def _paper000(out: Path, progress: bool, quick: bool) -> list[Path]:
    from exoctl.studies import paper000

    if quick:
        study = paper000.run_study(
            out, trials=QUICK_TRIALS, rest=5.0, quick=True, progress=progress
        )
    else:
        study = paper000.run_study(out, progress=progress)
    return list(study.files)


def _paper000_ilc(out: Path, progress: bool, quick: bool) -> list[Path]:
    from exoctl.studies import paper000_ilc

    if quick:
        study = paper000_ilc.run_study(
            out, iterations=QUICK_ILC_ITERATIONS, quick=True, progress=progress
        )
    else:
        study = paper000_ilc.run_study(out, progress=progress)
    return list(study.files)


def _paper002(out: Path, progress: bool, quick: bool) -> list[Path]:
    from exoctl.studies import paper002

    paper002.run_study(out, quick=quick, progress=progress)
    return sorted(p for p in (out / "paper002").glob("*") if p.is_file())


def _paper002_hri(out: Path, progress: bool, quick: bool) -> list[Path]:
    from exoctl.studies import paper002_hri

    paper002_hri.run_study(out, quick=quick, progress=progress)
    return sorted((out / "paper002" / "hri").glob("*"))


def _paper001(out: Path, progress: bool, quick: bool) -> list[Path]:
    from exoctl.studies import paper001

    cycles = {"cycles": QUICK_CYCLES} if quick else {}
    return list(paper001.run_pd_gravity(out, progress=progress, **cycles).files)


def _paper001_tables(out: Path, progress: bool, quick: bool) -> list[Path]:
    from exoctl.studies import paper001_tables

    duration = {"duration": QUICK_DURATION} if quick else {}
    return list(paper001_tables.run_tables(out, progress=progress, **duration).files)


STAGES: dict[str, list[_Stage]] = {
    "paper000": [
        _Stage(
            "paper 000, part 1: FES + motor sit-to-stand, MPC allocation",
            _paper000,
            ("paper000/REPORT.md",),
        ),
        _Stage(
            "paper 000, part 2: NN-ILC over repeated trials",
            _paper000_ilc,
            ("paper000/ILC_REPORT.md",),
        ),
    ],
    "paper002": [
        _Stage(
            "paper 002, section IV.A: arm tracking M1/M2/M3", _paper002, ("paper002/REPORT.md",)
        ),
        _Stage(
            "paper 002, section IV.B: interaction C1/C2/C3",
            _paper002_hri,
            ("paper002/hri/REPORT.md",),
        ),
    ],
    "paper001": [
        _Stage("paper 001: PD+G on the SEA leg, stability", _paper001, ("paper001/REPORT.md",)),
        _Stage(
            "paper 001: five controllers, Tables 5-7",
            _paper001_tables,
            ("paper001/TABLES_REPORT.md",),
        ),
    ],
}
STAGES["reproduce"] = [*STAGES["paper000"], *STAGES["paper002"], *STAGES["paper001"]]

HELP = {
    "reproduce": "run every paper study (papers 000, 002, 001; a few minutes)",
    "paper000": "paper 000: FES + motor sit-to-stand, MPC allocation, NN-ILC, Figs. 1-4",
    "paper001": "paper 001: SEA leg, five controllers, Tables 5-7, stability",
    "paper002": "paper 002: arm tracking M1/M2/M3 (Figs. 5-10), HRI C1/C2/C3 (Tables I-IV)",
    "tune": "paper 001: re-tune the five controllers with the PSO (minutes per controller "
    "at the paper's budget)",
    "convergence": "paper 001: MSEp against dt per law, condition and realisation (long)",
}


def _version() -> str:
    try:
        from exoctl import __version__
    except ImportError:  # the extension is not built: the installed metadata still knows
        from importlib.metadata import version

        return version("exoctl")
    return str(__version__)


def _parser() -> argparse.ArgumentParser:
    fmt = argparse.ArgumentDefaultsHelpFormatter
    parser = argparse.ArgumentParser(
        prog="exoctl", description=DESCRIPTION, epilog=EPILOG, formatter_class=fmt
    )
    parser.add_argument("--version", action="version", version=f"exoctl {_version()}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name, help_text in HELP.items():
        p = sub.add_parser(name, help=help_text, description=help_text, formatter_class=fmt)
        p.add_argument("--out", type=Path, default=Path("out"), help="output folder")
        p.add_argument("--no-progress", action="store_true", help="hide the progress bars (stderr)")
        if name not in ("tune", "convergence"):
            p.add_argument(
                "--quick",
                action="store_true",
                help="short settings (fewer trials and cycles, shorter runs) to check that every "
                "file is written; the numbers are not the study's",
            )
        if name == "tune":
            p.add_argument("--particles", type=int, default=150, help="PSO swarm size")
            p.add_argument("--iterations", type=int, default=50, help="PSO iterations")
            p.add_argument("--cycles", type=int, default=4, help="gait cycles per cost evaluation")
            p.add_argument("--seed", type=int, default=42, help="PSO seed")
            p.add_argument(
                "--controllers",
                nargs="*",
                default=argparse.SUPPRESS,
                metavar="NAME",
                help="controllers to tune (pd_gravity pid ct_smc ct_stsmc bs_stsmc); "
                "default: all five",
            )
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run a command; returns the exit status."""
    args = _parser().parse_args(argv)
    progress = not args.no_progress

    if args.command == "convergence":
        from exoctl.studies import paper001_convergence

        started = time.monotonic()
        study = paper001_convergence.run_convergence(args.out)
        print(
            f"convergence study done in {time.monotonic() - started:.0f} s: "
            f"{len(study.files)} files, the report is {args.out / 'paper001' / 'convergence.md'}"
        )
        return 0

    if args.command == "tune":
        from exoctl.studies import paper001_tuning

        started = time.monotonic()
        paper001_tuning.run_tuning(
            args.out,
            controllers=getattr(args, "controllers", None),
            particles=args.particles,
            iterations=args.iterations,
            cycles=args.cycles,
            seed=args.seed,
            progress=progress,
        )
        report = args.out / "paper001" / "tuning.md"
        print(f"tuning done in {time.monotonic() - started:.0f} s: the report is {report}")
        return 0

    stages = STAGES[args.command]
    files: list[Path] = []
    started = time.monotonic()
    from exoctl._validate import RunStatusWarning

    for i, stage in enumerate(stages, start=1):
        print(f"[{i}/{len(stages)}] {stage.label} ...", flush=True)
        t0 = time.monotonic()
        # The studies run failing cases on purpose (sweeps of initial errors, gains that are
        # unstable as published) and print each run's status in their reports: count the
        # warnings here instead of printing one line per failed run.
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", RunStatusWarning)
            files += stage.run(args.out, progress, getattr(args, "quick", False))
        failed = sum(issubclass(w.category, RunStatusWarning) for w in caught)
        for w in caught:
            if not issubclass(w.category, RunStatusWarning):
                warnings.showwarning(w.message, w.category, w.filename, w.lineno)
        note = f"; {failed} warnings of runs that did not complete (status in the reports)"
        note = note if failed else ""
        print(f"[{i}/{len(stages)}] done in {time.monotonic() - t0:.0f} s{note}", flush=True)
    print(_summary(args.out, stages, files, time.monotonic() - started))
    return 0


def _summary(out: Path, stages: list[_Stage], files: list[Path], seconds: float) -> str:
    """What was written where and how many claims hold, in a few lines."""
    from exoctl.studies._report import count_verdicts

    lines = [f"\nFinished in {seconds:.0f} s. Written under {out}/:"]
    folders: dict[Path, list[Path]] = {}
    for f in dict.fromkeys(files):  # unique, in order
        folders.setdefault(f.parent, []).append(f)
    for folder, fs in folders.items():
        kinds: dict[str, int] = {}
        for f in fs:
            kind = f.suffix.lstrip(".") or "other"
            kinds[kind] = kinds.get(kind, 0) + 1
        parts = ", ".join(f"{n} {k}" for k, n in sorted(kinds.items()))
        lines.append(f"  {folder}/: {len(fs)} files ({parts})")
    lines.append("The papers' claims (the reports give each with its numbers):")
    for stage in stages:
        for rel in stage.reports:
            path = out / rel
            if not path.exists():
                lines.append(f"  {path}: missing")
                continue
            lines.append(f"  {path}: {_describe(count_verdicts(path.read_text()))}")
    return "\n".join(lines)


def _describe(counts: dict[str, Any]) -> str:
    total = sum(counts.values())
    if total == 0:
        return "no verdicts (see the file)"
    plural = {"holds": "hold", "does not hold": "do not hold"}
    parts = [f"{n} {word if n == 1 else plural.get(word, word)}" for word, n in counts.items() if n]
    return f"{total} claim{'' if total == 1 else 's'}: " + ", ".join(parts)


if __name__ == "__main__":
    sys.exit(main())
