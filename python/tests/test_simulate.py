"""simulate() against bioquad_sim: the same scenario gives the same numbers, bit for bit."""
import json
import threading
import time

import numpy as np
import pytest

import bioquad
from conftest import read_csv, run_cli

# Disturbance steps, motor lag and seeded noise in one flight, at a firmware rate (short: 25 s at 1 kHz).
RICH = """
schema_version = 2
name = "rich"
duration_s = 25
control_rate_hz = 1000
log_rate_hz = 1000
[controller]
name = "bb-fbsmc"
[initial_state]
p_W = [0, 0, -8]
[reference]
kind = "helix"
[motor]
time_constant_s = 0.005
[noise]
seed = 7
position_m = [0.002, 0.002, 0.002]
rate_radps = [0.01, 0.01, 0.01]
[disturbance.force_W]
steps = [ { t_s = 20, value = [0.2, 0.2, 0.15] } ]
"""


def cli_run(sim_exe, tmp_path, scenario, *flags):
    csv, summary = tmp_path / "run.csv", tmp_path / "run.json"
    run_cli(sim_exe, "--scenario", scenario, "--out", csv, "--summary", summary, "--quiet", *flags)
    return read_csv(csv), json.loads(summary.read_text())


def assert_same(result, cli):
    (names, columns), summary = cli
    assert result.columns == names
    for name in names:
        assert np.array_equal(result[name], columns[name]), f"column {name} differs from the CLI's"
    assert result.metrics == summary["metrics"]
    for key in ("status", "fault", "fault_cause", "fault_t_s", "t_end_s", "samples", "noise_seed", "cvode"):
        assert result.summary[key] == summary[key], key


def test_file_scenario_bit_for_bit(sim_exe, tmp_path):
    path = tmp_path / "rich.toml"
    path.write_text(RICH)
    result = bioquad.simulate(path)
    assert result.status == "complete" and len(result) == 25001
    assert_same(result, cli_run(sim_exe, tmp_path, path))


def test_builtin_with_overrides_bit_for_bit(sim_exe, tmp_path):
    flags = dict(controller="cb-sat", duration=1.5, rate=5000, log_rate=500, rtol=1e-9)
    result = bioquad.simulate("disturbed", **flags)
    assert result.summary["controller"] == "cb-sat" and len(result) == 751
    assert_same(result, cli_run(sim_exe, tmp_path, "disturbed", "--controller", "cb-sat", "--duration", "1.5",
                                "--rate", "5000", "--log-rate", "500", "--rtol", "1e-9"))


def test_fault_is_a_result_not_an_exception(sim_exe, tmp_path):
    path = tmp_path / "low.toml"
    path.write_text(RICH.replace("[motor]", "[limits]\naltitude_max_m = -7.9\n[motor]"))
    result = bioquad.simulate(path)
    assert result.status == "fault" and result.fault_cause == "altitude_limit"
    assert result.fault.startswith("at t = ") and "altitude z = " in result.fault
    assert 0 < result.t[-1] < 25
    assert_same(result, cli_run(sim_exe, tmp_path, path))


def test_seed_override(sim_exe, tmp_path):
    path = tmp_path / "rich.toml"
    path.write_text(RICH.replace("duration_s = 25", "duration_s = 0.5"))
    a, b = bioquad.simulate(path, seed=1), bioquad.simulate(path, seed=2)
    assert not np.array_equal(a.x, b.x)
    assert_same(b, cli_run(sim_exe, tmp_path, path, "--seed", "2"))


@pytest.mark.parametrize("text, flags, kwargs", [
    ("schema_version = 2\nduration_s = -3\n", [], {}),
    ("schema_version = 2\n[vehicle]\nmass_kg = 0\n", [], {}),
    ("schema_version = 2\n[vehicle]\nmass_kgg = 1\n", [], {}),
    ("DUMP", ["--rate", "333"], {"rate": 333}),
    ("DUMP", ["--duration", "0.00001"], {"duration": 0.00001}),
])
def test_errors_carry_the_cli_message(sim_exe, tmp_path, text, flags, kwargs):
    path = tmp_path / "bad.toml"
    path.write_text(bioquad.dump_scenario("disturbed") if text == "DUMP" else text)
    proc = run_cli(sim_exe, "--scenario", path, *flags, check=False)
    assert proc.returncode == 2
    cli_message = proc.stderr.strip().removeprefix("bioquad_sim: error: ")
    with pytest.raises(bioquad.ScenarioError) as err:
        bioquad.simulate(bioquad.load_scenario(str(path)), **kwargs)
    message = str(err.value)
    if flags and cli_message.startswith(flags[0] + ":"):  # the CLI names its flag, Python its keyword
        assert message == flags[0][2:] + ":" + cli_message.split(":", 1)[1]
    else:
        assert message == cli_message and message.startswith(str(path) + ":")


def test_unknown_names(sim_exe):
    with pytest.raises(bioquad.ScenarioError, match="unknown scenario 'nope' \\(one of: undisturbed, disturbed"):
        bioquad.simulate("nope")
    with pytest.raises(ValueError, match="unknown controller 'xx' \\(one of: cb-smc"):
        bioquad.simulate("disturbed", controller="xx", duration=0.01)
    with pytest.raises(bioquad.ScenarioError, match="has no sensor noise to seed"):
        bioquad.simulate("disturbed", seed=3, duration=0.01)


def test_the_crazyflie_firmwares_controllers_by_name(sim_exe):
    # docs/crazyflie.md: with the firmware built in, cf-* fly as bioquad_sim flies them; without, one line
    # saying how to build it in, as the CLI's
    if not bioquad.external_controller_names():
        assert bioquad.external_code_notice() == ""
        with pytest.raises(ValueError, match="controller 'cf-mellinger': the Crazyflie firmware's controllers are not "
                                             "in this build: configure with -DFETCHCONTENT_SOURCE_DIR_CRAZYFLIE_FIRMWARE="):
            bioquad.simulate("crazyflie_helix", controller="cf-mellinger", duration=0.01)
        return
    assert "GPL-3.0" in bioquad.external_code_notice()
    assert {"cf-pid", "cf-mellinger", "cf-indi", "cf-brescianini", "cf-lee"} <= set(bioquad.external_controller_names())
    assert {"cf-oot-" + n for n in bioquad.controller_names()} <= set(bioquad.external_controller_names())
    run = bioquad.simulate("crazyflie_hover_step", controller="cf-mellinger", duration=3)
    cli = json.loads(run_cli(sim_exe, "--scenario", "crazyflie_hover_step", "--controller", "cf-mellinger",
                             "--duration", "3", "--quiet", "--summary", "-").stdout)
    assert run.summary["controller"] == "cf-mellinger"
    assert list(run.summary["metrics"]) == list(cli["metrics"])
    for key in ("rms_position_error_m", "time_at_rotor_limits_s", "thrust_effort_N2s", "torque_total_variation_Nmps"):
        assert run.summary["metrics"][key] == cli["metrics"][key], key
    with pytest.raises(bioquad.ScenarioError, match="preset = \"crazyflie\""):
        bioquad.simulate("disturbed", controller="cf-lee", duration=0.01)


def test_dump_and_load_round_trip(sim_exe, tmp_path):
    text = bioquad.dump_scenario("disturbed")
    assert text == run_cli(sim_exe, "--dump-scenario", "disturbed").stdout
    path = tmp_path / "copy.toml"
    path.write_text(text)
    loaded = bioquad.load_scenario(str(path))
    assert loaded.name == "disturbed" and loaded.controller == "bb-bsmc" and loaded.duration_s == 100
    a = bioquad.simulate(loaded, duration=0.05)
    b = bioquad.simulate("disturbed", duration=0.05)
    assert np.array_equal(a.data, b.data)


def test_to_pandas():
    result = bioquad.simulate("undisturbed", duration=0.2, rate=1000, controller="bb-fbsmc", log_rate=100)
    frame = result.to_pandas()
    assert list(frame.columns) == result.columns and len(frame) == 21
    assert np.array_equal(frame["z"].to_numpy(), result.z)


def test_gil_released_while_simulating():
    """A Python loop keeps running in the main thread while a flight runs in another."""
    done = threading.Event()
    worker = threading.Thread(target=lambda: (bioquad.simulate("disturbed", duration=2, log_rate=100), done.set()))
    ticks, start = 0, time.perf_counter()
    worker.start()
    while not done.is_set():
        ticks += 1
    worker.join()
    elapsed = time.perf_counter() - start
    assert elapsed > 0.05
    # With the GIL held for the whole run the loop would get a handful of iterations (switch interval 5 ms).
    assert ticks > 10000 * elapsed, (ticks, elapsed)
