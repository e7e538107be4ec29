"""The choices of the robust analysis that ``lpmsm design`` offers, one owner for each.

Plain data, no numpy: the command's parser offers these choices without
importing the design (:mod:`lpmsm.paper.commands.design`), and the analysis
(:mod:`lpmsm.paper.design_robust`, :mod:`lpmsm.paper.design_report`) checks
and names them from here.
"""
from __future__ import annotations

__all__ = ["GSC_PLACEMENTS", "DEFAULT_GSC_PLACEMENT", "GSC_KEYS", "GAIN_SETS", "DEFAULT_GAINS"]

#: ``gsc_placement`` values, as in the observer FMU, with what each means for the compensation loop.
GSC_PLACEMENTS = {
    0: "G_sc on the observer's command branch (the compensation loop sees G_sc)",
    1: "G_sc on the identifier's signal only (no G_sc in the compensation loop)",
}

#: Headline reading of the missing Fig. 2 (observer FMU's ``gsc_placement``): 1, G_sc on the
#: identifier's signal only, the reading the shipped scenarios use (docs/design.md, decisions).
DEFAULT_GSC_PLACEMENT = 1

#: JSON key suffix of each ``gsc_placement``.
GSC_KEYS = {0: "gsc_branch", 1: "gsc_identifier"}

#: PI gains the robust analysis can use: the paper's reduced-model method, the full-loop solution,
#: or the published gains of eq. (31).
GAIN_SETS = ("reduced", "exact", "paper")

#: The gain set used unless another is asked for.
DEFAULT_GAINS = "reduced"
