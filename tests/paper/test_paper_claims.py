"""The claims table (gsj_paper.claims): every row read from the summary it is given."""

from __future__ import annotations

import copy
import json
import os

import gsj_paper as G


def _summary(coarse_run):
    out, code, _ = coarse_run
    assert code == 0
    with open(os.path.join(out, "summary.json")) as fh:
        doc = json.load(fh)
    return {k: v for k, v in doc.items() if k != "claims"}, doc["claims"]


def test_claims_of_the_written_summary_are_the_written_claims(coarse_run):
    summary, written = _summary(coarse_run)
    rows = G.claims(summary)
    assert rows == written
    assert all(set(r) == {"claim", "paper", "measured", "verdict"} and r["verdict"] in G.VERDICTS for r in rows)
    with open(os.path.join(coarse_run[0], "claims.md")) as fh:
        assert fh.read() == G.claims_markdown(rows)


def test_claims_follow_the_summary_not_constants(coarse_run):
    summary, _ = _summary(coarse_run)
    changed = copy.deepcopy(summary)
    changed["space"]["radius"] = changed["eq16"]["radius"] = 0.61
    changed["eq11"]["computed_lower"][0] = 1.2345
    changed["distances"][1] = 2.5
    text = " ".join(r["claim"] + " " + r["measured"] for r in G.claims(changed))
    assert "cylinder of radius 0.61" in text and "(0.61 minus that" in text and "a 0.61 cylinder" in text
    assert "l_v >= 1.2345" in text and "l_O3 = 2.5 is" in text


def test_claims_markdown_escapes_pipes():
    md = G.claims_markdown([{"claim": "a | b", "paper": "p", "measured": "m", "verdict": "holds"}])
    assert md.splitlines()[2] == "| a \\| b | p | m | holds |"
