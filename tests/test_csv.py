"""CSV output: layout, header naming the Euler sequence, values equal to the result."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import mocaptutor as mt
from mocaptutor.io.c3d import read_c3d
from mocaptutor.io.csv import angle_columns, result_table, write_csv

ROOT = Path(__file__).resolve().parents[1]
LEG = ROOT / "data" / "scripts" / "chapter_leg.mcs"
WALK = ROOT / "data" / "synthetic" / "walk.c3d"


@pytest.fixture(scope="module")
def result():
    return mt.run(mt.load_script(LEG), read_c3d(WALK))


def test_angle_columns():
    assert angle_columns("rknee", "ZXY") == ["rknee.Z", "rknee.X", "rknee.Y"]
    assert angle_columns("k", "zxy") == ["k.z", "k.x", "k.y"]
    assert angle_columns("k", "ZXZ") == ["k.Z1", "k.X", "k.Z2"]


def test_csv_reads_back_equal(result, tmp_path):
    out = tmp_path / "walk.csv"
    write_csv(result, out)
    header = out.read_text().splitlines()[0].split(",")
    assert header[:5] == ["frame", "time", "root.x", "root.y", "root.z"]
    assert "rknee.Z" in header and header.index("rknee.Z") + 2 == header.index("rknee.Y")
    data = np.genfromtxt(out, delimiter=",", skip_header=1)
    F = result.trial.n_frames
    assert data.shape == (F, len(header))
    np.testing.assert_array_equal(data[:, 0], result.trial.first_frame + np.arange(F))
    np.testing.assert_allclose(data[:, 1], np.arange(F) / result.trial.rate)
    for name in result.names:
        i = header.index(f"{name}.x")
        np.testing.assert_allclose(data[:, i : i + 3], result.position(name), rtol=1e-12, atol=1e-12)
    for j in result.joints:
        i = header.index(f"{j.name}.{j.sequence[0]}")
        np.testing.assert_allclose(data[:, i : i + 3], result.angles(j.name), rtol=1e-12, atol=1e-9)


def test_missing_values_are_empty_cells(tmp_path):
    result = mt.run(mt.load_script(LEG), read_c3d(ROOT / "data" / "synthetic" / "straight_leg.c3d"))
    cols, values = result_table(result)
    out = tmp_path / "s.csv"
    write_csv(result, out)
    lines = out.read_text().splitlines()
    bad = np.asarray(result.singular("rknee"))
    assert bad.any(), "the straight-leg trial should make the knee singular"
    k = int(np.flatnonzero(bad)[0])
    cells = lines[1 + k].split(",")
    i = cols.index("rknee.x")
    assert cells[i] == "" and np.isnan(values[k, i])
    assert "nan" not in out.read_text().lower()
