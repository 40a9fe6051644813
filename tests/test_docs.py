"""The docs run: every code block of README.md and docs/*.md is executed or checked.

Blocks are fenced with a language tag, which says what the test does with them:

* ``python``: written to a file and run as a script (``python script.py``) in the
  document's working folder, so process pools need their ``__main__`` guard;
* ``console``: every ``$ `` line is a shell command run in that folder (``cd`` moves it);
  the first word of every output line shown (except ``...``) must appear in the output;
* ``bash``/``sh``/``shell``: every line is a command, as above;
* ``toml`` and ``json``: parsed; ``text``: equations and diagrams, not executed.

An indented (unfenced) block is taken as shell commands. A document's blocks run in order
in one fresh temporary folder, so the tour can run the demo and then work in its output.
Commands that cannot run here are skipped by the phrases in :data:`SKIP`, each with its
reason; every phrase must still match some block, so the list cannot go stale.
"""

from __future__ import annotations

import importlib
import json
import os
import re
import shlex
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]

#: Phrase in a command → why that command is not run by the tests.
SKIP = {
    "pip install": "installs bondlab into a fresh venv: .ci/run does exactly that",
    "python -m pytest": "runs the whole test suite, this test included",
    "dask scheduler": "starts a Dask scheduler server that never returns",
    "dask worker": "starts a Dask worker that needs a scheduler",
    "--scheduler tcp://": "needs a running Dask cluster at that address",
}
SHELLS = {"console", "bash", "sh", "shell"}
NOT_RUN = {"text"}
TIMEOUT_S = 180


def code_blocks(path: Path) -> list[tuple[str, str, int]]:
    """(language, text, first line number) of every code block of a markdown file."""
    lines = path.read_text(encoding="utf-8").split("\n")
    blocks, i = [], 0
    while i < len(lines):
        fence = re.match(r"^```(\S*)\s*$", lines[i])
        if fence:
            lang, start = fence.group(1), i + 1
            i += 1
            while i < len(lines) and not lines[i].startswith("```"):
                i += 1
            blocks.append((lang, "\n".join(lines[start:i]), start + 1))
        elif lines[i].startswith("    ") and (i == 0 or not lines[i - 1].strip()):
            start = i
            while i < len(lines) and (lines[i].startswith("    ") or not lines[i].strip()):
                i += 1
            text = "\n".join(ln[4:] for ln in lines[start:i]).strip("\n")
            blocks.append(("indented", text, start + 1))
            continue
        i += 1
    return blocks


def shell_commands(lang: str, text: str) -> list[tuple[str, list[str]]]:
    """(command, output lines shown after it) of a shell or console block."""
    commands: list[tuple[str, list[str]]] = []
    pending = ""
    for line in text.split("\n"):
        if lang == "console" and not line.startswith("$ ") and not pending:
            if commands and line.strip():
                commands[-1][1].append(line)
            continue
        line = line[2:] if lang == "console" and line.startswith("$ ") and not pending else line
        pending += line
        if pending.endswith("\\"):
            pending = pending[:-1] + " "
            continue
        if pending.strip():
            commands.append((pending.strip(), []))
        pending = ""
    return commands


def skip_reason(command: str) -> str | None:
    for phrase, reason in SKIP.items():
        if phrase in command:
            return reason
    return None


def _env() -> dict:
    env = dict(os.environ)
    env["PATH"] = str(Path(sys.executable).parent) + os.pathsep + env.get("PATH", "")
    env["PYTHONPATH"] = str(ROOT) + os.pathsep + env.get("PYTHONPATH", "")
    env.setdefault("OMP_NUM_THREADS", "1")
    return env


def _run_command(command: str, cwd: Path, shown: list[str]) -> Path:
    words = shlex.split(command, comments=True)
    if words and words[0] == "cd":
        target = (cwd / words[1]).resolve()
        assert target.is_dir(), f"cd {words[1]}: no such folder after the blocks above"
        return target
    done = subprocess.run(command, shell=True, cwd=cwd, env=_env(), capture_output=True,
                          text=True, timeout=TIMEOUT_S)
    assert done.returncode == 0, f"{command}\n{done.stdout}\n{done.stderr}"
    output = done.stdout + done.stderr
    for line in shown:
        word = line.split()[0]
        if word != "...":
            assert word in output, f"{command}: shown output {line!r} not produced"
    return cwd


def _run_python(text: str, cwd: Path, where: str, line: int) -> None:
    script = cwd / f"_docs_block_{line}.py"
    script.write_text(text + "\n", encoding="utf-8")
    try:
        done = subprocess.run([sys.executable, script.name], cwd=cwd, env=_env(),
                              capture_output=True, text=True, timeout=TIMEOUT_S)
    finally:
        script.unlink()
    assert done.returncode == 0, f"{where}\n{done.stdout}\n{done.stderr}"
    assert "Traceback" not in done.stderr and "Warning" not in done.stderr, done.stderr


def test_docs_found():
    assert {p.name for p in DOCS} >= {"README.md", "physics.md", "design.md", "tour.md",
                                      "formats.md"}


def test_every_block_is_marked_and_every_skip_is_used():
    used = set()
    for path in DOCS:
        for lang, text, line in code_blocks(path):
            where = f"{path.name}:{line}"
            assert lang, f"{where}: a code block without a language tag"
            assert lang in {"python", "toml", "json", "indented"} | SHELLS | NOT_RUN, \
                f"{where}: unknown block language {lang!r}"
            if lang in SHELLS or lang == "indented":
                for command, _ in shell_commands("bash" if lang == "indented" else lang,
                                                 text):
                    used |= {p for p in SKIP if p in command}
    assert used == set(SKIP), f"skip phrases that match nothing: {set(SKIP) - used}"


@pytest.mark.parametrize("path", DOCS, ids=lambda p: p.name)
def test_doc_code_blocks_run(path, tmp_path):
    cwd = tmp_path
    for lang, text, line in code_blocks(path):
        where = f"{path.name}:{line}"
        if lang == "python":
            _run_python(text, cwd, where, line)
        elif lang == "toml":
            tomllib.loads(text)
        elif lang == "json":
            json.loads(text)
        elif lang in SHELLS or lang == "indented":
            for command, shown in shell_commands("bash" if lang == "indented" else lang,
                                                 text):
                if skip_reason(command) is None:
                    cwd = _run_command(command, cwd, shown)


def _where_things_are() -> list[str]:
    text = (ROOT / "docs" / "design.md").read_text(encoding="utf-8")
    section = text.split("## Where things are", 1)[1].split("\n## ", 1)[0]
    return sorted(set(re.findall(r"`(bondlab(?:\.\w+)+)`", section)))


def test_design_map_names_functions_that_exist():
    names = _where_things_are()
    assert len(names) >= 20
    for name in names:
        parts = name.split(".")
        for cut in range(len(parts), 0, -1):  # longest importable module, then attributes
            try:
                obj = importlib.import_module(".".join(parts[:cut]))
            except ModuleNotFoundError:
                continue
            for attr in parts[cut:]:
                assert hasattr(obj, attr), f"docs/design.md names {name}: no {attr}"
                obj = getattr(obj, attr)
            break
        else:
            pytest.fail(f"docs/design.md names {name}: not importable")


def test_every_cited_physics_section_exists():
    headings = set(re.findall(r"^## §(\d+) ", (ROOT / "docs" / "physics.md").read_text(
        encoding="utf-8"), flags=re.M))
    assert headings == {"1", "2", "3", "4", "5", "6", "7"}
    cited = set()
    for folder in ("bondlab", "tests", "bench", "notebooks", "docs"):
        for file in (ROOT / folder).rglob("*.py" if folder != "docs" else "*.md"):
            text = file.read_text(encoding="utf-8")
            for ref in re.findall(r"(?i)physics\.md[ ,(]*(?:§|section )([\d\-–, §and]+)", text):
                cited |= set(re.findall(r"\d+", ref))
    assert cited and cited <= headings, f"cited sections missing: {cited - headings}"
