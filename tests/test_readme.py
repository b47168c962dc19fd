"""The README cannot drift: every fenced command and Python snippet in it runs here.

Shell blocks run line by line in a scratch copy of ``data/`` with ``cargo run --release -p
accalign-cli --`` replaced by the CLI under test (``$ACCALIGN_BIN``, built by ``cargo test`` in
scripts/test-all). A plain block that follows a shell block is that block's printed output and
must appear in it verbatim. Python blocks run in the same scratch directory with the installed
package. Two lines are not run, because they are what runs this test: ``scripts/test-all``
(checked to be what ``.ci/run`` runs) and ``pip install ./crates/accalign-py`` (the test script
installs the same directory with ``maturin develop``; checked to be importable from there).
"""

from __future__ import annotations

import os
import re
import shlex
import shutil
import subprocess
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
CARGO_RUN = "cargo run --release -p accalign-cli --"
SELF = {"scripts/test-all", "scripts/test-all --quick"}
PIP_INSTALL = "pip install ./crates/accalign-py"


@dataclass
class Block:
    lang: str
    text: str
    line: int


def blocks(markdown: str) -> list[Block]:
    """The fenced blocks of ``markdown`` with their info string and first line number."""
    found = []
    for m in re.finditer(r"^```([^\n`]*)\n(.*?)^```$", markdown, flags=re.M | re.S):
        found.append(Block(m.group(1).strip(), m.group(2), markdown[: m.start()].count("\n") + 1))
    return found


def commands(block: Block) -> list[str]:
    """The commands of a shell block: its lines without comments and blank lines."""
    lines = (line.split(" #")[0].strip() for line in block.text.splitlines())
    return [line for line in lines if line and not line.startswith("#")]


def cases() -> list[tuple[Block, Block | None]]:
    """Every shell and Python block, each with the plain block printed after it (if any)."""
    found = blocks(README.read_text(encoding="utf-8"))
    out = []
    for i, b in enumerate(found):
        if b.lang in ("sh", "bash", "python"):
            nxt = found[i + 1] if i + 1 < len(found) else None
            out.append((b, nxt if nxt is not None and nxt.lang == "" else None))
    return out


def test_readme_has_the_two_setup_commands_and_a_python_snippet():
    kinds = [b.lang for b, _ in cases()]
    assert "python" in kinds
    cmds = [c for b, _ in cases() if b.lang != "python" for c in commands(b)]
    assert any(c.startswith(CARGO_RUN + " replay data/") for c in cmds), cmds
    assert "scripts/test-all" in cmds, cmds


@pytest.fixture(scope="module")
def accalign_bin() -> Path:
    exe = os.environ.get("ACCALIGN_BIN")
    path = Path(exe) if exe else ROOT / "target" / "debug" / "accalign"
    assert path.is_file(), f"the CLI under test is missing: {path} (set ACCALIGN_BIN or run cargo test)"
    return path


@pytest.fixture()
def scratch(tmp_path: Path) -> Path:
    """A directory holding a copy of the repository's data/ (the README's paths are relative)."""
    shutil.copytree(ROOT / "data", tmp_path / "data")
    return tmp_path


def run_line(line: str, cwd: Path, exe: Path) -> str:
    if line in SELF:
        ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8")
        assert re.search(r"^scripts/test-all\s*$", ci, flags=re.M), ".ci/run must run scripts/test-all"
        assert os.access(ROOT / "scripts" / "test-all", os.X_OK)
        return ""
    if line == PIP_INSTALL:
        import accalign

        assert (ROOT / "crates" / "accalign-py" / "pyproject.toml").is_file()
        assert Path(accalign.__file__).resolve().is_relative_to(ROOT / "crates" / "accalign-py")
        return ""
    if line.startswith(CARGO_RUN):
        argv = [str(exe), *shlex.split(line[len(CARGO_RUN):])]
    else:
        argv = ["bash", "-c", line]
    run = subprocess.run(argv, cwd=cwd, capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, f"`{line}` exited {run.returncode}:\n{run.stderr[-3000:]}"
    return run.stdout


@pytest.mark.parametrize("block,printed", cases(), ids=lambda c: f"line{c.line}" if isinstance(c, Block) else "")
def test_readme_block_runs(block: Block, printed: Block | None, scratch: Path, accalign_bin: Path, monkeypatch):
    if block.lang == "python":
        monkeypatch.chdir(scratch)
        exec(compile(block.text, f"README.md:{block.line}", "exec"), {})
        return
    out = "".join(run_line(line, scratch, accalign_bin) for line in commands(block))
    if printed is not None:
        got = [line.rstrip() for line in out.splitlines()]
        want = [line.rstrip() for line in printed.text.splitlines()]
        n = len(want)
        assert any(got[i : i + n] == want for i in range(len(got) - n + 1)), (
            f"README.md:{printed.line} shows output the command no longer prints:\n"
            + "\n".join(want)
            + "\n--- printed:\n"
            + out
        )
