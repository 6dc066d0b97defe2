"""Atomic output: temporary file + rename, refusal to overwrite inputs, nothing left on failure."""
from __future__ import annotations

import os

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mocaptutor.errors import DataError
from mocaptutor.io.safe import atomic_output, refuse_overwrite, same_file, write_text


def test_writes_and_replaces(tmp_path):
    out = tmp_path / "a.txt"
    write_text(out, "one\n")
    write_text(out, "two\n")
    assert out.read_text() == "two\n"
    assert os.listdir(tmp_path) == ["a.txt"]


def test_failure_leaves_no_partial_file_and_keeps_the_old_one(tmp_path):
    out = tmp_path / "a.txt"
    out.write_text("old")
    with pytest.raises(RuntimeError):
        with atomic_output(out) as tmp:
            with open(tmp, "w") as f:
                f.write("half")
            raise RuntimeError("writer crashed")
    assert out.read_text() == "old"
    assert os.listdir(tmp_path) == ["a.txt"]
    new = tmp_path / "b.txt"
    with pytest.raises(KeyboardInterrupt):
        with atomic_output(new) as tmp:
            raise KeyboardInterrupt
    assert not new.exists() and os.listdir(tmp_path) == ["a.txt"]


def test_temporary_file_is_in_the_same_directory_with_the_suffix(tmp_path):
    with atomic_output(tmp_path / "x.c3d", suffix=".c3d") as tmp:
        assert os.path.dirname(tmp) == str(tmp_path) and tmp.endswith(".c3d")
        open(tmp, "w").close()


def test_writer_that_removes_its_file(tmp_path):
    with pytest.raises(DataError, match="no file"):
        with atomic_output(tmp_path / "x.txt") as tmp:
            os.unlink(tmp)
    assert not os.listdir(tmp_path)


def test_refuses_inputs_by_any_spelling(tmp_path):
    inp = tmp_path / "in.c3d"
    inp.write_bytes(b"data")
    (tmp_path / "sub").mkdir()
    link = tmp_path / "link.c3d"
    link.symlink_to(inp)
    hard = tmp_path / "hard.c3d"
    os.link(inp, hard)
    for spelling in (inp, tmp_path / "sub" / ".." / "in.c3d", link, hard, str(inp)):
        with pytest.raises(DataError, match="refusing to overwrite the input"):
            write_text(spelling, "x", inputs=[inp])
    assert inp.read_bytes() == b"data"
    refuse_overwrite(tmp_path / "other.c3d", [inp, None])


def test_same_file_for_missing_paths(tmp_path):
    assert same_file(tmp_path / "a" / ".." / "n.txt", tmp_path / "n.txt")
    assert not same_file(tmp_path / "n.txt", tmp_path / "m.txt")


def test_bad_directories(tmp_path):
    with pytest.raises(DataError, match="does not exist"):
        write_text(tmp_path / "nope" / "a.txt", "x")
    with pytest.raises(DataError, match="is a directory"):
        write_text(tmp_path, "x")


def test_permissions_are_those_of_a_new_file(tmp_path):
    out = tmp_path / "p.txt"
    write_text(out, "x")
    umask = os.umask(0)
    os.umask(umask)
    assert (out.stat().st_mode & 0o777) == (0o666 & ~umask)


@settings(max_examples=30, deadline=None)
@given(st.text())
def test_text_round_trip(text):
    import tempfile

    with tempfile.TemporaryDirectory() as d:
        out = os.path.join(d, "t.txt")
        write_text(out, text)
        with open(out, encoding="utf-8", newline="\n") as f:
            assert f.read() == text
