"""The replay in a real headless Chromium (software WebGL): scene content, animation, pixels, network.

Needs Debian's ``chromium`` and Playwright's Python package (never ``playwright install``). Without
them the tests skip, except with ``CI=true`` where a missing browser is a failure.
"""

import io
import os
import shutil
from urllib.parse import urlparse

import numpy as np
import pinocchio as pin
import pytest

from gaitdyn.datasets import generate_trial
from gaitdyn.models import load
from gaitdyn.passive import compass_walker, find_gait
from gaitdyn.passive.replay import walk
from gaitdyn.viz.replay import ReplayServer, write_html
from gaitdyn.viz.scene import build_scene

ON_CI = os.environ.get("CI", "").lower() in ("1", "true", "yes")
# ISB (X forward, Y up, Z right) seen in meshcat's Z-up world: (x, y, z) -> (x, -z, y).
ISB_IN_MESHCAT = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])
CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
ARGS = ["--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--no-sandbox",
        "--disable-background-networking", "--disable-component-update", "--no-first-run", "--disable-sync"]


def _missing(msg):
    if ON_CI:
        pytest.fail(msg + " (CI=true: browser tests may not skip)")
    pytest.skip(msg)


@pytest.fixture(scope="module")
def browser():
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        _missing("playwright (Python) is not installed")
    if not os.access(CHROMIUM, os.X_OK):
        _missing(f"chromium not found at {CHROMIUM} (apt-get install chromium)")
    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, headless=True, args=ARGS)
        yield b
        b.close()


@pytest.fixture(scope="module")
def body7_10s():
    return generate_trial(n_cycles=9).trajectory()  # 10.8 s


def _open(browser, url, allowed_schemes):
    page = browser.new_page(viewport={"width": 640, "height": 480})
    requests, errors = [], []
    page.on("pageerror", lambda e: errors.append(str(e)))

    def route(r):
        requests.append(r.request.url)
        if urlparse(r.request.url).scheme in allowed_schemes:
            r.continue_()
        else:
            r.abort()

    page.route("**/*", route)
    page.on("request", lambda r: requests.append(r.url))
    page.goto(url)
    page.wait_for_function("window.gaitdynReady && window.gaitdynReady()", timeout=30_000)
    page.wait_for_function("viewer.animator.actions.length > 0", timeout=10_000)
    return page, requests, errors


def _meshes_under(page, path):
    return page.evaluate("""(path) => { let n = 0;
        viewer.scene_tree.find(path).object.traverse(o => { if (o.isMesh) n++; }); return n; }""", path)


def _world_position(page, path, t):
    """Seek the animation to t; the mesh's origin in meshcat's (Z-up) world, m."""
    m, s = page.evaluate("""([path, t]) => {
        viewer.animator.pause(); viewer.animator.seek(t); viewer.scene.updateMatrixWorld(true);
        const o = viewer.scene_tree.find(path.concat(["<object>"])).object;
        return [Array.from(o.matrixWorld.elements), Array.from(viewer.scene.matrixWorld.elements)]; }""",
                         [path, t])
    world = np.array(m).reshape(4, 4).T[:, 3]         # three.js world (Y up)
    scene_to_world = np.array(s).reshape(4, 4).T      # the viewer's Z-up -> Y-up rotation
    return np.linalg.solve(scene_to_world, world)[:3]


def _expected(traj, scene, geom_name, k):
    model, data, visual = load(traj.urdf)
    gdata = visual.createData()
    pin.forwardKinematics(model, data, traj.q[k])
    pin.updateGeometryPlacements(model, data, visual, gdata)
    gid = visual.getGeometryId(geom_name)
    return ISB_IN_MESHCAT @ gdata.oMg[gid].translation + scene.origin


def _pixels(page):
    from PIL import Image

    page.evaluate("viewer.render()")
    return np.asarray(Image.open(io.BytesIO(page.screenshot())).convert("RGB"), float)


def _check_page(page, traj, scene, foot, samples):
    model, _, visual = load(traj.urdf)
    model_path = ["meshcat", "gaitdyn", "model"]
    assert _meshes_under(page, model_path) == len(visual.geometryObjects)
    for g in visual.geometryObjects:  # exactly one mesh per visual geometry, where the scene says
        assert _meshes_under(page, list(scene.geometry_paths[g.name])) == 1
    assert page.evaluate("viewer.animator.duration") == pytest.approx(scene.duration, abs=1e-3)
    path = list(scene.geometry_paths[foot])
    (k0, k1) = samples
    p0 = _world_position(page, path, float(traj.time[k0] - traj.time[0]))
    p1 = _world_position(page, path, float(traj.time[k1] - traj.time[0]))
    e0, e1 = _expected(traj, scene, foot, k0), _expected(traj, scene, foot, k1)
    assert np.linalg.norm(e1 - e0) > 0.05  # the foot does move between the two times
    np.testing.assert_allclose(p0, e0, atol=0.01)
    np.testing.assert_allclose(p1, e1, atol=0.01)
    np.testing.assert_allclose(p1 - p0, e1 - e0, atol=0.01)
    # Pixels: a drawn model, not a blank page (and not just the background gradient).
    shown = _pixels(page)
    assert shown.std() > 10
    page.evaluate("""() => { viewer.scene_tree.find(["meshcat", "gaitdyn", "model"]).object.visible = false; }""")
    hidden = _pixels(page)
    changed = (np.abs(shown - hidden).sum(axis=2) > 30).mean()
    assert changed > 0.001, f"only {changed:.4%} of the pixels belong to the model"


def test_body7_html_in_browser(browser, body7_10s, tmp_path):
    out = tmp_path / "body7.html"
    scene = build_scene(body7_10s)
    write_html(scene, out)
    size = out.stat().st_size
    assert size <= 10 * 1024 * 1024, f"{size / 1e6:.1f} MB"
    page, requests, errors = _open(browser, out.as_uri(), {"file", "data"})
    try:
        assert not errors
        _check_page(page, body7_10s, scene, "foot_r_0", (100, 130))  # right swing
        assert requests and all(urlparse(u).scheme in ("file", "data") for u in requests), requests
    finally:
        page.close()


def test_compass_html_in_browser(browser, tmp_path):
    traj = walk(find_gait(compass_walker(), 0.05), 3)
    out = tmp_path / "compass.html"
    scene = build_scene(traj)
    write_html(scene, out)
    page, requests, errors = _open(browser, out.as_uri(), {"file", "data"})
    try:
        assert not errors
        _check_page(page, traj, scene, "leg_b_0", (0, 50))
        assert all(urlparse(u).scheme in ("file", "data") for u in requests), requests
    finally:
        page.close()


def test_live_server_page(browser, synthetic_trial):
    traj = synthetic_trial.trajectory()
    with ReplayServer(traj) as server:
        page, requests, errors = _open(browser, server.url, {"http", "ws"})
        try:
            assert not errors
            _check_page(page, traj, server.scene, "foot_l_0", (10, 60))
            assert server.clients == 1
            origin = urlparse(server.url).netloc
            assert all(urlparse(u).netloc == origin for u in requests), requests
        finally:
            page.close()
