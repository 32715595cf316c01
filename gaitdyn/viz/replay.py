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

In either page ``window.gaitdynReady()`` turns true once the whole scene has been applied, and
``window.gaitdyn`` describes it (``duration``, ``origin``, ``geometryPaths``, ``jointPaths``).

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
import json
import os
import threading
import webbrowser
from pathlib import Path

from gaitdyn.io import atomic_write
from gaitdyn.trajectory import Trajectory
from gaitdyn.viz.scene import Scene, build_scene

HOST = "127.0.0.1"

_VIEWER_JS = Path(__import__("meshcat").__file__).parent / "viewer" / "dist" / "main.min.js"

_PAGE = """<!DOCTYPE html>
<html>
<head><meta charset="utf-8"><title>{title}</title>
<style>body {{ margin: 0; }} #meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}</style>
</head>
<body>
<div id="meshcat-pane"></div>
{script}
<script>
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
window.gaitdyn = {info};
{body}
</script>
</body>
</html>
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
    return json.dumps({
        "commands": len(scene.commands),
        "duration": scene.duration,
        "origin": [float(x) for x in scene.origin],
        "geometryPaths": {k: list(v) for k, v in scene.geometry_paths.items()},
        "jointPaths": {k: list(v) for k, v in scene.joint_paths.items()},
    })


def html(source, /, *, title: str = "gaitdyn replay", **options) -> str:
    """The replay as one self-contained HTML document (str).

    Parameters
    ----------
    source : Trajectory, Scene or path of a trajectory ``.npz``
    title : str, keyword-only
        The page title.
    **options
        Passed to :func:`~gaitdyn.viz.scene.build_scene` (``meshes``, ``force_scale``, ``urdf``, ``com``).
    """
    scene = _scene(source, **options)
    commands = ",\n".join(f'"{base64.b64encode(c).decode("ascii")}"' for c in scene.commands)
    script = "<script>\n" + _VIEWER_JS.read_text(encoding="utf-8") + "\n</script>"
    return _PAGE.format(title=title, script=script, info=_info(scene),
                        body=_STATIC_BODY.replace("__COMMANDS__", commands))


def write_html(source, path: str | os.PathLike, /, **options) -> None:
    """Write the replay as a self-contained HTML file (atomically: no partial file on failure).

    Parameters
    ----------
    source : Trajectory, Scene or path of a trajectory ``.npz``
    path : path-like
        The ``.html`` file to write; its folder must exist.
    **options
        As for :func:`html`.
    """
    text = html(source, **options)
    with atomic_write(path, "w") as fh:
        fh.write(text)


class ReplayServer:
    """The live viewer of one replay, on ``127.0.0.1`` only, in a background thread of this process.

    Parameters
    ----------
    source : Trajectory, Scene or path of a trajectory ``.npz``
    port : int, keyword-only
        TCP port; 0 (the default) lets the system pick a free one.
    **options
        As for :func:`html`.

    Use it as a context manager, or call :meth:`start` and :meth:`close`. :attr:`url` is the page
    to open.
    """

    def __init__(self, source, /, *, port: int = 0, **options):
        self.scene = _scene(source, **options)
        self._requested_port = int(port)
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

    def _app(self):
        import tornado.web
        import tornado.websocket

        server = self
        page = _PAGE.format(title="gaitdyn replay (live)", script='<script src="/main.min.js"></script>',
                            info=_info(self.scene), body=_LIVE_BODY)

        class PageHandler(tornado.web.RequestHandler):
            def get(self):
                self.set_header("Content-Type", "text/html; charset=utf-8")
                self.set_header("Cache-Control", "no-store")
                self.write(page)

        class ScriptHandler(tornado.web.RequestHandler):
            def get(self):
                self.set_header("Content-Type", "application/javascript")
                self.write(_VIEWER_JS.read_bytes())

        class SceneSocket(tornado.websocket.WebSocketHandler):
            def open(self):
                server.clients += 1
                for command in server.scene.commands:
                    self.write_message(command, binary=True)

        return tornado.web.Application([(r"/", PageHandler), (r"/main.min.js", ScriptHandler),
                                        (r"/ws", SceneSocket)])

    def start(self) -> ReplayServer:
        """Bind ``127.0.0.1:port`` and serve in a daemon thread; return self once listening."""
        if self._thread is not None:
            return self
        import socket

        from tornado.netutil import bind_sockets

        sockets = bind_sockets(self._requested_port, address=HOST, family=socket.AF_INET)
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
    """Serve the live viewer until interrupted (Ctrl-C), then close it.

    Parameters
    ----------
    source : Trajectory, Scene or path of a trajectory ``.npz``
    port : int, keyword-only
        TCP port on 127.0.0.1; 0 picks a free one.
    open_browser : bool
        Open the page in the default browser.
    announce : callable
        Called with the page URL once the server listens (default: print it).
    **options
        As for :func:`html`.

    Raises
    ------
    KeyboardInterrupt
        Re-raised after the server is closed, so callers can exit with status 130.
    """
    with ReplayServer(source, port=port, **options) as server:
        if announce is not None:
            announce(server.url)
        if open_browser:
            webbrowser.open(server.url, new=2)
        done = threading.Event()
        while not done.wait(0.5):
            pass
