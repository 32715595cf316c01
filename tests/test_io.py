"""Outputs are written whole or not at all, and never over a user's own files."""

import pytest

from gaitdyn.io import OUTPUT_MARK, OutputError, atomic_write, output_dir


def test_atomic_write_leaves_nothing_on_failure(tmp_path):
    target = tmp_path / "out.txt"
    with pytest.raises(RuntimeError):
        with atomic_write(target) as fh:
            fh.write("half")
            raise RuntimeError("boom")
    assert list(tmp_path.iterdir()) == []


def test_output_dir_keeps_the_old_folder_on_failure(tmp_path):
    target = tmp_path / "results"
    with output_dir(target) as tmp:
        (tmp / "a.txt").write_text("first")
    with pytest.raises(RuntimeError):
        with output_dir(target) as tmp:
            (tmp / "a.txt").write_text("second")
            raise RuntimeError("boom")
    assert (target / "a.txt").read_text() == "first"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["results"]


def test_output_dir_refuses_a_folder_it_did_not_write(tmp_path):
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "precious.txt").write_text("data")
    with pytest.raises(OutputError, match="not a gaitdyn output folder"):
        with output_dir(mine):
            pass
    assert (mine / "precious.txt").read_text() == "data"
    with output_dir(tmp_path / "ours") as tmp:
        (tmp / "x").write_text("1")
    assert (tmp_path / "ours" / OUTPUT_MARK).exists()
    with output_dir(tmp_path / "ours") as tmp:  # a gaitdyn folder is replaced
        (tmp / "y").write_text("2")
    assert sorted(p.name for p in (tmp_path / "ours").iterdir()) == [OUTPUT_MARK, "y"]
