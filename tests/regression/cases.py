"""The regression cases: which commands run, and what of their output is kept.

One definition for both sides: ``make_golden.py`` runs every case on the reference
commit and stores :func:`golden_view` of its result under ``data/``; the tests run the
same case on the code under test and compare (``compare.first_difference``). Every
case goes through the command line (``multiscale.cli.main``, in-process, so that the
package under test is the one ``tests/conftest.py`` imported) and reads what it prints
with ``--json`` and the files it writes: the most stable entry points while the
package is being reshaped.

Stdlib only (and ``compare.py`` beside it): ``make_golden.py`` imports it as a top-level
module, with any checkout of the package first on the path.
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import json
from dataclasses import dataclass
from pathlib import Path

try:
    from .compare import read_csv_columns
except ImportError:  # loaded as a top-level module by make_golden.py
    from compare import read_csv_columns

__all__ = ["DATA", "Case", "CASES", "SLOW_ENUMERATIONS", "STUDY_FILES", "run_cli",
           "golden_view", "canonical_sha256", "collect_enumeration", "collect_study"]

HERE = Path(__file__).resolve().parent
DATA = HERE / "data"

# Timing, machine and version fields: never part of a result.
VOLATILE = frozenset({"seconds", "packings_per_second", "trials_per_second", "engine",
                      "workers", "version", "resumed_trials", "trials_this_run",
                      # a relaxation's path, not its result (tests/ring/test_ramp.py)
                      "fire_steps", "max_force_n",
                      # a message, whose numbers (the forces' span, printed to 6 digits)
                      # reach FIRE's tolerance; G_mpa None says the same
                      "G_not_fitted"})
# Calibration fields that belong to the FEM hinge, which issue 9 changes on purpose to
# the printed outline (so its k_theta is expected to change): not in the golden record.
HINGE_FIELDS = frozenset({"hinge", "method"})
# What of the calibration record is a result (the rest repeats its inputs, whose layout
# issue 9 reshapes: records are to carry their geometry and material).
CALIBRATION_RESULTS = frozenset({"k_pp_n_per_mm", "k_pb_n_per_mm", "k_s_n_per_mm",
                                 "wall_axial_rigidity_n", "fit"})
# Inputs that a ring model describes (its parameters and fill spec): their effect is in
# every result number; their layout may be reshaped (e.g. a Hinge record), so not kept.
MODEL_INPUTS = frozenset({"ring", "fill"})

N7 = "studies/packings/N7/packings.json:0"


def run_cli(argv: list[str]) -> str:
    """Run ``multiscale ARGV`` in this process; its standard output.

    Raises
    ------
    RuntimeError
        if the command exits with a non-zero status (its stderr in the message).
    """
    from multiscale.cli import main

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        status = main([str(a) for a in argv])
    if status != 0:
        raise RuntimeError(f"multiscale {' '.join(map(str, argv))} exited with {status}: "
                           f"{err.getvalue().strip()}")
    return out.getvalue()


_DROP = object()


def _numeric(tree):
    """``tree`` with only its numbers, booleans and their containers."""
    if isinstance(tree, dict):
        kept = {k: _numeric(v) for k, v in tree.items()}
        return {k: v for k, v in kept.items() if v is not _DROP}
    if isinstance(tree, list):
        return [_numeric(v) for v in tree]
    if isinstance(tree, bool | int | float):
        return tree
    return _DROP


def golden_view(tree, drop=VOLATILE):
    """What of a result is stored as golden: ``tree`` without volatile keys, and of
    every ``model`` description (a ring model's) only its numbers, without its inputs."""
    if isinstance(tree, dict):
        out = {}
        for k, v in tree.items():
            if k in drop:
                continue
            if k == "model" and isinstance(v, dict):
                v = _numeric({kk: vv for kk, vv in v.items() if kk not in MODEL_INPUTS})
            out[k] = golden_view(v, drop)
        return out
    if isinstance(tree, list):
        return [golden_view(v, drop) for v in tree]
    return tree


def canonical_sha256(data) -> str:
    """SHA-256 of ``data`` as compact sorted JSON: the content, not the file's layout."""
    text = json.dumps(data, sort_keys=True, separators=(",", ":"), allow_nan=True)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


# ------------------------------------------------------------------ collectors
def collect_enumeration(argv: list[str], out: Path) -> dict:
    summary = json.loads(run_cli([*argv, "--out", out, "--json", "--no-progress"]))
    packings = json.loads((out / "packings.json").read_text(encoding="utf-8"))
    return {"summary": summary, "packings": packings}


def collect_json(argv: list[str], out: Path) -> dict:
    return {"json": json.loads(run_cli(argv))}


def collect_ramp(argv: list[str], out: Path) -> dict:
    ramp = out / "ramp.json"
    printed = json.loads(run_cli([*argv, "--json", "--out", ramp]))
    return {"json": printed, "ramp": json.loads(ramp.read_text(encoding="utf-8"))}


def collect_calibration(argv: list[str], out: Path) -> dict:
    record = out / "calibration.json"
    printed = json.loads(run_cli([*argv, "--out", record, "--json"]))
    printed = {k: v for k, v in printed.items() if k in CALIBRATION_RESULTS}
    printed["fit"] = {k: v for k, v in printed.get("fit", {}).items() if k not in HINGE_FIELDS}
    return {"record": printed, "curves": read_csv_columns(out / "calibration_curves.csv")}


def collect_study(study_file: Path, out: Path) -> dict:
    """The table (``--json``) and every configuration's CSV files, by column: those of its
    realisation 0 (``CONF/r0/``) where the study writes one directory per realisation
    (since the ensembles), else those of ``CONF/`` (the layout of before)."""
    table = json.loads(run_cli(["study", study_file, "--out", out, "--json"]))
    csv = {}
    for directory in sorted(p for p in out.iterdir() if p.is_dir()):
        source = directory / "r0" if (directory / "r0").is_dir() else directory
        files = {f.name: read_csv_columns(f) for f in sorted(source.glob("*.csv"))}
        if files:
            csv[directory.name] = files
    return {"table": table, "csv": csv}


def collect_data_study(argv: list[str], out: Path) -> dict:
    """:func:`collect_study` of the study file ``data/ARGV[0]``."""
    return collect_study(DATA / argv[0], out)


# ------------------------------------------------------------------ the cases
@dataclass(frozen=True)
class Case:
    """One command whose results are kept: ``rtol`` 0 means bitwise."""

    name: str
    argv: tuple
    collect: str
    rtol: float
    doc: str

    def run(self, out: Path) -> dict:
        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        return _COLLECTORS[self.collect](list(self.argv), out)

    @property
    def golden_path(self) -> Path:
        return DATA / "golden" / f"{self.name}.json"


_COLLECTORS = {"enumeration": collect_enumeration, "json": collect_json,
               "ramp": collect_ramp, "calibration": collect_calibration,
               "study": collect_data_study}

FEM_FORCES = "1,5,20,50"
FEM_MESH = "0.005"
#: The FEM's curves and calibration: its Newton iteration stops at a residual of 1e-6
#: of the loads (plain Newton: the last update's change is far smaller, ~1e-10), and
#: another machine's BLAS and SuperLU round-off moves the answer within that: measured
#: 1e-8 on a peak pressure, 5e-8 on the calibration's Hertz error (a difference of two
#: close numbers) between the machine that stored them and a 2-core AMD EPYC (AVX2).
RTOL = 1e-6
#: The ring's ramps and studies: a relaxation stops anywhere its largest force is below
#: FIRE's 1e-6 N, and another machine's round-off lands it elsewhere in that ball, of
#: radius 1e-6 N over the softest mode's stiffness (tests/ring/test_ramp.py, SAME_RAMP):
#: ~1e-6 mm for a ring its hinges hold, ~5e-4 mm for the physical ring sheared at
#: 0.03 MPa, whose G is 2e-6 E (a soft mode of ~2e-3 N/mm). Measured between the machine
#: that stored them and a 2-core AMD EPYC (AVX2): 1.8e-4 mm on a node of that sheared
#: ring, 1.5e-5 N on its shear reaction of 8e-5 N, 1.6e-5 N mm on a dissipated work of
#: 3e-4 N mm, 1.8e-3 relative on its G, 4.4e-4 on a step's dissipated work of the cord
#: ramp (a difference of work and energy), 1.1e-4 on B/E. Relative 3e-3, absolute 5e-4
#: (mm, N, N mm): a change of the model moves these results by percents.
FIRE_RTOL, FIRE_ATOL = 3e-3, 5e-4

#: The options of the idealised ring of before the beams (issue "the physical ring, part
#: 1"): one bond per wall, perfect, disks as enumerated, walls that do not touch, the
#: closed-form linear springs, no stability check (the bulk command had none), no friction.
IDEAL_RING = ("--segment-length", 0, "--imperfection", 0, "--clearance", 0,
              "--no-wall-contact", "--corner-hinges", "--calibration", "default",
              "--contact-law", "linear", "--no-stability", "--frictionless")

CASES = (
    Case("enumerate_N7_400", ("enumerate", "--particles", 7, "--trials", 400, "--seed", 0,
                              "--workers", 1), "enumeration", 0.0,
         "7 disks, 400 trials, seed 0: summary and packings.json, bitwise"),
    Case("enumerate_N6_400", ("enumerate", "--particles", 6, "--trials", 400, "--seed", 0,
                              "--workers", 1), "enumeration", 0.0,
         "6 disks, 400 trials, seed 0: summary and packings.json, bitwise"),
    *(Case(f"contact_{case}", ("contact", "--case", case, "--forces", FEM_FORCES,
                               "--mesh-size", FEM_MESH, "--json"), "json", RTOL,
           f"FEM force-approach curve {case}: approach, half-width, peak pressure per force"
           + (" (reference: commit 15238f6, the wall drawn as printed, with its hinge "
              "necks; at 8ccc04c the approach was 1.1e-4 larger)" if case == "disk-wall"
              else ""))
      for case in ("disk-plates", "disk-disk", "disk-wall")),
    Case("calibrate", ("calibrate", "--config", DATA / "calibrate.toml"), "calibration", RTOL,
         "FEM calibration record without its hinge (k_theta): contact springs, k_s "
         "(reference: commit 15238f6: the wall pulled is the printed one, two full "
         "filleted necks, k_s 1773 N/mm; 2436 N/mm at 8ccc04c with half necks)"),
    Case("bulk_cord_N7", ("bulk", "--fill", N7, "--steps", 5, *IDEAL_RING), "ramp", FIRE_RTOL,
         "cord bulk ramp of the 7-particle ring, 5 steps and unloading (the idealised ring "
         "of hinged bars with the closed-form stiffnesses: the model of 8ccc04c)"),
    Case("bulk_pressure_disk45", ("bulk", "--fill", "disk:45", "--load", "pressure",
                                  "--max-pressure", 0.05, "--steps", 4, "--no-unload",
                                  *IDEAL_RING),
         "ramp", FIRE_RTOL, "pressure bulk ramp, one 45 mm disk per cell, 4 steps (the "
         "idealised ring, as bulk_cord_N7)"),
    Case("shear_N7", ("shear", "--fill", N7, "--pressure", 0.03, "--steps", 3,
                      "--max-force", 6.0, "--window", 1.0, 6.0, "--no-unload",
                      "--frictionless"), "ramp", FIRE_RTOL,
         "shear ramp of the 7-particle ring at 0.03 MPa, 3 steps to 6 N, frictionless: "
         "mu = 0 gives back the frictionless ring as built of part 1 (golden of 1d8aa10)"),
    Case("study_reduced", ("reduced_study.toml",), "study", FIRE_RTOL,
         "reduced study (7 particles, one 44.5 mm disk): table and CSV columns"),
)

# The stored 10^4-trial enumerations (studies/packings/N*/summary.json gives the command:
# seed 0, 10000 trials, chunk size 200, equal radii, the default ring's cell).
SLOW_ENUMERATIONS = {
    particles: ("enumerate", "--particles", particles, "--trials", 10000, "--seed", 0,
                "--chunk-size", 200, "--workers", 2)
    for particles in (6, 7)
}
# The stored full studies: studies/<name>.toml, results in studies/results/<name>/.
STUDY_FILES = ("bulk", "g_over_b", "shear", "single_disk")
