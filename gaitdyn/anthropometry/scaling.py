"""Scale a subject's height, mass and sex to per-segment inertial parameters.

Segments (ISB axes of each segment in the standing posture: X forward, Y up along the segment,
Z to the right):

``hat``
    Head, arms and trunk lumped into one rigid body, from the mid-hip point (MIDH, between the
    hip joint centres) upward.
``thigh``
    Hip joint centre to knee joint centre.
``shank``
    Knee joint centre to the ankle (lateral malleolus for de Leva, medial malleolus for Dempster).
``foot``
    Heel to toe tip; the ankle sits above the sole ``ankle_height`` high and ``ankle_from_heel``
    in front of the heel.

Every :class:`Segment` gives the mass (kg), the length (m), the CoM position along the segment
measured from the proximal joint (m; for the foot, from the heel along heel -> toe; for the HAT,
from MIDH upward) and the principal moments of inertia through the CoM about the segment's X, Y and
Z axes (kg m^2). Z is the medio-lateral axis: ``inertia[2]`` is the one a sagittal-plane model uses.

Which de Leva radius goes on which axis
    de Leva's "transverse" radius is about the medio-lateral axis and his "sagittal" one about the
    antero-posterior axis: for the trunk the sagittal radius is the larger (37.2 % vs 34.7 % of
    length, male), as it must be for a body broader than it is deep. So ``inertia[2]`` (Z, ML) uses
    ``r_trans``, ``inertia[0]`` (X, AP) uses ``r_sag`` and the longitudinal radius ``r_long`` goes
    on the segment's long axis (Y for HAT, thigh and shank; X for the foot, whose long axis is
    heel -> toe).

How the HAT is lumped (de Leva)
    The head (VERT-CERV) and the trunk (CERV-MIDH) are stacked on the vertical line through MIDH;
    the shoulder joint centres sit at the MIDS-MIDH trunk length above MIDH, ``0.129 H`` to each
    side (Winter 2009 Fig. 4.1, mid-chest to shoulder), with upper arm, forearm and hand hanging
    straight down (SJC-EJC, EJC-WJC, WJC-MET3). The HAT mass is the sum of the ten masses, its CoM
    their mass-weighted mean, and its inertia the sum of each part's principal inertia moved to
    the HAT CoM by the parallel-axis theorem. Its length is MIDH to the vertex.

Dempster (Winter 2009 Table 4.1)
    Dempster gives no lengths: the thigh (0.245 H), shank (0.246 H), foot (0.152 H, heel to toe)
    and ankle height (0.039 H) come from Winter's Fig. 4.1, the HAT runs from the greater
    trochanter (0.530 H) to the glenohumeral joint (0.818 H). The table gives one radius of
    gyration (sagittal-plane rotation): gaitdyn uses it about all three axes, so only
    ``inertia[2]`` is from the table. Winter applies the foot's radius (0.475) to the heel-toe
    length, with the CoM at mid-foot; gaitdyn does the same.

Mass fractions
    The de Leva female fractions add up to 99.99 %; every mass is divided by the sum of the
    fractions so that the model's total is the body mass (a change of 1e-4 relative). The male and
    Dempster fractions add up to 100 % exactly.

The ankle on the foot
    Neither table places the ankle along the foot. gaitdyn puts it 0.24 of the heel-toe length in
    front of the heel, the median over the stride of Winter (2009) Table A.1's malleolus marker
    relative to its heel and toe markers, and ``0.039 H`` above the sole (Winter Fig. 4.1).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np

from gaitdyn.anthropometry.tables import de_leva_row, dempster_rows, winter_length_fractions
from gaitdyn.errors import SubjectParameterError

#: Reference subjects of de Leva (1996): stature (m) and mass (kg).
DE_LEVA_REFERENCE = {"male": (1.741, 73.0), "female": (1.735, 61.9)}

#: Where the ankle sits along the heel-toe line, as a fraction of foot length from the heel.
ANKLE_FROM_HEEL_FRACTION = 0.24

HEIGHT_RANGE = (0.5, 2.5)
MASS_RANGE = (10.0, 300.0)
SEXES = ("male", "female")
TABLES = ("de_leva", "dempster")


@dataclass(frozen=True)
class Segment:
    """Inertial parameters of one rigid segment.

    Attributes
    ----------
    name : str
        ``hat``, ``thigh``, ``shank`` or ``foot``.
    mass : float
        kg.
    length : float
        Proximal to distal joint, m (foot: heel to toe tip; HAT: mid-hip to vertex).
    com : float
        CoM position along the segment from the proximal end, m (foot: from the heel along
        heel -> toe; HAT: from the mid-hip point upward).
    inertia : tuple of float
        Principal moments of inertia through the CoM about the segment's X (antero-posterior),
        Y (vertical in standing) and Z (medio-lateral) axes, kg m^2.
    proximal, distal : str
        Endpoint landmarks (de Leva codes, or Dempster's).
    ankle_from_heel, ankle_height : float or None
        Foot only: the ankle joint's distance in front of the heel and above the sole, m.
    """

    name: str
    mass: float
    length: float
    com: float
    inertia: tuple[float, float, float]
    proximal: str = ""
    distal: str = ""
    ankle_from_heel: float | None = None
    ankle_height: float | None = None

    @property
    def izz(self) -> float:
        """Moment of inertia about the medio-lateral axis through the CoM, kg m^2."""
        return self.inertia[2]

    @property
    def com_fraction(self) -> float:
        """CoM position as a fraction of the segment length."""
        return self.com / self.length


@dataclass(frozen=True)
class SubjectParameters:
    """A subject's segment table: what :func:`segment_parameters` returns.

    ``segments`` maps ``hat``, ``thigh``, ``shank``, ``foot`` to :class:`Segment` (one leg; the two
    legs are the same). ``hip_half_width`` (m) places each hip joint centre to the side of the
    mid-hip point, for display only (no sagittal dynamics depends on it).
    """

    height: float
    mass: float
    sex: str
    table: str
    segments: dict[str, Segment] = field(default_factory=dict)
    hip_half_width: float = 0.0

    def __getitem__(self, name: str) -> Segment:
        return self.segments[name]

    def to_dict(self) -> dict:
        """Plain-data view (for ``--json``): subject fields plus one dict per segment."""
        out = {k: getattr(self, k) for k in ("height", "mass", "sex", "table", "hip_half_width")}
        out["segments"] = {name: asdict(seg) for name, seg in self.segments.items()}
        for seg in out["segments"].values():
            seg["inertia"] = list(seg["inertia"])
        return out


def check_subject(height: float, mass: float, sex: str, table: str) -> None:
    """Refuse impossible subjects with a :class:`~gaitdyn.errors.SubjectParameterError`."""
    lo, hi = HEIGHT_RANGE
    if not (isinstance(height, int | float) and math.isfinite(height) and lo <= height <= hi):
        raise SubjectParameterError(f"height must be between {lo} and {hi} m, got {height!r}")
    lo, hi = MASS_RANGE
    if not (isinstance(mass, int | float) and math.isfinite(mass) and lo <= mass <= hi):
        raise SubjectParameterError(f"mass must be between {lo:g} and {hi:g} kg, got {mass!r}")
    if sex not in SEXES:
        raise SubjectParameterError(f"sex must be one of {', '.join(SEXES)}, got {sex!r}")
    if table not in TABLES:
        raise SubjectParameterError(f"table must be one of {', '.join(TABLES)}, got {table!r}")


def segment_parameters(
    height: float, mass: float, sex: str = "male", table: str = "de_leva"
) -> SubjectParameters:
    """Per-segment mass, length, CoM and inertia for a subject.

    Parameters
    ----------
    height : float
        Stature, m (0.5-2.5).
    mass : float
        Body mass, kg (10-300).
    sex : {"male", "female"}
        Which de Leva column to use (Dempster's table has one column for both).
    table : {"de_leva", "dempster"}
        de Leva (1996) Table 4, or Dempster's data via Winter (2009) Table 4.1.

    Returns
    -------
    SubjectParameters

    Raises
    ------
    SubjectParameterError
        For a parameter outside the ranges above.

    Examples
    --------
    >>> p = segment_parameters(1.741, 73.0, "male")
    >>> round(p["thigh"].mass / 73.0, 4), round(p["thigh"].length, 4)
    (0.1416, 0.4222)
    """
    check_subject(height, mass, sex, table)
    builder = _de_leva if table == "de_leva" else _dempster
    segments = builder(height, mass, sex)
    hip_half_width = 0.25 * winter_length_fractions()["hip_width"] * height
    return SubjectParameters(height, mass, sex, table, segments, hip_half_width)


def _principal(mass: float, length: float, r_x: float, r_y: float, r_z: float) -> tuple:
    return tuple(float(mass * (r * length) ** 2) for r in (r_x, r_y, r_z))


def _de_leva(height: float, mass: float, sex: str) -> dict[str, Segment]:
    s = "M" if sex == "male" else "F"
    ref_height = DE_LEVA_REFERENCE[sex][0]

    def part(origin: str, other: str) -> dict:
        row = de_leva_row(origin, other)
        length = float(row[f"length_mm_{s}"]) / 1000.0 * height / ref_height
        return {
            "frac": float(row[f"mass_pct_{s}"]) / 100.0,
            "length": length,
            "com": float(row[f"com_pct_from_origin_{s}"]) / 100.0 * length,
            "r": tuple(float(row[f"r_{k}_pct_{s}"]) / 100.0 for k in ("sag", "long", "trans")),
            "origin": origin,
            "other": other,
        }

    thigh, shank, foot = part("HJC", "KJC"), part("KJC", "LMAL"), part("HEEL", "TTIP")
    head, trunk = part("VERT", "CERV"), part("CERV", "MIDH")
    shoulder_height = part("MIDS", "MIDH")["length"]
    arm = [part("SJC", "EJC"), part("EJC", "WJC"), part("WJC", "MET3")]

    total = head["frac"] + trunk["frac"] + 2 * (thigh["frac"] + shank["frac"] + foot["frac"])
    total += 2 * sum(p["frac"] for p in arm)
    scale = mass / total

    hat = _lump_hat(head, trunk, arm, shoulder_height, 0.129 * height, scale)

    def limb(name: str, p: dict) -> Segment:
        m = p["frac"] * scale
        rs, rl, rt = p["r"]
        return Segment(name, m, p["length"], p["com"], _principal(m, p["length"], rs, rl, rt),
                       p["origin"], p["other"])

    m_foot = foot["frac"] * scale
    rs, rl, rt = foot["r"]
    foot_seg = Segment(
        "foot", m_foot, foot["length"], foot["com"],
        _principal(m_foot, foot["length"], rl, rs, rt),  # the foot's long axis is X (heel -> toe)
        "HEEL", "TTIP",
        ankle_from_heel=ANKLE_FROM_HEEL_FRACTION * foot["length"],
        ankle_height=winter_length_fractions()["height_ankle"] * height,
    )
    return {"hat": hat, "thigh": limb("thigh", thigh), "shank": limb("shank", shank), "foot": foot_seg}


def _lump_hat(head, trunk, arm, shoulder_height, shoulder_half_width, scale) -> Segment:
    """Combine head, trunk and both arms into one rigid body (positions above MIDH)."""
    parts = []  # (mass, CoM position (x, y, z), principal inertia diag)
    y_cerv = trunk["length"]
    for p, y_top in ((trunk, y_cerv), (head, y_cerv + head["length"])):
        m = p["frac"] * scale
        parts.append((m, np.array([0.0, y_top - p["com"], 0.0]), _principal(m, p["length"], *p["r"])))
    for side in (-1.0, 1.0):
        y_joint = shoulder_height
        for p in arm:
            m = p["frac"] * scale
            com = np.array([0.0, y_joint - p["com"], side * shoulder_half_width])
            parts.append((m, com, _principal(m, p["length"], *p["r"])))
            y_joint -= p["length"]
    m_hat = sum(m for m, _, _ in parts)
    c_hat = sum(m * c for m, c, _ in parts) / m_hat
    inertia = np.zeros((3, 3))
    for m, c, diag in parts:
        d = c - c_hat
        inertia += np.diag(diag) + m * (d @ d * np.eye(3) - np.outer(d, d))
    # every part lies in the x = 0 plane with principal axes along the HAT's: inertia is diagonal
    length = trunk["length"] + head["length"]
    return Segment("hat", float(m_hat), float(length), float(c_hat[1]),
                   tuple(float(v) for v in np.diag(inertia)), "MIDH", "VERT")


def _dempster(height: float, mass: float, sex: str) -> dict[str, Segment]:
    rows = dempster_rows()
    frac = winter_length_fractions()

    def seg(name: str, row_name: str, length: float, ends: tuple | None = None, **extra) -> Segment:
        row = rows[row_name]
        m = float(row["mass_frac"]) * mass
        rg = float(row["rg_cm"])
        prox, dist = ends or (row["prox_code"], row["dist_code"])
        return Segment(name, m, length, float(row["cm_prox"]) * length,
                       _principal(m, length, rg, rg, rg), prox, dist, **extra)

    foot_length = frac["foot_length"] * height
    return {
        "hat": seg("hat", "HAT", (frac["height_shoulder"] - frac["height_hip"]) * height),
        "thigh": seg("thigh", "Thigh", frac["thigh"] * height),
        "shank": seg("shank", "Leg", frac["leg_shank"] * height),
        "foot": seg("foot", "Foot", foot_length, ("HEEL", "TTIP"),
                    ankle_from_heel=ANKLE_FROM_HEEL_FRACTION * foot_length,
                    ankle_height=frac["height_ankle"] * height),
    }
