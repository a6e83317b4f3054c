"""``multiscale run``: the main job, the default study (7-particle ring, bulk and shear)."""

from __future__ import annotations

__all__ = ["register"]


def _run(args) -> int:
    from multiscale.commands.study import run_spec
    from multiscale.ring.friction import Friction
    from multiscale.studies.spec import default_study

    friction = Friction.none() if args.frictionless else None
    return run_spec(default_study(args.fill, quick=args.quick, friction=friction), args)


def register(subparsers, common) -> None:
    from multiscale.commands.study import add_parallel_arguments

    p = subparsers.add_parser(
        "run", parents=[common], help="the main job: the 7-particle ring under bulk and shear",
        description="The default study: the ring with the densest 7-disk packing in every "
                    "cell, a reduced ensemble of 2 as-built realisations (both sheared, one "
                    "task each), a 20-step cord ramp (loading and unloading) and shear "
                    "ramps at 5 pressures; prints P/E, B/E, G/E, G/B (ensemble means ± "
                    "standard deviations), the verdict on the paper's trends, the caveats "
                    "and where the figures are.")
    p.add_argument("--out", default="results/run", metavar="DIR",
                   help="output directory (default: %(default)s)")
    p.add_argument("--fill", default="studies/packings/N7/packings.json:0",
                   help="the packing (default: %(default)s)")
    p.add_argument("--quick", action="store_true",
                   help="a reduced run (one realisation, 10 bulk steps, shear at 2 pressures)")
    p.add_argument("--frictionless", action="store_true",
                   help="the ring without friction (part 1's model): mu = 0, no drag of the "
                        "sheet")
    p.add_argument("--json", action="store_true",
                   help='print {"configurations": {NAME: [{"pressure_over_E", "B_over_E", '
                        '"G_over_E", "G_over_B", ...}, ...]}, "verdict": [...], '
                        '"caveats": [...]}')
    add_parallel_arguments(p)
    p.set_defaults(func=_run)
