"""Outputs are written atomically, with ordinary permissions, never over an input."""

import os
import stat

import pandas as pd
import pytest

from bondlab._files import atomic_write, ensure_out_dir, write_table
from bondlab.errors import InputError


def test_atomic_write_and_tables(tmp_path):
    out = ensure_out_dir(tmp_path / "out")
    paths = write_table(pd.DataFrame({"t_s": [0.0, 1.0]}), out, "front")
    assert [p.name for p in paths] == ["front.csv", "front.parquet"]
    assert pd.read_parquet(paths[1])["t_s"].tolist() == [0.0, 1.0]
    umask = os.umask(0)
    os.umask(umask)
    assert stat.S_IMODE(paths[0].stat().st_mode) == 0o666 & ~umask
    assert sorted(p.name for p in out.iterdir()) == ["front.csv", "front.parquet"]  # no temp


def test_failed_writer_leaves_nothing(tmp_path):
    def boom(path):
        path.write_text("half")
        raise RuntimeError("disk full")

    with pytest.raises(RuntimeError):
        atomic_write(tmp_path / "x.csv", boom)
    assert list(tmp_path.iterdir()) == []


def test_out_dir_must_not_be_a_file(tmp_path):
    f = tmp_path / "f"
    f.write_text("")
    with pytest.raises(InputError, match="--out"):
        ensure_out_dir(f)


def test_sigterm_while_writing_removes_the_temp_file(tmp_path):
    import signal

    from bondlab.errors import Terminated

    def interrupted(path):
        path.write_text("half")
        os.kill(os.getpid(), signal.SIGTERM)  # handled here, as an exception

    before = signal.getsignal(signal.SIGTERM)
    with pytest.raises(Terminated) as err:
        atomic_write(tmp_path / "x.png", interrupted)
    assert err.value.signum == signal.SIGTERM
    assert list(tmp_path.iterdir()) == []
    assert signal.getsignal(signal.SIGTERM) is before  # the handler is restored


def test_failed_session_removes_what_it_wrote_and_the_folders_it_made(tmp_path):
    from bondlab._files import output_session

    old = tmp_path / "old"
    old.mkdir()
    (old / "keep.txt").write_text("from an earlier run")
    with pytest.raises(RuntimeError), output_session():
        new = ensure_out_dir(tmp_path / "a" / "b")
        atomic_write(new / "x.csv", lambda p: p.write_text("1"))
        atomic_write(ensure_out_dir(old) / "y.csv", lambda p: p.write_text("2"))
        raise RuntimeError("the command failed")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["old"]
    assert [p.name for p in old.iterdir()] == ["keep.txt"]
    with pytest.raises(RuntimeError), output_session(keep_written=True):  # a batch
        atomic_write(ensure_out_dir(tmp_path / "batch") / "r.json", lambda p: p.write_text(""))
        ensure_out_dir(tmp_path / "empty")
        raise RuntimeError("interrupted")
    assert (tmp_path / "batch" / "r.json").is_file() and not (tmp_path / "empty").exists()


def test_out_dir_that_cannot_be_made_or_written(tmp_path):
    with pytest.raises(InputError, match="^--out: DIR: expected a folder that can be created"):
        ensure_out_dir("/proc/bondlab-test/x")
    with pytest.raises(InputError, match="^OUT: DIR: expected a folder that is not an input"):
        ensure_out_dir(tmp_path, (tmp_path,), option="OUT")
