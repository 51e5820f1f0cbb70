"""The cache of generated code is private: folders of the user only, files verified before import.

No numba pass is compiled here: ``load_generated`` is given a tiny module source.
"""
import builtins
import os
import stat
import sys
import warnings

import pytest

from sdpd.engine import codegen
from sdpd.engine.codegen import CacheError, cache_dir, load_generated


@pytest.fixture(autouse=True)
def private_cache(tmp_path, monkeypatch):
    """SDPD_CACHE_DIR: a private folder of this test; nothing memoised from an earlier test."""
    base = tmp_path / "cache"
    base.mkdir(mode=0o700)
    base.chmod(0o700)
    monkeypatch.setenv("SDPD_CACHE_DIR", str(base))
    monkeypatch.setattr(codegen, "_fallback", {})
    monkeypatch.setattr(codegen, "_loaded", {})
    before = set(sys.modules)
    yield base
    for name in set(sys.modules) - before:
        if name.startswith("sdpd_generated_"):
            del sys.modules[name]


def mode(path):
    return stat.S_IMODE(os.lstat(path).st_mode)


def source(tmp_path):
    return f"X = 1\n# {tmp_path}\n"  # one module name per test


def generated_path(src):
    return os.path.join(cache_dir(), "sdpd_generated_" + codegen._key(src) + ".py")


# ------------------------------------------------------------------ the folder
def test_new_folders_are_private_and_existing_ones_untouched(tmp_path, monkeypatch):
    xdg = tmp_path / "xdg"
    xdg.mkdir(mode=0o755)
    xdg.chmod(0o755)
    monkeypatch.delenv("SDPD_CACHE_DIR")
    monkeypatch.setenv("XDG_CACHE_HOME", str(xdg))
    old = os.umask(0)  # without the chmod, makedirs would leave the sdpd folder 0777
    try:
        d = cache_dir()
    finally:
        os.umask(old)
    assert d == str(xdg / "sdpd" / "generated")
    assert mode(d) == 0o700
    assert mode(xdg / "sdpd") == 0o700
    assert mode(xdg) == 0o755  # the user's folder: not chmodded


def test_others_writable_folder_refused(private_cache):
    d = private_cache / "generated"
    d.mkdir()
    d.chmod(0o777)
    with pytest.raises(CacheError, match="writable by group or others") as err:
        cache_dir()
    assert str(d) in str(err.value) and "SDPD_CACHE_DIR" in str(err.value)
    assert mode(d) == 0o777  # refused, not repaired behind the user's back


def test_folder_of_someone_else_refused(private_cache, monkeypatch):
    (private_cache / "generated").mkdir(mode=0o700)
    monkeypatch.setattr(codegen, "_uid", lambda: os.getuid() + 1)  # the folder's owner differs
    with pytest.raises(CacheError, match="is owned by uid"):
        cache_dir()


@pytest.mark.parametrize("target", ["folder", "dangling"])
def test_symlink_as_folder_refused(private_cache, tmp_path, target):
    real = tmp_path / "elsewhere"
    if target == "folder":
        real.mkdir(mode=0o700)
    (private_cache / "generated").symlink_to(real)
    with pytest.raises(CacheError, match="symbolic link"):
        cache_dir()


@pytest.mark.parametrize("bits, refused", [(0o777, True), (0o1777, False)])
def test_folder_above_writable_by_others(private_cache, bits, refused):
    """Others who may write the folder above could rename the cache away, unless it is sticky."""
    private_cache.chmod(bits)
    if refused:
        with pytest.raises(CacheError, match="writable by group or others"):
            cache_dir()
    else:
        assert cache_dir() == str(private_cache / "generated")


# ------------------------------------------------------------------ the fallback
def check_private_temporary(d, preferred):
    assert d != preferred and not os.path.exists(preferred)
    assert os.path.basename(d).startswith("sdpd-generated-")
    assert os.path.basename(d) != f"sdpd-generated-{os.getuid()}"  # not the old predictable name
    st = os.lstat(d)
    assert stat.S_ISDIR(st.st_mode) and st.st_uid == os.getuid() and mode(d) == 0o700


def test_fallback_is_private_and_unpredictable(private_cache, monkeypatch):
    def refuse(*args, **kwargs):
        raise PermissionError(13, "Permission denied")
    monkeypatch.setattr(codegen.os, "makedirs", refuse)
    preferred = str(private_cache / "generated")
    with pytest.warns(RuntimeWarning, match="compiled again in every run"):
        d = cache_dir()
    check_private_temporary(d, preferred)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert cache_dir() == d  # the same folder for the process, said once
    monkeypatch.setattr(codegen, "_fallback", {})  # another process
    with pytest.warns(RuntimeWarning):
        other = cache_dir()
    assert other != d
    mod = load_generated("Y = 2\n# fallback\n")
    assert mod.Y == 2 and os.path.dirname(mod.__file__) == other


def test_fallback_under_read_only_folder(tmp_path, monkeypatch):
    if os.geteuid() == 0:
        pytest.skip("root writes into a read-only folder; the simulated case covers this")
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    monkeypatch.setenv("SDPD_CACHE_DIR", str(ro / "sdpd"))
    try:
        with pytest.warns(RuntimeWarning, match="cannot use the cache folder"):
            d = cache_dir()
    finally:
        ro.chmod(0o700)
    check_private_temporary(d, str(ro / "sdpd" / "generated"))


# ------------------------------------------------------------------ the files
def test_planted_file_not_imported(tmp_path):
    src = source(tmp_path)
    path = generated_path(src)
    with open(path, "w") as fh:
        fh.write("import builtins\nbuiltins.sdpd_planted = True\nX = 666\n")
    mod = load_generated(src)
    assert mod.X == 1
    assert not hasattr(builtins, "sdpd_planted")
    with open(path, "rb") as fh:
        assert fh.read() == src.encode()
    assert stat.S_ISREG(os.lstat(path).st_mode) and mode(path) == 0o600


def test_verified_file_kept(tmp_path):
    """A file that holds the source is imported as it is (numba's cache keys on its time stamp)."""
    src = source(tmp_path)
    path = generated_path(src)
    with open(path, "w") as fh:
        fh.write(src)
    os.utime(path, (1_000_000_000, 1_000_000_000))
    ino = os.lstat(path).st_ino
    assert load_generated(src).X == 1
    assert os.lstat(path).st_ino == ino and os.lstat(path).st_mtime == 1_000_000_000


def test_file_of_someone_else_refused(tmp_path, private_cache, monkeypatch):
    src = source(tmp_path)
    path = generated_path(src)
    with open(path, "w") as fh:
        fh.write(src)
    monkeypatch.setattr(codegen, "cache_dir", lambda: os.path.dirname(path))  # the folder passes
    monkeypatch.setattr(codegen, "_uid", lambda: os.getuid() + 1)  # the file's owner differs
    with pytest.raises(CacheError, match="is owned by uid"):
        load_generated(src)
    assert not any(name.startswith("sdpd_generated_") and getattr(m, "__file__", None) == path
                   for name, m in list(sys.modules.items()))


def test_symlink_as_file_refused(tmp_path):
    src = source(tmp_path)
    planted = tmp_path / "planted.py"
    planted.write_text(src)  # even the right content: sdpd does not follow links
    os.symlink(planted, generated_path(src))
    with pytest.raises(CacheError, match="not a regular file"):
        load_generated(src)


def test_cli_refuses_a_shared_cache_with_one_line(tmp_path):
    """Through the command line: a cache folder writable by others is exit 2 and one
    ``sdpd: error:`` line naming it, before anything runs."""
    import shutil
    import subprocess
    cache = tmp_path / "cache"
    (cache / "generated").mkdir(parents=True)
    (cache / "generated").chmod(0o777)
    exe = shutil.which("sdpd")
    cmd = ([exe] if exe else [sys.executable, "-m", "sdpd.cli"]) + [
        "run", "smoke", "--out", str(tmp_path / "out"), "--steps", "1", "-q"]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=300,
                       env=dict(os.environ, SDPD_CACHE_DIR=str(cache)))
    assert p.returncode == 2, p.stderr[-2000:]
    assert "Traceback" not in p.stderr
    errs = [line for line in p.stderr.splitlines() if line.startswith("sdpd: error:")]
    assert len(errs) == 1 and str(cache / "generated") in errs[0], p.stderr
