"""The multiport (bond-graph) model of planar chains: the seed paper's second modelling technique.

- :mod:`~gaitdyn.bondgraph.graph`: elements, bonds, moduli and causality assignment (SCAP);
- :mod:`~gaitdyn.bondgraph.equations`: explicit state equations and the mass-matrix reduction;
- :mod:`~gaitdyn.bondgraph.chains`: the 3-link leg and the 7-link body, with maps to Pinocchio;
- :mod:`~gaitdyn.bondgraph.dot`: Graphviz DOT export and PNG rendering.
"""

from gaitdyn.bondgraph.chains import PlanarChain, PlanarSegment, body7_graph, leg3_graph
from gaitdyn.bondgraph.dot import render, to_dot
from gaitdyn.bondgraph.equations import MassMatrixEquations, StateEquations, build_schedule
from gaitdyn.bondgraph.graph import (
    Bond,
    BondGraph,
    BondGraphError,
    Causality,
    Element,
    FunctionModulus,
    Modulus,
    TrigModulus,
)

__all__ = [
    "Bond", "BondGraph", "BondGraphError", "Causality", "Element", "FunctionModulus", "MassMatrixEquations",
    "Modulus", "PlanarChain", "PlanarSegment", "StateEquations", "TrigModulus", "body7_graph", "build_schedule",
    "leg3_graph", "render", "to_dot",
]
