"""The docs cannot drift from the code: every ``vtools`` command in README.md and docs/*.md names a
real command and real options, every ``make`` target and script they name exists, the fast
commands run as written, and every Python block runs.

Commands are read from fenced and indented code blocks and from inline code; ``[...]``,
``...``, ``|`` and ``# comments`` are notation, not arguments.
"""

from __future__ import annotations

import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest
import typer

from virtualtools.cli import app

ROOT = Path(__file__).resolve().parents[1]
SHARED = ROOT.parent / "shared"
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
# Commands cheap enough to run as the docs show them (with their inputs at hand).
FAST = {"check", "show", "simulate", "levels", "--version"}


def _blocks(text: str) -> list[str]:
    fenced = [body for _, body in re.findall(r"```(\w*)\n(.*?)```", text, re.S)]
    rest = re.sub(r"```.*?```", "", text, flags=re.S)
    indented = [re.sub(r"(?m)^    ", "", m) for m in re.findall(r"(?m)(?:^    .*\S.*\n?)+", rest)]
    return fenced + indented


def commands() -> list[tuple[str, str]]:
    """(where, command) for every vtools command line the docs show."""
    out = []
    for doc in DOCS:
        text = doc.read_text()
        for body in _blocks(text):
            for line in body.replace("\\\n", " ").splitlines():
                line = line.strip()
                if re.match(r"(\.venv/bin/)?vtools\b", line):
                    out.append((doc.name, line))
        for m in re.finditer(r"`((?:\.venv/bin/)?vtools [^`]+)`", text):
            out.append((doc.name, " ".join(m.group(1).split())))
    return out


def _tokens(command: str) -> list[str]:
    command = re.sub(r"\s#\s.*$", "", command)  # a trailing comment
    command = command.replace("[", " ").replace("]", " ").replace("…", " ").replace("...", " ")
    words = shlex.split(command, posix=True)
    return [w for w in words[1:] if w != "|"]


def _resolve(tokens: list[str]):
    cmd = typer.main.get_command(app)
    rest = list(tokens)
    # A group has ``commands`` (typer may vendor its own click, so no isinstance check).
    while hasattr(cmd, "commands") and rest and not rest[0].startswith("-"):
        name = rest.pop(0)
        assert name in cmd.commands, f"no command {name!r} (commands: {sorted(cmd.commands)})"
        cmd = cmd.commands[name]
    return cmd, rest


def _options(cmd) -> set[str]:
    names = {"--help"}
    for p in cmd.params:
        names.update(getattr(p, "opts", []))
        names.update(getattr(p, "secondary_opts", []))
    return names


ALL = commands()


def test_the_docs_show_commands_at_all():
    assert len(ALL) > 50 and {w for w, _ in ALL} >= {"README.md", "agents.md", "leaderboard.md"}


@pytest.mark.parametrize(("where", "command"), ALL, ids=[f"{w}:{c[:60]}" for w, c in ALL])
def test_every_vtools_command_in_the_docs_exists_with_its_options(where, command):
    tokens = _tokens(command)
    group_opts = _options(typer.main.get_command(app))
    while tokens and tokens[0] in group_opts:  # global options before the command
        if tokens.pop(0) == "--version":
            return
    if not tokens or tokens[0] in ("COMMAND",):
        return
    cmd, rest = _resolve(tokens)
    known = _options(cmd)
    for t in rest:
        if t.startswith("--"):
            name = t.split("=", 1)[0]
            assert name in known, (
                f"{where}: `{command}` shows {name}, which vtools {cmd.name} does not have: {sorted(known)}"
            )


def test_every_make_target_the_docs_name_exists():
    makefile = (ROOT / "Makefile").read_text()
    targets = set(re.findall(r"(?m)^([a-z][\w-]*)\s*:", makefile))
    for doc in DOCS:
        for target in re.findall(r"`make ([a-z][\w-]*)", doc.read_text()):
            assert target in targets, f"{doc.name} names `make {target}`, which the Makefile does not have"


def test_every_script_the_docs_run_exists():
    for doc in DOCS:
        for script in re.findall(r"python ((?:benchmarks|docs|results|tests)/[\w/.-]+\.py)", doc.read_text()):
            assert (ROOT / script).is_file(), f"{doc.name} runs {script}, which does not exist"


def _runnable(command: str) -> list[str] | None:
    """The command as argv, inputs resolved against the repository, or None if it is not fast or
    names a placeholder or a file that a slower command would make first."""
    tokens = _tokens(command)
    if not tokens or tokens[0] not in FAST or any(t.isupper() or "$" in t for t in tokens):
        return None
    if tokens[0] != "--version" and len(tokens) < 2:
        return None  # a command named in prose, not a command line
    argv = []
    for i, t in enumerate(tokens):
        prev = tokens[i - 1] if i else ""
        if t.endswith(".json") and prev != "--out":
            if not (ROOT / t).exists():
                return None
            t = str(ROOT / t)
        argv.append(t)
    return argv


RUNNABLE = sorted({(w, c) for w, c in ALL if _runnable(c)})


@pytest.mark.parametrize(("where", "command"), RUNNABLE, ids=[f"{w}:{c[:50]}" for w, c in RUNNABLE])
def test_the_fast_commands_run_as_the_docs_show_them(where, command, tmp_path):
    r = subprocess.run(
        [sys.executable, "-m", "virtualtools.cli", *_runnable(command)],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert r.returncode == 0, f"{where}: `{command}` failed: {r.stderr}"


def python_blocks() -> list[tuple[str, str]]:
    out = []
    for doc in DOCS:
        for lang, body in re.findall(r"```(\w*)\n(.*?)```", doc.read_text(), re.S):
            if lang == "python":
                out.append((doc.name, body))
    return out


PY = python_blocks()
# What a reader replaces in a block before running it, and where the project keeps it.
PLACEHOLDERS = {
    '"path/to/Basic.json"': repr(str(SHARED / "tool-games" / "levels" / "Original" / "Basic.json")),
    '"../shared/tool-games/levels"': repr(str(SHARED / "tool-games" / "levels")),
    '"docs/examples/': '"' + str(ROOT / "docs" / "examples") + "/",
}


@pytest.mark.slow
@pytest.mark.parametrize(("where", "code"), PY, ids=[f"{w}:{i}" for i, (w, _) in enumerate(PY)])
def test_every_python_block_in_the_docs_runs(where, code, tmp_path):
    if "../shared" in code or "path/to/" in code:
        if not (SHARED / "tool-games").is_dir():
            pytest.skip("the block reads the published levels at ../shared/tool-games (absent here)")
    for old, new in PLACEHOLDERS.items():
        code = code.replace(old, new)
    r = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, f"{where}: a Python block failed:\n{code}\n{r.stderr[-2000:]}"


def test_the_readme_names_every_page_of_the_docs():
    readme = (ROOT / "README.md").read_text()
    missing = [p.name for p in sorted((ROOT / "docs").glob("*.md")) if f"docs/{p.name}" not in readme]
    assert not missing, f"README.md's table of docs lacks {missing}"
