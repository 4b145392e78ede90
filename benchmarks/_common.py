"""What the benchmark scripts share: running a `cargo bench` target and writing a report."""

from __future__ import annotations

import subprocess
from pathlib import Path


def cargo_bench(name: str) -> str:
    """The standard output of ``cargo bench -q -p exo-core --bench NAME`` (raises on failure)."""
    return subprocess.run(
        ["cargo", "bench", "-q", "-p", "exo-core", "--bench", name],
        check=True,
        capture_output=True,
        text=True,
    ).stdout


def write_report(out: Path, name: str, lines: list[str]) -> None:
    """Print the Markdown ``lines`` and write them to ``out/NAME`` (creating ``out``)."""
    text = "\n".join(lines) + "\n"
    print(text, end="")
    out.mkdir(parents=True, exist_ok=True)
    (out / name).write_text(text, encoding="utf-8")
