"""``multiscale shear``: one shear ramp at a given pressure."""

from __future__ import annotations

import json

__all__ = ["register"]


def check_window(f_min: float, f_max: float, max_force_n: float, steps: int) -> None:
    """Refuse a G-fit window that is empty, reversed or outside the loading forces.

    The loading forces are ``0, F/steps, ..., F`` (``F = --max-force``); the window must
    hold at least two of them for a straight-line fit.
    """
    from multiscale._validate import finite_number
    from multiscale.errors import ParameterError

    f_min = finite_number("--window F_MIN", f_min)
    f_max = finite_number("--window F_MAX", f_max)
    hint = (f"give F_MIN < F_MAX within [0, {max_force_n:g}] N holding at least 2 of the "
            f"{steps + 1} loading forces, e.g. --window {0.2 * max_force_n:g} "
            f"{0.8 * max_force_n:g}")
    if not f_min < f_max:
        raise ParameterError(f"--window {f_min:g} {f_max:g} is reversed or empty (F_MIN must be "
                             f"below F_MAX); {hint}")
    forces = [max_force_n * i / steps for i in range(steps + 1)]
    inside = sum(f_min <= f <= f_max for f in forces)
    if inside < 2:
        raise ParameterError(f"--window {f_min:g} {f_max:g} N holds {inside} of the loading "
                             f"forces (0 to {max_force_n:g} N in {steps} steps), a fit needs 2; "
                             f"{hint}")


def check_args(args) -> None:
    """Refuse bad options and an unwritable ``--out`` before any work."""
    from multiscale._validate import integer_at_least, positive
    from multiscale.commands._ring_options import check_model_options
    from multiscale.io.paths import check_output_file

    if args.out:
        check_output_file(args.out, "--out")
    positive("--pressure", args.pressure, "MPa")
    positive("--max-force", args.max_force, "N")
    integer_at_least("--steps", args.steps, 1)
    integer_at_least("--pressure-steps", args.pressure_steps, 1)
    check_window(args.window[0], args.window[1], args.max_force, args.steps)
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
    from multiscale.errors import ParameterError
    from multiscale.io.paths import save_or_fallback
    from multiscale.measure import shear_modulus
    from multiscale.ring.loads import bulk_loads, quasi_static
    from multiscale.ring.model import Fill, RingModel
    from multiscale.ring.ramp import shear_by_displacement
    from multiscale.studies.analysis import shear_curve

    check_args(args)
    ring = ring_from_config(args.config)
    model = RingModel.build(ring, Fill.parse(args.fill, seed=args.seed), stiffness_from_args(args),
                            as_built=as_built_from_args(args),
                            friction=friction_from_args(args))
    n_shear = args.steps * (1 if args.no_unload else 2)
    start_message(args, f"{args.pressure_steps} pressure steps to {args.pressure:g} MPa, then "
                        f"{n_shear} shear steps to {args.max_force:g} N, {model.n_disks} disks",
                  ramp_seconds(model.n_disks, args.pressure_steps, n_shear))
    if args.load == "cord":
        loads = bulk_loads(args.pressure * ring.outer_radius * ring.height, args.pressure_steps,
                           unload=False, kind="cord")
    else:
        loads = bulk_loads(args.pressure, args.pressure_steps, unload=False)
    pre = quasi_static(model, loads, force_tolerance_n=args.tolerance, progress=args.progress,
                       stability=True)
    ramp = shear_by_displacement(model, pre.states[-1], pre.steps[-1].load, args.max_force,
                                 args.steps, unload=not args.no_unload,
                                 force_tolerance_n=args.tolerance, progress=args.progress,
                                 stability=True, history=pre.history(-1))
    if args.out:
        save_or_fallback(args.out, ramp.to_json, "the ramp")
    sc = shear_curve(model, ramp)
    up = sc.loading
    e = model.stiffness.youngs_modulus_mpa
    g, why = float("nan"), ""
    try:
        g = shear_modulus(sc.force_n[up], sc.strain[up], sc.stress_mpa[up],
                          args.window[0], args.window[1]).modulus
    except ParameterError as exc:  # e.g. every point of the window at one strain
        why = str(exc)
    rows = [{"step": s.step, "force_n": s.shear_force_n, "strain": float(sc.strain[i]),
             "stress_mpa": float(sc.stress_mpa[i]), "rearranged": s.rearranged}
            for i, s in enumerate(ramp.steps)]
    p_eq = pre.steps[-1].pressure_equivalent_mpa
    summary = {"pressure_mpa": p_eq, "pressure_over_E": p_eq / e,
               "G_mpa": None if g != g else g, "G_over_E": None if g != g else g / e,
               "G_not_fitted": why or None, "steps": rows, "model": model.describe()}
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        for r in rows:
            print(f"{r['step']:>4} F = {r['force_n']:>7.3f} N  strain {r['strain']:.4g}  "
                  f"{'*' if r['rearranged'] else ''}")
        print(f"G/E = {g / e:.4g}" if g == g else f"G/E not fitted: {why}")
    return 0


def register(subparsers, common) -> None:
    from multiscale.commands._ring_options import add_model_options

    p = subparsers.add_parser(
        "shear", parents=[common], help="one shear ramp of the ring at a pressure",
        description="Pre-load the ring (cord or pressure), clamp the bottom cell's straight "
                    "outer element, drive the opposite one along its tangent in displacement "
                    "steps until the reaction reaches --max-force; prints the reaction and "
                    "strain per step and G/E.")
    add_model_options(p)
    p.add_argument("--load", choices=("cord", "pressure"), default="cord",
                   help="the pre-load (default: %(default)s; the cord: T = P R h)")
    p.add_argument("--pressure", type=float, default=0.02, help="MPa (default: %(default)s)")
    p.add_argument("--pressure-steps", type=int, default=10)
    p.add_argument("--max-force", type=float, default=12.0, help="N (default: %(default)s)")
    p.add_argument("--steps", type=int, default=12)
    p.add_argument("--window", type=float, nargs=2, default=(2.0, 10.0), metavar=("F_MIN", "F_MAX"),
                   help="force window of the G fit, N (default: 2 10)")
    p.add_argument("--no-unload", action="store_true")
    p.add_argument("--out", metavar="FILE.json", help="write the ramp (states included)")
    p.set_defaults(func=_run)
