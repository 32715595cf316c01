"""The gait the synthetic lab records: the tracking solution of :mod:`gaitdyn.optimal`, and its contacts.

:func:`walking_solution` is the periodic ``body7`` gait that tracks Winter's stride at a speed
(:func:`gaitdyn.optimal.tracking.solve_tracking`): dynamically consistent by construction, with
each foot's heel and forefoot on a smooth compliant ground. Every subject and speed is solved from
the reference's own angles (:func:`gaitdyn.optimal.tracking.reference_guess`). Solving needs
Winter (2009) Table A.1 (the project's ``../shared/data/winter``, or ``$GAITDYN_WINTER``). The one
built-in subject (1.80 m, 72.6 kg, male, 1.3 m/s: the demo's) is also shipped solved, in
``gaitdyn/datasets/data/``, so the demo runs on a machine without that table;
:func:`write_builtin_solution` writes that file, and a test solves the problem again and checks
that it gives the shipped solution.

:func:`foot_contacts` reads the stances off the feet's vertical force: a foot is loaded while it
carries at least :data:`LOADED_N` (the smooth contact model never quite lets go; below that the
force is dropped, from the plates and from the truth alike), and its strike and foot-off events are
where the force crosses :data:`~gaitdyn.conventions.CONTACT_N`, as a force-plate threshold sets them.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache
from pathlib import Path

import numpy as np

from gaitdyn.conventions import CONTACT_N
from gaitdyn.processing.runs import runs

#: The shipped solution and the subject and speed it is of.
BUILTIN = Path(__file__).with_name("data") / "tracking_male_1.80m_72.6kg_1.3mps.npz"
BUILTIN_KEY = (1.80, 72.6, "male", 1.3)
#: N: a foot carrying less is unloaded (its force dropped).
LOADED_N = 1.0


@cache
def walking_solution(height: float, mass: float, sex: str, speed: float):
    """The tracking gait of a ``body7`` subject at ``speed`` m/s (the shipped one for the built-in subject).

    Raises
    ------
    FileFormatError
        Another subject or speed, and Winter's Table A.1 cannot be found (see the module docstring).
    ConvergenceError
        IPOPT found no solution.

    Examples
    --------
    >>> sol = walking_solution(1.80, 72.6, "male", 1.3)
    >>> round(sol.stride_time, 2), sol.stats["status"]
    (1.05, 'Solve_Succeeded')
    """
    from gaitdyn.optimal.solution import WalkingSolution

    if (height, mass, sex, speed) == BUILTIN_KEY and BUILTIN.is_file():
        from gaitdyn.anthropometry.scaling import segment_parameters
        from gaitdyn.models.subject import body7

        shipped = WalkingSolution.load(BUILTIN)
        if shipped.urdf == body7(segment_parameters(height, mass, sex)):
            return shipped  # else the model changed since it was solved: solve again
    return solve_walking(height, mass, sex, speed)


def solve_walking(height: float, mass: float, sex: str, speed: float):
    """Solve the tracking gait afresh (Winter's stride; see :func:`walking_solution`)."""
    from gaitdyn.anthropometry.scaling import segment_parameters
    from gaitdyn.errors import FileFormatError
    from gaitdyn.optimal.tracking import default_winter_path, solve_tracking

    winter = default_winter_path()
    if not winter.is_file():
        raise FileFormatError(f"a synthetic trial of a {height} m, {mass} kg {sex} at {speed} m/s needs its gait "
                              f"solved, which tracks Winter's Table A.1: not found at {winter} (set GAITDYN_WINTER); "
                              f"only the built-in subject ({BUILTIN_KEY[0]} m, {BUILTIN_KEY[1]} kg, "
                              f"{BUILTIN_KEY[2]}, {BUILTIN_KEY[3]} m/s) is shipped solved")
    return solve_tracking(segment_parameters(height, mass, sex), speed, reference=winter)


def write_builtin_solution(path: Path = BUILTIN) -> Path:
    """Solve the built-in subject's gait and write it where :func:`walking_solution` finds it."""
    solve_walking(*BUILTIN_KEY).save(path)
    return path


@dataclass(frozen=True)
class Stance:
    """One foot's contact with the ground.

    Attributes
    ----------
    side : str
        ``"r"`` or ``"l"``.
    strike, off : float
        s: the vertical force crosses :data:`~gaitdyn.conventions.CONTACT_N` upwards and downwards
        (linear interpolation);
        NaN where the contact began before the samples or goes on after them.
    first, last : int
        The first and last loaded sample (at least :data:`LOADED_N`).
    """

    side: str
    strike: float
    off: float
    first: int
    last: int

    @property
    def complete(self) -> bool:
        """Whether both events lie within the samples."""
        return bool(np.isfinite(self.strike) and np.isfinite(self.off))


def _crossing(t: np.ndarray, f: np.ndarray, i: int) -> float:
    """Time between samples ``i`` and ``i + 1`` where ``f`` crosses :data:`~gaitdyn.conventions.CONTACT_N`."""
    return float(t[i] + (CONTACT_N - f[i]) / (f[i + 1] - f[i]) * (t[i + 1] - t[i]))


def foot_contacts(time: np.ndarray, fy: dict) -> list[Stance]:
    """The stances of each foot, by time: runs of ``fy[side] >= LOADED_N`` and their events.

    Parameters
    ----------
    time : numpy.ndarray, shape (N,)
        s.
    fy : dict of str to numpy.ndarray, shape (N,)
        Each foot's vertical ground reaction, N.

    Examples
    --------
    >>> t = np.arange(10) * 0.1
    >>> [(c.side, round(c.strike, 3), round(c.off, 3)) for c in foot_contacts(t, {"r": np.array(
    ...     [0, 0, 10, 30, 60, 60, 30, 10, 0, 0.0])})]
    [('r', 0.25, 0.65)]
    """
    out = []
    for side, f in fy.items():
        for first, last in runs(f >= LOADED_N):
            above = np.flatnonzero(f[first:last + 1] >= CONTACT_N) + first
            if above.size == 0:
                continue
            # the sample before the first above the threshold, and the one after the last, lie below it
            strike = np.nan if first == 0 else _crossing(time, f, above[0] - 1)
            off = np.nan if last == len(f) - 1 else _crossing(time, f, above[-1])
            out.append(Stance(side, strike, off, int(first), int(last)))
    return sorted(out, key=lambda c: c.first)
