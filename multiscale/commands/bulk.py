"""``multiscale bulk``: one bulk ramp (pressure or cord), loading and unloading."""

from __future__ import annotations

import json

__all__ = ["register"]


def check_args(args) -> None:
    """Refuse bad options and an unwritable ``--out`` before any work."""
    from multiscale._validate import integer_at_least, positive
    from multiscale.commands._ring_options import check_model_options
    from multiscale.io.paths import check_output_file

    if args.out:
        check_output_file(args.out, "--out")
    positive("--max-pressure", args.max_pressure, "MPa")
    integer_at_least("--steps", args.steps, 1)
    check_model_options(args)


def _run(args) -> int:
    from multiscale.commands._common import start_message
    from multiscale.commands._ring_options import (
        as_built_from_args,
        friction_from_args,
        ramp_seconds,
        stiffness_from_args,
    )
    from multiscale.config import ring_from_config
    from multiscale.io.paths import save_or_fallback
    from multiscale.ring.loads import bulk_loads, quasi_static
    from multiscale.ring.model import Fill, RingModel
    from multiscale.studies.analysis import bulk_curve

    check_args(args)
    ring = ring_from_config(args.config)
    model = RingModel.build(ring, Fill.parse(args.fill, seed=args.seed), stiffness_from_args(args),
                            as_built=as_built_from_args(args),
                            friction=friction_from_args(args))
    if args.load == "cord":
        top = args.max_pressure * ring.outer_radius * ring.height
        loads = bulk_loads(top, args.steps, not args.no_unload, kind="cord")
    else:
        loads = bulk_loads(args.max_pressure, args.steps, not args.no_unload)
    start_message(args, f"{len(loads) - 1} {args.load} load steps to {args.max_pressure:g} MPa"
                        f"{'' if args.no_unload else ' and back'}, {model.n_disks} disks",
                  ramp_seconds(model.n_disks, bulk_steps=len(loads) - 1))
    ramp = quasi_static(model, loads, force_tolerance_n=args.tolerance, progress=args.progress,
                        stability=not args.no_stability)
    if args.out:
        save_or_fallback(args.out, ramp.to_json, "the ramp")
    bc = bulk_curve(model, ramp)
    b_mpa = bc.bulk_modulus_mpa
    e = model.stiffness.youngs_modulus_mpa
    rows = [{"step": s.step, "pressure_mpa": s.pressure_equivalent_mpa,
             "cord_tension_n": s.cord_tension_n, "cord_fraction": s.cord_fraction,
             "area_strain": float(bc.area_strain[i]),
             "B_over_E": None if b_mpa[i] != b_mpa[i] else float(b_mpa[i] / e),
             "rearranged": s.rearranged, "dissipated_nmm": s.dissipated_nmm,
             "friction_dissipated_nmm": s.friction_dissipated_nmm}
            for i, s in enumerate(ramp.steps)]
    if args.json:
        print(json.dumps({"model": model.describe(), "steps": rows}, indent=2))
    else:
        print(f"{'step':>4} {'P (MPa)':>10} {'f':>6} {'area strain':>12} {'B/E':>10}  snap")
        for r in rows:
            b = "" if r["B_over_E"] is None else f"{r['B_over_E']:.3g}"
            print(f"{r['step']:>4} {r['pressure_mpa']:>10.4g} {r['cord_fraction']:>6.3f} "
                  f"{r['area_strain']:>12.4g} {b:>10}  {'*' if r['rearranged'] else ''}")
    return 0


def register(subparsers, common) -> None:
    from multiscale.commands._ring_options import add_model_options

    p = subparsers.add_parser(
        "bulk", parents=[common], help="one bulk ramp of the ring (pressure or cord)",
        description="Quasi-static bulk ramp: every step a FIRE minimisation; prints the area "
                    "strain, B/E and rearrangements per step.")
    add_model_options(p)
    p.add_argument("--load", choices=("cord", "pressure"), default="cord")
    p.add_argument("--max-pressure", type=float, default=0.07,
                   help="largest pressure, MPa (cord: T = P R h) (default: %(default)s)")
    p.add_argument("--steps", type=int, default=50, help="loading steps (default: %(default)s)")
    p.add_argument("--no-unload", action="store_true", help="do not unload")
    p.add_argument("--no-stability", action="store_true",
                   help="skip the stability check of every step (as the studies' "
                        "stability = false)")
    p.add_argument("--out", metavar="FILE.json", help="write the ramp (states included)")
    p.set_defaults(func=_run)
