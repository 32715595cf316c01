"""One vocabulary for the whole package: gravity, sides, signs, coordinate names and column names.

Every other module imports these facts from here instead of restating them.

- :data:`GRAVITY`: standard gravity, m/s^2 (ISO 80000-3; the ISB benchmark's value). In ISB axes
  (Y up) the gravity vector is :data:`GRAVITY_VECTOR`.
- :data:`CONTACT_N`: the vertical ground reaction (N) above which a foot is in contact with a plate:
  plate events, the contact masks of the moments pipeline, and the centre of pressure (undefined
  below it) all use it.
- :class:`Side`: a leg, parsed from ``"r"``, ``"R"``, ``"right"``, ``"Right"`` (and the same for left).
- :data:`MOMENT_SIGNS`: Pinocchio's ``tau`` of each planar joint -> the clinically named net internal
  moment (``hip extension = -tau_hip``, ``knee extension = +tau_knee``, ``ankle plantarflexion =
  -tau_ankle``); :data:`ANGLE_SIGNS`: Pinocchio's ``q`` -> the clinical angle (hip flexion ``+q``,
  knee flexion ``-q``: the models' knee is positive in extension, ankle dorsiflexion ``+q``).
- :data:`OPENSIM_COORDINATES` and :data:`OPENSIM_TO_CLINICAL`: OpenSim's gait-model coordinate names
  with gait2392's signs (knee negative in flexion; Rajagopal 2015's knee is positive in flexion) and
  their clinical meaning and sign.
- :func:`column_name` / :func:`parse_column`: result columns are ``<subject>_<side>_<quantity>_<unit>``
  (``knee_r_extension_moment_Nm_per_kg``, ``grf_l_Fy_N``, ``hip_r_flexion_deg``); build and read them
  only through this pair, and joint or segment names (``knee_r``) through :func:`joint_name` /
  :func:`parse_joint`.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum

from gaitdyn.errors import InputShapeError

__all__ = [
    "ANGLE_SIGNS", "CONTACT_N", "GRAVITY", "GRAVITY_VECTOR", "MOMENT_SIGNS", "OPENSIM_COORDINATES",
    "OPENSIM_TO_CLINICAL", "UNITS", "Column", "Side", "column_name", "joint_name", "parse_column", "parse_joint",
    "side_of",
]

#: Standard gravity, m/s^2 (the only place the number is written).
GRAVITY = 9.80665
#: Gravity in ISB axes (X forward, Y up, Z right), m/s^2.
GRAVITY_VECTOR = (0.0, -GRAVITY, 0.0)
#: N: a vertical ground reaction above this is a foot's contact; below it the centre of pressure is
#: undefined (a plate's noise and offset drift are of the order of a few newtons).
CONTACT_N = 20.0


class Side(StrEnum):
    """A leg. Its value is the C3D event context (``"Right"``/``"Left"``), its :attr:`code` the
    one-letter key of joint and column names (``"r"``/``"l"``).

    Examples
    --------
    >>> Side.parse("r"), Side.parse("Left").code, Side.RIGHT == "Right"
    (<Side.RIGHT: 'Right'>, 'l', True)
    """

    RIGHT = "Right"
    LEFT = "Left"

    @property
    def code(self) -> str:
        """``"r"`` or ``"l"``."""
        return self.value[0].lower()

    @property
    def other(self) -> Side:
        """The other leg."""
        return Side.LEFT if self is Side.RIGHT else Side.RIGHT

    @classmethod
    def parse(cls, value) -> Side:
        """The side named by ``value`` (``r``, ``R``, ``right``, ``Right``, ``l`` … or a :class:`Side`).

        Raises
        ------
        InputShapeError
            Anything else, named in the message.
        """
        if isinstance(value, Side):
            return value
        side = _SIDE_WORDS.get(str(value).strip().lower())
        if side is None:
            raise InputShapeError(f"side must be right or left (r, R, right, Right, ...), got {value!r}")
        return side


_SIDE_WORDS = {"r": Side.RIGHT, "right": Side.RIGHT, "l": Side.LEFT, "left": Side.LEFT}

#: Planar joint -> (positive direction of its clinically named moment, sign): moment = sign * tau.
MOMENT_SIGNS = {"hip": ("extension", -1.0), "knee": ("extension", 1.0), "ankle": ("plantarflexion", -1.0)}
#: Planar joint -> (positive direction of its clinical angle, sign): clinical angle = sign * q.
ANGLE_SIGNS = {"hip": ("flexion", 1.0), "knee": ("flexion", -1.0), "ankle": ("dorsiflexion", 1.0)}
#: gaitdyn planar joint -> OpenSim gait-model coordinate (the same positive direction as Pinocchio's q).
OPENSIM_COORDINATES = {"hip": "hip_flexion", "knee": "knee_angle", "ankle": "ankle_angle"}
#: OpenSim coordinate -> (clinical name, sign): clinical = sign * OpenSim.
OPENSIM_TO_CLINICAL = {
    "pelvis_tilt": ("pelvis_anterior_tilt", -1.0),
    "pelvis_tx": ("pelvis_forward", 1.0),
    "pelvis_ty": ("pelvis_up", 1.0),
    **{f"{OPENSIM_COORDINATES[joint]}_{side.code}": (f"{joint}_{word}_{side.code}", sign)
       for joint, (word, sign) in ANGLE_SIGNS.items() for side in Side},
}
#: Unit suffixes of result columns, longest first (how :func:`parse_column` finds the unit).
UNITS = ("Nm_per_kg", "Nm", "deg", "rad", "N", "m")


def joint_name(joint: str, side) -> str:
    """A model's joint or segment name: ``joint_name("knee", "right") == "knee_r"``.

    Examples
    --------
    >>> joint_name("thigh", Side.LEFT)
    'thigh_l'
    """
    return f"{joint}_{Side.parse(side).code}"


def parse_joint(name: str) -> tuple[str, Side]:
    """Inverse of :func:`joint_name`: ``"knee_r"`` -> ``("knee", Side.RIGHT)``.

    Raises
    ------
    InputShapeError
        A name without a side suffix.

    Examples
    --------
    >>> parse_joint("ankle_l")
    ('ankle', <Side.LEFT: 'Left'>)
    """
    side = side_of(name)
    if side is None:
        raise InputShapeError(f"{name!r} is not a sided joint or segment name like 'knee_r'")
    return name[:-2], side


def side_of(name: str) -> Side | None:
    """The side a sided name ends in (``"sole_r"`` -> ``Side.RIGHT``), or None for an unsided name.

    Examples
    --------
    >>> side_of("foot_l"), side_of("hat")
    (<Side.LEFT: 'Left'>, None)
    """
    joint, sep, code = name.rpartition("_")
    return Side.parse(code) if sep and joint and code in ("r", "l") else None


@dataclass(frozen=True)
class Column:
    """What a result column holds: ``subject`` (a joint, ``grf``, ``cop``), ``side``, ``quantity``
    (``extension_moment``, ``flexion``, ``Fy``, ``reaction_Fx``, ``x``) and ``unit`` (:data:`UNITS`)."""

    subject: str
    side: Side
    quantity: str
    unit: str

    @property
    def name(self) -> str:
        """The column's name, :func:`column_name` of its fields."""
        return column_name(self.subject, self.side, self.quantity, self.unit)


def column_name(subject: str, side, quantity: str, unit: str) -> str:
    """A result column's name, ``<subject>_<side code>_<quantity>_<unit>``.

    Examples
    --------
    >>> column_name("knee", "right", "extension_moment", "Nm_per_kg")
    'knee_r_extension_moment_Nm_per_kg'
    """
    if unit not in UNITS:
        raise InputShapeError(f"unit {unit!r} is not one of {', '.join(UNITS)}")
    return "_".join(p for p in (joint_name(subject, side), quantity, unit) if p)


def parse_column(name: str) -> Column:
    """Inverse of :func:`column_name`.

    Raises
    ------
    InputShapeError
        A name that is not ``<subject>_<r|l>_[quantity_]<unit>``.

    Examples
    --------
    >>> parse_column("knee_r_extension_moment_Nm_per_kg")
    Column(subject='knee', side=<Side.RIGHT: 'Right'>, quantity='extension_moment', unit='Nm_per_kg')
    >>> parse_column("grf_l_Fy_N").quantity
    'Fy'
    """
    unit = next((u for u in UNITS if name.endswith("_" + u)), None)
    head = name[: -len(unit) - 1] if unit else ""
    subject, _, rest = head.partition("_")
    code, _, quantity = rest.partition("_")
    if unit is None or not subject or code not in ("r", "l"):
        raise InputShapeError(f"{name!r} is not a result column name like 'knee_r_extension_moment_Nm'")
    return Column(subject, Side.parse(code), quantity, unit)
