"""Write the golden data of the regression tests (``tests/regression/data/``).

Run it ON THE COMMIT WHOSE RESULTS ARE THE REFERENCE, never on code under change: the
golden files are what every later commit must reproduce, so regenerating them from new
code would make the test pass by definition. The reference today is commit 8ccc04c
(issue 9: the reshaping must not change results). To regenerate from commit C::

    git worktree add /tmp/ref C                       # a clean checkout of C
    python tests/regression/make_golden.py --checkout /tmp/ref          # CI goldens
    python tests/regression/make_golden.py --checkout /tmp/ref --full   # + full studies

(``--checkout`` says whose ``multiscale`` package computes; the script, the cases and
the output directory are this checkout's; default: this checkout). The script refuses
a checkout whose ``multiscale/`` has uncommitted changes (``--allow-dirty`` overrides,
for trying things out, never for committed golden data). It records per golden file the
commit, the library versions and the machine in ``data/golden/MANIFEST.json``: exact (bitwise)
equality of the enumerations holds on the same CPU and library versions; another
machine may differ in the last bits.

Written:

- ``data/golden/<case>.json`` for every case of :data:`cases.CASES` (the CI part, about
  a minute of CPU), ``--only NAME`` for some;
- ``data/golden/enumerate_N6_10000.json`` and ``N7``: the stored 10^4-trial
  enumerations' summaries (``studies/packings/N*/summary.json``, made with seed 0) and the
  content hash of the shipped ``multiscale/data/packings/N*/packings.json``: the slow
  test reruns them and compares bitwise;
- with ``--full``: ``data/studies/<name>.json``, the full-precision table and CSV
  columns of every stored study ``studies/<name>.toml`` (about 50 min of CPU;
  ``--studies NAME`` for some; with ``--work DIR`` a rerun reuses finished ramps); the
  stored ``studies/results/<name>/summary.md`` holds only three digits, so these are
  the 1e-9 reference of the slow test. The run is also compared with the stored
  summaries and any difference logged (the golden data are written regardless: they
  record what the reference commit computes; on 8ccc04c the 25-particle rows of the
  bulk, g_over_b and shear summaries differ, see ``test_golden_slow.py``).
"""

from __future__ import annotations

import argparse
import datetime
import json
import logging
import platform
import subprocess
import sys
import tempfile
from importlib import metadata
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]

log = logging.getLogger("make_golden")


def _git(checkout: Path, *args) -> str:
    return subprocess.run(["git", "-C", str(checkout), *args], check=True,
                          capture_output=True, text=True).stdout.strip()


def _shown(arg) -> str:
    """A command-line argument as recorded: paths relative to this checkout."""
    if isinstance(arg, Path) and REPO in arg.resolve().parents:
        return str(arg.resolve().relative_to(REPO))
    return str(arg)


def _versions() -> dict:
    out = {"python": platform.python_version(), "machine": platform.machine(),
           "processor": platform.processor() or platform.machine()}
    for name in ("numpy", "numba", "scipy", "scikit-fem", "gmsh", "meshio"):
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = None
    return out


def _import_package(checkout: Path, allow_dirty: bool):
    """Import ``multiscale`` from ``checkout`` (first on the path); its commit."""
    dirty = _git(checkout, "status", "--porcelain", "--", "multiscale")
    if dirty and not allow_dirty:
        sys.exit(f"make_golden: {checkout}/multiscale has uncommitted changes:\n{dirty}\n"
                 "golden data come from a commit: commit or use a clean checkout "
                 "(git worktree add /tmp/ref COMMIT), or pass --allow-dirty to try things")
    sys.path.insert(0, str(checkout))
    import multiscale

    where = Path(multiscale.__file__).resolve()
    if checkout.resolve() not in where.parents:
        sys.exit(f"make_golden: imported multiscale from {where}, not from {checkout}")
    return _git(checkout, "rev-parse", "HEAD"), bool(dirty)


def _stored_enumerations(checkout: Path, cases, compare) -> dict:
    """Golden references of the stored 10^4-trial enumerations (read, not rerun)."""
    from importlib.resources import files

    written = {}
    for particles in cases.SLOW_ENUMERATIONS:
        summary = json.loads((checkout / "studies" / "packings" / f"N{particles}" /
                              "summary.json").read_text(encoding="utf-8"))
        shipped = files("multiscale") / "data" / "packings" / f"N{particles}" / "packings.json"
        packings = json.loads(shipped.read_text(encoding="utf-8"))
        name = f"enumerate_N{particles}_10000"
        golden = {"argv": list(cases.SLOW_ENUMERATIONS[particles]),
                  "summary": cases.golden_view(summary),
                  "packings_sha256": cases.canonical_sha256(packings),
                  "packings_count": len(packings)}
        compare.dump_golden(cases.DATA / "golden" / f"{name}.json", golden)
        written[name] = {"argv": golden["argv"], "rtol": 0.0,
                         "doc": f"stored {particles}-disk enumeration, 10^4 trials"}
    return written


def _full_studies(checkout: Path, work: Path, cases, compare, names) -> dict:
    written = {}
    for name in names:
        study = checkout / "studies" / f"{name}.toml"
        log.warning("full study %s (minutes)", study)
        result = cases.collect_study(study, work / f"study_{name}")
        compare.dump_golden(cases.DATA / "studies" / f"{name}.json", cases.golden_view(result))
        stored = checkout / "studies" / "results" / name / "summary.md"
        found = compare.summary_difference(
            stored.read_text(encoding="utf-8"),
            (work / f"study_{name}" / "summary.md").read_text(encoding="utf-8"))
        if found:
            log.warning("study %s does NOT reproduce %s: %s", name, stored, found)
        else:
            log.warning("study %s reproduces %s", name, stored)
        written[f"study_{name}"] = {"argv": ["study", f"studies/{name}.toml"], "rtol": 1e-9,
                                    "reproduces_stored_summary": found is None,
                                    "doc": f"full study {name}"}
    return written


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--checkout", type=Path, default=REPO,
                        help="checkout of the reference commit whose package computes "
                             "(default: this one)")
    parser.add_argument("--only", nargs="+", metavar="NAME", help="only these cases")
    parser.add_argument("--full", action="store_true",
                        help="also the full studies (about 15 min of CPU)")
    parser.add_argument("--studies", nargs="+", metavar="NAME",
                        help="with --full: only these studies (default: all)")
    parser.add_argument("--no-cases", action="store_true",
                        help="skip the CI cases (with --full: only the full studies)")
    parser.add_argument("--work", type=Path,
                        help="keep the runs' outputs here (a study run again in the same "
                             "directory reuses its finished ramps)")
    parser.add_argument("--allow-dirty", action="store_true")
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.WARNING, format="%(name)s: %(message)s")

    commit, dirty = _import_package(args.checkout.resolve(), args.allow_dirty)
    import cases  # this checkout's (the script's directory is on the path)
    import compare

    names = {c.name for c in cases.CASES}
    unknown = set(args.only or ()) - names
    if unknown:
        parser.error(f"unknown case(s) {sorted(unknown)}; cases are {sorted(names)}")
    written = {}
    with tempfile.TemporaryDirectory() as tmp:
        work = args.work or Path(tmp)
        for case in cases.CASES:
            if args.no_cases or (args.only and case.name not in args.only):
                continue
            log.warning("case %s", case.name)
            result = case.run(work / case.name)
            compare.dump_golden(case.golden_path, cases.golden_view(result))
            written[case.name] = {"argv": [_shown(a) for a in case.argv],
                                  "rtol": case.rtol, "doc": case.doc}
        if not args.only and not args.no_cases:
            written.update(_stored_enumerations(args.checkout, cases, compare))
        if args.full:
            written.update(_full_studies(args.checkout, work, cases, compare,
                                         args.studies or cases.STUDY_FILES))
    provenance = {"commit": commit, "dirty": dirty, "versions": _versions(),
                  "made": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds")}
    for entry in written.values():
        entry.update(provenance)
    # read now, not at the start: another run may have written meanwhile
    manifest_path = cases.DATA / "golden" / "MANIFEST.json"
    manifest = (json.loads(manifest_path.read_text(encoding="utf-8"))
                if manifest_path.exists() else {})
    manifest["by"] = "tests/regression/make_golden.py (see its docstring)"
    manifest.setdefault("cases", {}).update(written)
    compare.dump_golden(manifest_path, manifest)
    log.warning("golden data of commit %s written to %s", commit[:10], cases.DATA)
    return 0


if __name__ == "__main__":
    sys.exit(main())
