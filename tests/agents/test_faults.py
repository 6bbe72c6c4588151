"""Issue 13, items 6 and 8: nothing lost, nothing half-written, no traceback.

Signals during a short training (a subprocess), resuming it, atomic writes, truncated and corrupt files
of every kind the commands read, huge inputs, internal errors (exit 3), pybullet's lines off the console.
Each test asserts the clear one-line error or the saved state."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
import zipfile

import numpy as np
import pytest

from agents import train as T
from agents.cli import main
from agents.errors import EXIT_INTERNAL, EXIT_INTERRUPTED, EXIT_USER

HP = ["n_envs:1", "n_steps:32", "batch_size:32", "n_epochs:1", "policy_kwargs:dict(net_arch=dict(pi=[16],vf=[16]))"]
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def _gsj(args, **kw):
    """``python -m agents.cli ARGS`` (the console entry point) in a subprocess."""
    env = {**os.environ, "MPLBACKEND": "Agg", "PYTHONWARNINGS": "default"}
    return subprocess.Popen([sys.executable, "-m", "agents.cli", *args], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, cwd=kw.get("cwd", ROOT), env=env)


def _one_line(err: str) -> str:
    assert "Traceback" not in err, err
    lines = [ln for ln in err.strip().splitlines() if ln.strip()]
    assert len(lines) == 1, err
    return lines[0]


# ------------------------------------------------------------------------------- signals and resume
@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_signal_during_training_saves_the_model_and_resume_continues(tmp_path, sig):
    run = tmp_path / "run"
    proc = _gsj(["train", "--out", str(run), "-n", "200000", "--hyperparams", *HP, "--eval-freq", "0",
                 "--save-freq", "32", "--no-tensorboard", "--no-progress"])
    ckpt = run / "checkpoints"
    t0 = time.time()
    while not (ckpt.is_dir() and any(ckpt.iterdir())):        # training has started: a checkpoint exists
        assert proc.poll() is None, proc.communicate()
        assert time.time() - t0 < 240, "training did not start"
        time.sleep(0.2)
    proc.send_signal(sig)
    out, err = proc.communicate(timeout=240)
    assert proc.returncode == EXIT_INTERRUPTED, (out, err)
    assert "Traceback" not in err and "--resume" in err
    meta = json.loads((run / "model.json").read_text())
    assert meta["interrupted"] is True and 0 < meta["timesteps"] < 200000
    assert (run / "model.npz").is_file()
    with zipfile.ZipFile(run / "model.zip") as z:                # a complete SB3 zip: the steps done
        assert json.loads(z.read("data"))["num_timesteps"] == meta["timesteps"]
    assert not [p for p in os.listdir(run) if p.startswith(".")]   # no temporary file left behind

    done = meta["timesteps"]
    assert main(["train", "--resume", str(run), "-n", str(done + 64), "--no-progress"]) == 0
    meta2 = json.loads((run / "model.json").read_text())
    assert meta2["timesteps"] >= done + 64 and meta2["interrupted"] is False and meta2["resumed"] == 1
    assert meta2["settings"]["hyperparams"]["n_steps"] == 32 and meta2["train_seconds"] >= meta["train_seconds"]


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_during_a_save_is_held_until_the_save_is_complete(tmp_path, sig):
    """The race behind a training stopped while SB3's CheckpointCallback writes a zip (the interrupt used to
    cut the zip off and surface as torch's RuntimeError, exit 3, nothing saved): a signal arriving inside
    ``save`` of ``saves_finish_first(PPO)`` is raised once the zip is complete, and the zip loads; a signal
    outside any deferred block still interrupts at once."""
    from stable_baselines3 import PPO

    from agents.runs import interrupt_on_signals, saves_finish_first, signals_deferred

    class SignalledMidSave(saves_finish_first(PPO)):
        def get_parameters(self):                  # called by save() while its zip is being written
            os.kill(os.getpid(), sig)
            return super().get_parameters()

    model = SignalledMidSave("MlpPolicy", "Pendulum-v1", n_steps=32, batch_size=32, device="cpu",
                             policy_kwargs=dict(net_arch=[8]))
    path = tmp_path / "ckpt.zip"
    with interrupt_on_signals():
        with pytest.raises(KeyboardInterrupt):
            model.save(path)
        assert PPO.load(path, device="cpu").n_steps == 32             # complete, not cut off
        reached = []
        with pytest.raises(KeyboardInterrupt):
            with signals_deferred():
                with signals_deferred():
                    os.kill(os.getpid(), sig)
                    time.sleep(0.01)
                    reached.append("inner")
                reached.append("outer")                               # held to the outermost block's end
        assert reached == ["inner", "outer"]
        with pytest.raises(KeyboardInterrupt):
            os.kill(os.getpid(), sig)
            time.sleep(1.0)                                           # not deferred: at once
    assert saves_finish_first(PPO).__name__ == "PPO"


def test_resume_needs_a_larger_total(tmp_path):
    run = tmp_path / "run"
    T.train(T.TrainSettings(timesteps=32, out=str(run), hyperparams={"n_envs": 1, "n_steps": 32, "batch_size": 32,
                                                                     "n_epochs": 1}, eval_freq=0, tensorboard=False,
                            progress=False))
    from agents.errors import UserError
    with pytest.raises(UserError, match="--resume"):
        T.train(T.resume_settings(str(run), timesteps=32, progress=False))
    meta = json.loads((run / "model.json").read_text())
    del meta["settings"]
    (run / "model.json").write_text(json.dumps(meta))
    with pytest.raises(UserError, match="trained-agent"):
        T.resume_settings(str(run))


def test_resume_of_an_arm_run_trains_the_same_arm(tmp_path):
    """An --arm run stores its arm in model.json (Chain.to_dict) and --resume rebuilds that Chain."""
    from gsj_core import Chain

    arm = Chain.from_dict({"n": 6, "length": 0.8, "twist_deg": 5, "limit_deg": 30, "link_radius": 0.12})
    run = tmp_path / "run"
    hp = {"n_envs": 1, "n_steps": 32, "batch_size": 32, "n_epochs": 1}
    T.train(T.TrainSettings(timesteps=32, out=str(run), hyperparams=hp, eval_freq=0, tensorboard=False,
                            env_kwargs={"chain": arm}, progress=False))
    meta = json.loads((run / "model.json").read_text())
    assert meta["settings"]["env_kwargs"]["chain"] == arm.to_dict()
    s = T.resume_settings(str(run), timesteps=64, progress=False)
    assert s.env_kwargs["chain"].same_as(arm)
    res = T.train(s)
    assert res.timesteps >= 64 and json.loads((run / "model.json").read_text())["chain"]["n"] == 6


# ------------------------------------------------------------------------------------------ atomic
def test_atomic_write_keeps_the_old_file_on_a_crash(tmp_path):
    from gsj_core.atomic import atomic_path, write_json_atomic

    path = tmp_path / "x.json"
    write_json_atomic(str(path), {"a": 1})
    with pytest.raises(RuntimeError):
        with atomic_path(str(path)) as tmp:
            with open(tmp, "w") as fh:
                fh.write('{"a": ')                                # half written, then a crash
            raise RuntimeError("crash")
    assert json.loads(path.read_text()) == {"a": 1}
    assert os.listdir(tmp_path) == ["x.json"]


def test_atomic_file_gets_the_umask_permissions(tmp_path):
    from gsj_core.atomic import write_text_atomic

    old = os.umask(0o022)
    try:
        write_text_atomic(str(tmp_path / "a.txt"), "x")
        assert (os.stat(tmp_path / "a.txt").st_mode & 0o777) == 0o644          # mkstemp alone gives 0o600
    finally:
        os.umask(old)


def _crash_on_replace(monkeypatch):
    import gsj_core.atomic as A

    def boom(src, dst):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(A.os, "replace", boom)


@pytest.mark.parametrize("what", ["arm", "urdf", "paper-json", "tune-yaml"])
def test_every_writer_keeps_the_old_file_on_a_crash(tmp_path, monkeypatch, what):
    """Arm files, URDFs, the paper's outputs and the sweep's best YAML are written through gsj_core.atomic:
    a failure at the last moment leaves the previous file whole and no temporary file behind."""
    from gsj_core import Chain, write_urdf

    chain = Chain.paper()
    path = tmp_path / {"arm": "arm.json", "urdf": "arm.urdf", "paper-json": "summary.json",
                       "tune-yaml": "best.yml"}[what]
    path.write_text("previous")

    def write():
        if what == "arm":
            chain.to_file(path)
        elif what == "urdf":
            write_urdf(chain, path)
        elif what == "paper-json":
            from gsj_paper.outputs import write_summary
            write_summary({"a": 1.0}, [], str(path))
        else:
            from agents.tune import write_best_yaml
            write_best_yaml(str(path), "gsj/TunnelReach-v0", {"n_envs": 1}, header="h")

    _crash_on_replace(monkeypatch)
    with pytest.raises((OSError, ValueError)):
        write()
    assert path.read_text() == "previous" and sorted(os.listdir(tmp_path)) == [path.name]
    monkeypatch.undo()
    write()
    assert path.read_text() != "previous"


# --------------------------------------------------------------------------- corrupt and truncated files
@pytest.fixture(scope="module")
def pipe(tmp_path_factory, pipe_kit):
    path = tmp_path_factory.mktemp("pipe") / "pipe.obj"
    pipe_kit.obj(path, pipe_kit.joints())
    return str(path)


def _target(pipe_kit):
    return ["--target"] + [repr(v) for v in pipe_kit.target()]


def _model_copy(tmp_path):
    from agents.metadata import metadata_path
    from agents.model import default_model_path, npz_path

    src = default_model_path()
    for a, b in ((src, "m.zip"), (npz_path(src), "m.npz"), (metadata_path(src), "m.json")):
        (tmp_path / b).write_bytes(open(a, "rb").read())
    return tmp_path / "m.zip"


@pytest.mark.parametrize("which,how", [("m.zip", "truncate"), ("m.zip", "garbage"), ("m.npz", "truncate"),
                                       ("m.npz", "garbage"), ("m.json", "truncate"), ("m.json", "garbage")])
def test_corrupt_model_files(pipe, tmp_path, capsys, pipe_kit, which, how):
    model = _model_copy(tmp_path)
    if which == "m.zip":
        (tmp_path / "m.npz").unlink()                             # the zip itself is read
    f = tmp_path / which
    data = f.read_bytes()
    f.write_bytes(data[: len(data) // 3] if how == "truncate" else b"\x00garbage\xff" * 50)
    code = main(["solve", "--world", pipe, *_target(pipe_kit), "--method", "policy", "--model", str(model)])
    line = _one_line(capsys.readouterr().err)
    assert code == EXIT_USER and which in line, line


@pytest.mark.parametrize("text", ['{"worlds": [', "\x00\x01\x02", '{"worlds": [{"world": "x.obj", "target": [0, 0]}]}',
                                  "[]", '{"worlds": [{"family": "nope"}]}'])
def test_corrupt_suite_files(tmp_path, capsys, text):
    f = tmp_path / "suite.json"
    f.write_text(text, encoding="latin-1")
    code = main(["evaluate", "--suite", str(f), "--methods", "random", "--no-progress"])
    line = _one_line(capsys.readouterr().err)
    assert code == EXIT_USER and "--suite" in line


@pytest.mark.parametrize("how", ["truncate", "garbage", "binary", "empty"])
def test_corrupt_meshes(pipe, tmp_path, capsys, pipe_kit, how):
    data = open(pipe, "rb").read()
    f = tmp_path / "w.obj"
    f.write_bytes({"truncate": data[: len(data) // 2] + b"\nf 1 2 99999\n", "garbage": b"v 1 2\nf a b c\n",
                   "binary": bytes(range(256)) * 8, "empty": b""}[how])
    code = main(["solve", "--world", str(f), *_target(pipe_kit)])
    line = _one_line(capsys.readouterr().err)
    assert code == EXIT_USER and "--world" in line


def test_corrupt_urdf(tmp_path, capsys, pipe_kit):
    f = tmp_path / "w.urdf"
    f.write_text('<robot name="x"><link name="a"><collision><geometry><mesh filename="missing.obj"/>')
    code = main(["solve", "--world", str(f), *_target(pipe_kit)])
    assert code == EXIT_USER and "--world" in _one_line(capsys.readouterr().err)


@pytest.mark.parametrize("text", ["", "{", "n: 5\nlengths: [1, 1", "\x00\xff", "n: 2\n"])
def test_corrupt_arm_files(tmp_path, text):
    from gsj_core import Chain

    f = tmp_path / "arm.yml"
    f.write_bytes(text.encode("latin-1"))
    with pytest.raises(ValueError):
        Chain.from_file(f)


def test_corrupt_hyperparameter_file(tmp_path, capsys):
    f = tmp_path / "hp.yml"
    f.write_text("gsj/TunnelReach-v0:\n  n_envs: [1\n")
    code = main(["train", "--out", str(tmp_path / "run"), "--conf-file", str(f), "-n", "32", "--no-progress"])
    assert code == EXIT_USER and "--conf-file" in _one_line(capsys.readouterr().err)


def test_truncated_trained_agent(tmp_path, capsys):
    f = tmp_path / "prev.zip"
    f.write_bytes(b"PK\x03\x04 truncated")
    code = main(["train", "--out", str(tmp_path / "run"), "-n", "32", "--hyperparams", *HP, "--eval-freq", "0",
                 "--no-tensorboard", "--no-progress", "-i", str(f)])
    assert code == EXIT_USER and "--trained-agent" in _one_line(capsys.readouterr().err)


# ------------------------------------------------------------------------------------------ huge inputs
@pytest.mark.parametrize("target", [["1e300", "0", "4", "0", "0", "1"], ["1e200", "1e200", "4", "0", "0", "1"],
                                    ["0.1", "0", "4", "0", "0", "1e300"]])
def test_huge_target_no_numpy_warning(pipe, target):
    proc = _gsj(["solve", "--world", pipe, "--target", *target])
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == EXIT_USER
    assert "RuntimeWarning" not in err and "overflow" not in err
    _one_line(err)


def test_huge_numbers_of_the_planners(pipe, capsys, pipe_kit):
    code = main(["solve", "--world", pipe, *_target(pipe_kit), "--method", "random:budget=1e400"])
    assert code == EXIT_USER and "budget" in _one_line(capsys.readouterr().err)


@pytest.mark.parametrize("spec", ["random:budget=1", "greedy:k=1", "oracle:budget=1", "grid:budget=1",
                                  "policy-search:budget=1:strategy=dfs", "policy-search:beam=1:samples=1:rounds=1"])
def test_planners_under_tiny_budgets_answer_cleanly(pipe, capsys, pipe_kit, spec):
    code = main(["solve", "--world", pipe, *_target(pipe_kit), "--method", spec, "--json"])
    cap = capsys.readouterr()
    assert code in (0, 1) and "Traceback" not in cap.err
    data = json.loads(cap.out)
    assert data["success"] == (code == 0)
    assert data["success"] or data["reason"]


# ------------------------------------------------------------------------------ exit codes and console
def test_internal_error_is_one_line_exit_3(monkeypatch, capsys, pipe, pipe_kit):
    from agents.planners import greedy

    def boom(self, problem, rng):
        raise ZeroDivisionError("a bug")

    monkeypatch.setattr(greedy.GreedyPlanner, "propose", boom)
    argv = ["solve", "--world", pipe, *_target(pipe_kit), "--method", "greedy"]
    assert main(argv) == EXIT_INTERNAL
    line = _one_line(capsys.readouterr().err)
    assert "internal error" in line and "ZeroDivisionError" in line and "--debug" in line
    assert main(["--debug", *argv]) == EXIT_INTERNAL
    assert "Traceback" in capsys.readouterr().err
    assert main([*argv, "--debug"]) == EXIT_INTERNAL
    assert "Traceback" in capsys.readouterr().err


def test_exit_codes_in_every_help(capsys):
    from agents.cli import SUBCOMMANDS

    for cmd in [[]] + [[c] for c in SUBCOMMANDS]:
        with pytest.raises(SystemExit):
            main([*cmd, "--help"])
        text = " ".join(capsys.readouterr().out.split())
        assert "exit codes: 0" in text and "2 bad input" in text and "3 an unexpected internal error" in text, cmd


def test_console_keeps_pybullet_lines_off_stderr(tmp_path):
    f = tmp_path / "w.urdf"                                       # pybullet warns (b3Warning) about the mesh
    f.write_text('<robot name="x"><link name="a"><collision><geometry><mesh filename="missing.obj"/></geometry>'
                 '</collision></link></robot>')
    proc = _gsj(["solve", "--world", str(f), "--target", "0", "0", "4", "0", "0", "1"])
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == EXIT_USER
    assert "b3Warning" not in err + out and "b3Error" not in err + out and "pybullet build time" not in out + err
    assert _one_line(err).startswith("gsj solve: error: --world")


def test_console_filter_forwards_everything_else():
    from agents.console import is_pybullet_line

    assert is_pybullet_line(b"pybullet build time: Jan 29 2025 23:17:20")
    assert is_pybullet_line(b"b3Warning[examples/Importers/ImportURDFDemo/BulletUrdfImporter.cpp,126]:")
    assert not is_pybullet_line(b"gsj solve: error: --world: x")
    assert not is_pybullet_line(b"method        greedy")


def test_closed_output_pipe_is_not_an_internal_error(pipe, pipe_kit):
    proc = subprocess.Popen([sys.executable, "-m", "agents.cli", "solve", "--world", pipe, *_target(pipe_kit),
                             "--method", "greedy"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, cwd=ROOT)
    proc.stdout.close()                                           # the reader went away before any output
    err = proc.stderr.read().decode()
    proc.wait(timeout=120)
    assert proc.returncode == 141 and "internal error" not in err and "Traceback" not in err


def test_warnings_are_one_line_on_the_console(tmp_path):
    """A warning of gsj (here: a URDF's concave collision mesh without concave="yes") reaches the console
    as one ``gsj CMD: warning: ...`` line, not Python's file/line/source-echo format."""
    ex = os.path.join(ROOT, "examples")
    urdf = tmp_path / "bay.urdf"
    urdf.write_text(open(os.path.join(ex, "bay.urdf")).read().replace(' concave="yes"', "")
                    .replace("bay_walls.obj", os.path.join(ex, "bay_walls.obj")))
    proc = _gsj(["solve", "--world", str(urdf), "--target", "0", "0", "4.6", "0", "0", "1", "--method", "greedy"])
    out, err = proc.communicate(timeout=120)
    assert "Traceback" not in err and "UserWarning" not in err and "warnings.warn" not in err, err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert all(ln.startswith("gsj solve: ") for ln in lines), err
    warned = [ln for ln in lines if ln.startswith("gsj solve: warning: ")]
    assert len(warned) == 1 and 'concave="yes"' in warned[0], err


def test_the_console_entry_point_freezes_what_the_command_left():
    """``agents.cli.console`` (the process exits next) freezes the objects the command left, so that the
    interpreter's shutdown does not collect them; ``main`` (for a longer-lived process) leaves them alone."""
    arm = os.path.join(ROOT, "examples", "arms", "snake8.json")
    code = ("import gc, sys; import agents.cli as c; "
            f"rc = c.{{}}(['arm', '--arm', {arm!r}]); print(rc, gc.get_freeze_count(), file=sys.stderr)")
    for entry, frozen in (("console", True), ("main", False)):
        proc = subprocess.run([sys.executable, "-c", code.format(entry)], capture_output=True, text=True,
                              cwd=ROOT, timeout=120)
        rc, count = proc.stderr.strip().splitlines()[-1].split()
        assert rc == "0" and (int(count) > 1000) is frozen, (entry, proc.stderr)
