"""The paper's published cases: which scenario reproduces each, and the values it publishes.

Plain data, no computation.  Every value is in SI units; the paper's own units
appear only in :data:`PAPER_UNITS` (how the report displays a quantity beside
the published number).  Sources: Su & Liaw (2006), Sections III-D and IV-C, and
``shared/REFERENCE.md``.

The paper does not state the unit of its 2-norms.  The simulated schemes (b)
and (c) of Fig. 7 come out at 0.034 and 0.0148 when the error is taken in mm
and time in s (0.0314 and 0.0141 published); in V (= cm) or m they are off by
factors of 10 and 1000.  So published 2-norms are read as mm*s^0.5 and stored
here in m*s^0.5 (``0.0314 mm s^0.5 = 3.14e-5 m s^0.5``).
"""
from __future__ import annotations

from dataclasses import dataclass, field

from lpmsm.fmus import lpmsm_paper_values as values
from lpmsm.orchestrator.plotting import Layout
from lpmsm.paper.layouts import STEP_PANELS as _STEP_PANELS
from lpmsm.paper.layouts import TRACKING_PANELS as _TRACKING_PANELS

__all__ = ["Published", "Case", "Figure", "CASES", "FIGURES", "RESONANCE", "PAPER_UNITS", "case"]

#: How the report shows a metric next to the paper: (unit label, factor from SI).
PAPER_UNITS: dict[str, tuple[str, float]] = {
    "tracking_error_2norm": ("mm*s^0.5", 1e3),
    "max_dip": ("um", 1e6),
    "peak_velocity": ("um/s", 1e6),
}


@dataclass(frozen=True, slots=True, kw_only=True)
class Published:
    """One number the paper publishes (or specifies) for a case.

    Parameters
    ----------
    value : float
        The value in SI units (m, m/s, A, kg, s, m*s^0.5).
    source : str
        Where the paper gives it.
    kind : str
        ``simulated``, ``measured``, ``specified`` (a design specification) or
        ``formula`` (a closed form the paper gives, e.g. eq. 34).
    """

    value: float
    source: str
    kind: str = "simulated"


@dataclass(frozen=True, slots=True, kw_only=True)
class Case:
    """One reproduced case: a report id, its scenario file and the published values.

    Parameters
    ----------
    id : str
        Key in ``report.json`` (``fig7d``, ``fig7d_gsc1``, ...).
    scenario : str
        Scenario file name under ``scenarios/``.
    label : str
        Curve label in the figures, as in the paper (``b: 2DOFC``).
    paper : dict
        Metric label -> :class:`Published`.
    notes : dict
        Metric label -> why our value may differ (shown when it does by more than 10 %).
    """

    id: str
    scenario: str
    label: str
    paper: dict[str, Published] = field(default_factory=dict)
    notes: dict[str, str] = field(default_factory=dict)


@dataclass(frozen=True, slots=True, kw_only=True)
class Figure:
    """One figure of the report: its cases overlaid, in the paper's panel layout."""

    id: str
    title: str
    cases: tuple[str, ...]
    panels: Layout
    t_max: float = 0.25



_IQ34 = values.M * 3 * values.MU_DR ** 2 / (values.KT * values.KX) / 10.0   # eq. (34), 0.1 cm step at 3 M
_PEAK_NOTE = ("eq. (34) is the peak of ideal model following at this mass, reached at t = 0; the sampled "
              "loop issues its first feedforward sample before any estimate exists (the identifier's first "
              "estimate adapts the second sample), and M_eq = M + (1 - w) dM adapts only half of dM, the "
              "robust compensation supplying the rest with its own lag; with dM known in advance (fig7d_oracle) "
              "and per rate: docs/studies.md.")
_NORM_D_NOTE = ("the sampled identifier cannot know dM before the stage moves: the feedforward's first "
                "sample (t = 0) goes out with the nominal mass; the estimate from the first motion adapts the "
                "second (the identifier runs ahead of the controller in each sample; one sample later, as "
                "inside the observer, gives 0.00443: fig7d_late). The diagnostic case fig7d_oracle (dM given "
                "from t = 0) shows what the scheme leaves without that start-up, the rest being the current "
                "loop and the Tustin feedforward on a zero-order-hold plant; near-continuously the scheme "
                "reaches the paper's value (docs/studies.md).")

CASES: tuple[Case, ...] = (
    Case(id="fig3a", scenario="fig3a-nominal-step.yaml", label="a: M = 4.55 kg, simulated conditions", paper={
        "rise_time_90": Published(value=0.05, source="Sec. III-B spec t_rc, Fig. 3a", kind="specified"),
        "overshoot": Published(value=0.0, source="Sec. III-B spec, Fig. 3a", kind="specified"),
        "peak_current_command": Published(value=0.777, source="eq. (13) for 0.1 cm", kind="formula"),
    }, notes={
        "overshoot": "the paper specifies none; ours is below 1e-6 of the step, a sampling residue.",
    }),
    Case(id="fig3a_deadtime", scenario="fig3a-deadtime-2ms.yaml", label="a, with 2 ms dead time", paper={
        "rise_time_90": Published(value=0.05, source="Sec. III-B spec t_rc (no dead time in the design)",
                                  kind="specified"),
    }),
    Case(id="fig3b", scenario="fig3b-load-step.yaml", label="a: actual (published PI gains)", paper={
        "max_dip": Published(value=9e-6, source="Sec. III-D, simulated"),
        "restore_time": Published(value=0.1, source="Sec. III-C reduced-model spec", kind="specified"),
        "peak_velocity": Published(value=-650e-6, source="Sec. III-D, simulated"),
        "peak_current_command": Published(value=0.036, source="Sec. III-D, simulated"),
        "final_current_command": Published(value=0.029, source="Sec. III-D, simulated"),
    }, notes={
        "restore_time": "0.1 s is the specification met by the 2nd-order reduced model; the full 3rd-order "
                        "loop with the same gains restores faster (lpmsm design reports the same).",
        "peak_velocity": "the paper reads its value off a figure; our velocity is the exact plant velocity "
                         "sampled at 1 kHz, and the paper's drive model of Fig. 3b is not given in full.",
    }),
    Case(id="fig7b", scenario="fig7b-2dofc.yaml", label="b: 2DOFC", paper={
        "tracking_error_2norm": Published(value=0.0314e-3, source="Sec. IV-C"),
    }),
    Case(id="fig7c", scenario="fig7c-robust.yaml", label="c: 2DOFC + RC", paper={
        "tracking_error_2norm": Published(value=0.0141e-3, source="Sec. IV-C"),
    }),
    Case(id="fig7d", scenario="fig7d-proposed.yaml", label="d: proposed", paper={
        "tracking_error_2norm": Published(value=0.0016e-3, source="Sec. IV-C"),
        "peak_current_command": Published(value=_IQ34, source="eq. (34), Fig. 7a", kind="formula"),
        "dM_hat_0.1s": Published(value=9.1, source="true dM = 2 x 4.55 kg; Fig. 7b", kind="specified"),
    }, notes={"tracking_error_2norm": _NORM_D_NOTE, "peak_current_command": _PEAK_NOTE}),
    Case(id="fig7d_gsc1", scenario="fig7d-proposed-gsc1.yaml", label="d, G_sc = 1", paper={
        "tracking_error_2norm": Published(value=0.0028e-3, source="Sec. IV-C"),
        "dM_hat_0.1s": Published(value=9.1, source="true dM; Fig. 7b curve b shows a slight error",
                                 kind="specified"),
    }, notes={"tracking_error_2norm": "not reproduced in any reading of the rate study (0.0053 to 0.0156 from 1 to "
                                      "20 kHz, either current loop; docs/studies.md): with G_sc = 1 the new command "
                                      "stays in the identifier's equation, the estimate overshoots in the first "
                                      "milliseconds while the feedforward is largest, and faster sampling makes the "
                                      "overshoot larger. The paper's ordering (worse than with G_sc) holds."}),
    Case(id="fig7c_gsc_branch", scenario="fig7c-robust-gsc-branch.yaml", label="c, G_sc on command branch",
         paper={"tracking_error_2norm": Published(value=0.0141e-3, source="Sec. IV-C (scheme c)")},
         notes={"tracking_error_2norm": "the alternative reading of Fig. 2 (G_sc also filters the "
                                        "compensation's command branch) weakens the compensation."}),
    Case(id="fig7d_gsc_branch", scenario="fig7d-proposed-gsc-branch.yaml", label="d, G_sc on command branch",
         paper={"tracking_error_2norm": Published(value=0.0016e-3, source="Sec. IV-C (scheme d)")},
         notes={"tracking_error_2norm": "the alternative reading of Fig. 2: G_sc in the compensation loop weakens "
                                        "the compensation (scheme c +18.5 %), and the proposed scheme with it; "
                                        "the shipped reading (fig7d) is the one that reproduces the 2-norms."}),
    Case(id="fig7d_oracle", scenario="fig7d-proposed-oracle.yaml", label="d, dM known from t = 0", paper={
        "tracking_error_2norm": Published(value=0.0016e-3, source="Sec. IV-C (scheme d)"),
        "peak_current_command": Published(value=_IQ34, source="eq. (34)", kind="formula"),
    }, notes={
        "tracking_error_2norm": "with dM known from t = 0 what remains is the current loop (bandwidth "
                                "5000 rad/s) and the Tustin feedforward acting on a zero-order-hold plant: "
                                "0.00075 near-continuously (rate-fig7-known-mass, docs/studies.md).",
        "peak_current_command": "eq. (34) needs the full 13.65 kg in the feedforward (the 2DOFC with "
                                "controller.M = 13.65 gives 2.236 A at 1 kHz and 2.326 A near-continuously); the "
                                "proposed feedforward carries M_eq = M + (1 - w) dM = 9.1 kg and the compensation "
                                "w(s) eps_d adds the rest with the lag of its filters (1.86 A near-continuously).",
    }),
    Case(id="fig7d_late", scenario="fig7d-proposed-late-estimate.yaml",
         label="d, estimate one sample later (observer's identifier)", paper={
             "tracking_error_2norm": Published(value=0.0016e-3, source="Sec. IV-C (scheme d)"),
         }, notes={"tracking_error_2norm": "the data flow before issue 13: the controller steps before the "
                                           "observer, so the observer's estimate of each sample reaches the "
                                           "feedforward one sample later (the first motion's at the third "
                                           "sample); the estimates themselves are the identifier's."}),
    Case(id="fig7d_two_mass", scenario="fig7d-two-mass.yaml", label="d, load on a spring (two-mass plant)"),
    Case(id="fig8b", scenario="fig8b-2dofc.yaml", label="b: 2DOFC"),
    Case(id="fig8c", scenario="fig8c-robust.yaml", label="c: 2DOFC + RC"),
    Case(id="fig8d", scenario="fig8d-proposed.yaml", label="d: proposed"),
    Case(id="fig11b", scenario="fig11b-2dofc.yaml", label="b: 2DOFC"),
    Case(id="fig11c", scenario="fig11c-robust.yaml", label="c: 2DOFC + RC"),
    Case(id="fig11d", scenario="fig11d-proposed.yaml", label="d: proposed", paper={
        "dM_hat_final": Published(value=9.1, source="true dM; Fig. 11b", kind="specified"),
    }),
    Case(id="fig4a", scenario="fig4a-exp-step.yaml", label="M = 4.55 kg, measured conditions", paper={
        "rise_time_90": Published(value=0.05, source="Fig. 4a: measured close to simulated", kind="measured"),
    }),
    Case(id="fig4b", scenario="fig4b-exp-load.yaml", label="M = 4.55 kg, measured conditions", paper={
        "max_dip": Published(value=5.316 * 8.2e-6, source="Sec. III-D: 8.2 um per N measured", kind="measured"),
        "peak_current_command": Published(value=5.316 * 0.049, source="Sec. III-D: 0.049 A per N",
                                          kind="measured"),
        "final_current_command": Published(value=5.316 * 0.028, source="Sec. III-D: 0.028 A per N",
                                           kind="measured"),
    }, notes={
        "max_dip": "the paper says its measured load change was not an ideal step (it rose gradually), "
                   "which lowers the dip; ours is an ideal step acting through the 2 ms dead time, which "
                   "deepens it (the same loop without dead time: fig3b).",
        "peak_current_command": "the measured load step was not ideal (paper Sec. III-D); with an ideal "
                                "step through the dead time the current command peaks differently.",
    }),
    Case(id="fig9b", scenario="fig9b-exp-2dofc.yaml", label="b: 2DOFC"),
    Case(id="fig9c", scenario="fig9c-exp-robust.yaml", label="c: 2DOFC + RC"),
    Case(id="fig9d", scenario="fig9d-exp-proposed.yaml", label="d: proposed", paper={
        "dM_hat_0.1s": Published(value=11.102, source="Fig. 9b, measured identifier output", kind="measured"),
    }),
    Case(id="fig10b", scenario="fig10b-exp-2dofc.yaml", label="b: 2DOFC"),
    Case(id="fig10c", scenario="fig10c-exp-robust.yaml", label="c: 2DOFC + RC"),
    Case(id="fig12b", scenario="fig12b-exp-2dofc.yaml", label="b: 2DOFC"),
    Case(id="fig12c", scenario="fig12c-exp-robust.yaml", label="c: 2DOFC + RC"),
    Case(id="fig12d", scenario="fig12d-exp-proposed.yaml", label="d: proposed", paper={
        "dM_hat_final": Published(value=11.08, source="true dM of the experiment", kind="specified"),
    }),
)

FIGURES: tuple[Figure, ...] = (
    Figure(id="fig3a", title="Fig. 3a: nominal mass, 0.1 cm step (and with the 2 ms dead time)",
           cases=("fig3a", "fig3a_deadtime"), panels=_STEP_PANELS[:1]),
    Figure(id="fig3b", title="Fig. 3b: nominal mass, 1 N load step", cases=("fig3b",), panels=_STEP_PANELS[:1]),
    Figure(id="fig7", title="Fig. 7: M = 3 x 4.55 kg, 0.1 cm step",
           cases=("fig3a", "fig7b", "fig7c", "fig7d", "fig7d_gsc1"), panels=_STEP_PANELS),
    Figure(id="fig7-readings", title="Fig. 7 cases under the readings of the missing Fig. 2 (where G_sc acts)",
           cases=("fig7c", "fig7c_gsc_branch", "fig7d", "fig7d_gsc_branch", "fig7d_gsc1", "fig7d_oracle", "fig7d_late"),
           panels=_TRACKING_PANELS),
    Figure(id="fig8", title="Fig. 8: M = 3 x 4.55 kg, 1 N load step", cases=("fig8b", "fig8c", "fig8d"),
           panels=_STEP_PANELS[:1]),
    Figure(id="fig11", title="Fig. 11: M = 3 x 4.55 kg, 10 Hz sine of 0.1 cm",
           cases=("fig11b", "fig11c", "fig11d"), panels=_TRACKING_PANELS),
    Figure(id="fig4a", title="Fig. 4a conditions: nominal mass, 0.1 cm step, 2 ms dead time, 1 um encoder",
           cases=("fig3a", "fig4a"), panels=_STEP_PANELS[:1]),
    Figure(id="fig4b", title="Fig. 4b conditions: nominal mass, 5.316 N load step, 2 ms dead time, 1 um encoder",
           cases=("fig4b",), panels=_STEP_PANELS[:1]),
    Figure(id="fig9", title="Fig. 9 conditions: dM = 11.08 kg, 0.1 cm step, 2 ms dead time",
           cases=("fig9b", "fig9c", "fig9d"), panels=_STEP_PANELS),
    Figure(id="fig10", title="Fig. 10 conditions: dM = 11.08 kg, 5.316 N load step, 2 ms dead time",
           cases=("fig10b", "fig10c"), panels=_STEP_PANELS[:1]),
    Figure(id="fig12", title="Fig. 12 conditions: dM = 11.08 kg, 10 Hz sine, 2 ms dead time",
           cases=("fig12b", "fig12c", "fig12d"), panels=_TRACKING_PANELS),
)

#: Not a figure of the paper: Fig. 7d on the rigid plant and on the two-mass plant (docs/fmus.md, "Replacing
#: the plant"), its own section of the report.
RESONANCE = Figure(id="fig7d-two-mass", title="The proposed scheme on a plant with a resonance (Fig. 7d conditions, "
                                             "the 9.1 kg added mass on a 2e5 N/m spring)",
                   cases=("fig7d", "fig7d_two_mass"), panels=_STEP_PANELS)


def case(case_id: str) -> Case:
    """The case with id ``case_id``."""
    for c in CASES:
        if c.id == case_id:
            return c
    raise KeyError(f"unknown case {case_id!r}; expected one of {[c.id for c in CASES]}")
