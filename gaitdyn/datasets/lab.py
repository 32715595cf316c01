"""The synthetic lab: its Z-up axes, the walkway of force plates and the marker set on ``body7``.

Steps 6 and 7 of :mod:`gaitdyn.datasets.synthetic`.
"""

from __future__ import annotations

import numpy as np

from gaitdyn.datasets.gait import TOE_OFF
from gaitdyn.mocap.c3d_write import PLATE_CHANNELS

#: Plate size (m, along X and across) and transducer depth below the surface (m).
PLATE_LENGTH, PLATE_WIDTH, PLATE_DEPTH = 0.60, 0.40, 0.040
#: Rotation taking ISB vectors to the Z-up lab: ``v_lab = ISB_TO_LAB @ v_isb``.
ISB_TO_LAB = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])


def isb_to_lab(xyz):
    """ISB coordinates (X forward, Y up, Z right) to the Z-up lab of the C3D file.

    Parameters
    ----------
    xyz : array_like, shape (..., 3)
        Points or vectors in ISB axes (any unit).

    Returns
    -------
    ndarray, shape (..., 3)
        ``(X, -Z, Y)``: lab X forward, lab Y to the left, lab Z up.

    Examples
    --------
    >>> isb_to_lab([1.0, 2.0, 3.0])
    array([ 1., -3.,  2.])
    """
    return np.asarray(xyz, dtype=float) @ ISB_TO_LAB.T


def lab_to_isb_matrix() -> np.ndarray:
    """The rotation ``R`` with ``v_isb = R @ v_lab`` for the files :func:`write_trial` writes.

    Examples
    --------
    >>> lab_to_isb_matrix() @ isb_to_lab([1.0, 2.0, 3.0])
    array([1., 2., 3.])
    """
    return ISB_TO_LAB.T.copy()


def marker_table(segs, half):
    """Marker -> (frame, offset in that frame), ISB-sided (right = +Z)."""
    pw = (half * 1000 - 7.3) / 0.33 / 1000  # Harrington: z = 0.33 PW + 7.3 mm = hip half-width
    pd = 0.160
    ax = (0.24 * pd * 1000 + 9.9) / 1000  # mid-ASIS ahead of the HJC (pelvis frame)
    ay = (0.30 * pw * 1000 + 10.9) / 1000  # and above it
    l1, l2 = segs["thigh"].length, segs["shank"].length
    table = {
        "LASI": ("hat", (ax, ay, -pw / 2)), "RASI": ("hat", (ax, ay, pw / 2)),
        "LPSI": ("hat", (ax - pd, ay, -0.045)), "RPSI": ("hat", (ax - pd, ay, 0.045)),
        "C7": ("sjc", (-0.07, 0.06, 0.0)),
        "LSHO": ("sjc", (0.0, 0.0, -0.18)), "RSHO": ("sjc", (0.0, 0.0, 0.18)),
    }
    for s, sign in (("R", 1.0), ("L", -1.0)):
        lo = s.lower()
        table.update({
            f"{s}THI": (f"thigh_{lo}", (0.01, -0.55 * l1, sign * 0.07)),
            f"{s}KNE": (f"kjc_{lo}", (0.0, 0.0, sign * 0.05)),
            f"{s}TIB": (f"shank_{lo}", (0.01, -0.55 * l2, sign * 0.05)),
            f"{s}ANK": (f"ajc_{lo}", (0.0, 0.0, sign * 0.035)),
            f"{s}HEE": (f"heel_{lo}", (0.0, 0.0, 0.0)),
            f"{s}TOE": (f"toe_{lo}", (0.0, 0.0, 0.0)),
        })
    return table


def walkway_plates(gait, strikes, grf, cop, zfoot, n, h):
    """Plate geometry and analog channels (force ON the plate, moment about the transducer)."""
    r_pl = np.diag([1.0, -1.0, -1.0])  # plate axes in the lab: x = X, y = -Y, z = down
    plates, analogs = [], {}
    t = np.arange(n) * h
    length = min(PLATE_LENGTH, gait.step - 0.01)
    for j, (ths, s, k) in enumerate(strikes):
        xh = float(gait.heel_place(s, k)[0])
        centre = isb_to_lab([xh + gait.lf / 2, 0.0, zfoot[s]])
        a2, b2 = length / 2, PLATE_WIDTH / 2
        corners = centre + np.array([[a2, -b2, 0], [-a2, -b2, 0], [-a2, b2, 0], [a2, b2, 0]])
        origin = np.array([0.0, 0.0, -PLATE_DEPTH])  # transducer -> surface centre, plate axes
        transducer = centre - r_pl @ origin
        on = (t >= ths - 1e-9) & (t <= ths + TOE_OFF * gait.period + 1e-9)
        g_lab = isb_to_lab(np.where(on[:, None], grf[s], 0.0))
        c_lab = isb_to_lab(np.where(on[:, None], np.nan_to_num(cop[s]), 0.0))
        f_on = -g_lab
        m_lab = np.cross(c_lab - transducer, f_on)
        m_lab[~on] = 0.0
        f_pl, m_pl = f_on @ r_pl, m_lab @ r_pl * 1000.0  # r_pl is symmetric: R^T v = v @ R
        chans = {}
        for i, lab in enumerate(PLATE_CHANNELS):
            vals = (f_pl if i < 3 else m_pl)[:, i % 3]
            chans[f"{lab}{j + 1}"] = vals
        analogs.update(chans)
        plates.append(dict(corners=corners, origin=origin, centre=centre, side=s,
                           strike_time=float(ths), channels=chans, length=length,
                           width=PLATE_WIDTH))
    return plates, analogs
