"""Shared arguments of ``geometry`` and ``stiffness``: one gear pair from the command line (SI units)."""

from __future__ import annotations

import math

from gearbox_mbs.errors import ParameterError, check_real
from gearbox_mbs.inputs.gears import ISO53_RACKS, GearPair, HelicalGear

#: gear field → command-line option, for error messages in the user's words
_OPTION = {"teeth": ("--z1", "--z2"), "normal_module": ("--mn",) * 2, "face_width": ("--face-width",) * 2,
           "profile_shift": ("--x1", "--x2")}


def add_pair_arguments(p) -> None:
    p.add_argument("--z1", type=float, required=True, help="pinion (planet) teeth")
    p.add_argument("--z2", type=float, required=True, help="gear (ring with --internal) teeth")
    p.add_argument("--mn", type=float, required=True, help="normal module [m]")
    p.add_argument("--beta-deg", type=float, required=True, help="helix angle [deg] (0 = spur)")
    p.add_argument("--alpha-n-deg", type=float, default=20.0, help="normal pressure angle [deg] (20)")
    p.add_argument("--face-width", type=float, default=None, help="face width of one helix [m] (10 m_n)")
    p.add_argument("--internal", action="store_true", help="internal mesh (z2 = ring)")
    p.add_argument("--x1", type=float, default=0.0, help="pinion profile shift coefficient [-]")
    p.add_argument("--x2", type=float, default=0.0, help="gear profile shift coefficient [-]")
    p.add_argument("--center-distance", type=float, default=None, help="operating centre distance [m]")
    p.add_argument("--rack", choices=sorted(ISO53_RACKS), default="A", help="ISO 53 basic rack (A)")
    p.add_argument("--json", action="store_true", help="one JSON object on stdout (SI units)")


def pair_from_args(args) -> GearPair:
    """Build a validated :class:`GearPair`; bad values raise ParameterError naming the option's field."""
    check_real("--beta-deg", args.beta_deg, 0.0, 45.0, hi_open=True, unit="deg")
    check_real("--alpha-n-deg", args.alpha_n_deg, 10.0, 35.0, unit="deg")
    ha, hf, rho = ISO53_RACKS[args.rack]
    b = args.face_width if args.face_width is not None else (10.0 * args.mn if args.mn > 0 else 0.0)
    beta = math.radians(args.beta_deg)
    common = dict(normal_module=args.mn, helix_angle=beta, normal_pressure_angle=math.radians(args.alpha_n_deg),
                  face_width=b, addendum_coef=ha, dedendum_coef=hf, root_radius_coef=rho)
    gears = []
    for i, (z, x) in enumerate(((args.z1, args.x1), (args.z2, args.x2))):
        try:
            gears.append(HelicalGear(teeth=z, hand=1 if (i == 0 or args.internal) else -1, profile_shift=x,
                                     internal=args.internal and i == 1, **common))
        except ParameterError as err:
            opt = _OPTION.get(err.field, (err.field, err.field))[i]
            raise ParameterError(opt, err.value, err.valid) from None
    return GearPair(gears[0], gears[1], center_distance=args.center_distance)
