"""The script editor: its traits, and the bundle that ships with its licence."""
import json
from pathlib import Path

import pytest

pytest.importorskip("anywidget")

from mocaptutor.widgets.editor import BUNDLE, CodeEditor  # noqa: E402

JS = Path(__file__).resolve().parents[1] / "js"


def test_traits():
    ed = CodeEditor(text="position root RHIP LHIP .5")
    assert ed.text == "position root RHIP LHIP .5"
    assert (ed.error_line, ed.warning_lines, ed.debounce_ms) == (0, [], 150)
    ed.error_line = 3
    ed.warning_lines = [1, 2]
    state = ed.get_state()
    assert state["error_line"] == 3 and state["warning_lines"] == [1, 2] and state["text"] == ed.text


def test_bundle_pins_and_licence():
    assert BUNDLE.is_file() and BUNDLE.stat().st_size > 100_000
    assert "export" in BUNDLE.read_text()[-200:] or "export{" in BUNDLE.read_text()
    pkg = json.loads((JS / "package.json").read_text())
    for name, version in pkg["devDependencies"].items():
        assert version[0].isdigit(), f"{name} is not pinned exactly: {version}"
    lock = json.loads((JS / "package-lock.json").read_text())
    licence = (BUNDLE.parent / "LICENSE-codemirror.txt").read_text()
    assert "MIT License" in licence and "Marijn Haverbeke" in licence
    for path, meta in lock["packages"].items():
        if not path or "esbuild" in path:
            continue   # the build tool is not in the bundle
        name = path.replace("node_modules/", "")
        assert f"{name} {meta['version']} ({meta.get('license')})" in licence, name
        assert meta.get("license") == "MIT", name
