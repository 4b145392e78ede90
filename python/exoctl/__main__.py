"""Command line: ``python -m exoctl reproduce --out out`` (or the ``exoctl`` script)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="exoctl", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    for name, help_text in (
        ("reproduce", "run every paper study"),
        ("paper000", "paper 000: FES + motor sit-to-stand, MPC allocation, NN-ILC, Figs. 1-4"),
        ("paper001", "paper 001: SEA leg, five controllers, Tables 5-7, stability"),
        ("paper002", "paper 002: arm tracking M1/M2/M3 (Figs. 5-10), HRI C1/C2/C3 (Tables I-IV)"),
        ("tune", "paper 001: re-tune the five controllers with the PSO (long at full budget)"),
        ("convergence", "paper 001: MSEp against dt per law, condition, realisation (long)"),
    ):
        p = sub.add_parser(name, help=help_text)
        p.add_argument("--out", type=Path, default=Path("out"), help="output folder")
        p.add_argument("--no-progress", action="store_true", help="hide progress bars")
        if name == "tune":
            p.add_argument("--particles", type=int, default=150)
            p.add_argument("--iterations", type=int, default=50)
            p.add_argument("--cycles", type=int, default=4)
            p.add_argument("--seed", type=int, default=42)
            p.add_argument("--controllers", nargs="*", default=None)
    args = parser.parse_args(argv)

    if args.command == "convergence":
        from exoctl.studies import paper001_convergence

        study = paper001_convergence.run_convergence(args.out)
        print((args.out / "paper001" / "convergence.md").read_text())
        _list(study.files)
        return 0

    if args.command == "tune":
        from exoctl.studies import paper001_tuning

        paper001_tuning.run_tuning(
            args.out,
            controllers=args.controllers,
            particles=args.particles,
            iterations=args.iterations,
            cycles=args.cycles,
            seed=args.seed,
            progress=not args.no_progress,
        )
        print((args.out / "paper001" / "tuning.md").read_text())
        return 0

    progress = not args.no_progress
    files = []
    if args.command in ("reproduce", "paper000"):
        from exoctl.studies import paper000, paper000_ilc

        study000 = paper000.run_study(args.out, progress=progress)
        print((args.out / "paper000" / "REPORT.md").read_text())
        ilc = paper000_ilc.run_study(args.out, progress=progress)
        print((args.out / "paper000" / "ILC_REPORT.md").read_text())
        files += study000.files + ilc.files
        if args.command == "paper000":
            _list(files)
            return 0

    if args.command in ("reproduce", "paper002"):
        from exoctl.studies import paper002, paper002_hri

        paper002.run_study(args.out, quick=False, progress=progress)
        print((args.out / "paper002" / "REPORT.md").read_text())
        files += sorted((args.out / "paper002").glob("*"))
        paper002_hri.run_study(args.out, quick=False, progress=progress)
        print((args.out / "paper002" / "hri" / "REPORT.md").read_text())
        files += sorted((args.out / "paper002" / "hri").glob("*"))
        if args.command == "paper002":
            _list(files)
            return 0

    from exoctl.studies import paper001, paper001_tables

    pd_gravity = paper001.run_pd_gravity(args.out, progress=progress)
    tables = paper001_tables.run_tables(args.out, progress=progress)
    print((args.out / "paper001" / "REPORT.md").read_text())
    print((args.out / "paper001" / "TABLES_REPORT.md").read_text())
    _list([*files, *pd_gravity.files, *tables.files])
    return 0


def _list(files: list[Path]) -> None:
    print("files:")
    for f in files:
        print(f"  {f}")


if __name__ == "__main__":
    sys.exit(main())
