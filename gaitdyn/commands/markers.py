"""``gaitdyn markers``: a file's marker labels, the preset that matches them, and a map template."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from gaitdyn.errors import FileFormatError
from gaitdyn.io import atomic_write, check_output_file
from gaitdyn.mocap import markersets

_HELP = """\
Labels match case-insensitively, without subject prefixes (Name:RASI) and with spaces, dots,
underscores and hyphens ignored. Presets: {presets}.

A map (for `gaitdyn moments --markers MAP.json`) is JSON:
  {{"name": "mylab",
    "sides": {{"Right": {{"hip": "@hjc", "knee": "RKNEE", "ankle": ["RMAL+RMMAL", "RMAL"],
                        "heel": "RHEEL", "toe": "RMT2"}}, "Left": {{...}}}},
    "pelvis": {{"LASI": "LASIS", "RASI": "RASIS", "LPSI": "LPSIS", "RPSI": "RPSIS", "SACR": "SACRUM"}},
    "trunk": "C7",
    "clusters": {{"Right": {{"thigh": ["RTH1", "RTH2", "RTH3"], "shank": ["RSH1", "RSH2", "RSH3"]}}}}}}
Each landmark is a label, "A+B" (the midpoint) or a list of alternatives (the first present wins);
"@hjc" regresses the hip joint centre from the pelvis markers (Harrington 2007). "clusters" name
the technical markers of each segment for a static calibration (--static).

Examples:
  gaitdyn markers walk.c3d
  gaitdyn markers walk.trc --static standing.trc -o my_map.json
"""


def add_parser(sub) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "markers",
        help="list a file's marker labels, the matching marker-set preset, and write a map template",
        description="Print the marker labels of a C3D or TRC file, the marker-set preset that matches "
        "them (or the nearest one and the landmarks it lacks), and optionally write a JSON map "
        "template to fill in.",
        epilog=_HELP.format(presets=", ".join(markersets.PRESETS)),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("file", help="C3D or TRC file")
    p.add_argument("--static", help="standing trial (C3D or TRC) whose extra landmarks a static calibration adds")
    p.add_argument("-o", "--output", help="JSON map template to write")
    return p


def file_labels(path) -> list[str]:
    """Marker labels of a C3D or TRC file as the readers name them (C3D: model outputs left out).

    Only the labels are read: a file whose force plates cannot be read still lists its markers.
    """
    path = Path(path)
    if path.suffix.lower() == ".trc":
        from gaitdyn.mocap.opensim import read_trc

        return list(read_trc(path)[0])
    from gaitdyn.mocap.c3d_block import read_parameters
    from gaitdyn.mocap.labels import unique_labels

    if not path.is_file():
        raise FileFormatError(f"{path}: no such file; give a .c3d or .trc file")
    point = read_parameters(path).get("POINT", {})
    if "USED" not in point:
        raise FileFormatError(f"{path}: no POINT:USED parameter; not a C3D file gaitdyn can read")
    used = int(np.ravel(point["USED"]["value"])[0])
    labels, k = list(point.get("LABELS", {}).get("value", [])), 2
    while len(labels) < used and f"LABELS{k}" in point:
        labels, k = labels + list(point[f"LABELS{k}"]["value"]), k + 1
    labels = unique_labels((labels + [""] * used)[:used])
    outputs = {str(s).strip() for g in ("ANGLES", "FORCES", "MOMENTS", "POWERS")
               for s in point.get(g, {}).get("value", [])}
    return [lab for lab in labels if lab not in outputs]


def report(labels, static_labels=()) -> list[str]:
    """The lines ``gaitdyn markers`` prints for these labels."""
    lines = [f"{len(labels)} marker labels: {', '.join(labels)}"]
    if static_labels:
        extra = [lab for lab in static_labels if lab not in labels]
        lines.append(f"static trial adds {len(extra)}: {', '.join(extra) or '-'}")
    ranked = markersets.match_presets(labels, static_labels)
    best, lacking = ranked[0]
    if not lacking:
        lines.append(f"marker set: {best.name} (every landmark found)")
    else:
        lines.append(f"no preset matches; nearest: {best.name}, which lacks: {'; '.join(lacking)}")
        if best.clusters and not static_labels:
            lines.append(f"{best.name} rebuilds its joint landmarks from technical clusters: give the standing "
                         "trial with --static")
        lines.append("write a map template with -o map.json, fill in the lacking landmarks and pass it as "
                     "--markers map.json")
        for ms, lack in ranked[1:3]:
            lines.append(f"  next: {ms.name}, lacks {len(lack)}: {'; '.join(lack)}")
    return lines


def run(args) -> int:
    labels = file_labels(args.file)
    static = file_labels(args.static) if args.static else []
    if args.output:
        check_output_file(args.output)
    lines = report(labels, static)
    if args.output:
        with atomic_write(args.output) as fh:
            json.dump(markersets.markerset_template(labels, static), fh, indent=2)
            fh.write("\n")
        lines.append(f"wrote a map template to {args.output}")
    print("\n".join(lines))
    return 0
