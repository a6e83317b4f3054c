"""``multiscale calibrate``: the DEM's stiffnesses from the FEM, as a calibration record."""

from __future__ import annotations

import json

__all__ = ["register"]


def _summary(run) -> str:
    c = run.calibration
    rows = [("k_pp (disk-disk)", f"{c.k_pp_n_per_mm:.5g} N/mm"),
            ("k_pb (disk-wall)", f"{c.k_pb_n_per_mm:.5g} N/mm"),
            ("k_pb (rigid plate)", f"{c.fit['k_pb_rigid_plate_n_per_mm']:.5g} N/mm"),
            ("k_theta (hinge)", f"{c.k_theta_nmm_per_rad:.5g} N mm/rad"),
            (f"k_s (wall, {c.k_s_length_mm:g} mm)", f"{c.k_s_n_per_mm:.5g} N/mm")]
    lo, hi = c.fit["force_range_n"]
    for case, err in c.fit["linear_spring_errors"].items():
        rows.append((f"linear spring error {case}",
                     f"max {100 * err['max_rel_error']:.1f} %, RMS "
                     f"{100 * err['rms_rel_error']:.1f} % over {lo:g}-{hi:g} N"))
    width = max(len(k) for k, _ in rows)
    return "\n".join(f"{k:<{width}}  {v}" for k, v in rows)


def _run(args) -> int:
    from multiscale.fem._output import plot_calibration, write_csv
    from multiscale.fem.calibrate import CalibrationConfig, calibrate
    from multiscale.io.paths import check_output_file, save_or_fallback

    out = check_output_file(args.out, "--out")
    config = CalibrationConfig.from_toml(args.config) if args.config else CalibrationConfig()
    run = calibrate(config, progress=args.progress)
    save_or_fallback(out, run.calibration.to_json, "the calibration record")
    stem = out.with_suffix("")
    plot_calibration({case: {"approach_mm": f.approach_mm, "force_n": f.force_n,
                             **f.summary()} for case, f in run.fits.items()},
                     f"{stem}_linear_spring.png")
    rows = [{"case": case, "force_N": float(force), "approach_mm": float(d),
             "linear_spring_N": float(fit.k_n_per_mm * d)}
            for case, fit in run.fits.items() for force, d in zip(fit.force_n, fit.approach_mm,
                                                                  strict=True)]
    write_csv(rows, f"{stem}_curves.csv")
    print(json.dumps(run.calibration.to_dict(), indent=2) if args.json else _summary(run))
    return 0


def register(subparsers, common) -> None:
    p = subparsers.add_parser(
        "calibrate", parents=[common], help="DEM stiffnesses from the FEM (calibration record)",
        description="Run the FEM virtual experiments (disk between plates, disk-disk, disk-wall, "
                    "hinge bending, wall pulling), fit linear springs and power laws over the "
                    "contact forces of the ring, and write the calibration record (JSON) that "
                    "the ring DEM reads; also <out>_linear_spring.png and <out>_curves.csv.")
    p.add_argument("--config", metavar="FILE.toml",
                   help="TOML file with calibration parameters (particle_youngs_modulus_mpa, "
                        "poisson_ratio, plane, disk_diameter_mm, force_min_n, ...)")
    p.add_argument("--out", required=True, metavar="calibration.json",
                   help="where to write the record")
    p.add_argument("--json", action="store_true", help="print the record as JSON")
    p.add_argument("--progress", action="store_true", help="show progress bars")
    p.set_defaults(func=_run)
