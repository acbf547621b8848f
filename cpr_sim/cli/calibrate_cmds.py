"""``cpr-sim calibrate DATA.csv``: Young's modulus from cantilever bending tests.

Registered by :mod:`cpr_sim.cli.energy_cmds` (``register(subparsers)``).  The
numerical work is :func:`cpr_sim.calibration.calibrate_youngs_modulus`
(paper Section 4.1, Eq. 17–23); this module only parses arguments and prints.
"""

from __future__ import annotations

import argparse
import math
import sys

from . import CliError
from .common import add_robot_argument

__all__ = ["register", "run_calibrate"]

_DESCRIPTION = """\
Calibrate the rods' Young's modulus E from cantilever bending tests (paper
Section 4.1): E = argmin sum_j |p_m,j(E) - p_e,j|^2 with the large-deflection
planar rod model and its exact Jacobian dp_m/dE, solved by Newton on G(E) = 0.
Prints E, the measurement sensitivity w = sqrt(W W^T) (Eq. 22-23; in GPa/mm as
in the paper, and in Pa/m) and sigma_E = w sigma_x.

DATA.csv: a header line, then one row per load case (lines starting with '#'
are comments, extra columns are ignored):

  rod_length_m,tip_force_x_n,tip_force_y_n,tip_x_m,tip_y_m
  0.300,0.0,-0.2943,0.2844,-0.0878

The rod is clamped horizontally at the origin with its tangent along +x,
gravity along -y (y up): a hung weight of mass m gives tip_force_y_n = -m g.
rod_length_m is the free length, forces in N, the measured tip position in m.
Rod diameter and density come from the robot file ([rods] of --robot),
--diameter-m overrides the diameter; --no-self-weight ignores the rod's weight.
Without DATA.csv the packaged synthetic data set is used
(cpr_sim/data/calibration/bending_tests_synthetic.csv, E = 36.1 GPa plus noise).
"""


def register(subparsers) -> None:
    """Add the ``calibrate`` subcommand to ``subparsers``."""
    p = subparsers.add_parser(
        "calibrate", help="Young's modulus from cantilever bending tests (CSV of tip loads and positions)",
        description=_DESCRIPTION, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("data", metavar="DATA.csv", nargs="?", default=None,
                   help="bending-test CSV (format above); default the packaged synthetic data set")
    add_robot_argument(p)
    p.add_argument("--diameter-m", type=float, default=None, metavar="D",
                   help="rod diameter [m] (default: rods.diameter_m of the robot file)")
    p.add_argument("--density-kg-per-m3", type=float, default=None, metavar="RHO",
                   help="rod density [kg/m^3] (default: rods.density_kg_per_m3 of the robot file)")
    p.add_argument("--no-self-weight", action="store_true",
                   help="ignore the rod's own weight (default: include it, g = 9.81 m/s^2 along -y)")
    p.add_argument("--sigma-x-mm", type=float, default=2.0, metavar="MM",
                   help="measurement standard deviation per tip coordinate for sigma_E = w sigma_x "
                        "[mm] (default 2, as in the paper)")
    p.add_argument("--modes", type=int, default=8, metavar="N_F",
                   help="assumed curvature modes of the rod model (default 8)")
    p.add_argument("--e0-gpa", type=float, default=None, metavar="E0",
                   help="starting E [GPa] (default: small-deflection estimate from the data)")
    p.add_argument("--cases", action="store_true", help="also print the per-case fit (predicted vs measured)")
    p.set_defaults(func=run_calibrate)


def run_calibrate(args: argparse.Namespace) -> int:
    from ..calibration import calibrate_youngs_modulus, load_bending_tests
    from .common import robot_from_args

    if args.sigma_x_mm is None or not (args.sigma_x_mm >= 0.0):
        raise ValueError(f"--sigma-x-mm must be >= 0, got {args.sigma_x_mm!r}")
    if args.data is None:
        from importlib.resources import as_file

        from ..data import packaged

        with as_file(packaged("calibration", "bending_tests_synthetic")) as f:
            cases = load_bending_tests(f)
    else:
        cases = load_bending_tests(args.data)
    if args.e0_gpa is not None and not (math.isfinite(args.e0_gpa) and args.e0_gpa > 0):
        raise CliError(f"--e0-gpa must be a positive finite Young's modulus in GPa, got {args.e0_gpa:g}")
    robot = None
    if args.diameter_m is None or args.density_kg_per_m3 is None:
        robot = robot_from_args(args)
    d = args.diameter_m if args.diameter_m is not None else robot.rods.diameter_m
    rho = args.density_kg_per_m3 if args.density_kg_per_m3 is not None else robot.rods.density_kg_per_m3
    sigma_x_m = args.sigma_x_mm * 1e-3
    res = calibrate_youngs_modulus(
        cases, diameter_m=d, density_kg_per_m3=rho, modes=args.modes,
        e0=None if args.e0_gpa is None else args.e0_gpa * 1e9,
        include_self_weight=not args.no_self_weight, sigma_x_m=sigma_x_m)
    E = res.youngs_modulus_pa
    weight = "without self weight" if args.no_self_weight else f"with self weight (rho = {rho:g} kg/m^3)"
    print(f"bending tests: {args.data} ({len(cases)} load cases), d = {d * 1e3:g} mm, {weight}, "
          f"N_f = {args.modes}")
    print(f"E        = {E / 1e9:.4f} GPa  ({E:.6e} Pa)")
    print(f"w        = {res.w_gpa_per_mm:.4e} GPa/mm  ({res.w_pa_per_m:.6e} Pa/m)")
    print(f"sigma_E  = {res.sigma_e_pa / 1e9:.4f} GPa  ({res.sigma_e_pa:.6e} Pa, "
          f"{100 * res.sigma_e_pa / E:.3f} % of E) for sigma_x = {args.sigma_x_mm:g} mm")
    print(f"residual = {res.residual_rms_m * 1e3:.4f} mm RMS per coordinate; the residuals suggest "
          f"sigma_x ~ {res.sigma_x_residual_m * 1e3:.4f} mm, i.e. sigma_E ~ "
          f"{res.w_pa_per_m * res.sigma_x_residual_m / 1e9:.4f} GPa")
    print(f"solver   : {res.message}")
    if args.cases:
        print(f"{'case':>4} {'L [m]':>7} {'Fx [N]':>9} {'Fy [N]':>9} {'x_e [mm]':>9} {'y_e [mm]':>9} "
              f"{'x_m [mm]':>9} {'y_m [mm]':>9} {'|r| [mm]':>8}")
        for j, (c, pe, pm) in enumerate(zip(cases, res.measured_tip_positions_m, res.predicted_tip_positions_m)):
            r = 1e3 * float(((pm - pe) ** 2).sum() ** 0.5)
            print(f"{j + 1:>4} {c.rod_length_m:>7.3f} {c.tip_force_n[0]:>9.4f} {c.tip_force_n[1]:>9.4f} "
                  f"{1e3 * pe[0]:>9.2f} {1e3 * pe[1]:>9.2f} {1e3 * pm[0]:>9.2f} {1e3 * pm[1]:>9.2f} {r:>8.3f}")
    if not res.success:
        print(f"cpr-sim calibrate: warning: {res.message}", file=sys.stderr)
        return 1
    return 0
