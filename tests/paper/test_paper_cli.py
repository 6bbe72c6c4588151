"""``gsj paper`` (agents/cmd_paper.py over gsj_paper.reproduction and gsj_paper.outputs), and the
package's place in the layers."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest

import gsj_paper as G
from agents.cli import main


def test_gsj_paper_coarse_writes_every_file(coarse_run):
    out, code, seconds = coarse_run
    assert code == 0
    assert seconds < 60
    for name in G.OUTPUTS:
        path = os.path.join(out, name)
        assert os.path.isfile(path) and os.path.getsize(path) > 0, name
    with open(os.path.join(out, "summary.json")) as fh:
        summary = json.load(fh)                                  # strict JSON (no NaN)
    assert summary["section_4_1"]["within_limits"] == 6
    assert summary["figure8"]["step"] == G.DEFAULT_STEP and summary["figure8"]["n_combinations"] > 0
    assert summary["figure8_printed_eq16"]["n_combinations"] == 0
    assert {c["verdict"] for c in summary["claims"]} <= set(G.VERDICTS)
    assert set(summary["timings_s"]) >= {"pose", "figure8", "paths", "plots_and_files", "total", "compute"}
    data = np.load(os.path.join(out, "data.npz"))
    assert data["fig9_beta"].shape[1:] == (8, 5)
    with open(os.path.join(out, "claims.md")) as fh:
        text = fh.read()
    assert text.startswith("| claim |") and len(text.splitlines()) == 2 + len(summary["claims"])


@pytest.mark.parametrize("argv, message", [
    (["--step", "-1"], "--step"), (["--step", "0.2"], "--step"), (["--step", "nan"], "--step"),
    (["--path-step", "0"], "--path-step"), (["--circle-step", "20"], "--circle-step"),
    (["--path-step", "0.05", "--max-travel", "0.01"], "--path-step"), (["--dpi", "5"], "--dpi")])
def test_gsj_paper_bad_arguments(tmp_path, capsys, argv, message):
    assert main(["paper", "--out", str(tmp_path)] + argv) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1


def test_gsj_paper_out_is_a_file(tmp_path, capsys):
    f = tmp_path / "file"
    f.write_text("x")
    assert main(["paper", "--out", str(f)]) == 2
    assert "--out" in capsys.readouterr().err


def test_gsj_paper_step_options_exclusive(tmp_path):
    with pytest.raises(SystemExit) as exc:
        main(["paper", "--out", str(tmp_path), "--step", "0.01", "--paper-step"])
    assert exc.value.code == 2


def test_gsj_paper_depends_on_gsj_core_only():
    code = ("import sys, gsj_paper; bad = sorted(m for m in sys.modules if m.split('.')[0] in "
            "('gsj_env', 'agents', 'matplotlib', 'pybullet', 'torch')); print(bad); sys.exit(1 if bad else 0)")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stdout + res.stderr
