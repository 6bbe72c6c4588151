"""``gsj evaluate --env path``: the table, the JSON keys, the picture, a path-suite file, --workers, and
every bad input as one line with exit 2."""

from __future__ import annotations

import json
import os
import sys

import pytest

from agents.cli import main
from agents.evaluate_path import load_path_suite
from agents.report_path import PATH_KEYS, PATH_RECORD_KEYS

EXAMPLES = os.path.join(os.path.dirname(__file__), "..", "..", "examples")
METHODS = "policy,policy-search:start=none:budget=40"


def _run(argv, capsys):
    code = main(argv)
    return code, capsys.readouterr()


def test_path_evaluation_writes_the_table_the_json_and_the_picture(path_model, tmp_path, capsys):
    out, pics = tmp_path / "paths.json", tmp_path / "pics"
    code, cap = _run(["evaluate", "--env", "path", "--suite", "validation", "--limit", "2", "--methods", METHODS,
                      "--model", path_model, "--json", str(out), "--out", str(pics), "--no-progress", "--seed", "1"],
                     capsys)
    assert code == 0, cap.err
    assert "path suite validation: 2 paths, 20 waypoints" in cap.out and "followed" in cap.out
    records = json.loads(out.read_text())
    assert [r["method"] for r in records] == ["policy", "policy-search"]
    for r in records:
        assert set(PATH_RECORD_KEYS) | {"paths"} == set(r)
        assert r["n_paths"] == 2 and r["n_waypoints"] == 20 and r["seed"] == 1 and r["env"] == "path"
        assert [set(p) for p in r["paths"]] == [set(PATH_KEYS)] * 2
        assert 0.0 <= r["followed_rate"] <= r["success_rate"] <= 1.0
        assert r["completed_fraction"] == pytest.approx(sum(p["completed"] / p["n_waypoints"] for p in r["paths"]) / 2)
    assert records[0]["queries_per_waypoint"] == 0.0                 # the policy alone asks no collision query
    assert (pics / "paths.png").stat().st_size > 10_000


def test_a_path_suite_file_with_a_path_file_and_inline_waypoints(path_model, tmp_path, capsys):
    wps = json.load(open(os.path.join(EXAMPLES, "pipe_path.json")))["waypoints"]
    suite = tmp_path / "mine.json"
    suite.write_text(json.dumps({"name": "mine", "paths": [
        {"world": os.path.abspath(os.path.join(EXAMPLES, "pipe.obj")),
         "path": os.path.abspath(os.path.join(EXAMPLES, "pipe_path.json"))},
        {"world": os.path.abspath(os.path.join(EXAMPLES, "pipe.obj")), "waypoints": wps[:3]}]}))
    s = load_path_suite(str(suite))
    assert s.name == "mine" and len(s.worlds) == 2 and len(s.worlds[1].path) == 3
    out = tmp_path / "o.json"
    code, cap = _run(["evaluate", "--env", "path", "--suite", str(suite), "--methods", METHODS, "--model", path_model,
                      "--json", str(out), "--no-progress"], capsys)
    assert code == 0, cap.err
    assert [p["n_waypoints"] for p in json.loads(out.read_text())[0]["paths"]] == [len(wps), 3]


def test_workers_give_the_same_answers(path_model, tmp_path, capsys):
    one, two = tmp_path / "1.json", tmp_path / "2.json"
    for f, w in ((one, "1"), (two, "2")):
        code, cap = _run(["evaluate", "--env", "path", "--suite", "validation", "--limit", "3", "--methods", METHODS,
                          "--model", path_model, "--json", str(f), "--workers", w, "--no-progress"], capsys)
        assert code == 0, cap.err
    a, b = json.loads(one.read_text()), json.loads(two.read_text())
    for ra, rb in zip(a, b):
        for pa, pb in zip(ra["paths"], rb["paths"]):
            for k in ("followed", "success", "completed", "max_joint_step_deg", "queries_per_waypoint", "seed"):
                assert pa[k] == pb[k], k


def test_bad_path_inputs_are_one_line_with_exit_2(bad, tmp_path, path_model):
    base = ["evaluate", "--env", "path", "--no-progress", "--model", path_model]
    bad(["evaluate", "--env", "paths"], "--env", "reach, path", "'paths'")
    bad(base + ["--suite", "nope"], "--suite", "heldout", "'nope'")
    bad(base + ["--suite", str(tmp_path / "missing.json")], "--suite", "no such file")
    f = tmp_path / "bad.json"
    f.write_text(json.dumps({"paths": [{"world": "pipe.obj", "waypoints": [[0, 0, 4, 0, 0, 0], [0, 0, 4, 0, 0, 1]]}]}))
    bad(base + ["--suite", str(f), "--methods", "policy"], "paths[0]", "waypoints[0]", "approach")
    f.write_text(json.dumps({"paths": [{"world": "pipe.obj"}]}))
    bad(base + ["--suite", str(f), "--methods", "policy"], "paths[0]", "exactly one")
    bad(base + ["--methods", "policy,nope"], "--methods", "nope")
    bad(base + ["--ray", "local"], "--ray", "--env path")
    bad(base + ["--target", "1", "2", "3", "0", "0", "1"], "--target", "--env path")
    bad(base + ["--limit", "0"], "--limit")
    for argv in (["evaluate", "--env", "paths"], base + ["--suite", "nope"]):
        assert main(argv) == 2


_INTERRUPTED_PATHS = r"""
import faulthandler, signal, sys, time
signal.signal(signal.SIGINT, signal.default_int_handler)     # as a terminal's command, whatever the runner
faulthandler.register(signal.SIGUSR1, all_threads=True)      # the test's dump of every thread should it hang
import agents.evaluate_path as EP
from agents.evaluate_path import load_path_suite

real = EP.follow_path

def slow(*a, **k):                           # forked workers inherit it
    print("started", flush=True)
    time.sleep(10.0)
    return real(*a, **k)

EP.follow_path = slow
try:
    EP.run_path_suite_parallel(load_path_suite("validation", limit=4), "independent", workers=2, progress=False,
                               start_method="fork")
except KeyboardInterrupt:
    print("interrupted", flush=True)
    sys.exit(130)
"""


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="forked workers")
def test_an_interrupt_stops_the_path_workers():
    """Ctrl-C sent to the evaluating process only (a fresh interpreter, as the command is): it answers and
    its path workers are gone at once, not after their 10-second paths."""
    import signal
    import subprocess
    import time

    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    proc = subprocess.Popen([sys.executable, "-c", _INTERRUPTED_PATHS], cwd=root, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline().strip() == "started"        # a worker is in its first path
        time.sleep(0.5)
        proc.send_signal(signal.SIGINT)
        sent = time.perf_counter()
        try:
            out, err = proc.communicate(timeout=30)
        except subprocess.TimeoutExpired:
            proc.send_signal(signal.SIGUSR1)
            time.sleep(1.0)
            proc.kill()
            pytest.fail("no answer 30 s after the SIGINT; its threads:\n" + proc.communicate()[1][-6000:])
    finally:
        proc.kill()
    assert proc.returncode == 130 and "interrupted" in out, err[-2000:]
    assert time.perf_counter() - sent < 3.0                        # the interpreter's exit included
    assert "Traceback" not in err, err[-2000:]                    # no thread of the pool failed meanwhile


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="forked workers")
def test_forked_path_workers_give_the_answers_of_spawned_ones(path_model):
    """Forked workers (holding this process' suite and planners) and spawned ones (rebuilding them) follow
    the same paths to the same numbers, and this process' worker slot is left as it was."""
    import agents.evaluate_path as EP

    suite = load_path_suite("validation", limit=3)
    runs = {m: EP.run_path_suite_parallel(suite, METHODS, path_model, seed=2, workers=2, progress=False, start_method=m)
            for m in ("fork", "spawn")}
    for a, b in zip(runs["fork"], runs["spawn"]):
        assert a.index == b.index
        for k in a.results:
            x, y = a.results[k], b.results[k]
            assert (x.followed(), x.success, x.queries) == (y.followed(), y.success, y.queries)
    assert EP._WORKER is None


def test_the_path_suite_example_loads():
    """examples/pipe_paths.json (the README's path-suite example): the path file and the inline waypoints."""
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    suite = load_path_suite(os.path.join(root, "examples", "pipe_paths.json"))
    with open(os.path.join(root, "examples", "pipe_path.json")) as fh:
        full = json.load(fh)["waypoints"]
    assert [len(w.path) for w in suite.worlds] == [len(full), 12]
