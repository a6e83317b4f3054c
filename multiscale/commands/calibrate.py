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


#: Options that set the geometry a record is made for, and the config fields they set.
_GEOMETRY_OPTIONS = {
    "disk_diameter": ("disk_diameter_mm", "disk diameter"),
    "wall_thickness": ("wall_thickness_mm", "wall thickness"),
    "height": ("thickness_mm", "height of the parts (out of plane)"),
    "hinge_thickness": ("hinge_thickness_mm", "thickness of the hinge's neck"),
    "hinge_length": ("hinge_length_mm", "length of the hinge's neck"),
    "hinge_fillet": ("hinge_fillet_radius_mm", "radius of the neck's fillets"),
    "hinge_offset": ("hinge_offset_mm", "distance from the node to the notch"),
}


def _config(args):
    from multiscale.fem.calibrate import CalibrationConfig

    values = {field: getattr(args, option) for option, (field, _) in _GEOMETRY_OPTIONS.items()
              if getattr(args, option) is not None}
    if args.config:
        return CalibrationConfig.from_toml(args.config, **values)
    from multiscale._validate import dataclass_from_mapping

    return dataclass_from_mapping(CalibrationConfig, values, "multiscale calibrate")


def _run(args) -> int:
    from multiscale.fem._output import plot_calibration
    from multiscale.fem.calibrate import calibrate
    from multiscale.io.csv import write_csv_rows
    from multiscale.io.paths import check_output_file, save_or_fallback

    out = check_output_file(args.out, "--out")
    run = calibrate(_config(args), progress=args.progress)
    save_or_fallback(out, run.calibration.to_json, "the calibration record")
    stem = out.with_suffix("")
    plot_calibration({case: {"approach_mm": f.approach_mm, "force_n": f.force_n,
                             **f.summary()} for case, f in run.fits.items()},
                     f"{stem}_linear_spring.png")
    rows = [{"case": case, "force_N": float(force), "approach_mm": float(d),
             "linear_spring_N": float(fit.k_n_per_mm * d)}
            for case, fit in run.fits.items() for force, d in zip(fit.force_n, fit.approach_mm,
                                                                  strict=True)]
    write_csv_rows(f"{stem}_curves.csv", rows)
    print(json.dumps(run.calibration.to_dict(), indent=2) if args.json else _summary(run))
    return 0


def register(subparsers, common) -> None:
    p = subparsers.add_parser(
        "calibrate", parents=[common], help="DEM stiffnesses from the FEM (calibration record)",
        description="Run the FEM virtual experiments (disk between plates, disk-disk, disk-wall, "
                    "hinge bending, wall pulling), fit linear springs and power laws over the "
                    "contact forces of the ring, and write the calibration record (JSON) that "
                    "the ring DEM reads; also <out>_linear_spring.png and <out>_curves.csv. "
                    "The record says the disks, walls, hinge and material it was made for: a "
                    "ring or fill of other geometry refuses it.")
    p.add_argument("--config", metavar="FILE.toml",
                   help="TOML file with calibration parameters (particle_youngs_modulus_mpa, "
                        "poisson_ratio, plane, disk_diameter_mm, force_min_n, ...)")
    for option, (field, text) in _GEOMETRY_OPTIONS.items():
        p.add_argument(f"--{option.replace('_', '-')}", type=float, metavar="MM",
                       help=f"{text}, mm (sets {field}; overrides --config)")
    p.add_argument("--out", required=True, metavar="calibration.json",
                   help="where to write the record")
    p.add_argument("--json", action="store_true", help="print the record as JSON")
    p.add_argument("--progress", action="store_true", help="show progress bars")
    p.set_defaults(func=_run)
