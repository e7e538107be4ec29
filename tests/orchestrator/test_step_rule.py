"""``lpmsm check`` refuses a step or stop time that an FMU declares it cannot take (issue 9).

The controller and observer declare ``canHandleVariableCommunicationStepSize="false"`` and the
vendor annotation ``<Tool name="lpmsm-cosim"><CommunicationStep multipleOf=.. parameter="Ts"/>``;
the engine reads only the model description (it imports nothing of the FMUs).
"""
from __future__ import annotations

from fractions import Fraction

import pytest

from lpmsm.orchestrator.errors import TimingError
from lpmsm.orchestrator.fmu_unit import describe
from lpmsm.orchestrator.runner import prepare

from conftest import write_scenario


def _scenario(tmp_path, controller_fmu, *, step="1 ms", stop="0.01", start="{}"):
    return write_scenario(tmp_path / "s.yaml", f"""
        stop_time: {stop}
        master: {{base_step: 0.5 ms}}
        fmus:
          controller: {{fmu: {controller_fmu}, step: {step}, start: {start}}}
        """)


def test_describe_reads_the_step_annotation(controller_fmu, observer_fmu, plant_fmu):
    for fmu in (controller_fmu, observer_fmu):
        info = describe(fmu)
        assert (info.step_multiple_of, info.step_parameter) == (Fraction(1, 1000), "Ts")
        assert not info.can_handle_variable_step
    info = describe(plant_fmu)
    assert (info.step_multiple_of, info.step_parameter, info.can_handle_variable_step) == (None, None, True)


@pytest.mark.parametrize("kwargs, expected", [
    ({"step": "1.5 ms"}, r"fmus\.controller\.step: step of controller \(0\.0015 s\) is not a whole multiple of Ts = "
                         r"0\.001 s \(its default\); the FMU takes only steps n\*Ts"),
    ({"start": "{Ts: 0.002}"}, r"step of controller \(0\.001 s\) is not a whole multiple of Ts = 0\.002 s "
                               r"\(its start value\)"),
    ({"stop": "0.0105"}, r"stop_time = 0\.0105 s is not a whole number of steps of controller \(0\.001 s\), and "
                         r"controller cannot shorten its last step"),
    ({"step": "2 ms", "stop": "0.011"}, r"stop_time = 0\.011 s is not a whole number of steps of controller "
                                        r"\(0\.002 s\)"),
], ids=["step-not-a-multiple", "step-below-a-set-Ts", "stop-between-samples", "stop-between-steps"])
def test_check_refuses_what_the_fmu_cannot_take(tmp_path, controller_fmu, kwargs, expected):
    with pytest.raises(TimingError, match=expected):
        prepare(_scenario(tmp_path, controller_fmu, **kwargs))


@pytest.mark.parametrize("kwargs", [{"step": "3 ms", "stop": "0.012"}, {"step": "2 ms", "start": "{Ts: 0.002}"}],
                         ids=["multiple-of-the-default", "multiple-of-a-set-Ts"])
def test_check_accepts_whole_multiples(tmp_path, controller_fmu, kwargs):
    setup = prepare(_scenario(tmp_path, controller_fmu, **kwargs))
    assert setup.plan.steps[0][0] == "controller"
