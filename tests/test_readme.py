"""The README's code and the docstrings' examples run as written.

The README's ``python`` blocks run in order in one namespace (a reader's session), in a
temporary directory so that the files they write land there. ``bash`` blocks are not run here
(``./scripts/reproduce`` takes minutes); the scripts, setup modes and CLI commands they name
are checked to exist. Every literal block of a module, class or function docstring under
``python/exoctl`` introduced by ``Example::`` or ``Quick start::`` (reST's ``::``) runs on
its own.
"""

from __future__ import annotations

import ast
import os
import re
import shlex
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
PACKAGE = ROOT / "python" / "exoctl"

_FENCE = re.compile(r"^```(\w*)\n(.*?)^```", re.S | re.M)


def readme_blocks(language: str) -> list[str]:
    """The README's fenced blocks of ``language``, in order."""
    return [body for lang, body in _FENCE.findall(README.read_text()) if lang == language]


def docstring_examples() -> list[tuple[str, str]]:
    """(where, code) of every ``...::`` literal block in the package's docstrings."""
    out = []
    for path in sorted(PACKAGE.rglob("*.py")):
        tree = ast.parse(path.read_text())
        nodes = [tree, *ast.walk(tree)]
        for node in nodes:
            if not isinstance(
                node, ast.Module | ast.ClassDef | ast.FunctionDef | ast.AsyncFunctionDef
            ):
                continue
            doc = ast.get_docstring(node, clean=True)
            if not doc:
                continue
            name = getattr(node, "name", "<module>")
            for k, block in enumerate(_literal_blocks(doc)):
                out.append((f"{path.relative_to(ROOT)}:{name}[{k}]", block))
    return list(dict.fromkeys(out))


def _literal_blocks(doc: str) -> list[str]:
    """reST literal blocks: the indented lines after a line ending in ``::``."""
    lines = doc.splitlines()
    blocks = []
    i = 0
    while i < len(lines):
        if lines[i].rstrip().endswith("::"):
            j = i + 1
            while j < len(lines) and not lines[j].strip():
                j += 1
            body = []
            while j < len(lines) and (not lines[j].strip() or lines[j].startswith((" ", "\t"))):
                body.append(lines[j])
                j += 1
            code = textwrap.dedent("\n".join(body)).strip()
            if code:
                blocks.append(code + "\n")
            i = j
        else:
            i += 1
    return blocks


def test_the_readme_has_python_and_bash_blocks() -> None:
    assert len(readme_blocks("python")) >= 3
    assert readme_blocks("bash")


def test_readme_python_blocks_run_in_order(tmp_path: Path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    namespace: dict[str, object] = {"__name__": "__readme__"}
    for k, block in enumerate(readme_blocks("python")):
        code = compile(block, f"README.md python block {k + 1}", "exec")
        exec(code, namespace)  # noqa: S102 - the README's own code, run as a reader would
    assert (tmp_path / "tracking.png").exists()


@pytest.mark.parametrize("where,code", docstring_examples(), ids=lambda v: str(v)[:60])
def test_docstring_examples_run(where: str, code: str, tmp_path: Path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    exec(compile(code, where, "exec"), {"__name__": "__doc_example__"})  # noqa: S102


def test_there_are_docstring_examples() -> None:
    names = [w for w, _ in docstring_examples()]
    assert any("allocation.py" in n for n in names) and any("__init__.py" in n for n in names)


def test_readme_bash_blocks_name_things_that_exist() -> None:
    """Every command of a bash block: a script that exists and is executable, a setup mode
    that setup.sh knows, a ``python -m exoctl`` command that its parser accepts."""
    setup = (ROOT / "scripts" / "setup.sh").read_text()
    from exoctl.__main__ import HELP

    for block in readme_blocks("bash"):
        for line in block.splitlines():
            command = line.split("#", 1)[0].strip()
            for part in filter(None, (p.strip() for p in command.split("&&"))):
                words = shlex.split(part)
                if words[0].startswith("./scripts/"):
                    script = ROOT / words[0]
                    assert script.is_file() and os.access(script, os.X_OK), part
                elif words[:2] == ["source", "scripts/setup.sh"]:
                    mode = words[2] if len(words) > 2 else "test"
                    assert re.search(rf"^\s*(\w+ \| )*{mode}\b.*\)", setup, re.M), part
                elif words[:3] == ["python", "-m", "exoctl"]:
                    assert words[3] in HELP or words[3].startswith("-"), part
                else:
                    assert words[0] in ("jupyter", "pip", "maturin", "cargo"), part


def test_cli_version_and_plain_help() -> None:
    env = {**os.environ, "COLUMNS": "100"}
    version = subprocess.run(
        [sys.executable, "-m", "exoctl", "--version"], capture_output=True, text=True, env=env
    )
    assert version.returncode == 0 and re.fullmatch(r"exoctl \d+\.\d+\.\d+\S*\n", version.stdout)
    top = subprocess.run(
        [sys.executable, "-m", "exoctl", "--help"], capture_output=True, text=True, env=env
    )
    assert top.returncode == 0
    assert "``" not in top.stdout and ":func:" not in top.stdout, top.stdout
    tune = subprocess.run(
        [sys.executable, "-m", "exoctl", "tune", "--help"],
        capture_output=True,
        text=True,
        env=env,
    )
    # Every option with its default.
    for option, default in (
        ("--out", "out"),
        ("--particles", "150"),
        ("--iterations", "50"),
        ("--cycles", "4"),
        ("--seed", "42"),
    ):
        block = tune.stdout.split(f"\n  {option}", 1)[1].split("\n  -", 1)[0]
        assert f"(default: {default})" in " ".join(block.split()), (option, tune.stdout)
    assert "(default: None)" not in tune.stdout
