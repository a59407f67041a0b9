"""``hltl_env.files``: atomic writes, the user's umask, one ``OutputError`` per failure."""

from __future__ import annotations

import ast
import errno
import os
import stat
from pathlib import Path

import pytest

import hltl_env.files as files
from hltl_env.errors import HLTLError
from hltl_env.files import (
    OutputError,
    check_writable,
    ensure_dir,
    open_atomic,
    write_bytes_atomic,
    write_text_atomic,
)


@pytest.fixture
def umask():
    """Set the process umask for one test, restore it after."""
    old = os.umask(0o022)
    yield lambda m: os.umask(m)
    os.umask(old)


def _mode(p: Path) -> int:
    return stat.S_IMODE(p.stat().st_mode)


def _leftovers(d: Path) -> list[str]:
    return sorted(p.name for p in d.iterdir() if p.name.endswith(".tmp"))


@pytest.mark.parametrize(("mask", "mode"), [(0o022, 0o644), (0o077, 0o600), (0o002, 0o664)])
def test_a_new_file_gets_the_users_umask(tmp_path, umask, mask, mode):
    umask(mask)
    assert files.umask() == mask
    p = write_text_atomic(tmp_path / "a" / "b" / "spec.yaml", "x: 1\n")  # parents created
    assert p.read_text() == "x: 1\n" and _mode(p) == mode


def test_an_existing_file_keeps_its_mode_and_a_symlink_its_target(tmp_path, umask):
    p = tmp_path / "f.json"
    p.write_text("old")
    p.chmod(0o640)
    write_text_atomic(p, "new")
    assert p.read_text() == "new" and _mode(p) == 0o640
    link = tmp_path / "link.json"
    link.symlink_to(p)
    write_text_atomic(link, "via link")
    assert link.is_symlink() and p.read_text() == "via link"


def test_an_error_while_writing_leaves_the_old_file_and_no_temporary(tmp_path):
    p = tmp_path / "plan.json"
    p.write_text("complete old plan")
    with pytest.raises(RuntimeError), open_atomic(p) as fh:
        fh.write(b"half of a new")
        raise RuntimeError("killed half-way")
    with pytest.raises(KeyboardInterrupt), open_atomic(p) as fh:
        fh.write(b"half")
        raise KeyboardInterrupt
    assert p.read_text() == "complete old plan" and _leftovers(tmp_path) == []


def test_a_full_disk_is_an_output_error_and_leaves_nothing(tmp_path, monkeypatch):
    def full(fd):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(files.os, "fsync", full)
    with pytest.raises(OutputError, match=r"cannot write .*new\.rrd: No space left on device"):
        write_bytes_atomic(tmp_path / "new.rrd", b"x" * 10_000)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="needs /dev/full")
def test_dev_full_is_written_in_place_and_fails_cleanly():
    with pytest.raises(OutputError, match="No space left on device"):
        write_text_atomic("/dev/full", "x" * 100_000)
    assert stat.S_ISCHR(os.stat("/dev/full").st_mode)  # never renamed over


def test_dev_null_stays_a_device():
    write_text_atomic(os.devnull, "discarded")
    assert stat.S_ISCHR(os.stat(os.devnull).st_mode)


@pytest.mark.parametrize("kind", ["directory", "under a file", "proc", "empty"])
def test_unwritable_targets_are_one_output_error(tmp_path, kind):
    (tmp_path / "file").write_text("")
    target = {"directory": str(tmp_path), "under a file": str(tmp_path / "file" / "x.yaml"),
              "proc": "/proc/hltl-x.yaml", "empty": ""}[kind]
    if kind == "proc" and not Path("/proc/self").exists():
        pytest.skip("needs /proc")
    for fn in (lambda: write_text_atomic(target, "x"), lambda: check_writable(target)):
        with pytest.raises(OutputError) as e:
            fn()
        assert isinstance(e.value, HLTLError) and "\n" not in str(e.value)
        assert str(target) in str(e.value) or kind == "empty"
    assert (tmp_path / "file").read_text() == "" and _leftovers(tmp_path) == []


def test_check_writable_creates_the_directories_and_writes_nothing(tmp_path):
    p = check_writable(tmp_path / "a" / "b" / "out.rrd")
    assert p.parent.is_dir() and list(p.parent.iterdir()) == []
    p.write_text("")
    with pytest.raises(OutputError, match="a file of that name exists"):
        ensure_dir(p)


def test_files_is_a_bottom_layer_module():
    """Every layer may import it, so it imports nothing of the package but errors."""
    tree = ast.parse(Path(files.__file__).read_text(encoding="utf-8"))
    mods = {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)}
    mods |= {a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
    assert {m for m in mods if m and m.startswith("hltl_env")} == {"hltl_env.errors"}


@pytest.mark.parametrize("sig, code", [("SIGTERM", -15), ("SIGINT", 130), ("SIGHUP", -1)])
def test_a_stop_signal_during_a_write_leaves_no_temporary_file(tmp_path, sig, code):
    """SIGTERM (timeout, kill) and SIGHUP end the process as before (killed by the signal) and
    SIGINT raises KeyboardInterrupt, but none leaves the half-written ``.x.*.tmp`` behind."""
    import signal
    import subprocess
    import sys

    target = tmp_path / "out" / "plan.json"
    child = (
        "import sys, time\n"
        "from hltl_env.files import open_atomic\n"
        "try:\n"
        f"    with open_atomic({str(target)!r}) as fh:\n"
        "        fh.write(b'x' * 100000)\n"
        "        print('writing', flush=True)\n"
        "        time.sleep(60)\n"
        "except KeyboardInterrupt:\n"
        "    sys.exit(130)\n")
    def defaults() -> None:  # a background job (nohup, `&`) starts with SIGINT/SIGHUP ignored
        for s in (signal.SIGINT, signal.SIGHUP):
            signal.signal(s, signal.SIG_DFL)

    p = subprocess.Popen([sys.executable, "-c", child], stdout=subprocess.PIPE, text=True,
                         preexec_fn=defaults)
    assert p.stdout.readline() == "writing\n"
    assert [f.name.endswith(".tmp") for f in target.parent.iterdir()] == [True]
    p.send_signal(getattr(signal, sig))
    rc = p.wait(timeout=60)
    assert rc == (code if code != -1 else -signal.SIGHUP)
    assert list(target.parent.iterdir()) == []


def test_an_ignored_signal_stays_ignored_and_the_handlers_are_restored(tmp_path):
    import signal

    old = signal.signal(signal.SIGHUP, signal.SIG_IGN)
    try:
        before = {s: signal.getsignal(s) for s in files._STOP_SIGNALS}
        with files.open_atomic(tmp_path / "a.txt", "w") as fh:
            assert signal.getsignal(signal.SIGHUP) == signal.SIG_IGN
            assert signal.getsignal(signal.SIGTERM) not in (signal.SIG_DFL, before[signal.SIGTERM])
            fh.write("a")
        assert {s: signal.getsignal(s) for s in files._STOP_SIGNALS} == before
        assert (tmp_path / "a.txt").read_text() == "a"
    finally:
        signal.signal(signal.SIGHUP, old)
