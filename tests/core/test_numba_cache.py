"""gsj_core.numba_cache: the package's numba cache is deleted exactly when a source file changes."""

from __future__ import annotations

import os

from gsj_core.numba_cache import STAMP, refresh_cache


def _package(tmp_path):
    (tmp_path / "a.py").write_text("x = 1\n")
    (tmp_path / "b.py").write_text("y = 2\n")
    cache = tmp_path / "__pycache__"
    cache.mkdir()
    return cache


def _fake_cache(cache):
    for name in ("a.f-3.py311.nbi", "a.f-3.py311.1.nbc", "b.g-1.py311.nbi"):
        (cache / name).write_bytes(b"compiled")


def _kept(cache):
    return sorted(p for p in os.listdir(cache) if p.endswith((".nbi", ".nbc")))


def test_cache_kept_while_sources_are_unchanged_and_deleted_after_an_edit(tmp_path):
    cache = _package(tmp_path)
    _fake_cache(cache)
    assert refresh_cache(str(tmp_path)) is True and _kept(cache) == []   # no stamp yet: unknown sources
    assert (cache / STAMP).is_file()
    _fake_cache(cache)
    assert refresh_cache(str(tmp_path)) is False and len(_kept(cache)) == 3
    os.utime(tmp_path / "a.py")                                         # touched, same content: kept
    assert refresh_cache(str(tmp_path)) is False and len(_kept(cache)) == 3
    (tmp_path / "b.py").write_text("y = 3\n")                           # an edit of another file than a's
    assert refresh_cache(str(tmp_path)) is True and _kept(cache) == []
    (cache / "c.pyc").write_bytes(b"bytecode")                          # not numba's: never deleted
    (tmp_path / "c.py").write_text("")                                  # a new file changes the digest
    _fake_cache(cache)
    assert refresh_cache(str(tmp_path)) is True and _kept(cache) == [] and (cache / "c.pyc").is_file()


def test_unwritable_package_is_left_alone(tmp_path, monkeypatch):
    import gsj_core.numba_cache as NC

    cache = _package(tmp_path)
    _fake_cache(cache)

    def refuse(*args, **kwargs):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(NC.os, "unlink", refuse)
    assert refresh_cache(str(tmp_path)) is False and len(_kept(cache)) == 3 and not (cache / STAMP).exists()
