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
