"""Smooth compliant foot-ground contact: one formulation for swing, single and double support.

Each foot touches the ground (the plane ``y = 0``) at two points of the model: the heel (frame
``heel_s``) and the metatarsal heads (frame ``mth_s``, 0.70 of the foot length from the heel), so
that the rigid one-piece foot rolls onto its heel at heel strike and over the forefoot at push-off.
At each point, with ``d = -y`` the penetration (m) and ``(xd, yd)`` the point's velocity (m/s),

``Fy = k * w * softplus(d / w) * g(1 - c * yd)``,   ``Fx = -mu * Fy * tanh(xd / v_slip)``,

in the style of Ackermann & van den Bogert (2010, J Biomech 43:1055) and csu-hmc/gait2d: a linear
spring with Hunt-Crossley damping whose contact onset is smoothed over ``w`` (``g`` a softplus of width 0.05 that
keeps the damping from pulling the foot down when it leaves fast), and Coulomb friction
smoothed over the slip velocity ``v_slip``. Every force is a smooth function of the state, so a
direct-collocation problem needs no contact schedule: swing (``d < 0``: force ~ 0), single and
double support, heel strike and toe-off all come out of the optimisation, which is why this was
chosen over contact phases with forces as variables (DIRCON), whose phase sequence and durations
must be fixed in advance. The price is a small slip of a loaded foot (``v_slip`` sets it) and a
ground that the points penetrate a little: since ``w softplus(d / w) >= d``, a point carrying the
force ``F`` penetrates at most ``F / k``, and the default ``k`` (1.3 body weights per cm) keeps it
under 1 cm up to 1.3 body weights on one point.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from gaitdyn.errors import ModelError

#: Contact points of each foot: frame prefixes of :mod:`gaitdyn.models.subject`, heel first.
CONTACT_POINTS = ("heel", "mth")


@dataclass(frozen=True)
class ContactModel:
    """Parameters of the smooth contact (see the module docstring).

    Attributes
    ----------
    stiffness : float
        ``k``, N/m per contact point.
    damping : float
        ``c``, s/m (Hunt-Crossley: the damping force is ``c * yd`` times the elastic force).
    friction : float
        ``mu``, dimensionless.
    slip_velocity : float
        ``v_slip``, m/s: the slip speed at which friction reaches 76 % (tanh 1) of ``mu Fy``.
    smoothing : float
        ``w``, m: width of the smoothed contact onset.

    Examples
    --------
    >>> from gaitdyn.conventions import GRAVITY
    >>> c = ContactModel.for_body_weight(72.6 * GRAVITY)
    >>> round(c.stiffness)
    92555
    >>> [round(float(f), 1) for f in c.force_numeric([0.0, -0.005], [0.0, 0.0])]  # 5 mm deep, at rest
    [-0.0, 463.4]
    """

    stiffness: float
    damping: float = 2.0
    friction: float = 0.8
    slip_velocity: float = 0.05
    smoothing: float = 0.001

    def __post_init__(self):
        for name in ("stiffness", "damping", "friction", "slip_velocity", "smoothing"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v > 0):
                raise ModelError(f"contact {name} must be positive and finite, got {v!r}")

    @classmethod
    def for_body_weight(cls, weight: float, *, max_depth: float = 0.01, max_load: float = 1.3, **kw) -> ContactModel:
        """The contact whose points sink at most ``max_depth`` (m) under ``max_load`` body weights."""
        return cls(stiffness=max_load * weight / max_depth, **kw)

    def force(self, p, pd):
        """Ground reaction (Fx, Fy) on a point at ``p`` moving at ``pd`` (CasADi or numpy), N."""
        symbolic = isinstance(p, (ca.SX, ca.MX))
        depth = _softplus(-p[1], self.smoothing, symbolic)
        factor = _softplus(1 - self.damping * pd[1], 0.05, symbolic)  # >= 0: the damping never pulls
        fy = self.stiffness * depth * factor
        tanh = ca.tanh if symbolic else np.tanh
        fx = -self.friction * fy * tanh(pd[0] / self.slip_velocity)
        return fx, fy

    def force_numeric(self, p, pd) -> np.ndarray:
        """:meth:`force` on numpy arrays: ``p``, ``pd`` of shape (2,) or (2, N); returns (2,) or (2, N)."""
        fx, fy = self.force(np.asarray(p, float), np.asarray(pd, float))
        return np.array([fx, fy])


def _softplus(x, width, symbolic):
    """``width * log(1 + exp(x / width))``, written so that it cannot overflow."""
    z = x / width
    if symbolic:
        return width * (ca.fmax(z, 0) + ca.log1p(ca.exp(-ca.fabs(z))))
    return width * np.logaddexp(0.0, z)


def contact_frames(sides=("r", "l")) -> tuple[str, ...]:
    """Names of the contact frames, per side then point.

    Examples
    --------
    >>> contact_frames()
    ('heel_r', 'mth_r', 'heel_l', 'mth_l')
    """
    return tuple(f"{p}_{s}" for s in sides for p in CONTACT_POINTS)
