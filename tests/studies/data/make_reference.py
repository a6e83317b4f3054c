"""Write ``reference.json``: the numbers of a reduced study as computed by commit 8ccc04c.

The regression test (``tests/studies/test_regression.py``) runs the same study with
the current code and compares every number to 1e-9 relative. To remake the file from
the original code::

    git -C /work/main worktree add /tmp/base_studies 8ccc04c
    cd /tmp/base_studies && python tests/studies/data/make_reference.py OUT_DIR

(this script uses only the API of that commit: ``Study.from_dict``, ``run_study`` and
the CSV files it writes). The study itself is :data:`STUDY` below; the test reads it
from ``reference.json``.
"""

import json
import sys
import tempfile
from pathlib import Path

STUDY = {
    "title": "reduced reference",
    "configuration": [
        {"name": "one 45 mm disk", "fill": "disk:45"},
        {"name": "7 particles", "fill": "tests/dem/data/n7_packing.json:0",
         "shear": {"unload": False}},
    ],
    "bulk": {"load": "cord", "max_pressure_mpa": 0.03, "steps": 4},
    "shear": {"pressures_mpa": [0.01, 0.02], "max_force_n": 6.0, "steps": 3,
              "force_window_n": [1.0, 6.0]},
}
BULK_COLUMNS = ("pressure_mpa", "tension_n", "cord_fraction", "area_strain", "B_over_E")
SHEAR_COLUMNS = ("force_n", "stress_mpa", "strain", "strain_norm", "ring_rotation_deg")
TABLE_COLUMNS = ("pressure_mpa", "B_mpa", "G_mpa", "G_over_B", "G_fit_r2", "G_fit_points",
                 "ring_rotation_deg")


def _slug(name):
    return "".join(ch if ch.isalnum() else "_" for ch in name).strip("_").lower()


def main(out):
    from multiscale.studies.analysis import read_csv
    from multiscale.studies.runner import Study, run_study

    out = Path(out)
    run_study(Study.from_dict(STUDY, source="reference"), out)
    data = {"commit": "8ccc04c", "study": STUDY, "configurations": {}}
    for conf in STUDY["configuration"]:
        d = out / _slug(conf["name"])
        bulk = read_csv(d / "bulk.csv")
        table = read_csv(d / "table.csv")
        entry = {"bulk": {k: bulk[k].tolist() for k in BULK_COLUMNS},
                 "table": {k: table[k].tolist() for k in TABLE_COLUMNS}, "shear": {}}
        for p in STUDY["shear"]["pressures_mpa"]:
            shear = read_csv(d / f"shear_{p:g}.csv")
            entry["shear"][f"{p:g}"] = {k: shear[k].tolist() for k in SHEAR_COLUMNS}
        data["configurations"][conf["name"]] = entry
    target = Path(__file__).with_name("reference.json")
    target.write_text(json.dumps(data, indent=1) + "\n", encoding="utf-8")
    print(f"wrote {target}")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else tempfile.mkdtemp())
