"""The reference models kept in the repository's ``urdf/`` folder.

de Leva's reference subjects (male 1.741 m / 73.0 kg, female 1.735 m / 61.9 kg) as ``leg3``,
``body5`` and ``body7``; the compass walker with Goswami's parameters and the kneed walker with
Hsu Chen's. ``pipelines/build_reference_urdfs.py`` writes them; a test checks that the files are
what the builders make now.
"""

from __future__ import annotations

from gaitdyn.anthropometry import DE_LEVA_REFERENCE, segment_parameters
from gaitdyn.models.subject import body5, body7, leg3
from gaitdyn.models.walkers import compass, kneed


def reference_urdfs() -> dict[str, str]:
    """File name -> URDF text of every reference model.

    Examples
    --------
    >>> sorted(reference_urdfs())[:3]
    ['body5_de_leva_female.urdf', 'body5_de_leva_male.urdf', 'body7_de_leva_female.urdf']
    """
    out = {}
    for sex, (height, mass) in DE_LEVA_REFERENCE.items():
        params = segment_parameters(height, mass, sex, "de_leva")
        for builder in (leg3, body5, body7):
            name = f"{builder.__name__}_de_leva_{sex}"
            out[f"{name}.urdf"] = builder(params, name=name)
    out["compass_goswami.urdf"] = compass(name="compass_goswami")
    out["kneed_hsu_chen.urdf"] = kneed(name="kneed_hsu_chen")
    return out
