"""Fixtures that start JupyterLab and drive it with headless Chromium.

- ``lab_server``: JupyterLab on a free loopback port, no token, in temporary
  HOME / Jupyter directories, with mocaptutor's settings override
  (``mocaptutor/jupyter-config/``) applied and the repository on the kernel's path.
- ``chromium``: Debian's ``chromium`` launched through Playwright with the flags
  that give software WebGL (SwiftShader).
- ``lab_page``: a fresh page; ``open_notebook`` opens a notebook with ``?reset``.

Screenshots go to ``artifacts/browser/`` at the repository root.
Every browser test is marked ``browser`` and skipped when Chromium or
Playwright is missing; with ``MOCAPTUTOR_REQUIRE_BROWSER=1`` (set in CI) it fails instead.

The server's root holds copies of ``NOTEBOOK_FILES`` and of the repository's
``notebooks/`` directory (open those as ``notebooks/NAME.ipynb``); copies, so that
JupyterLab's autosave never writes outputs into the repository.
"""
from __future__ import annotations

import importlib
import json
import os
import shutil
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
ARTIFACTS = REPO / "artifacts" / "browser"

CHROMIUM_FLAGS = [
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
    "--enable-unsafe-swiftshader", "--use-angle=swiftshader",
]

#: Files copied next to the test notebooks in the server's root directory.
NOTEBOOK_FILES = ["explorer_demo.ipynb", "handmade.py", "lab_demo.ipynb"]
#: Directories of the repository copied into the server's root directory (same name).
NOTEBOOK_DIRS = ["notebooks"]

#: In CI a missing browser, JupyterLab or Playwright is a failure, not a skip.
REQUIRE_BROWSER = os.environ.get("MOCAPTUTOR_REQUIRE_BROWSER") == "1"


def _missing(reason: str):
    """Skip the test, or fail it when ``MOCAPTUTOR_REQUIRE_BROWSER=1``."""
    (pytest.fail if REQUIRE_BROWSER else pytest.skip)(reason)


def _import(module: str):
    try:
        return importlib.import_module(module)
    except ImportError as exc:
        _missing(f"{module} is not importable: {exc}")


def pytest_collection_modifyitems(config, items):
    for item in items:
        if HERE in Path(str(item.fspath)).resolve().parents:
            item.add_marker(pytest.mark.browser)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _get(url, timeout=5.0):
    with urllib.request.urlopen(url, timeout=timeout) as r:  # noqa: S310 - loopback only
        return r.status, r.read()


@pytest.fixture(scope="session")
def artifacts() -> Path:
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    return ARTIFACTS


def _start_server(tmp_path_factory, app):
    """Start ``jupyter lab`` or ``jupyter notebook``; yield its description."""
    base = tmp_path_factory.mktemp(app)
    home, cfg, data, runtime, root = (base / n for n in ("home", "config", "data", "runtime",
                                                          "notebooks"))
    for d in (home, cfg, data, runtime, root):
        d.mkdir()
    # the settings override, as `pip install mocaptutor` puts it under <prefix>/etc/jupyter
    shutil.copytree(REPO / "mocaptutor" / "jupyter-config" / "labconfig", cfg / "labconfig")
    for name in NOTEBOOK_FILES:
        shutil.copy(HERE / name, root / name)
    for name in NOTEBOOK_DIRS:
        if (REPO / name).is_dir():
            shutil.copytree(REPO / name, root / name,
                            ignore=shutil.ignore_patterns(".ipynb_checkpoints", "__pycache__"))
    port = _free_port()
    env = dict(os.environ)
    env.update(
        HOME=str(home), JUPYTER_CONFIG_DIR=str(cfg), JUPYTER_DATA_DIR=str(data),
        JUPYTER_RUNTIME_DIR=str(runtime), JUPYTERLAB_SETTINGS_DIR=str(home / "lab-user-settings"),
        JUPYTERLAB_WORKSPACES_DIR=str(home / "lab-workspaces"),
        PYTHONPATH=os.pathsep.join([str(REPO), env.get("PYTHONPATH", "")]).rstrip(os.pathsep),
        MPLBACKEND="Agg", PYDEVD_DISABLE_FILE_VALIDATION="1",
    )
    env.pop("JUPYTER_PATH", None)
    log_path = base / f"jupyter-{app}.log"
    log = open(log_path, "w")
    appclass = "LabApp" if app == "lab" else "JupyterNotebookApp"
    cmd = [
        sys.executable, "-m", "jupyter", app, "--no-browser",
        "--ServerApp.ip=127.0.0.1", f"--ServerApp.port={port}", "--ServerApp.port_retries=0",
        "--IdentityProvider.token=", "--ServerApp.password=",
        "--ServerApp.disable_check_xsrf=True", f"--ServerApp.root_dir={root}",
        f"--{appclass}.expose_app_in_browser=True", "--ServerApp.open_browser=False",
    ]
    if app == "lab":
        cmd += ["--LabApp.news_url=", "--LabApp.extension_manager=readonly"]
    if hasattr(os, "geteuid") and os.geteuid() == 0:
        cmd.append("--allow-root")
    proc = subprocess.Popen(cmd, env=env, stdout=log, stderr=subprocess.STDOUT, cwd=root)
    url = f"http://127.0.0.1:{port}"
    deadline = time.monotonic() + 60
    try:
        while True:
            if proc.poll() is not None:
                log.flush()
                pytest.fail(f"jupyter {app} exited:\n" + log_path.read_text()[-3000:])
            try:
                if _get(url + "/api/status")[0] == 200:
                    break
            except OSError:
                pass
            if time.monotonic() > deadline:
                pytest.fail(f"jupyter {app} did not answer within 60 s:\n"
                            + log_path.read_text()[-3000:])
            time.sleep(0.3)
        yield {"url": url, "root": root, "log": log_path, "env": env, "app": app}
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=15)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(timeout=5)
        log.close()
        if ARTIFACTS.exists():
            shutil.copy(log_path, ARTIFACTS / log_path.name)


@pytest.fixture(scope="session")
def lab_server(tmp_path_factory):
    """A running JupyterLab; yields ``{"url", "root", "log", "env", "app"}``."""
    _import("jupyterlab")
    yield from _start_server(tmp_path_factory, "lab")


@pytest.fixture(scope="session")
def notebook_server(tmp_path_factory):
    """A running Notebook 7 (skipped, or failed in CI, when it is missing)."""
    nb = _import("notebook")
    if int(nb.__version__.split(".")[0]) < 7:
        _missing(f"Notebook 7 or later is needed, found {nb.__version__}")
    yield from _start_server(tmp_path_factory, "notebook")


@pytest.fixture(scope="session")
def chromium():
    """Headless Chromium (Debian's package) through Playwright."""
    sync_api = _import("playwright.sync_api")
    exe = shutil.which("chromium") or shutil.which("chromium-browser")
    if exe is None:
        _missing("the chromium package is not installed (apt-get install -y chromium)")
    with sync_api.sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=exe, headless=True, args=CHROMIUM_FLAGS,
                                     timeout=60_000)
        try:
            yield browser
        finally:
            browser.close()


@pytest.fixture
def lab_page(chromium, artifacts, request):
    """A new browser page (1400x1000); console errors are kept in ``page.console_errors``."""
    context = chromium.new_context(viewport={"width": 1400, "height": 1000})
    page = context.new_page()
    page.set_default_timeout(30_000)
    page.console_errors = []
    page.on("console", lambda m: page.console_errors.append(m.text) if m.type == "error" else None)
    page.on("pageerror", lambda e: page.console_errors.append(str(e)))
    try:
        yield page
    finally:
        try:
            page.screenshot(path=str(artifacts / f"{request.node.name}-final.png"))
        except Exception:  # the page may already be gone
            pass
        (artifacts / f"{request.node.name}-console.txt").write_text(
            "\n".join(page.console_errors))
        context.close()


def open_notebook(page, server, name, timeout=60_000):
    """Open ``name`` (in JupyterLab or Notebook 7) and wait until its kernel is idle."""
    if server.get("app", "lab") == "lab":
        page.goto(f"{server['url']}/lab/tree/{name}?reset", timeout=timeout)
    else:
        page.goto(f"{server['url']}/notebooks/{name}", timeout=timeout)
    page.wait_for_selector(".jp-Notebook .jp-Cell", timeout=timeout)
    page.wait_for_function("() => window.jupyterapp !== undefined", timeout=timeout)
    wait_kernel_idle(page, timeout)


def wait_kernel_idle(page, timeout=60_000):
    """Wait until the current notebook's kernel exists and is idle."""
    page.wait_for_function(
        """() => {
            const w = window.jupyterapp.shell.currentWidget;
            const k = w && w.sessionContext && w.sessionContext.session
                      && w.sessionContext.session.kernel;
            return !!k && k.status === 'idle';
        }""",
        timeout=timeout,
    )


def run_all(page, timeout=120_000):
    """Run every cell (the Run > Run All Cells command) and wait for the kernel to finish."""
    page.evaluate("() => window.jupyterapp.commands.execute('notebook:run-all-cells')")
    # all execution counts filled and the kernel idle again
    page.wait_for_function(
        """() => {
            const w = window.jupyterapp.shell.currentWidget;
            if (!w || !w.content) return false;
            const cells = w.content.widgets.filter(c => c.model.type === 'code');
            const k = w.sessionContext.session && w.sessionContext.session.kernel;
            return cells.length > 0 && cells.every(c => c.model.executionCount !== null)
                   && !!k && k.status === 'idle';
        }""",
        timeout=timeout,
    )


def read_json(server, path):
    """GET a JSON document from the server (e.g. ``/lab/api/settings/...``)."""
    status, body = _get(server["url"] + path)
    assert status == 200
    return json.loads(body)
