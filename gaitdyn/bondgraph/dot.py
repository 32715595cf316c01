"""Graphviz export of a bond graph: DOT text, and a rendered image when ``dot`` is installed.

Bonds are drawn as half arrows in the power direction; with a causality, the causal stroke is a
bar at the end where the effort goes in. Elements sharing a ``group`` (a segment, a joint) are
drawn in one cluster, so the chain reads as in the seed's Fig. 6 and 11.
"""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

from gaitdyn.bondgraph.graph import BondGraph, BondGraphError

_SHAPES = {"0": "circle", "1": "circle", "I": "box", "C": "box", "R": "box", "Se": "box", "Sf": "box",
           "TF": "box", "MTF": "box", "GY": "box"}
_COLOURS = {"I": "#d8e8ff", "Se": "#ffe3c8", "Sf": "#ffe3c8", "MTF": "#e3f5d8", "TF": "#e3f5d8",
            "0": "#ffffff", "1": "#f0f0f0", "C": "#f5e0f5", "R": "#f5e0f5", "GY": "#e3f5d8"}


def _quote(text: str) -> str:
    return '"' + str(text).replace("\\", "\\\\").replace('"', '\\"') + '"'


def to_dot(graph: BondGraph, *, causality=None, title: str = "") -> str:
    """The graph as Graphviz DOT text.

    Every element is one node whose ``kind`` attribute is its element kind (``I``, ``Se``, ``MTF``,
    ``0``, ``1``...), so the DOT can be counted and checked.

    Parameters
    ----------
    graph : BondGraph
    causality : Causality, optional, keyword-only
        Draw the causal strokes of this assignment.
    title : str, keyword-only

    Examples
    --------
    >>> g = BondGraph(); _ = g.add("Se", "F", 1.0), g.add("1", "v"), g.add("I", "m", 2.0)
    >>> _ = g.connect("F", "v"), g.connect("v", "m")
    >>> text = to_dot(g, causality=g.assign_causality())
    >>> text.count('kind="I"'), text.count("->")
    (1, 2)
    """
    lines = ["digraph bondgraph {", "  rankdir=LR; newrank=true; nodesep=0.15; ranksep=0.35;",
             '  node [fontname="Helvetica", fontsize=10, style=filled, height=0.3];',
             '  edge [fontname="Helvetica", fontsize=8, dir=both];']
    if title:
        lines.append(f"  label={_quote(title)}; labelloc=t; fontname=Helvetica;")
    groups: dict = {}
    for name, el in graph.elements.items():
        groups.setdefault(el.group, []).append(name)
    for k, (group, names) in enumerate(groups.items()):
        indent = "  "
        if group:
            lines.append(f"  subgraph cluster_{k} {{ label={_quote(group)}; style=rounded; color=gray;")
            indent = "    "
        for name in names:
            el = graph.elements[name]
            text = el.kind if el.kind in ("0", "1") else f"{el.kind}: {el.label or name}"
            width = ' width=0.3 fixedsize=true' if el.kind in ("0", "1") else ""
            if el.kind in ("0", "1") and el.label:
                width += f" xlabel={_quote(el.label)}"
            lines.append(f"{indent}{_quote(name)} [kind={_quote(el.kind)} label={_quote(text)} "
                         f"shape={_SHAPES[el.kind]} fillcolor={_quote(_COLOURS[el.kind])}{width}];")
        if group:
            lines.append("  }")
    for i, bond in enumerate(graph.bonds):
        head, tail = "lnormal", "none"
        if causality is not None:
            if causality.stroke[i] == bond.head:
                head = "lnormaltee"
            else:
                tail = "tee"
        lines.append(f"  {_quote(bond.tail)} -> {_quote(bond.head)} [arrowhead={head} arrowtail={tail}];")
    lines.append("}")
    return "\n".join(lines) + "\n"


def render(graph: BondGraph, path: str | os.PathLike, *, causality=None, title: str = "",
           engine: str = "dot") -> Path:
    """Write the DOT text next to ``path`` and render it (format from the suffix, e.g. ``.png``).

    Raises
    ------
    BondGraphError
        When the Graphviz program ``engine`` is not on PATH (Debian: ``apt install graphviz``) or
        fails.

    Examples
    --------
    >>> import tempfile
    >>> g = BondGraph(); _ = g.add("Se", "F", 1.0), g.add("1", "v"), g.add("I", "m", 2.0)
    >>> _ = g.connect("F", "v"), g.connect("v", "m")
    >>> out = render(g, Path(tempfile.mkdtemp()) / "mass.png") if shutil.which("dot") else None
    >>> out is None or out.stat().st_size > 0
    True
    """
    path = Path(path)
    exe = shutil.which(engine)
    if exe is None:
        raise BondGraphError(f"Graphviz {engine!r} is not on PATH: install graphviz to render {path.name}")
    dot_path = path.with_suffix(".dot")
    dot_path.write_text(to_dot(graph, causality=causality, title=title))
    fmt = path.suffix.lstrip(".") or "png"
    proc = subprocess.run([exe, f"-T{fmt}", str(dot_path), "-o", str(path)], capture_output=True, text=True,
                          timeout=120)
    if proc.returncode != 0:
        raise BondGraphError(f"{engine} failed on {dot_path}: {proc.stderr.strip()}")
    return path
