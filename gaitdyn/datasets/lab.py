"""The synthetic lab: its Z-up axes, the walkway of force plates and the marker set on ``body7``.

Steps 5 and 6 of :mod:`gaitdyn.datasets.synthetic`.
"""

from __future__ import annotations

import numpy as np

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


def walkway_plates(stances, grf, cop, t, step):
    """Plate geometry and analog channels (force ON the plate, moment about the transducer).

    Parameters
    ----------
    stances : list of Stance
        The complete stances to put a plate under (:func:`gaitdyn.datasets.walking.foot_contacts`).
    grf, cop : dict of str to ndarray, shape (N, 3)
        Each foot's ground reaction (N, ISB, on the subject; 0 when unloaded) and centre of pressure
        (m, ISB, NaN when unloaded) at the times ``t`` (s).
    step : float
        Step length, m: a plate is at most 1 cm shorter, so that it never carries the other foot.

    Returns
    -------
    plates : list of dict
        ``corners`` (4, 3) lab m, ``origin`` (3,) plate axes m, ``centre`` (3,) lab m, ``side``,
        ``strike_time`` and ``off_time`` s, ``channels`` label -> analog values, ``length``, ``width``.
    analogs : dict of str to ndarray
        Every plate's channels (N, N·mm).
    """
    r_pl = np.diag([1.0, -1.0, -1.0])  # plate axes in the lab: x = X, y = -Y, z = down
    plates, analogs = [], {}
    length = min(PLATE_LENGTH, step - 0.01)
    for j, c in enumerate(stances):
        s = c.side
        on = np.zeros(len(t), bool)
        on[c.first:c.last + 1] = True
        x = cop[s][on, 0]
        centre = isb_to_lab([0.5 * (x.min() + x.max()), 0.0, cop[s][c.first, 2]])
        a2, b2 = length / 2, PLATE_WIDTH / 2
        corners = centre + np.array([[a2, -b2, 0], [-a2, -b2, 0], [-a2, b2, 0], [a2, b2, 0]])
        origin = np.array([0.0, 0.0, -PLATE_DEPTH])  # transducer -> surface centre, plate axes
        transducer = centre - r_pl @ origin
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
        plates.append(dict(corners=corners, origin=origin, centre=centre, side=s, strike_time=c.strike,
                           off_time=c.off, channels=chans, length=length, width=PLATE_WIDTH))
    return plates, analogs
