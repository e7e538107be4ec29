"""The paper's application: Su & Liaw (2006) on the generic co-simulation engine.

Everything that knows the paper lives here: the built-in FMU registry plugged into
the engine (:mod:`lpmsm.paper.plugin`), the control design of Sections III-IV
(:mod:`lpmsm.paper.design_robust`, :mod:`lpmsm.paper.design_readings`), the published
cases (:mod:`lpmsm.paper.cases`), the comparison report (:mod:`lpmsm.paper.report`)
and the ``design``, ``report``, ``build`` and ``scenarios`` commands.
"""
