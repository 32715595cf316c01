"""Visualisation: meshcat replay in the browser (HTML file or live viewer on loopback) and plots.

- :mod:`gaitdyn.viz.scene`: a :class:`~gaitdyn.trajectory.Trajectory` as meshcat drawing commands.
- :mod:`gaitdyn.viz.replay`: :func:`write_html`, :class:`ReplayServer`, :func:`serve`.
- :mod:`gaitdyn.viz.plots`: gait-cycle and ground-reaction-force figures (matplotlib, PNG).
- :mod:`gaitdyn.viz.meshes`: example-robot-data's human meshes fitted to the subject models.

Examples
--------
>>> from gaitdyn.viz import build_scene, write_html, serve, ReplayServer
"""

from gaitdyn.viz.replay import ReplayServer, html, serve, write_html
from gaitdyn.viz.scene import Scene, build_scene

__all__ = ["ReplayServer", "Scene", "build_scene", "html", "serve", "write_html"]
