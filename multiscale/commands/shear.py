"""``multiscale shear``: one shear ramp at a given pressure."""

from __future__ import annotations

import json

__all__ = ["register"]


def _run(args) -> int:
    from multiscale.commands._ring_options import stiffness_from_args
    from multiscale.config import ring_from_config
    from multiscale.measure import shear_modulus
    from multiscale.ring.loads import ShearSetup, bulk_loads, quasi_static, shear_loads
    from multiscale.ring.model import Fill, RingModel
    from multiscale.studies.analysis import shear_curve

    ring = ring_from_config(args.config)
    model = RingModel.build(ring, Fill.parse(args.fill, seed=args.seed), stiffness_from_args(args))
    pre = quasi_static(model, bulk_loads(args.pressure, args.pressure_steps, unload=False),
                       force_tolerance_n=args.tolerance, progress=args.progress)
    start = pre.states[-1]
    setup = ShearSetup.at(model, start)
    loads = shear_loads(args.pressure, args.max_force, args.steps, not args.no_unload)
    ramp = quasi_static(model, loads, start, shear=setup, kind="shear",
                        force_tolerance_n=args.tolerance, progress=args.progress)
    if args.out:
        ramp.to_json(args.out)
    sc = shear_curve(model, ramp)
    up = sc.loading
    e = model.stiffness.youngs_modulus_mpa
    try:
        fit = shear_modulus(sc.force_n[up], sc.strain[up], sc.stress_mpa[up],
                            args.window[0], args.window[1])
        g = fit.modulus
    except Exception:  # noqa: BLE001 - reported as missing
        g = float("nan")
    rows = [{"step": s.step, "force_n": s.shear_force_n, "strain": float(sc.strain[i]),
             "stress_mpa": float(sc.stress_mpa[i]), "rearranged": s.rearranged}
            for i, s in enumerate(ramp.steps)]
    summary = {"pressure_mpa": args.pressure, "pressure_over_E": args.pressure / e,
               "G_mpa": None if g != g else g, "G_over_E": None if g != g else g / e,
               "steps": rows, "model": model.describe()}
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        for r in rows:
            print(f"{r['step']:>4} F = {r['force_n']:>7.3f} N  strain {r['strain']:.4g}  "
                  f"{'*' if r['rearranged'] else ''}")
        print(f"G/E = {summary['G_over_E']}")
    return 0


def register(subparsers, common) -> None:
    from multiscale.commands._ring_options import add_model_options

    p = subparsers.add_parser(
        "shear", parents=[common], help="one shear ramp of the ring at a pressure",
        description="Pressurise the ring, fix the bottom cell's middle outer segment, push "
                    "the opposite one tangentially; prints strain per step and G/E.")
    add_model_options(p)
    p.add_argument("--pressure", type=float, default=0.02, help="MPa (default: %(default)s)")
    p.add_argument("--pressure-steps", type=int, default=10)
    p.add_argument("--max-force", type=float, default=12.0, help="N (default: %(default)s)")
    p.add_argument("--steps", type=int, default=12)
    p.add_argument("--window", type=float, nargs=2, default=(2.0, 10.0), metavar=("F_MIN", "F_MAX"),
                   help="force window of the G fit, N (default: 2 10)")
    p.add_argument("--no-unload", action="store_true")
    p.add_argument("--out", metavar="FILE.json", help="write the ramp (states included)")
    p.set_defaults(func=_run)
