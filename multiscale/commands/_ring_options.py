"""Options shared by ``multiscale bulk``, ``shear``, ``study`` and ``run``."""

from __future__ import annotations

from multiscale._validate import finite_number, positive
from multiscale.calibration import PLA_YOUNGS_MPA
from multiscale.errors import MultiscaleError, ParameterError
from multiscale.geometry import DISK_CLEARANCE_MM
from multiscale.ring.structure import DEFAULT_IMPERFECTION_MM, DEFAULT_SEGMENT_MM

#: The contact laws of ``--contact-law`` (:data:`multiscale.ring.calibrated.CONTACT_LAWS`).
CONTACT_LAWS = ("power", "linear")

__all__ = ["add_model_options", "as_built_from_args", "check_model_options",
           "friction_from_args", "ramp_seconds", "stiffness_from_args"]

#: The stiffness options, their ``Stiffness`` fields and units.
STIFFNESS_OPTIONS = (("k_pp", "k_pp_n_per_mm", "N/mm"), ("k_pb", "k_pb_n_per_mm", "N/mm"),
                     ("k_theta", "k_theta_nmm_per_rad", "N mm/rad"),
                     ("wall", "wall_n_per_mm", "N/mm"))


def add_model_options(p) -> None:
    p.add_argument("--config", metavar="FILE.toml", help="TOML file setting ring parameters")
    p.add_argument("--fill", default="studies/packings/N7/packings.json:0",
                   help="PATH/packings.json[:K], disk:DIAMETER_MM, random:N or empty "
                        "(default: %(default)s)")
    p.add_argument("--seed", type=int, default=0,
                   help="seed of random fills and of the imperfection (default: %(default)s)")
    p.add_argument("--imperfection", type=float, default=DEFAULT_IMPERFECTION_MM, metavar="MM",
                   help="RMS imperfection of the ring as built, mm (default: %(default)s)")
    p.add_argument("--segment-length", type=float, default=DEFAULT_SEGMENT_MM, metavar="MM",
                   help="beam segments of the walls, mm; 0: hinged bars, no bending "
                        "(default: %(default)s)")
    p.add_argument("--clearance", type=float, default=DISK_CLEARANCE_MM, metavar="MM",
                   help="disks printed smaller in diameter by this, mm (default: %(default)s)")
    p.add_argument("--no-wall-contact", action="store_true",
                   help="let walls pass through each other (the model before wall contact)")
    p.add_argument("--corner-hinges", action="store_true",
                   help="one spring of one neck's k_theta per cell corner (the hinged-bar "
                        "model) instead of the printed necks on free hubs")
    p.add_argument("--hinge-at-neck", action="store_true",
                   help="the necks turn at their printed place, 4.3 mm along each wall on "
                        "a rigid hub, instead of at the ring's nodes (the hub a point)")
    p.add_argument("--calibration", metavar="fem|default|FILE.json", default="fem",
                   help="the stiffnesses: 'fem' the FEM of the ring's own parts for the fill's "
                        "disks (computed once, about 10 s, then cached under "
                        "$MULTISCALE_CACHE_DIR or ~/.cache/multiscale), 'default' the closed "
                        "forms, or a calibration record file (default: %(default)s)")
    p.add_argument("--contact-law", choices=CONTACT_LAWS, default="power",
                   help="contacts: the FEM's fitted power law F = A d^n, or linear springs "
                        "(default: %(default)s; the closed forms are linear)")
    p.add_argument("--particle-youngs", type=float, metavar="MPA", default=PLA_YOUNGS_MPA,
                   help="Young's modulus of the disks for --calibration fem, MPa (default: "
                        "%(default)s, solid PLA)")
    p.add_argument("--wall-youngs", type=float, metavar="MPA", default=PLA_YOUNGS_MPA,
                   help="Young's modulus of the walls and hinges for --calibration fem, MPa "
                        "(default: %(default)s, solid PLA)")
    p.add_argument("--allow-calibration-mismatch", action="store_true",
                   help="apply a calibration record made for other disks, walls or hinges "
                        "(with a warning) instead of refusing it")
    p.add_argument("--k-pp", type=float, help="disk-disk contact stiffness, N/mm")
    p.add_argument("--k-pb", type=float, help="disk-wall contact stiffness, N/mm")
    p.add_argument("--k-theta", type=float, help="hinge stiffness, N mm/rad (0: free hinges)")
    p.add_argument("--wall", type=float, help="axial stiffness of every wall, N/mm "
                                             "(default: E A / L from the calibration)")
    g = p.add_argument_group("friction (default: on, multiscale.ring.friction)")
    g.add_argument("--mu", type=float, metavar="MU",
                   help="Coulomb coefficient of every contact, disk-disk and disk-wall "
                        "(default: 0.4, printed PLA on PLA)")
    g.add_argument("--mu-pp", type=float, metavar="MU", help="disk-disk only")
    g.add_argument("--mu-pw", type=float, metavar="MU", help="disk-wall only")
    g.add_argument("--substrate-mu", type=float, metavar="MU",
                   help="Coulomb coefficient of the parts on the sheet (default: 0.53: the "
                        "paper's 1 N to slide the 7-particle ring over its printed weight)")
    g.add_argument("--infill", type=float, metavar="FRACTION",
                   help="infill of the printed parts, for their weight (default: 0.2)")
    g.add_argument("--no-rotation", action="store_true",
                   help="disks slide but do not turn (a comparison)")
    g.add_argument("--frictionless", action="store_true",
                   help="no friction at all (the model of part 1): mu = 0, no substrate drag")
    p.add_argument("--tolerance", type=float, default=1e-6,
                   help="force tolerance of every minimisation, N (default: %(default)s)")
    p.add_argument("--json", action="store_true", help="print a JSON summary")


def check_model_options(args) -> None:
    """Refuse bad stiffness, friction and tolerance options by their names, before any work."""
    stiffness_from_args(args)
    friction_from_args(args)


def friction_from_args(args):
    """The :class:`~multiscale.ring.friction.Friction` of the options (checked: a bad one
    raises naming the option)."""
    from multiscale.ring.friction import Friction

    if getattr(args, "frictionless", False):
        given = [o for o in ("mu", "mu_pp", "mu_pw", "substrate_mu")
                 if getattr(args, o, None) is not None]
        if given:
            raise ParameterError(f"--frictionless contradicts --{given[0].replace('_', '-')}; "
                                 "give one or the other")
        return Friction.none()
    changes = {}
    if getattr(args, "mu", None) is not None:
        changes.update(mu_pp=args.mu, mu_pw=args.mu)
    for option in ("mu_pp", "mu_pw", "substrate_mu", "infill"):
        if getattr(args, option, None) is not None:
            changes[option] = getattr(args, option)
    if getattr(args, "no_rotation", False):
        changes["rotation"] = False
    try:
        return Friction(**changes)
    except MultiscaleError as exc:
        text = str(exc)
        for field in ("mu_pp", "mu_pw", "substrate_mu", "infill"):
            text = text.replace(field, f"--{field.replace('_', '-')}")
        raise type(exc)(text) from None


def as_built_from_args(args):
    """The :class:`~multiscale.ring.structure.AsBuilt` of the options (the study's defaults)."""
    from multiscale.ring.structure import AsBuilt

    segment = None if args.segment_length == 0 else args.segment_length
    return AsBuilt(segment, args.imperfection, args.seed, args.clearance,
                   not args.no_wall_contact, not args.corner_hinges,
                   getattr(args, "hinge_at_neck", False))


def stiffness_from_args(args):
    """The :class:`~multiscale.ring.calibrated.StiffnessChoice` of the options (checked:
    a bad one raises naming the option); resolved when the fill is known."""
    from multiscale.ring.calibrated import StiffnessChoice

    for option, _, unit in STIFFNESS_OPTIONS:
        value = getattr(args, option)
        if value is None:
            continue
        name = f"--{option.replace('_', '-')}"
        if option == "k_theta":
            if finite_number(name, value) < 0.0:
                raise ParameterError(f"{name} must be >= 0 {unit} (0: free hinges), got "
                                     f"{value!r}")
        else:
            positive(name, value, unit)
    positive("--tolerance", args.tolerance, "N")
    positive("--particle-youngs", args.particle_youngs, "MPa")
    positive("--wall-youngs", args.wall_youngs, "MPa")
    overrides = tuple((field, getattr(args, option)) for option, field, _ in STIFFNESS_OPTIONS
                      if getattr(args, option) is not None)
    try:
        return StiffnessChoice(calibration=args.calibration, contact_law=args.contact_law,
                               particle_youngs_modulus_mpa=args.particle_youngs,
                               wall_youngs_modulus_mpa=args.wall_youngs,
                               allow_mismatch=args.allow_calibration_mismatch,
                               overrides=overrides)
    except MultiscaleError as exc:
        text = str(exc).replace("calibration = ", "--calibration ")
        for option, field, _ in STIFFNESS_OPTIONS:
            text = text.replace(field, f"--{option.replace('_', '-')}")
        raise type(exc)(text) from None


#: Rough cost of one load step per disk of the ring, s, measured on the 2-core machine:
#: a bulk step of the 7-particle ring (112 disks) takes ~7 ms, a shear step (stability
#: check included) ~0.36 s and grows about as the square of the number of disks.
BULK_SECONDS_PER_DISK = 6e-5
SHEAR_SECONDS_PER_DISK2 = 2.9e-5


def ramp_seconds(n_disks: int, bulk_steps: int = 0, shear_steps: int = 0) -> float:
    """A rough wall time (s) of ``bulk_steps`` bulk and ``shear_steps`` shear load steps."""
    n = max(int(n_disks), 1)
    return bulk_steps * BULK_SECONDS_PER_DISK * n + shear_steps * SHEAR_SECONDS_PER_DISK2 * n * n
