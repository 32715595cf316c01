"""Static calibration: anatomical landmarks rebuilt from technical marker clusters.

Cappozzo A., Catani F., Della Croce U., Leardini A. (1995), *Position and orientation in space of
bones during movement: anatomical frame definition and determination*, Clin. Biomech. 10(4),
171–178 ("calibrated anatomical systems technique"): in a standing (static) trial each landmark
(a medial epicondyle, a malleolus) is expressed in the frame of its segment's technical cluster
(3–4 markers on a thigh or shank); in the walking trial the cluster's pose is found frame by frame
and the landmark is carried with it.

Here the cluster frame is the cluster's own static pose: per walking frame, the rigid motion
``(R, t)`` that best maps the static cluster onto the seen markers in the least-squares sense
(Kabsch W. (1976), Acta Cryst. A32, 922; via the SVD of the cross-covariance, with the
reflection guard ``diag(1, 1, det(V Uᵀ))``), vectorised over frames; a landmark is then
``R · p_static + t``. A frame with a cluster marker missing is fitted on the remaining ones while
at least three are seen; with fewer the landmark is NaN there (a gap the gap filler may fill). A
marker more than 10 mm off the fit in a frame (mislabelled, a ghost) is dropped from that frame's
fit, again while three remain.

The static trial also gives, when it has loaded plates, the body mass (mean total vertical force
/ g, :func:`standing_mass`). Standing height is not taken from it: none of the static trials at
hand marks the vertex (the highest markers are on the shoulders or the pelvis).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from gaitdyn.conventions import GRAVITY
from gaitdyn.errors import InputShapeError, MissingMarkerError
from gaitdyn.mocap import markersets

__all__ = ["ClusterCalibration", "ClusterFit", "calibrate", "calibrate_markerset", "carried_landmarks", "cluster_fits",
           "rebuild", "rigid_fit", "standing_mass", "static_pose", "with_static"]



@dataclass(frozen=True)
class ClusterCalibration:
    """One technical cluster and the landmarks it carries, from the static trial.

    Attributes
    ----------
    name : str
        What the cluster is, e.g. ``'Right thigh'``.
    cluster : tuple of str
        Labels of the cluster markers (in the walking trial's spelling).
    reference : ndarray, shape (k, 3)
        Their positions in the static trial (m).
    landmarks : dict of str to ndarray, shape (3,)
        Landmark label → its static position (m), same axes as ``reference``.
    """

    name: str
    cluster: tuple
    reference: np.ndarray
    landmarks: dict


def static_pose(markers, labels) -> np.ndarray:
    """Median position (m) of each marker over the static frames where it is seen, shape (k, 3).

    Raises
    ------
    MissingMarkerError
        A marker absent from, or never seen in, the static trial.

    Examples
    --------
    >>> import numpy as np
    >>> static_pose({"A": np.array([[0.0, 1, 0], [np.nan, 1, 0], [0.0, 1, 0.002]])}, ["A"]).tolist()
    [[0.0, 1.0, 0.001]]
    """
    out = []
    for lab in labels:
        if lab not in markers:
            raise MissingMarkerError(f"static trial: no marker {lab!r}")
        x = np.asarray(markers[lab], float)
        seen = np.isfinite(x).all(axis=1)
        if not seen.any():
            raise MissingMarkerError(f"static trial: marker {lab!r} is never seen")
        out.append(np.median(x[seen], axis=0))
    return np.array(out)


def rigid_fit(reference, observed):
    """Least-squares rigid motions mapping ``reference`` onto each frame of ``observed``.

    Parameters
    ----------
    reference : array_like, shape (k, 3)
        Cluster marker positions in the reference (static) pose.
    observed : array_like, shape (N, k, 3)
        The same markers per frame; NaN where a marker is not seen.

    Returns
    -------
    rotation : ndarray, shape (N, 3, 3)
    translation : ndarray, shape (N, 3)
        ``observed[n, j] ≈ rotation[n] @ reference[j] + translation[n]``; NaN in frames with
        fewer than three markers seen.

    Examples
    --------
    >>> import numpy as np
    >>> ref = np.array([[0.0, 0, 0], [0.1, 0, 0], [0, 0.1, 0], [0, 0, 0.1]])
    >>> c, s = np.cos(0.3), np.sin(0.3)
    >>> R = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    >>> obs = (ref @ R.T + [1.0, 2.0, 3.0])[None]
    >>> obs[0, 1] = np.nan  # one marker missing: three remain
    >>> rot, t = rigid_fit(ref, obs)
    >>> bool(np.allclose(rot[0], R)), np.round(t[0], 12).tolist()
    (True, [1.0, 2.0, 3.0])
    """
    ref = np.asarray(reference, float)
    obs = np.asarray(observed, float)
    if obs.ndim != 3 or obs.shape[1:] != ref.shape or ref.shape[1] != 3:
        raise InputShapeError(f"rigid_fit: reference {ref.shape} and observed {obs.shape} do not match")
    w = np.isfinite(obs).all(axis=2).astype(float)  # (N, k)
    n_seen = w.sum(axis=1)
    enough = n_seen >= 3
    wn = w / np.where(n_seen > 0, n_seen, 1.0)[:, None]
    o = np.where(w[..., None] > 0, obs, 0.0)
    c_obs = np.einsum("nk,nki->ni", wn, o)
    c_ref = wn @ ref
    a = ref[None] - c_ref[:, None]  # (N, k, 3)
    b = o - c_obs[:, None]
    h = np.einsum("nk,nki,nkj->nij", w, a, b)  # cross-covariance Σ a bᵀ
    u, _, vt = np.linalg.svd(h)
    d = np.sign(np.linalg.det(np.einsum("nji,nkj->nik", vt, u)))  # det(V Uᵀ)
    d = np.where(d == 0, 1.0, d)
    v = np.swapaxes(vt, 1, 2) * np.stack([np.ones_like(d), np.ones_like(d), d], axis=1)[:, None, :]
    rot = np.einsum("nij,nkj->nik", v, u)  # V diag(1, 1, d) Uᵀ
    t = c_obs - np.einsum("nij,nj->ni", rot, c_ref)
    rot[~enough], t[~enough] = np.nan, np.nan
    return rot, t


def calibrate(static_markers, clusters: dict, landmarks: dict) -> list[ClusterCalibration]:
    """Calibrate each cluster's landmarks in a static trial.

    Parameters
    ----------
    static_markers : dict of str to ndarray, shape (N, 3)
        The standing trial (m), any axes.
    clusters : dict
        ``{name: (cluster labels ...)}``, at least three labels each.
    landmarks : dict
        ``{name: (landmark labels ...)}`` carried by each cluster.

    Returns
    -------
    list of ClusterCalibration

    Examples
    --------
    >>> import numpy as np
    >>> st = {"T1": np.array([[0.0, 0.5, 0.0]]), "T2": np.array([[0.1, 0.5, 0.0]]),
    ...       "T3": np.array([[0.0, 0.6, 0.0]]), "KNEE": np.array([[0.0, 0.45, 0.05]])}
    >>> cal = calibrate(st, {"thigh": ("T1", "T2", "T3")}, {"thigh": ("KNEE",)})
    >>> cal[0].landmarks["KNEE"].tolist()
    [0.0, 0.45, 0.05]
    """
    out = []
    for name, cluster in clusters.items():
        cluster = tuple(cluster)
        if len(cluster) < 3:
            raise InputShapeError(f"cluster {name}: {len(cluster)} markers; a rigid fit needs at least 3")
        lms = tuple(landmarks.get(name, ()))
        pos = static_pose(static_markers, cluster + lms)
        out.append(ClusterCalibration(name, cluster, pos[:len(cluster)],
                                      {lab: pos[len(cluster) + i] for i, lab in enumerate(lms)}))
    return out


@dataclass(frozen=True)
class ClusterFit:
    """One calibrated cluster's rigid motion over a (walking) trial.

    Attributes
    ----------
    calibration : ClusterCalibration
    rotation : ndarray, shape (N, 3, 3)
    translation : ndarray, shape (N, 3)
        m; NaN where fewer than three cluster markers are seen.
    residual : float
        m: the marker noise the fit implies, per coordinate (the median over frames of
        ``sqrt(sum of squared distances from the fitted positions / (3 k - 6))``, k the markers
        seen: comparable between clusters of three and four markers). Below a millimetre for a
        rigid cluster seen as in the static trial; more when its markers moved on the segment or
        were relabelled between the trials.
    """

    calibration: ClusterCalibration
    rotation: np.ndarray
    translation: np.ndarray
    residual: float


def _distances(reference, observed, rotation, translation) -> np.ndarray:
    """(N, k) distances (m) of the observed markers from their fitted positions (NaN where unseen)."""
    fitted = np.einsum("nij,kj->nki", rotation, reference) + translation[:, None]
    return np.linalg.norm(observed - fitted, axis=2)


def cluster_fits(markers, calibrations, *, outlier: float = 0.01) -> list[ClusterFit]:
    """Each calibrated cluster fitted, frame by frame, to a (walking) trial's markers.

    Parameters
    ----------
    markers : dict of str to ndarray, shape (N, 3)
        The walking trial, same length unit as the static trial.
    calibrations : list of ClusterCalibration
    outlier : float, optional
        A cluster marker farther than this (m, default 10 mm) from its fitted position is left
        out of that frame's fit, while three markers remain (a mislabelled or ghost marker).

    Returns
    -------
    list of ClusterFit

    Raises
    ------
    MissingMarkerError
        A cluster with fewer than three of its markers in the trial.
    """
    out = []
    for cal in calibrations:
        missing = [m for m in cal.cluster if m not in markers]
        if len(cal.cluster) - len(missing) < 3:
            raise MissingMarkerError(f"cluster {cal.name}: the walking trial lacks {missing}; fewer than three "
                                     "cluster markers remain")
        n = len(next(np.asarray(markers[m]) for m in cal.cluster if m in markers))
        obs = np.stack([np.asarray(markers[m], float) if m in markers else np.full((n, 3), np.nan)
                        for m in cal.cluster], axis=1)
        rot, t = rigid_fit(cal.reference, obs)
        res = _distances(cal.reference, obs, rot, t)
        if len(cal.cluster) > 3:  # a marker off the rigid fit by more than `outlier` (a swap, a ghost) is dropped
            worst = np.argmax(np.where(np.isfinite(res), res, -1.0), axis=1)
            bad = np.take_along_axis(res, worst[:, None], axis=1)[:, 0] > outlier
            if bad.any():
                obs = obs.copy()
                obs[np.flatnonzero(bad), worst[bad]] = np.nan
                rot, t = rigid_fit(cal.reference, obs)
                res = _distances(cal.reference, obs, rot, t)
        k = np.isfinite(res).sum(axis=1)
        fitted = k >= 3
        ssr = np.nansum(res[fitted] ** 2, axis=1)
        noise = np.sqrt(ssr / (3 * k[fitted] - 6))  # a rigid fit of k points leaves 3k - 6 degrees of freedom
        out.append(ClusterFit(cal, rot, t, float(np.median(noise)) if noise.size else float("nan")))
    return out


def carried_landmarks(fits: list[ClusterFit]) -> dict:
    """Landmark trajectories (m) carried by fitted clusters (:func:`cluster_fits`).

    Where two clusters carry the same landmark (the knee on the thigh and on the shank), it is the
    mean of the two, each weighted by the inverse square of its cluster's
    :attr:`ClusterFit.residual` (a cluster whose markers no longer keep their static shape counts
    little: 3.7 mm against 0.6 mm gives it 3 %), frame by frame over the clusters that see it; each
    cluster's own is kept as ``'<label>@<cluster name>'``.

    Returns
    -------
    dict
        ``{landmark label: (N, 3)}``.
    """
    carriers = {}
    for fit in fits:
        for lab, p in fit.calibration.landmarks.items():
            carriers.setdefault(lab, []).append((fit, np.einsum("nij,j->ni", fit.rotation, p) + fit.translation))
    out = {}
    for lab, versions in carriers.items():
        if len(versions) == 1:
            out[lab] = versions[0][1]
            continue
        total, weight = 0.0, 0.0
        for fit, x in versions:
            w = np.where(np.isfinite(x).all(axis=1), 1.0 / max(fit.residual, 1e-5) ** 2, 0.0)[:, None]
            total, weight = total + w * np.nan_to_num(x), weight + w
            out[f"{lab}@{fit.calibration.name}"] = x
        with np.errstate(invalid="ignore", divide="ignore"):
            out[lab] = total / weight
    return out


def rebuild(markers, calibrations, *, outlier: float = 0.01) -> dict:
    """Landmark trajectories (m) rebuilt in a (walking) trial from the calibrated clusters.

    :func:`carried_landmarks` of :func:`cluster_fits` (see those for ``outlier`` and for which
    cluster gives a landmark that two carry).

    Returns
    -------
    dict
        ``{landmark label: (N, 3)}``.

    Examples
    --------
    >>> import numpy as np
    >>> pts = {"A": [0, 0, 0], "B": [0.1, 0, 0], "C": [0, 0.1, 0], "K": [0, -0.2, 0.05]}
    >>> cal = calibrate({k: np.array([v], float) for k, v in pts.items()}, {"shank": "ABC"}, {"shank": ["K"]})
    >>> walk = {k: np.array([v], float) + 1.0 for k, v in pts.items() if k != "K"}  # moved by (1, 1, 1)
    >>> rebuild(walk, cal)["K"].round(12).tolist()
    [[1.0, 0.8, 1.05]]
    """
    return carried_landmarks(cluster_fits(markers, calibrations, outlier=outlier))


def calibrate_markerset(static_markers, walk_labels, ms) -> list[ClusterCalibration]:
    """Calibrations for a marker set's clusters: the knee landmarks on the thigh and the shank, the
    ankle landmarks on the shank, for those labels the static trial has and the walking trial lacks.

    Parameters
    ----------
    static_markers : dict of str to ndarray
    walk_labels : iterable of str
        Labels of the walking trial (cluster labels are taken in its spelling).
    ms : MarkerSet, str or dict
        With ``clusters`` (``{side: {'thigh': labels, 'shank': labels}}``).

    Raises
    ------
    MissingMarkerError
        The marker set has no clusters, or a cluster has fewer than three markers in either trial.
    """
    ms = markersets.load_markerset(ms)
    if not ms.clusters:
        raise MissingMarkerError(f"marker set {ms.name!r} names no technical clusters; a static calibration "
                                 "needs them (\"clusters\" in the map)")
    walk = markersets._index(walk_labels)
    static = markersets._index(static_markers)
    carried = {"thigh": ("knee",), "shank": ("knee", "ankle")}
    clusters, lms = {}, {}
    for side, segs in ms.clusters.items():
        for seg, labels in segs.items():
            in_both = [static[markersets.normalise_label(m)] for m in labels
                       if markersets.normalise_label(m) in walk and markersets.normalise_label(m) in static]
            names = []
            for what in carried.get(seg, ()):
                for alt in markersets._alternatives(ms.sides[side][what]):
                    for part in alt.split("+"):
                        key = markersets.normalise_label(part)
                        if key in static and key not in walk and static[key] not in names:
                            names.append(static[key])
            if names:
                clusters[f"{side} {seg}"] = in_both
                lms[f"{side} {seg}"] = names
    if not clusters:
        raise MissingMarkerError(f"static calibration: the standing trial adds no knee or ankle landmark of "
                                 f"marker set {ms.name!r} that the walking trial lacks")
    cals = calibrate(static_markers, clusters, lms)
    # cluster labels in the walking trial's spelling
    return [ClusterCalibration(c.name, tuple(walk[markersets.normalise_label(m)] for m in c.cluster),
                               c.reference, c.landmarks) for c in cals]


def standing_mass(trial, *, gravity: float = GRAVITY):
    """Body mass (kg) from a standing trial's plates: mean total vertical force / g, or None.

    The subject must stand on the plates for at least half of the trial (total vertical force
    above the plates' summed thresholds); the mean runs over the frames within 20 % of the median
    of those (stepping on or off is left out). None when the plates are not stood on.

    Examples
    --------
    >>> standing_mass(static_trial)  # doctest: +SKIP
    70.2
    """
    plates = list(trial.forceplates)
    if not plates:
        return None
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        fz = np.sum([np.where(np.isfinite(p.vertical_force), p.vertical_force, 0.0) for p in plates], axis=0)
    on = fz > sum(p.cop_threshold for p in plates)
    if on.mean() < 0.5:
        return None
    med = np.median(fz[on])
    steady = on & (np.abs(fz - med) < 0.2 * med)
    return float(np.mean(fz[steady]) / gravity)


def with_static(trial, static, ms=None):
    """The walking trial with the landmarks its standing trial calibrates, and a line saying which.

    Both trials must be in the same laboratory axes (one session; rotate afterwards). A marker set
    without clusters calibrates nothing (the static trial may still give the mass). Rebuilt
    landmarks are added to the walking trial's markers under their static-trial labels; a label
    two clusters carry (the knee on the thigh and on the shank) is their mean weighted by how well
    each cluster keeps its static shape (:func:`carried_landmarks`), and the note gives each
    cluster's fit and how far apart the two clusters put the landmark.

    Parameters
    ----------
    trial, static : Trial
        Walking and standing trials.
    ms : MarkerSet, str or dict, optional
        Detected from both trials' labels when omitted.

    Returns
    -------
    trial : Trial
    note : str

    Examples
    --------
    >>> walk, note = with_static(walk_trial, static_trial)  # doctest: +SKIP
    """
    import dataclasses

    ms = markersets.detect_markerset(trial.markers, static.markers) if ms is None else markersets.load_markerset(ms)
    if not ms.clusters:
        return trial, f"static trial: marker set {ms.name!r} has no technical clusters; nothing to calibrate"
    cals = calibrate_markerset(static.markers, list(trial.markers), ms)
    fits = cluster_fits(trial.markers, cals)
    every = carried_landmarks(fits)
    rebuilt = {k: v for k, v in every.items() if "@" not in k}
    clusters = "; ".join(f"{f.calibration.name} ({len(f.calibration.cluster)} markers, fit {1000 * f.residual:.1f} mm)"
                         for f in fits)
    note = f"static calibration ({ms.name}): {', '.join(sorted(rebuilt))} rebuilt from the clusters {clusters}"
    shared = sorted({k.split("@")[0] for k in every if "@" in k})
    if shared:
        gaps = []
        for lab in shared:  # the farthest apart of the clusters that carry it
            versions = [every[k] for k in sorted(every) if k.startswith(f"{lab}@")]
            rms = max(np.sqrt(np.nanmean(np.sum((a - b) ** 2, axis=1)))
                      for i, a in enumerate(versions) for b in versions[i + 1:])
            gaps.append(f"{lab} {1000 * rms:.0f} mm")
        note += (f"; a landmark two clusters carry is their mean weighted by 1/fit^2 (the two apart by "
                 f"{', '.join(gaps)} RMS)")
    return dataclasses.replace(trial, markers={**trial.markers, **rebuilt}), note
