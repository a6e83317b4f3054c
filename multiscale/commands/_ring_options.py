"""Options shared by ``multiscale bulk``, ``shear``, ``study`` and ``run``."""

from __future__ import annotations

from multiscale.ring.model import Stiffness

__all__ = ["add_model_options", "stiffness_from_args"]


def add_model_options(p) -> None:
    p.add_argument("--config", metavar="FILE.toml", help="TOML file setting ring parameters")
    p.add_argument("--fill", default="studies/packings/N7/packings.json:0",
                   help="PATH/packings.json[:K], disk:DIAMETER_MM, random:N or empty "
                        "(default: %(default)s)")
    p.add_argument("--seed", type=int, default=0, help="seed of random fills")
    p.add_argument("--calibration", metavar="FILE.json",
                   help="calibration record (default: closed-form PLA estimates)")
    p.add_argument("--allow-calibration-mismatch", action="store_true",
                   help="apply a calibration record made for other disks, walls or hinges "
                        "(with a warning) instead of refusing it")
    p.add_argument("--k-pp", type=float, help="disk-disk contact stiffness, N/mm")
    p.add_argument("--k-pb", type=float, help="disk-wall contact stiffness, N/mm")
    p.add_argument("--k-theta", type=float, help="hinge stiffness, N mm/rad (0: free hinges)")
    p.add_argument("--wall", type=float, help="axial stiffness of every wall, N/mm "
                                             "(default: E A / L from the calibration)")
    p.add_argument("--tolerance", type=float, default=1e-6,
                   help="force tolerance of every minimisation, N (default: %(default)s)")
    p.add_argument("--progress", action="store_true", help="show progress bars")
    p.add_argument("--json", action="store_true", help="print a JSON summary")


def stiffness_from_args(args) -> Stiffness:
    overrides = {"k_pp_n_per_mm": args.k_pp, "k_pb_n_per_mm": args.k_pb,
                 "k_theta_nmm_per_rad": args.k_theta, "wall_n_per_mm": args.wall}
    overrides = {k: v for k, v in overrides.items() if v is not None}
    if args.calibration:
        return Stiffness.from_file(args.calibration, allow_mismatch=args.allow_calibration_mismatch,
                                   **overrides)
    return Stiffness.default(**overrides)
