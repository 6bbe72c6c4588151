"""Shared checks for the command-line tests."""

from agents.cli import main


def assert_one_line_error(capsys, argv, *words):
    """`gsj argv` fails with a non-zero exit and exactly one line on stderr (no traceback) that contains
    every word of ``words``; returns that line."""
    code = main(argv)
    err = capsys.readouterr().err
    assert code != 0
    assert "Traceback" not in err
    lines = [ln for ln in err.strip().splitlines() if ln.strip()]
    assert len(lines) == 1, err
    for w in words:
        assert w in lines[0], (w, lines[0])
    return lines[0]
