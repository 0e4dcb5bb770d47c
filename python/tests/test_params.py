"""Parameter structs by field name, from the scenario schema's tables; scenario keys by path."""
import math

import numpy as np
import pytest

import bioquad


def test_parameter_structs_by_field_name():
    p = bioquad.preset("paper")
    v = p.vehicle
    assert v.mass_kg == 0.18 and list(v.inertia_kgm2) == [2.5e-4, 2.5e-4, 3.738e-4]
    assert "mass_kg" in bioquad.VehicleParams.keys() and "[kg]" in bioquad.VehicleParams.mass_kg.__doc__
    c = p.controller
    assert list(c.position.k_P) == [1.48, 1.48, 1.2]
    assert c.position.mapping == "exact"
    c.position.mapping = "linear"  # nested tables are live references
    assert p.controller.position.mapping == "linear"
    with pytest.raises(ValueError, match="mapping: unknown value 'curved' \\(one of: exact, linear\\)"):
        c.position.mapping = "curved"
    c.rate.fbsmc.rate_gain = [50, 50, 40]
    assert list(p.controller.rate.fbsmc.rate_gain) == [50, 50, 40]
    with pytest.raises(TypeError):
        c.rate.fbsmc.rate_gain = [1, 2]
    d = c.to_dict()
    assert d["position"]["k_V"] == [6, 6, 4.8] and d["model"]["mass_kg"] == 0.18
    # every key the scenario file has under [controller.*] is an attribute, and vice versa
    text = bioquad.dump_scenario("undisturbed")
    for key in ("k_Theta", "command_rate_feedforward"):
        assert key in text and key in bioquad.AngleParams.keys()


def test_a_changed_gain_changes_the_flight():
    p = bioquad.preset("firmware")
    ref, x = bioquad.ReferenceSample([1, 0, 0]), bioquad.PlantState()
    a = bioquad.Controller("bb-fbsmc", p.controller).update(ref, x, 1e-3)
    p.controller.position.k_P = [3, 3, 3]
    b = bioquad.Controller("bb-fbsmc", p.controller).update(ref, x, 1e-3)
    assert not np.array_equal(a.v_c_W, b.v_c_W)


def test_scenario_keys_by_path(tmp_path):
    s = bioquad.load_scenario("disturbed")
    keys = s.keys()
    assert "vehicle.mass_kg" in keys and "controller.rate.fbsmc.rate_gain" in keys
    assert s["vehicle.mass_kg"] == 0.18 and s["initial_state.p_W"] == [0, 0, -8] and s["initial_state.p_W[2]"] == -8
    assert s.unit("vehicle.mass_kg") == "kg"
    t = s.copy()
    t["vehicle.mass_kg"] = 0.2
    t["controller.model.mass_kg"] = 0.2
    assert s["vehicle.mass_kg"] == 0.18 and t["vehicle.mass_kg"] == 0.2
    a, b = bioquad.simulate(s, duration=0.2), bioquad.simulate(t, duration=0.2)
    assert not np.array_equal(a.z, b.z)
    with pytest.raises(bioquad.ScenarioError, match="vehicle.mass_kg"):
        t["vehicle.mass_kg"] = -1
    assert t["vehicle.mass_kg"] == 0.2  # refused, not kept
    with pytest.raises(bioquad.ScenarioError, match="vehicle.mass_kgg"):
        t["vehicle.mass_kgg"]
    # the file written from the changed scenario reads back to it
    path = tmp_path / "heavier.toml"
    path.write_text(t.to_toml())
    back = bioquad.load_scenario(str(path))
    assert back["vehicle.mass_kg"] == 0.2
    assert np.array_equal(bioquad.simulate(back, duration=0.2).data, b.data)


@pytest.mark.parametrize("key, value", [("noise.seed", 33.2), ("noise.seed", -1), ("noise.seed", 1e300),
                                        ("integrator.substeps", 2.5)])
def test_a_whole_number_key_refuses_what_is_not_a_whole_number_in_its_range(key, value):
    s = bioquad.load_scenario("disturbed")
    s["noise.position_m"] = [0.001, 0.001, 0.001]  # a [noise] section, so that noise.seed exists
    before = s[key]
    with pytest.raises(bioquad.ScenarioError, match=rf"{key}: .* is not a whole number in \["):
        s[key] = value
    assert s[key] == before  # refused, not kept (the old code flew 33.2 as seed 33)
    if key == "noise.seed":
        s[key] = 2**53  # the largest seed a double holds exactly: kept exactly
        assert s[key] == 2**53


def test_the_tables_of_every_law_are_attributes():
    c = bioquad.preset("paper").controller
    assert list(c.px4_rate.k_p) == [0.15, 0.15, 0.2] and "[s/rad]" in bioquad.Px4RateParams.k_p.__doc__
    c.px4_position.limits.max_tilt_rad = 0.5  # two levels down, still live
    assert c.px4_position.limits.max_tilt_rad == 0.5
    assert c.to_dict()["geometric_attitude"]["command_accel_feedforward"] is True
    assert set(bioquad.ControllerParams.keys()) >= {"bio_integral", "geometric_position", "px4_attitude"}


def test_loop_rates_are_scenario_keys():
    s = bioquad.load_scenario("undisturbed")
    assert s["controller.position_rate_hz"] is None
    s["controller.position_rate_hz"] = 1000
    assert s["controller.position_rate_hz"] == 1000
    with pytest.raises(bioquad.ScenarioError, match="controller.position_rate_hz"):
        s["controller.position_rate_hz"] = 3000  # does not divide 10 kHz
    assert s["controller.position_rate_hz"] == 1000
    assert "position_rate_hz = 1000" in s.to_toml()


def test_scenario_sections_are_the_files_tables():
    # GIVEN a built-in scenario with [motor] added WHEN its file is read back with a TOML parser THEN its
    # tables are the sections that Scenario.sections() lists after 'top' ([noise] absent, as it is unset)
    import tomllib

    s = bioquad.load_scenario("disturbed")
    s["motor.time_constant_s"] = 0.02
    tables = [k for k, v in tomllib.loads(s.to_toml()).items() if isinstance(v, dict)]
    sections = bioquad.Scenario.sections()
    assert sections[0] == "top" and len(set(sections)) == len(sections)
    assert [t for t in sections[1:] if t != "noise"] == tables
    # each section's keys are the scenario's keys under that name, with the values s[...] gives
    motor = s.section("motor")
    assert motor["motor.time_constant_s"] == 0.02 and list(motor["motor.initial_speed_radps"]) == list(
        s["motor.initial_speed_radps"])
    assert s.section("top")["duration_s"] == s.duration_s
    every = {}
    for name in sections:
        every.update(s.section(name))
    assert list(every) == s.keys()
    with pytest.raises(bioquad.ScenarioError, match="unknown section 'sensors'"):
        s.section("sensors")
