"""Bad inputs raise ValidationError (a ValueError) naming the field and the
rule, in the server's words: compared with a live server's answers."""

from __future__ import annotations

import pytest

import tandem
from conftest import Server

# (tandem.sim keywords, the same run in POST /api/experiments's form)
BAD_RUNS = [
    ({"params": {"k1": -1}}, {"params": {"k1": -1}}),
    ({"params": {"mass_xy": 1e9}}, {"params": {"mass_xy": 1e9}}),
    ({"params": {"zeta_low": 2.0}}, {"params": {"zeta_low": 2.0}}),
    ({"params": {"k1": None}}, {"params": {"k1": None}}),
    ({"params": {"wobble": 1}}, {"params": {"wobble": 1}}),
    ({"params": {"k1": "x"}}, {"params": {"k1": "x"}}),
    ({"params": {"bap": "no"}}, {"params": {"bap": "no"}}),
    ({"damping_mode": "mid"}, {"damping_mode": "mid"}),
    ({"sensor_hz": 0}, {"sensor_hz": 0}),
    ({"duration_s": 4000}, {"duration_s": 4000}),
    ({"lever_m": -0.5}, {"scenario_overrides": {"lever_m": -0.5}}),
    ({"lever_m": "x"}, {"scenario_overrides": {"lever_m": "x"}}),
    ({"wobble": 2}, {"scenario_overrides": {"wobble": 2}}),
]


@pytest.mark.parametrize("kwargs,api_run", BAD_RUNS)
def test_a_bad_run_is_refused_as_the_experiments_api_refuses_it(kwargs, api_run, server: Server) -> None:
    status, body = server.api("POST", "/api/experiments", {"runs": [{"scenario": "arc", **api_run}]})
    assert status == 422, body
    with pytest.raises(tandem.ValidationError) as e:
        tandem.sim("arc", **kwargs)
    assert isinstance(e.value, ValueError)
    assert (e.value.field, e.value.rule, e.value.run) == (body["field"], body["rule"], None)
    assert body["error"] == f"run 0: {e.value}"
    # in a batch, with the run's index, exactly the server's message
    with pytest.raises(tandem.ValidationError) as e:
        tandem.batch([{"scenario": "translate"}, {"scenario": "arc", **kwargs}])
    assert e.value.run == 1 and str(e.value) == body["error"].replace("run 0:", "run 1:", 1)


def test_the_scenario_kind_and_a_missing_one(server: Server) -> None:
    status, body = server.api("POST", "/api/experiments", {"runs": [{"scenario": "walk"}]})
    with pytest.raises(tandem.ValidationError) as e:
        tandem.sim("walk")
    assert body["error"] == f"run 0: {e.value}" and e.value.field == "scenario"
    status, body = server.api("POST", "/api/experiments", {"runs": [{"bap": True}]})
    with pytest.raises(tandem.ValidationError) as e:
        tandem.batch([{"bap": True}])
    assert str(e.value) == body["error"] and e.value.field == body["field"]


@pytest.mark.parametrize(
    "params",
    [{"k1": -1}, {"f_min": 3}, {"zeta_low": 2, "zeta_high": 1}, {"v_max_xy": 50}, {"omega_max": float("nan")}],
)
def test_controller_parameters_are_refused_as_patch_params_refuses_them(params, server: Server) -> None:
    body_params = {k: (None if v != v else v) for k, v in params.items()}  # NaN is JSON's null
    status, body = server.api("PATCH", "/api/params", body_params)
    assert status == 422, body
    with pytest.raises(tandem.ValidationError) as e:
        tandem.Controller(params)
    assert str(e.value) == body["error"]
    assert (e.value.field, e.value.rule) == (body["field"], body["rule"])
    c = tandem.Controller()
    with pytest.raises(tandem.ValidationError) as e:
        c.set_params(params)
    assert str(e.value) == body["error"]


def test_unknown_names_and_wrong_types_name_the_field() -> None:
    for params, field in [({"wobble": 1}, "wobble"), ({"k1": "x"}, "k1"), ({"bap": 1}, "bap"), ({"damping_mode": None}, "damping_mode")]:
        with pytest.raises(tandem.ValidationError) as e:
            tandem.Controller(params)
        assert e.value.field == field and f"`{field}`" in str(e.value)
    with pytest.raises(TypeError):
        tandem.Controller([1, 2])  # type: ignore[arg-type]
    with pytest.raises(TypeError):
        tandem.batch(["arc"])  # type: ignore[list-item]
