"""``lpmsm design``: the Section III/IV design, checked against the paper's numbers.

Parses options into a :class:`~lpmsm.paper.design.DesignSpec`, calls
:func:`~lpmsm.paper.design_report.design_summary` and prints its table or one
JSON object.  ``--gsc-placement`` picks the reading of the missing Fig. 2 behind
the headline robust numbers (the JSON holds both).  ``--plot PATH`` draws the
Fig. 6 stability limits for both readings.  The design modules (numpy, scipy)
are imported only when the command runs, so building the ``lpmsm`` parser
imports neither.
"""
from __future__ import annotations

import argparse
import json
import sys

from lpmsm.fmus import lpmsm_paper_values as values
from lpmsm.paper.design_choices import DEFAULT_GAINS, DEFAULT_GSC_PLACEMENT, GAIN_SETS, GSC_PLACEMENTS

__all__ = ["register", "spec_from_args"]

# option name -> (DesignSpec field, help)
_SPEC_OPTIONS = {
    "--trc": ("t_rc", f"tracking 90%% time t_rc [s] ({values.T_RC:g})"),
    "--rise-fraction": ("rise_fraction", "fraction defining t_rc (0.9)"),
    "--velocity-ratio": ("velocity_ratio", f"mu_v = ratio / t_rc ({values.VELOCITY_RATIO:g})"),
    "--dip": ("dip", "max position dip [m] for the load step (10e-6)"),
    "--restore": ("restore_time", "restore time [s] to the restore fraction of the dip (0.1)"),
    "--restore-fraction": ("restore_fraction", "fraction of the dip defining the restore time (0.1)"),
    "--load": ("load_step", "load-force step [N] of the regulation spec (1)"),
    "--tau": ("tau", f"observer filter time constant [s] ({values.TAU:g})"),
    "--w": ("w", f"robust-control weighting factor ({values.W:g})"),
    "--Ts": ("Ts", f"controller sample period [s] ({values.TS:g})"),
    "--step": ("step", "position step [m] for Iq_max_step (0.01)"),
}
# option name -> (PlantEstimate field, help)
_PLANT_OPTIONS = {
    "--M": ("M", f"nominal mass [kg] ({values.M:g})"),
    "--D": ("D", f"nominal damping [kg/s] ({values.D:g})"),
    "--Kt": ("Kt", f"force constant [N/A] ({values.KT:g})"),
    "--Kx": ("Kx", f"position sensing factor [V/m] ({values.KX:g})"),
    "--Kv": ("Kv", f"velocity sensing factor [s] ({values.KV:g})"),
}


def register(subparsers) -> None:
    """Add the ``design`` subcommand."""
    p = subparsers.add_parser("design", help="compute the controller design and compare it with the paper",
                              description=__doc__.split("\n\n")[0])
    for opt, (_, text) in {**_SPEC_OPTIONS, **_PLANT_OPTIONS}.items():
        p.add_argument(opt, type=float, default=None, help=text)
    p.add_argument("--tau-d", type=float, default=2e-3, help="dead time [s] for the margins (2e-3)")
    p.add_argument("--gains", choices=GAIN_SETS, default=DEFAULT_GAINS,
                   help="PI gains of the robust analysis: reduced (the paper's method), exact (the full loop) "
                        f"or paper (eq. 31); default {DEFAULT_GAINS}")
    p.add_argument("--gsc-placement", type=int, choices=sorted(GSC_PLACEMENTS), default=DEFAULT_GSC_PLACEMENT,
                   help="where G_sc sits in the robust analysis, as the observer's parameter: 0 on the command "
                        "branch (the compensation loop sees it), 1 on the identifier's signal only (no G_sc in "
                        f"the compensation loop; default {DEFAULT_GSC_PLACEMENT}); the JSON has both readings")
    p.add_argument("--json", action="store_true", help="print one JSON object instead of the table")
    p.add_argument("--plot", metavar="PNG", default=None, help="also draw the Fig. 6 stability limits to PNG")
    p.set_defaults(execute=_execute)


def _given(args: argparse.Namespace, options: dict) -> dict:
    """Field -> value of the options of ``options`` given on the command line."""
    out = {}
    for opt, (name, _) in options.items():
        value = getattr(args, opt[2:].replace("-", "_"))
        if value is not None:
            out[name] = value
    return out


def spec_from_args(args: argparse.Namespace):
    """The :class:`~lpmsm.paper.design.DesignSpec` of parsed options (unset options keep the paper's values)."""
    from lpmsm.paper import design

    return design.DesignSpec(plant=design.PlantEstimate(**_given(args, _PLANT_OPTIONS)),
                             **_given(args, _SPEC_OPTIONS))


def _execute(args: argparse.Namespace) -> int:
    from lpmsm.paper import design_report as report
    from lpmsm.paper.design import DesignError

    try:
        spec = spec_from_args(args)
        summary = report.design_summary(spec, tau_d=args.tau_d, gains=args.gains, gsc_placement=args.gsc_placement)
        if args.plot:
            report.plot_w_limit(spec, args.plot, gains=args.gains, gsc_placement=args.gsc_placement)
    except DesignError as exc:
        print(f"lpmsm: error: {exc}", file=sys.stderr)
        return 1
    if args.json:
        print(json.dumps(summary, allow_nan=False))
    else:
        print(report.summary_table(summary))
        if args.plot:
            print(f"\nwrote {args.plot}")
    return 0
