"""The script-lab benchmark runs at a small size and prints its whole table (no timing checks)."""
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

pytest.importorskip("pythreejs")
pytest.importorskip("anywidget")

from benchmarks import lab as bench  # noqa: E402


def test_lab_benchmark_small(tmp_path):
    rows = bench.measure(edits=2, frames=240, log=lambda msg: None)
    by = {r["edit"]: r for r in rows}
    assert set(by) == {"last", "first"}
    assert all(r["commands"] == 20 and r["frames"] == 240 for r in rows)
    assert by["last"]["recomputed"] == 1          # only the edited command
    assert 1 < by["first"]["recomputed"] < 20     # what depends on the root, not the pass-1 knee
    text = bench.report(rows)
    for col, _ in bench.COLUMNS:
        assert col in text
    assert "edit of the last line" in text and "edit of the first line" in text
    md = tmp_path / "RESULTS.md"
    md.write_text("# results\n\nother sections\n")
    bench.write_results(rows, md)
    bench.write_results(rows, md)                 # replaced, not added twice
    out = md.read_text()
    assert out.count(bench.MARK_BEGIN) == 1 and "other sections" in out
    assert "| edit | frames |" in out
