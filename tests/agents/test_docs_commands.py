"""The ``gsj`` commands of the README and docs/ as written: every one in a code block parses with the
command line's own parser, and every file it reads is shipped (or written by an earlier command of the
same block: a model trained there, a sweep's best YAML). Synopses (``[--flag X]``, ``FILE``) are skipped."""

from __future__ import annotations

import pathlib
import re
import shlex

import pytest

from agents.cli import build_parser, protect_negative_numbers

ROOT = pathlib.Path(__file__).resolve().parents[2]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
#: the flags whose value a command reads (a file, or a built-in name without a suffix)
INPUTS = {"--world", "--path", "--arm", "--model", "--conf-file", "--suite", "--trained-agent"}
#: the flags whose value a command writes (a later command of the block may read it)
OUTPUTS = {"--out", "--json", "--urdf", "--png", "--gif"}
_SYNOPSIS = re.compile(r"\[|\bFILE\b|\bOUT\b|\.\.\.")


def doc_commands(path: pathlib.Path) -> list[tuple[int, int, str]]:
    """(line, block, command after ``gsj``) of every ``gsj`` / ``.venv/bin/gsj`` line in a fenced code block,
    continuation lines joined and a trailing ``# comment`` dropped."""
    out, lines, block, inside = [], path.read_text().splitlines(), 0, False
    for i, line in enumerate(lines):
        if line.strip().startswith("```"):
            inside = not inside
            block += inside
            continue
        m = re.match(r"^(?:\.venv/bin/)?gsj\s+(.*)$", line.strip()) if inside else None
        if m is None:
            continue
        cmd, j = m.group(1), i
        while cmd.rstrip().endswith("\\") and j + 1 < len(lines):
            j += 1
            cmd = cmd.rstrip()[:-1] + " " + lines[j].strip()
        out.append((i + 1, block, re.sub(r"\s+#.*$", "", cmd).strip()))
    return out


COMMANDS = [(doc, line, block, cmd) for doc in DOCS for line, block, cmd in doc_commands(doc)]


def test_the_docs_have_commands():
    assert len(COMMANDS) >= 30 and any(doc.name == "README.md" for doc, *_ in COMMANDS)


@pytest.mark.parametrize("doc, line, block, cmd", COMMANDS,
                         ids=[f"{doc.name}:{line}" for doc, line, _, _ in COMMANDS])
def test_doc_command_parses_and_names_files_that_exist(doc, line, block, cmd, capsys):
    if _SYNOPSIS.search(cmd):
        pytest.skip("a synopsis, not a command")
    argv = shlex.split(cmd)
    try:
        build_parser().parse_args(protect_negative_numbers(argv))
    except SystemExit as exc:
        err = capsys.readouterr().err.strip().splitlines()
        raise AssertionError(f"{doc.name}:{line}: gsj {cmd}: {err[-1] if err else exc}") from None
    written = [v for d, l, b, c in COMMANDS if d == doc and b == block and l < line
               for k, v in _pairs(shlex.split(c)) if k in OUTPUTS]
    for flag, value in _pairs(argv):
        if flag in INPUTS and pathlib.PurePath(value).suffix:
            assert (ROOT / value).exists() or any(value.startswith(w) for w in written), \
                f"{doc.name}:{line}: {flag} {value}: not shipped nor written by the block"


def _pairs(argv: list[str]):
    return zip(argv[:-1], argv[1:])


def test_a_bad_command_would_fail():
    """The check above fails for a flag that does not exist (so it can fail)."""
    with pytest.raises(SystemExit):
        build_parser().parse_args(["evaluate", "--suite", "heldout", "--no-such-flag"])
