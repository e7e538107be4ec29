"""What ``lpmsm design`` reports: the design summary, its table and the Fig. 6 plot.

:func:`design_summary` runs the Section III design (:mod:`lpmsm.paper.design`),
the robust analysis (:mod:`lpmsm.paper.design_robust`) and the readings of the
printed equations (:mod:`lpmsm.paper.design_readings`) and returns every
number in SI units, ready for JSON; :func:`summary_table` writes the text table
comparing it with the published values :data:`PAPER`; :func:`plot_w_limit`
draws Fig. 6 (the only place of the design path that imports matplotlib, when
called).  The command :mod:`lpmsm.paper.commands.design` only parses, calls
these and prints.
"""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from lpmsm.fmus import lpmsm_paper_values as values
from lpmsm.paper import design as core
from lpmsm.paper import design_readings as readings
from lpmsm.paper import design_robust as robust
from lpmsm.paper.design_choices import DEFAULT_GAINS, DEFAULT_GSC_PLACEMENT, GAIN_SETS, GSC_KEYS

__all__ = ["PAPER", "HEADLINE_POINT", "paper_values", "tustin_error", "pi_gains", "loop_model",
           "design_summary", "summary_table", "plot_w_limit"]

#: Published values (Su & Liaw 2006) the table compares with; SI units.
PAPER = {
    "Kvp": 2.407,
    "mu_v": 200.0,
    "mu_dr": values.MU_DR,
    "Iq_max_1cm": 7.77,
    "Iq_max_3M_0p1cm": 2.331,
    "c1": 21.98,
    "d2": 171.4647,
    "d1_per_Kpp": 1589.6465,
    "Kpp_reduced": values.KPP,
    "Kpi_reduced": values.KPI,
    "dip_paper_gains_m": 9e-6,
    "phase_margin_deg": 48.7,
    "phase_margin_deg_gsc_branch": 48.7,
    "phase_margin_deg_gsc_identifier": 48.7,
}

#: Breaking point whose margins are the headline ``phase_margin_deg``/``gain_margin_db``.
HEADLINE_POINT = "controller_output"


def tustin_error(filt: core.Filter, f_max: float, n: int = 2000) -> float:
    """Largest relative error ``|H_d - H_c| / |H_c|`` of the Tustin filter on (0, f_max] Hz."""
    f = np.linspace(f_max / n, f_max, n)
    hc = filt.continuous_response(f)
    return float(np.max(np.abs(filt.discrete_response(f) - hc) / np.abs(hc)))



def pi_gains(d: core.Design, gains: str = DEFAULT_GAINS) -> tuple[float, float]:
    """``(Kpp, Kpi)`` of design ``d``: ``reduced`` (the paper's method), ``exact`` or ``paper`` (eq. 31)."""
    if gains == "reduced":
        return d.reduced.Kpp, d.reduced.Kpi
    if gains == "exact":
        return d.exact.Kpp, d.exact.Kpi
    if gains == "paper":
        return values.KPP, values.KPI
    raise core.DesignError(f"unknown gain set {gains!r}: expected one of {', '.join(GAIN_SETS)}")


def loop_model(d: core.Design, tau_d: float, discrete: bool = False, gains: str = DEFAULT_GAINS,
               gsc_placement: int = DEFAULT_GSC_PLACEMENT) -> robust.LoopModel:
    """The robust-analysis loop of design ``d`` at nominal mass, with the PI gains named by ``gains``.

    ``discrete=True`` gives the sampled-data loop at the design's ``Ts``; ``gsc_placement`` is
    where ``G_sc`` sits (0 command branch, 1 identifier only), as in the observer FMU.
    """
    pl = d.spec.plant
    kpp, kpi = pi_gains(d, gains)
    return robust.LoopModel(nominal=pl, M=pl.M, D=pl.D, tau_d=tau_d, Kvp=d.Kvp, Kpp=kpp, Kpi=kpi,
                            tau=d.spec.tau, Ts=d.spec.Ts if discrete else None, gsc_placement=gsc_placement)


def _margins_json(model: robust.LoopModel, w: float) -> dict:
    out = {}
    for pt, text in robust.BREAK_POINTS.items():
        m = robust.margins(model, w, pt)
        out[pt] = {"description": text, "phase_margin_deg": m.phase_margin_deg,
                   "gain_crossover_rad_s": m.gain_crossover_rad_s, "gain_margin_db": m.gain_margin_db,
                   "phase_crossover_rad_s": m.phase_crossover_rad_s, "lower_gain_margin_db": m.lower_gain_margin_db}
    return out


def design_summary(spec: core.DesignSpec, tau_d: float = 2e-3, gains: str = DEFAULT_GAINS,
                   gsc_placement: int = DEFAULT_GSC_PLACEMENT) -> dict:
    """Every number ``lpmsm design`` reports, in SI units (JSON-ready; inf becomes None).

    ``tau_d`` [s] is the dead time of the margins; ``gains`` the PI gains of the robust analysis;
    ``gsc_placement`` the reading of Fig. 2 behind the headline robust keys (``phase_margin_deg``,
    ``gain_margin_db``, ``margins``, ``w_limit`` and the other ``w_limit_*``/``margins_*`` tables).
    Both readings' continuous full-loop limits and margins are always in ``w_limit_gsc_branch``,
    ``w_limit_gsc_identifier``, ``margins_gsc_branch``, ``margins_gsc_identifier``.

    Raises
    ------
    DesignError
        If the spec cannot be met.
    """
    d = core.design(spec)
    pl = spec.plant
    readings_gsc = {}
    for placement in GSC_KEYS:
        m = loop_model(d, tau_d, gains=gains, gsc_placement=placement)
        readings_gsc[placement] = (m, _margins_json(m, spec.w), robust.w_limit_table(m, loop="full"))
    model, marg, limits = readings_gsc[gsc_placement]
    head = marg[HEADLINE_POINT]
    whole_samples = all(abs(t / spec.Ts - round(t / spec.Ts)) < 1e-9 for t in (tau_d, 1e-3, 2e-3, 3e-3, 4e-3))
    out = {
        "Kvp": d.Kvp, "mu_v": d.mu_v, "mu_dr": d.mu_dr,
        "Iq_max_1cm": core.peak_current(pl, d.mu_dr, 0.01),
        "Iq_max_3M_0p1cm": core.peak_current(pl, d.mu_dr, 0.001, M=3 * pl.M),
        "Iq_max_step": d.Iq_max_step, "step_m": spec.step,
        "c1": d.c1, "d2": d.d2,
        "d1_per_Kpp": core.regulation_coefficients(pl, d.Kvp, 1.0, 1.0)[2],
        "d0_per_Kpi": core.regulation_coefficients(pl, d.Kvp, 1.0, 1.0)[3],
        "Kpp_min_reduced_model": d.mu_dr ** 2 / core.regulation_coefficients(pl, d.Kvp, 1.0, 1.0)[2],
        "Kpp_reduced": d.reduced.Kpp, "Kpi_reduced": d.reduced.Kpi,
        "Kpp_exact": d.exact.Kpp, "Kpi_exact": d.exact.Kpi,
    }
    for name, r in (("reduced", d.reduced.full), ("exact", d.exact.full), ("paper_gains", d.paper_gains),
                    ("reduced_model", d.reduced.model)):
        if r is None:  # published gains unstable on an overridden plant
            r = core.RegulationResponse(dip=math.nan, dip_time=math.nan, restore_time=math.nan,
                                        fraction=spec.restore_fraction, overshoot=math.nan)
        out[f"dip_{name}_m"] = r.dip
        out[f"dip_time_{name}_s"] = r.dip_time
        out[f"restore_{name}_s"] = r.restore_time
        out[f"overshoot_{name}_m"] = r.overshoot
    out.update({
        "phase_margin_deg": head["phase_margin_deg"], "gain_margin_db": head["gain_margin_db"],
        "margin_point": HEADLINE_POINT, "margin_tau_d_s": tau_d, "margin_w": spec.w,
        "robust_gains": gains,
        "gsc_placement": gsc_placement,
        "gsc_placement_note": "; ".join(f"{k} ({GSC_KEYS[k]}): {v}" for k, v in robust.GSC_PLACEMENTS.items())
                              + "; margins, w_limit and the other w_limit_*/margins_* keys are the "
                                "gsc_placement reading, the *_gsc_branch/*_gsc_identifier keys both",
        "margins": marg,
        "closed_loop_stable": spec.w < robust.w_limit(model, loop="full"),
        "w_limit": limits,
        "w_limit_dob_only": robust.w_limit_table(model, loop="dob"),
    })
    for placement, suffix in GSC_KEYS.items():
        m, mg, lim = readings_gsc[placement]
        out[f"phase_margin_deg_{suffix}"] = mg[HEADLINE_POINT]["phase_margin_deg"]
        out[f"gain_margin_db_{suffix}"] = mg[HEADLINE_POINT]["gain_margin_db"]
        out[f"margins_{suffix}"] = mg
        out[f"w_limit_{suffix}"] = lim
        out[f"closed_loop_stable_{suffix}"] = spec.w < robust.w_limit(m, loop="full")
    pade = replace(model, delay="pade1")
    out["margins_pade1"] = _margins_json(pade, spec.w)
    out["w_limit_pade1"] = robust.w_limit_table(pade, loop="full")
    out["paper_readings"] = readings.paper_readings(spec, d)
    if whole_samples:  # the sampled-data loop needs the dead times in whole samples
        discrete = loop_model(d, tau_d, discrete=True, gains=gains, gsc_placement=gsc_placement)
        out["margins_discrete"] = _margins_json(discrete, spec.w)
        out["closed_loop_stable_discrete"] = spec.w < robust.w_limit(discrete, loop="full")
        out["w_limit_discrete"] = robust.w_limit_table(discrete, loop="full")
        out["w_limit_discrete_dob_only"] = robust.w_limit_table(discrete, loop="dob")
    out.update({
        "w_limit_note": "tau_d [ms] -> M/M_nominal -> stability limit of w; 0: unstable already at w = 0; "
                        "null: stable for every "
                        f"w <= {robust.W_SEARCH_MAX:g}; 'w_limit' is the full loop, 'w_limit_dob_only' the "
                        "observer loop alone",
        "G_dr": {"num": d.G_dr.num, "den": d.G_dr.den, "b": d.G_dr.b, "a": d.G_dr.a},
        "G_fc": {"num": d.G_fc.num, "den": d.G_fc.den, "b": d.G_fc.b, "a": d.G_fc.a},
        "Ts": spec.Ts,
        "tustin_error_30Hz": {"G_dr": tustin_error(d.G_dr, 30.0), "G_fc": tustin_error(d.G_fc, 30.0)},
        "tustin_error_100Hz": {"G_dr": tustin_error(d.G_dr, 100.0), "G_fc": tustin_error(d.G_fc, 100.0)},
    })
    return _jsonable(out)


def _jsonable(x):
    if isinstance(x, dict):
        return {k: _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, (float, np.floating)):
        return float(x) if math.isfinite(x) else None
    return x


def paper_values() -> dict:
    """The published values compared in the table (copy)."""
    return dict(PAPER)


def summary_table(s: dict) -> str:
    """The text table of summary ``s`` (from :func:`design_summary`): paper, computed and difference."""
    head, other = s["gsc_placement"], 1 - s["gsc_placement"]
    rows = [
        ("Kvp [A/V]", "Kvp", 1.0), ("mu_v [rad/s]", "mu_v", 1.0), ("mu_dr [rad/s]", "mu_dr", 1.0),
        ("Iq_max, 1 cm, M [A]", "Iq_max_1cm", 1.0), ("Iq_max, 0.1 cm, 3M [A]", "Iq_max_3M_0p1cm", 1.0),
        ("c1 = b Kx [V/(N s^2)]", "c1", 1.0), ("d2 [1/s]", "d2", 1.0),
        ("d1/Kpp = d0/Kpi = Kvp Kt b Kx [1/s^2]", "d1_per_Kpp", 1.0),
        ("Kpp reduced", "Kpp_reduced", 1.0), ("Kpi reduced [1/s]", "Kpi_reduced", 1.0),
        ("Kpp exact", "Kpp_exact", 1.0), ("Kpi exact [1/s]", "Kpi_exact", 1.0),
        ("dip reduced model, reduced gains [um]", "dip_reduced_model_m", 1e6),
        ("restore reduced model, reduced gains [s]", "restore_reduced_model_s", 1.0),
        ("dip full loop, reduced gains [um]", "dip_reduced_m", 1e6),
        ("restore full loop, reduced gains [s]", "restore_reduced_s", 1.0),
        ("dip full loop, exact gains [um]", "dip_exact_m", 1e6),
        ("restore full loop, exact gains [s]", "restore_exact_s", 1.0),
        ("dip full loop, paper gains [um]", "dip_paper_gains_m", 1e6),
        ("restore full loop, paper gains [s]", "restore_paper_gains_s", 1.0),
        (f"phase margin at iq_c, gsc_placement {head} [deg]", "phase_margin_deg", 1.0),
        (f"gain margin at iq_c, gsc_placement {head} [dB]", "gain_margin_db", 1.0),
        (f"phase margin at iq_c, gsc_placement {other} [deg]", f"phase_margin_deg_{GSC_KEYS[other]}", 1.0),
        (f"gain margin at iq_c, gsc_placement {other} [dB]", f"gain_margin_db_{GSC_KEYS[other]}", 1.0),
    ]
    lines = [f"{'quantity':44s} {'paper':>12s} {'computed':>12s} {'difference':>11s}"]
    for label, key, scale in rows:
        val = s[key]
        ref = PAPER.get(key)
        comp = "inf" if val is None else f"{val * scale:12.6g}"
        if ref is None or val is None:
            lines.append(f"{label:44s} {'-':>12s} {comp:>12s} {'-':>11s}")
        else:
            lines.append(f"{label:44s} {ref * scale:12.6g} {comp:>12s} {100 * (val / ref - 1):+10.2f}%")
    lines.append("")
    lines.append("margins at M = M_nominal, tau_d = %g ms, w = %g, %s PI gains, gsc_placement %d: %s "
                 "(exact dead time, continuous time):" % (1e3 * s["margin_tau_d_s"], s["margin_w"], s["robust_gains"],
                                                          head, robust.GSC_PLACEMENTS[head]))
    for pt, m in s["margins"].items():
        md = s.get("margins_discrete", {}).get(pt)
        mp = s["margins_pade1"][pt]
        lines.append(f"  {pt:18s} PM {_fmt(m['phase_margin_deg'], 'deg'):>10s}  GM {_fmt(m['gain_margin_db'], 'dB'):>9s}"
                     + (f"   | sampled at Ts: PM {_fmt(md['phase_margin_deg'], 'deg'):>10s}  "
                        f"GM {_fmt(md['gain_margin_db'], 'dB'):>9s}" if md else "")
                     + f"   | Pade-1 delay: PM {_fmt(mp['phase_margin_deg'], 'deg'):>10s}")
    for key, label in (("closed_loop_stable", "continuous"), ("closed_loop_stable_discrete", "sampled")):
        if key in s and not s[key]:
            lines.append(f"  note: the {label} closed loop is UNSTABLE here (w above its stability limit): "
                         "its margins describe an unstable loop")
    lines.append(f"  other reading, gsc_placement {other}: {robust.GSC_PLACEMENTS[other]} (continuous):")
    for pt, m in s[f"margins_{GSC_KEYS[other]}"].items():
        lines.append(f"  {pt:18s} PM {_fmt(m['phase_margin_deg'], 'deg'):>10s}  GM {_fmt(m['gain_margin_db'], 'dB'):>9s}")
    if not s[f"closed_loop_stable_{GSC_KEYS[other]}"]:
        lines.append(f"  note: with gsc_placement {other} the continuous closed loop is UNSTABLE here")
    lines.append("  where the loop is broken:")
    lines.extend(f"    {pt:18s} {m['description']}" for pt, m in s["margins"].items())
    h = f"gsc_placement {head}"
    for key, title in (("w_limit", f"{h}, full loop (controller + observer + plant), continuous"),
                       (f"w_limit_{GSC_KEYS[other]}", f"other reading, gsc_placement {other}, full loop, continuous"),
                       ("w_limit_dob_only", f"{h}, observer loop alone, continuous"),
                       ("w_limit_pade1", f"{h}, full loop, continuous, first-order Pade delay of eq. 35"),
                       ("w_limit_discrete", f"{h}, full loop, sampled at Ts (ZOH plant, Tustin filters)"),
                       ("w_limit_discrete_dob_only", f"{h}, observer loop alone, sampled at Ts")):
        if key not in s:
            continue
        tab = s[key]
        ratios = list(next(iter(tab.values())))
        lines.append("")
        lines.append(f"stability limit of w, {title}; rows tau_d [ms], columns M/M_nominal:")
        lines.append("  tau_d " + "".join(f"{r:>9s}" for r in ratios))
        for td, row in tab.items():
            lines.append(f"  {td:>5s} " + "".join(f"{'inf' if v is None else f'{v:.4f}':>9s}" for v in row.values()))
    pr = s["paper_readings"]
    lines.append("")
    lines.append(f"readings of the printed PI design (published Kpp={values.KPP}, Kpi={values.KPI}):")
    for key, text in (("step_response_Kvp_2407", "correct step response, design Kvp, spec fraction (used)"),
                      ("literal_eq29_30", "eq. 29-30 as printed: impulse response, 0.9, volts"),
                      ("printed_d2_171", "correct step response with printed d2=171.4647 (Kvp=2.041)"),
                      ("step_response_restore_0p9", "correct step response, restore at 0.9 of the dip")):
        g = pr[key]
        lines.append(f"  {text:62s} " + ("no solution" if g is None else f"Kpp={g['Kpp']:.4f} Kpi={g['Kpi']:.4f}"))
    on = pr["paper_gains_on_reduced_model"]
    if on is not None:
        lines.append(f"  published gains on the reduced model: dip {on['dip_m'] * 1e6:.4f} um, "
                     f"restore {on['restore_s']:.4f} s")
    lines.append("")
    lines.append("Tustin error max |Hd-Hc|/|Hc| at Ts=%g s: G_dr %.3f%% / G_fc %.3f%% below 30 Hz, "
                 "%.3f%% / %.3f%% below 100 Hz" % (
                     s["Ts"], 100 * s["tustin_error_30Hz"]["G_dr"], 100 * s["tustin_error_30Hz"]["G_fc"],
                     100 * s["tustin_error_100Hz"]["G_dr"], 100 * s["tustin_error_100Hz"]["G_fc"]))
    return "\n".join(lines)


def _fmt(value, unit: str) -> str:
    return "inf" if value is None else f"{value:.2f} {unit}"


def plot_w_limit(spec: core.DesignSpec, path: str, mass_points: int = 21, gains: str = DEFAULT_GAINS,
                 gsc_placement: int = DEFAULT_GSC_PLACEMENT) -> None:
    """Draw Fig. 6: stability limit of w versus M/M_nominal for tau_d = 0..4 ms, saved as PNG.

    Two panels, one per reading of Fig. 2, the ``gsc_placement`` one on the left; solid lines the full
    loop, dashed the observer loop alone (continuous, exact dead time); dotted ``w = spec.w``.
    """
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    d = core.design(spec)
    ratios = np.linspace(1.0, 3.0, mass_points)
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5), sharey=True)
    for ax, placement in zip(axes, (gsc_placement, 1 - gsc_placement)):
        for k, td in enumerate((0, 1, 2, 3, 4)):
            model = loop_model(d, td * 1e-3, gains=gains, gsc_placement=placement)
            for loop, style in (("full", "-"), ("dob", "--")):
                lim = [robust.w_limit(replace(model, M=r * spec.plant.M), loop) for r in ratios]
                lim = [min(v, 10.0) for v in lim]  # unbounded -> off the top of the axes
                ax.plot(ratios, lim, style, color=f"C{k}", label=f"tau_d = {td} ms" if loop == "full" else None)
        ax.axhline(spec.w, color="k", lw=0.8, ls=":")
        ax.text(1.02, spec.w + 0.03, f"w = {spec.w:g}", fontsize=8)
        ax.set_ylim(0, 3)
        ax.set_xlim(1, 3)
        ax.set_xlabel("M / M_nominal")
        where = "identifier only" if placement == 1 else "command branch"
        ax.set_title(f"gsc_placement {placement}: G_sc on the {where}", fontsize=10)
        ax.grid(True, alpha=0.3)
    axes[0].set_ylabel("stability limit of w")
    axes[0].legend(fontsize=8)
    fig.suptitle("Stability limit of w (solid: full loop, dashed: observer loop alone; continuous, "
                 f"exact dead time, {gains} PI gains)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
