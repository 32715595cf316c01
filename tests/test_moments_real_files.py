"""Every walking recording of ../shared/data through `compute_moments`, held to normal-gait ranges.

On every gait cycle with kinetics (its stance on one clean plate contact): ankle plantarflexor peak
1.0-2.0 N m/kg, both vertical ground-reaction peaks 0.95-1.4 body weights, stance 55-67 % of the
cycle (normal adult walking: Winter 2009, ch. 5). Options are only those issue 15 allows: --static,
--mass, --height, and --max-gap where the file's own gaps call for it (edge runs of subjects walking
into and out of view, which the default refuses).
"""

import pytest
from conftest import shared_path

from gaitdyn.conventions import GRAVITY
from gaitdyn.moments.pipeline import compute_moments

C3D, OSIM = ("data", "c3d"), ("data", "opensim_rajagopal")
OUT_OF_RANGE = "the Type-2/Type-4 sample (mass 46 kg from its plates, no subject data): ankle 0.90-1.05 N m/kg, " \
    "second vGRF peak 0.93-0.98 BW"
CASES = {
    "vicon_cgm24": ((*C3D, "c3dorg_sample00_Vicon_pyCGM2_CGM24_Walking01.c3d"), {}),
    "motion_analysis": ((*C3D, "c3dorg_sample00_MotionAnalysis_Walk1.c3d"), {"height": 1.75}),
    "type2a": ((*C3D, "c3dorg_sample10_TYPE-2a.c3d"), {"height": 1.7, "max_gap": 3.0}),
    "type4a": ((*C3D, "c3dorg_sample10_TYPE-4a.c3d"), {"height": 1.7, "max_gap": 3.0}),
    "qualisys": ((*C3D, "c3dorg_sample26_Capture0002.c3d"),
                 {"height": 1.7, "max_gap": 0.5, "static": (*C3D, "c3dorg_sample26_Capture0008_Standing.c3d")}),
    "qualisys_hybrid": ((*C3D, "c3dorg_sample26_Walking_Hybrid_2.c3d"),
                        {"height": 1.7, "max_gap": 0.5, "static": (*C3D, "c3dorg_sample26_Standing_Hybrid_2.c3d")}),
    "demotu": ((*C3D, "demotuBMC_Gait.c3d"), {"height": 1.7, "max_gap": 2.0}),
    "rajagopal": ((*OSIM, "motion_capture_walk.trc"),
                  {"height": 1.8, "grf": (*OSIM, "grf_walk.mot"), "loads": (*OSIM, "grf_walk.xml"),
                   "static": (*OSIM, "static_walk_1.trc")}),
}
XFAIL = {"type2a": OUT_OF_RANGE, "type4a": OUT_OF_RANGE}


def figures(result):
    """(side, start, ankle peak N m/kg, first and second vGRF peaks in BW, stance %) per kinetic cycle."""
    out = []
    weight = result.mass * GRAVITY
    for c in result.cycles:
        if not (c.on_plate and c.stride_ok):
            continue
        stance = (result.time >= c.start) & (result.time <= c.foot_off)
        fy = result.loads[c.side].force[stance, 1] / weight
        half = len(fy) // 2
        ankle = result.moment("ankle", c.side, per_kg=True)[stance]
        out.append((c.side.value, c.start, float(ankle.max()), float(fy[:half].max()), float(fy[half:].max()),
                    100 * (c.foot_off - c.start) / c.duration))
    return out


@pytest.mark.parametrize("name", [pytest.param(n, marks=pytest.mark.xfail(strict=True, reason=XFAIL[n]))
                                  if n in XFAIL else n for n in CASES])
def test_every_kinetic_cycle_is_in_the_normal_ranges(name):
    parts, options = CASES[name]
    options = {k: shared_path(*v) if isinstance(v, tuple) else v for k, v in options.items()}
    rows = figures(compute_moments(shared_path(*parts), **options))
    assert rows, f"{name}: no cycle with kinetics"
    for side, start, ankle, p1, p2, stance in rows:
        where = f"{name} {side} cycle at {start:.2f} s"
        assert 1.0 <= ankle <= 2.0, f"{where}: ankle plantarflexor peak {ankle:.2f} N m/kg"
        assert 0.95 <= p1 <= 1.4 and 0.95 <= p2 <= 1.4, f"{where}: vGRF peaks {p1:.2f}, {p2:.2f} BW"
        assert 55 <= stance <= 67, f"{where}: stance {stance:.1f} %"
