"""Watch a trajectory in the browser: a self-contained HTML file, or a live viewer on loopback.

Both show the same :class:`~gaitdyn.viz.scene.Scene` with meshcat's own three.js viewer (the
``main.min.js`` shipped in the meshcat wheel).

- :func:`write_html` writes one file that needs no server and no network: the viewer's script and
  every drawing command are inlined (the commands as base64 msgpack, decoded synchronously in
  order, the same bytes meshcat's ``static_html()`` would embed). It plays at real speed and loops.
- :class:`ReplayServer` (and :func:`serve`, which blocks until Ctrl-C) runs the live viewer in this
  Python process: a tornado server on a background thread, bound to ``127.0.0.1`` only, on a free
  port unless one is given. It serves the viewer page at ``/``, the script at ``/main.min.js`` and
  the scene over a websocket at ``/ws``. Unlike meshcat's stock ``Visualizer()``, which starts a
  ``meshcat-server`` subprocess whose HTTP port listens on every interface, nothing here outlives
  the Python process: closing the server (or the process exiting, or being interrupted) closes its
  socket. No call waits for a browser to connect (meshcat's ``vis.wait()`` would block forever).

Both pages carry their own controls over meshcat's viewer: the trial's name as a title, a legend
(right red, left blue, an arrow is the ground reaction force, the yellow ball the centre of mass), a
play/pause button, a time slider and a readout of the time, or of the percent of the gait cycle
where the scene knows the cycles (:attr:`~gaitdyn.viz.scene.Scene.cycles`). The camera follows the
walker along the walkway (it keeps the user's own orbit and zoom).

In either page ``window.gaitdynReady()`` turns true once the whole scene has been applied, and
``window.gaitdyn`` describes it (``duration``, ``origin``, ``geometryPaths``, ``jointPaths``,
``cycles``, ``followPath``, ``slope``).

Security of the live server: it listens on ``127.0.0.1`` only, and answers only requests whose
``Host`` header names that server (``127.0.0.1``, ``localhost`` or ``[::1]`` with its port; any
other host gets ``421 Misdirected Request``), which defeats DNS rebinding (a foreign page whose name
resolves to 127.0.0.1 still sends its own name as ``Host``). The websocket also refuses (403) an
``Origin`` other than those same three ``http://`` origins. A request without ``Origin`` is
accepted: every browser sends one on a websocket, so its absence means a non-browser client (a
script on this machine), which could read the page anyway.

Examples
--------
>>> import numpy as np, tempfile, pathlib
>>> from gaitdyn.models import compass
>>> from gaitdyn.trajectory import Trajectory
>>> traj = Trajectory(compass(), np.linspace(0, 1, 11), np.zeros((11, 2)))
>>> out = pathlib.Path(tempfile.mkdtemp()) / "replay.html"
>>> write_html(traj, out)
>>> out.stat().st_size > 800_000   # the viewer's script is inlined
True
>>> with ReplayServer(traj) as server:
...     server.url.startswith("http://127.0.0.1:")
True
>>> serve(traj, open_browser=True)   # doctest: +SKIP
"""

from __future__ import annotations

import asyncio
import base64
import errno
import html as _html
import json
import os
import socket
import threading
import webbrowser
from pathlib import Path

from gaitdyn.errors import GaitdynError
from gaitdyn.io import atomic_write
from gaitdyn.stopping import stop_on_signals
from gaitdyn.trajectory import Trajectory
from gaitdyn.viz.scene import Scene, build_scene

HOST = "127.0.0.1"
#: Host names the live server answers to (with its own port): loopback only.
LOOPBACK_NAMES = ("127.0.0.1", "localhost", "[::1]")


class ReplayServerError(GaitdynError, OSError):
    """The live viewer cannot listen: a port out of range, busy, or not allowed."""

_VIEWER_JS = Path(__import__("meshcat").__file__).parent / "viewer" / "dist" / "main.min.js"

_PAGE = """<!DOCTYPE html>
<html>
<head><meta charset="utf-8"><title>{title}</title>
<style>
body {{ margin: 0; font: 14px/1.3 system-ui, sans-serif; }}
#meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}
#gaitdyn-title {{ position: fixed; top: 10px; left: 12px; font-size: 18px; font-weight: 600; color: #222;
  background: rgba(255,255,255,0.8); padding: 4px 10px; border-radius: 4px; }}
#gaitdyn-legend {{ position: fixed; top: 48px; left: 12px; color: #222; background: rgba(255,255,255,0.8);
  padding: 4px 10px; border-radius: 4px; }}
#gaitdyn-legend span.key {{ display: inline-block; width: 12px; height: 12px; border-radius: 2px;
  margin: 0 4px 0 10px; vertical-align: -1px; }}
#gaitdyn-controls {{ position: fixed; left: 12px; right: 12px; bottom: 12px; display: flex; gap: 10px;
  align-items: center; background: rgba(255,255,255,0.85); padding: 6px 10px; border-radius: 4px; }}
#gaitdyn-play {{ min-width: 5.5em; font: inherit; padding: 3px 8px; }}
#gaitdyn-slider {{ flex: 1; }}
#gaitdyn-readout {{ min-width: 15em; font-variant-numeric: tabular-nums; }}
</style>
</head>
<body>
<div id="meshcat-pane"></div>
<div id="gaitdyn-title">{title}</div>
<div id="gaitdyn-legend" aria-label="legend">{legend}</div>
<div id="gaitdyn-controls">
<button id="gaitdyn-play" type="button" aria-label="play or pause">Pause</button>
<input id="gaitdyn-slider" type="range" min="0" max="1000" step="1" value="0" aria-label="time">
<span id="gaitdyn-readout">0.00 s</span>
</div>
{script}
<script>
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
window.gaitdyn = {info};
{body}
</script>
<script>
{controls}
</script>
</body>
</html>
"""

# The page's own controls over meshcat's animator: play/pause, a slider over the whole animation,
# a readout (percent of the gait cycle inside a known cycle, time otherwise), and a camera that
# follows the walker forward (and down the slope), keeping the user's own orbit and zoom.
_CONTROLS = """(function () {
  var info = window.gaitdyn, button = document.getElementById("gaitdyn-play");
  var slider = document.getElementById("gaitdyn-slider"), readout = document.getElementById("gaitdyn-readout");
  var followed = null, last = null, here = new MeshCat.THREE.Vector3();
  function anim() { return viewer.animator; }
  function now() { var a = anim(); return a.actions.length ? a.actions[0].time : 0; }
  function label(t) {
    var text = t.toFixed(2) + " s of " + info.duration.toFixed(2) + " s";
    for (var i = 0; i < info.cycles.length; i++) {
      var c = info.cycles[i];
      if (t >= c.start && t < c.end) {
        return c.side + " gait cycle " + (100 * (t - c.start) / (c.end - c.start)).toFixed(0) + " % (" + text + ")";
      }
    }
    return text;
  }
  function show() {
    var t = now();
    if (info.duration > 0) { slider.value = Math.round(1000 * t / info.duration); }
    readout.textContent = label(t);
    button.textContent = anim().playing ? "Pause" : "Play";
  }
  function follow() {
    if (!followed) {
      var node = info.followPath && viewer.scene_tree.find(info.followPath.concat(["<object>"]));
      followed = node ? node.object : null;
      if (!followed) { return; }
    }
    followed.getWorldPosition(here);
    if (last === null) { last = viewer.controls.target.x; }  // first: bring the walker to the centre
    if (here.x !== last) {
      var dx = here.x - last, dy = -Math.tan(info.slope) * dx;
      viewer.camera.position.x += dx; viewer.camera.position.y += dy;
      viewer.controls.target.x += dx; viewer.controls.target.y += dy;
      viewer.controls.update(); viewer.set_dirty();
    }
    last = here.x;
  }
  button.addEventListener("click", function () {
    if (anim().playing) { anim().pause(); } else { anim().play(); }
    show();
  });
  slider.addEventListener("input", function () {
    anim().pause();
    anim().seek(slider.value / 1000 * info.duration);
    follow();
    show();
  });
  // Right after meshcat's animator has moved the scene, before the frame is drawn.
  var update = viewer.animator.update.bind(viewer.animator);
  viewer.animator.update = function () { update(); if (window.gaitdynReady()) { follow(); show(); } };
  window.gaitdyn.now = now;
})();
"""

_STATIC_BODY = """(function () {
  var commands = [
__COMMANDS__
  ];
  for (var i = 0; i < commands.length; i++) {
    var text = atob(commands[i]);
    var bytes = new Uint8Array(text.length);
    for (var k = 0; k < text.length; k++) { bytes[k] = text.charCodeAt(k); }
    viewer.handle_command_bytearray(bytes);
  }
  window.gaitdyn.applied = commands.length;
})();
window.gaitdynReady = function () { return window.gaitdyn.applied === window.gaitdyn.commands; };
"""

_LIVE_BODY = """viewer.connect("ws://" + location.host + "/ws");
window.gaitdynReady = function () { return viewer.num_messages_received >= window.gaitdyn.commands; };
"""


def _scene(source, **options) -> Scene:
    if isinstance(source, Scene):
        if options:
            raise TypeError("options apply when building a scene, not to a Scene already built")
        return source
    if isinstance(source, (str, os.PathLike)):
        source = Trajectory.load(source)
    return build_scene(source, **options)


def _info(scene: Scene) -> str:
    text = json.dumps({
        "commands": len(scene.commands),
        "duration": scene.duration,
        "origin": [float(x) for x in scene.origin],
        "geometryPaths": {k: list(v) for k, v in scene.geometry_paths.items()},
        "jointPaths": {k: list(v) for k, v in scene.joint_paths.items()},
        "cycles": [{"side": side, "start": start, "end": end} for side, start, end in scene.cycles],
        "followPath": list(scene.follow_path) if scene.follow_path else None,
        "slope": scene.slope,
    })
    return text.replace("<", "\\u003c")  # no "</script>" can end the script early


def _hex(rgb) -> str:
    return "#" + "".join(f"{min(255, max(0, round(255 * c))):02x}" for c in rgb)


def _page(scene: Scene, title: str, script: str, body: str) -> str:
    from gaitdyn.viz.scene import COM_RGB, FOOT_COLOURS

    legend = (f'<span class="key" style="background:{_hex(FOOT_COLOURS["r"])}"></span>right'
              f'<span class="key" style="background:{_hex(FOOT_COLOURS["l"])}"></span>left')
    if scene.drawn.get("com"):
        legend += f'<span class="key" style="background:{_hex(COM_RGB)};border-radius:6px"></span>centre of mass'
    if scene.drawn.get("grf"):
        legend += '<span style="margin-left:10px">arrow = ground reaction force</span>'
    return _PAGE.format(title=_html.escape(title), legend=legend, script=script, info=_info(scene), body=body,
                        controls=_CONTROLS)


def html(source, /, *, title: str = "gaitdyn replay", **options) -> str:
    """The replay as one self-contained HTML document (str).

    Parameters
    ----------
    source : Trajectory, Scene or path of a trajectory ``.npz``
    title : str, keyword-only
        The trial's name: the page's title and its heading (HTML-escaped here).
    **options
        Passed to :func:`~gaitdyn.viz.scene.build_scene` (``meshes``, ``force_scale``, ``urdf``, ``com``,
        ``cycles``).

    Examples
    --------
    >>> import numpy as np
    >>> from gaitdyn.models import compass
    >>> from gaitdyn.trajectory import Trajectory
    >>> page = html(Trajectory(compass(), np.linspace(0, 1, 11), np.zeros((11, 2))), title="walk <1>")
    >>> "<title>walk &lt;1&gt;</title>" in page, 'id="gaitdyn-play"' in page
    (True, True)
    """
    scene = _scene(source, **options)
    commands = ",\n".join(f'"{base64.b64encode(c).decode("ascii")}"' for c in scene.commands)
    script = "<script>\n" + _VIEWER_JS.read_text(encoding="utf-8") + "\n</script>"
    return _page(scene, title, script, _STATIC_BODY.replace("__COMMANDS__", commands))


def write_html(source, path: str | os.PathLike, /, **options) -> None:
    """Write the replay as a self-contained HTML file (atomically: no partial file on failure).

    Parameters
    ----------
    source : Trajectory, Scene or path of a trajectory ``.npz``
    path : path-like
        The ``.html`` file to write; its folder must exist.
    **options
        As for :func:`html` (``title`` included).
    """
    text = html(source, **options)
    with atomic_write(path, "w") as fh:
        fh.write(text)


def check_port(port) -> int:
    """A TCP port number from 0 to 65535 (0: let the system pick a free one).

    Parameters
    ----------
    port : int or str
        The number, or its decimal text (as typed after ``--port``).

    Raises
    ------
    ReplayServerError
        When ``port`` is not a whole number in that range.

    Examples
    --------
    >>> check_port("8080"), check_port(0)
    (8080, 0)
    >>> check_port(70000)
    Traceback (most recent call last):
    ...
    gaitdyn.viz.replay.ReplayServerError: port must be a whole number from 0 to 65535 (0 picks a free one), got 70000
    """
    text = str(port).strip()
    if isinstance(port, bool) or not text.isdigit() or int(text) > 65535:
        raise ReplayServerError(f"port must be a whole number from 0 to 65535 (0 picks a free one), got {port!r}")
    return int(text)


def _listen(port: int):
    from tornado.netutil import bind_sockets

    try:
        return bind_sockets(port, address=HOST, family=socket.AF_INET)
    except OSError as exc:
        if exc.errno == errno.EADDRINUSE:
            raise ReplayServerError(f"port {port} on {HOST} is already in use: give another --port, "
                                    "or 0 for a free one") from exc
        raise ReplayServerError(f"cannot listen on {HOST}:{port}: {exc.strerror or exc}") from exc


class ReplayServer:
    """The live viewer of one replay, on ``127.0.0.1`` only, in a background thread of this process.

    Parameters
    ----------
    source : Trajectory, Scene or path of a trajectory ``.npz``
    port : int, keyword-only
        TCP port, 0 to 65535; 0 (the default) lets the system pick a free one.
    title : str, keyword-only
        The trial's name, shown on the page.
    **options
        As for :func:`html`.

    Use it as a context manager, or call :meth:`start` and :meth:`close`. :attr:`url` is the page
    to open. Requests naming another host than :attr:`allowed_hosts` are refused (421), and so is a
    websocket from a foreign ``Origin`` (403); see the module docstring.

    Raises
    ------
    ReplayServerError
        From the constructor for a port out of range; from :meth:`start` when the port is busy.
    """

    def __init__(self, source, /, *, port: int = 0, title: str = "gaitdyn replay (live)", **options):
        self._requested_port = check_port(port)
        self.scene = _scene(source, **options)
        self.title = title
        self.port: int | None = None
        self._thread: threading.Thread | None = None
        self._loop: asyncio.AbstractEventLoop | None = None
        self._stop: asyncio.Event | None = None
        self._started = threading.Event()
        self._error: BaseException | None = None
        self.clients = 0

    @property
    def url(self) -> str:
        """The viewer page, ``http://127.0.0.1:PORT/``."""
        if self.port is None:
            raise RuntimeError("the replay server is not running: call start() first")
        return f"http://{HOST}:{self.port}/"

    @property
    def allowed_hosts(self) -> frozenset[str]:
        """The ``Host`` header values this server answers: the loopback names with its port."""
        return frozenset(f"{name}:{self.port}" for name in LOOPBACK_NAMES)

    def _app(self):
        import tornado.web
        import tornado.websocket

        server = self
        page = _page(self.scene, self.title, '<script src="/main.min.js"></script>', _LIVE_BODY)

        def check_host(handler) -> None:
            host = handler.request.headers.get("Host", "").strip().lower()
            if host not in server.allowed_hosts:
                raise tornado.web.HTTPError(421, reason="Misdirected Request")

        def trusted(origin: str | None) -> bool:
            return origin is None or origin.strip().lower() in {f"http://{h}" for h in server.allowed_hosts}

        class PageHandler(tornado.web.RequestHandler):
            def prepare(self):
                check_host(self)

            def get(self):
                self.set_header("Content-Type", "text/html; charset=utf-8")
                self.set_header("Cache-Control", "no-store")
                self.write(page)

        class ScriptHandler(PageHandler):
            def get(self):
                self.set_header("Content-Type", "application/javascript")
                self.write(_VIEWER_JS.read_bytes())

        class SceneSocket(tornado.websocket.WebSocketHandler):
            def prepare(self):
                check_host(self)
                if not trusted(self.request.headers.get("Origin")):
                    raise tornado.web.HTTPError(403, reason="Forbidden Origin")

            def check_origin(self, origin):
                return trusted(origin)

            def open(self):
                server.clients += 1
                for command in server.scene.commands:
                    self.write_message(command, binary=True)

        class Nothing(PageHandler):
            def get(self):
                raise tornado.web.HTTPError(404)

        class NoIcon(PageHandler):  # browsers ask for one: answer without a 404 in the log
            def get(self):
                self.set_status(204)

        return tornado.web.Application([(r"/", PageHandler), (r"/main.min.js", ScriptHandler),
                                        (r"/ws", SceneSocket), (r"/favicon.ico", NoIcon)],
                                       default_handler_class=Nothing)

    def start(self) -> ReplayServer:
        """Bind ``127.0.0.1:port`` and serve in a daemon thread; return self once listening.

        Raises
        ------
        ReplayServerError
            When the port is busy or may not be used.
        """
        if self._thread is not None:
            return self
        sockets = _listen(self._requested_port)
        self.port = sockets[0].getsockname()[1]

        def run():
            async def main():
                from tornado.httpserver import HTTPServer

                self._loop = asyncio.get_running_loop()
                self._stop = asyncio.Event()
                http = HTTPServer(self._app())
                http.add_sockets(sockets)
                self._started.set()
                await self._stop.wait()
                http.stop()
                await http.close_all_connections()

            try:
                asyncio.run(main())
            except BaseException as exc:  # noqa: BLE001 - reported by start()
                self._error = exc
                self._started.set()
            finally:
                for s in sockets:
                    s.close()

        self._thread = threading.Thread(target=run, name=f"gaitdyn-replay-{self.port}", daemon=True)
        self._thread.start()
        self._started.wait(10.0)
        if self._error is not None:
            raise RuntimeError(f"the replay server could not start: {self._error}") from self._error
        return self

    def close(self) -> None:
        """Stop serving and close the listening socket (safe to call twice)."""
        thread, self._thread = self._thread, None
        if thread is None:
            return
        if self._loop is not None and self._stop is not None:
            try:
                self._loop.call_soon_threadsafe(self._stop.set)
            except RuntimeError:  # loop already closed
                pass
        thread.join(5.0)
        self.port = None

    def __enter__(self) -> ReplayServer:
        return self.start()

    def __exit__(self, *exc) -> None:
        self.close()


def serve(source, /, *, port: int = 0, open_browser: bool = False, announce=print, **options) -> None:
    """Serve the live viewer until interrupted (SIGINT or Ctrl-C; SIGTERM), then close it.

    SIGINT and SIGTERM are handled explicitly (:func:`gaitdyn.stopping.stop_on_signals`), so the server stops in the
    foreground, as a background job, under ``nohup`` and under a supervisor alike.

    Parameters
    ----------
    source : Trajectory, Scene or path of a trajectory ``.npz``
    port : int, keyword-only
        TCP port on 127.0.0.1, 0 to 65535; 0 picks a free one.
    open_browser : bool
        Open the page in the default browser.
    announce : callable
        Called with the page URL once the server listens (default: print it).
    **options
        As for :class:`ReplayServer` (``title``) and :func:`html`.

    Raises
    ------
    KeyboardInterrupt
        On SIGINT, re-raised after the server is closed, so callers can exit with status 130.
    gaitdyn.stopping.Terminated
        On SIGTERM (a KeyboardInterrupt; the command exits 143), after the server is closed.
    ReplayServerError
        When the port is out of range, busy or not allowed.
    """
    with stop_on_signals(), ReplayServer(source, port=port, **options) as server:
        if announce is not None:
            announce(server.url)
        if open_browser:
            webbrowser.open(server.url, new=2)
        done = threading.Event()
        while not done.wait(0.5):
            pass
