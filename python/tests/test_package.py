"""What a user of the package relies on (docs/python.md): errors that name what is wrong, paths taken as
paths, picklable scenarios, array-like arguments typed as such, results as read-only arrays with their
groups, reprs, plots and CSVs, the progress bar, the Gymnasium env's rendering and termination, and the
RotorPy adapter's period check."""
import copy
import os
import pickle
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import bioquad
from conftest import read_csv, run_cli

SCENARIO = """
schema_version = 2
name = "short"
duration_s = 0.2
control_rate_hz = 500
[controller]
name = "bb-fbsmc"
[initial_state]
p_W = [0, 0, -8]
[reference]
kind = "helix"
[noise]
seed = 3
position_m = [0.001, 0.001, 0.001]
"""

CAMPAIGN = """schema_version = 1
name = "small"
scenario = "disturbed"
flights = 3
seed = 5
duration_s = 0.1
control_rate_hz = 500
controllers = ["bb-fbsmc"]
[[vary]]
key = "vehicle.mass_kg"
distribution = "uniform"
min = -0.1
max = 0.1
apply = "relative"
"""


# --- defect 1: a value of the wrong type is a TypeError naming the key ----------------------------------------
def test_setting_a_key_to_a_non_number_is_a_type_error_naming_it():
    s = bioquad.load_scenario("disturbed")
    with pytest.raises(TypeError, match=r"vehicle\.mass_kg: expected a number, got str"):
        s["vehicle.mass_kg"] = "heavy"
    with pytest.raises(TypeError, match=r"initial_state\.p_W\[1\]: expected a number, got str"):
        s["initial_state.p_W"] = [0, "up", 0]
    with pytest.raises(TypeError, match=r"initial_state\.p_W: expected 3 numbers, got float"):
        s["initial_state.p_W"] = 1.0
    assert s["vehicle.mass_kg"] == bioquad.load_scenario("disturbed")["vehicle.mass_kg"]  # nothing kept


# --- defect 5: one rule for non-finite inputs; finite out-of-range speeds are clipped -----------------------
@pytest.mark.parametrize("bad", [float("nan"), float("inf"), -float("inf")])
def test_a_non_finite_rotor_speed_is_refused_and_nothing_flies(bad):
    sim = bioquad.Simulator("undisturbed", duration=0.1, rate=500)
    before = sim.state.pack()
    with pytest.raises(ValueError, match=r"rotor_speed_radps\[1\] is -?(nan|inf): rotor speeds must be finite"):
        sim.step([390.0, bad, 390.0, 390.0])
    assert sim.k == 0 and np.array_equal(sim.state.pack(), before) and sim.status == "running"
    sim.step([390.0] * 4)  # the simulator goes on
    assert sim.k == 1
    # the controller's side of the same rule: a NaN measurement is refused (its result says so)
    c = sim.controller()
    out = c.update(sim.reference, bioquad.PlantState([bad, 0, -8]), sim.dt)
    assert out.result == bioquad.StepResult.invalid_input


def test_finite_rotor_speeds_outside_the_limits_are_clipped_to_them():
    v = bioquad.load_scenario("undisturbed").vehicle
    low, high = v.rotor_speed_min_radps, v.rotor_speed_max_radps
    a = bioquad.Simulator("undisturbed", duration=0.1, rate=500)
    b = bioquad.Simulator("undisturbed", duration=0.1, rate=500)
    for _ in range(5):
        a.step([-10.0, 1e4, low, high])
        b.step([low, high, low, high])
    assert np.array_equal(a.state.pack(), b.state.pack())


# --- defect 6: a wrong-length vector says what was expected ------------------------------------------------
def test_a_wrong_length_vector_names_the_argument_and_the_count():
    sim = bioquad.Simulator("undisturbed", duration=0.1, rate=500)
    with pytest.raises(TypeError, match=r"rotor_speed_radps: expected 4 rotor speeds, got 3"):
        sim.step([390.0] * 3)
    with pytest.raises(TypeError, match=r"p_W: expected 3 numbers, got 2"):
        bioquad.PlantState([0.0, 1.0])
    with pytest.raises(TypeError, match=r"tau_B: expected 3 numbers, got str"):
        bioquad.mix(bioquad.preset("paper").vehicle, 1.0, "xyz")
    with pytest.raises(TypeError, match=r"initial_offset_m: expected 3 numbers, got 4"):
        sim.reset(initial_offset_m=[0, 0, 0, 0])


def test_array_likes_of_any_dtype_are_accepted():
    sim = bioquad.Simulator("undisturbed", duration=0.1, rate=500)
    sim.step(np.full(4, 390.0, dtype=np.float32))
    sim.step((390, 390, 390, 390))
    x = bioquad.PlantState(np.array([1, 2, 3]), w_B=np.zeros(3))
    assert list(x.p_W) == [1.0, 2.0, 3.0]
    x.v_W = np.arange(3)
    assert list(x.v_W) == [0.0, 1.0, 2.0]
    assert np.array_equal(bioquad.PlantState.unpack(x.pack()).pack(), x.pack())


# --- defect 7: path objects are paths ------------------------------------------------------------------------
def test_path_objects_are_files_whatever_their_suffix(tmp_path):
    path = tmp_path / "short.scenario"  # not .toml: a str of this name would be a built-in's name
    path.write_text(SCENARIO)
    expected = bioquad.simulate(bioquad.parse_scenario(SCENARIO))
    assert np.array_equal(bioquad.simulate(path).data, expected.data)
    sim = bioquad.Simulator(path)
    assert sim.steps == 100
    assert bioquad.load_scenario(path).name == "short"
    with pytest.raises(bioquad.ScenarioError, match="cannot|no such|not"):
        bioquad.Simulator(tmp_path / "missing.toml")
    pytest.importorskip("gymnasium")
    from bioquad.gym import QuadrotorEnv

    env = QuadrotorEnv(path, duration=0.1, rate=500)
    env.reset(seed=1)


# --- defect 8: campaign paths are not guessed from the suffix ---------------------------------------------
def test_a_campaign_path_without_toml_is_a_file_and_a_missing_one_is_file_not_found(tmp_path):
    pytest.importorskip("pandas")
    path = tmp_path / "small.campaign"
    path.write_text(CAMPAIGN)
    by_path = bioquad.run_campaign(path)
    by_str = bioquad.run_campaign(str(path))
    by_text = bioquad.run_campaign(CAMPAIGN)
    assert len(by_path) == 3
    assert by_path.equals(by_str) and by_path.drop(columns=[]).equals(by_text)
    with pytest.raises(FileNotFoundError):
        bioquad.run_campaign(tmp_path / "missing.campaign")
    with pytest.raises(FileNotFoundError):
        bioquad.run_campaign(str(tmp_path / "missing.toml"))


# --- defect 9: scenarios pickle; the env deep-copies ---------------------------------------------------------
def test_an_edited_scenario_pickles_and_flies_the_same():
    s = bioquad.load_scenario("disturbed")
    s["vehicle.mass_kg"] = 0.55
    s["initial_state.p_W"] = [0.1, 0, -8]
    back = pickle.loads(pickle.dumps(s))
    assert back.to_toml() == s.to_toml() and back.origin == s.origin and back.name == s.name
    assert back["vehicle.mass_kg"] == 0.55
    a, b = bioquad.simulate(s, duration=0.3), bioquad.simulate(back, duration=0.3)
    assert np.array_equal(a.data, b.data, equal_nan=True)
    errors = []
    for scenario in (s, back):  # a bad edit after the trip is refused as before it
        with pytest.raises(bioquad.ScenarioError) as e:
            scenario["vehicle.mass_kg"] = -1.0
        errors.append(str(e.value))
    assert errors[0] == errors[1] and "vehicle.mass_kg" in errors[0]
    assert copy.deepcopy(s).to_toml() == s.to_toml()


def test_a_copied_simulator_and_env_go_on_as_the_original():
    sim = bioquad.Simulator(bioquad.parse_scenario(SCENARIO))
    sim.reset(initial_offset_m=[0.1, 0, 0], seed=7)
    for k in range(30):
        sim.step([390.0 + k, 391.0, 389.0, 390.0])
    twin = copy.deepcopy(sim)
    assert twin.k == sim.k and np.array_equal(twin.state.pack(), sim.state.pack())
    assert np.array_equal(twin.measured.pack(), sim.measured.pack())
    for _ in range(10):
        sim.step([395.0, 385.0, 390.0, 390.0])
        twin.step([395.0, 385.0, 390.0, 390.0])
    assert np.array_equal(twin.state.pack(), sim.state.pack())
    pytest.importorskip("gymnasium")
    from bioquad.gym import QuadrotorEnv

    env = QuadrotorEnv(bioquad.parse_scenario(SCENARIO), duration=0.2, rate=500)
    env.reset(seed=4)
    for _ in range(5):
        env.step(env.action_space.sample())
    other = copy.deepcopy(env)
    action = np.array([0.1, -0.1, 0.05, 0.0], dtype=np.float32)
    assert np.array_equal(env.step(action)[0], other.step(action)[0])


# --- defect 3: the stubs type array-likes and arrays (mypy on a small typed example) ---------------------
TYPED_OK = """
import numpy as np
import numpy.typing as npt
import bioquad

sim = bioquad.Simulator("undisturbed")
sim.step(np.full(4, 390.0))
sim.step([390.0, 390.0, 390.0, 390.0])
sim.reset(initial_offset_m=np.zeros(3))
x = bioquad.PlantState(np.zeros(3), v_W=[0.0, 0.0, 0.0])
x.w_B = np.ones(3)
speeds, saturated = bioquad.mix(bioquad.preset("paper").vehicle, 1.0, np.zeros(3))
r = bioquad.simulate("undisturbed", duration=0.1, integrator="rk4", substeps=2)
column: npt.NDArray[np.float64] = r.x
group: npt.NDArray[np.float64] = r.p_W
"""
TYPED_BAD = """
import bioquad

r = bioquad.simulate("undisturbed")
a: str = r.x
b: str = r.p_W
"""


def test_the_stubs_type_array_likes_and_arrays(tmp_path):
    pytest.importorskip("mypy")
    stubs = Path(bioquad.__file__).parent
    assert (stubs / "_core.pyi").is_file()
    # The package assembled in a build tree is found through MYPYPATH; an installed one mypy finds by itself
    # (it refuses site-packages in MYPYPATH).
    env = dict(os.environ)
    if "site-packages" not in stubs.parts:
        env["MYPYPATH"] = str(stubs.parent)

    def mypy(code):
        f = tmp_path / "example.py"
        f.write_text(code)
        return subprocess.run([sys.executable, "-m", "mypy", "--no-error-summary", "--cache-dir",
                               str(tmp_path / "cache"), "--follow-imports=silent", str(f)],
                              capture_output=True, text=True, env=env, cwd=tmp_path)

    ok = mypy(TYPED_OK)
    assert ok.returncode == 0, ok.stdout + ok.stderr
    bad = mypy(TYPED_BAD)  # were r.x or r.p_W Any, mypy would accept both lines
    assert "example.py:5: error" in bad.stdout and "example.py:6: error" in bad.stdout, bad.stdout
    # run_campaign returns a DataFrame (typed as such for pandas-stubs users; pandas itself ships no types)
    assert "DataFrame" in str(bioquad.run_campaign.__annotations__["return"])


# --- simulate(integrator=, substeps=) is the CLI's --integrator/--substeps ----------------------------
def test_integrator_and_substeps_are_the_cli_flags(sim_exe, tmp_path):
    out = tmp_path / "rk4.csv"
    run_cli(sim_exe, "--scenario", "undisturbed", "--duration", "0.5", "--rate", "1000", "--integrator", "rk4",
            "--substeps", "3", "--out", out, "--quiet")
    names, cli = read_csv(out)
    r = bioquad.simulate("undisturbed", duration=0.5, rate=1000, integrator="rk4", substeps=3)
    assert names == r.columns
    for name in names:
        assert np.array_equal(cli[name], r[name], equal_nan=True), name
    assert not np.array_equal(r.x, bioquad.simulate("undisturbed", duration=0.5, rate=1000).x)
    with pytest.raises(bioquad.ScenarioError, match=r"integrator: unknown method 'euler' \(one of: "):
        bioquad.simulate("undisturbed", integrator="euler")
    with pytest.raises(bioquad.ScenarioError, match=r"substeps: 0 is not a whole number in \[1, 10000\]"):
        bioquad.simulate("undisturbed", integrator="rk4", substeps=0)


# --- results: groups, read-only arrays, dir, reprs ------------------------------------------------------------
def test_results_group_columns_are_read_only_and_listed():
    r = bioquad.simulate("disturbed", duration=0.2)
    assert r.p_W.shape == (len(r), 3)
    assert np.array_equal(r.p_W, np.column_stack([r.x, r.y, r.z]))
    assert np.array_equal(r.t_s, r.t) and np.array_equal(r.rotor_speed_radps[:, 3], r.w4)
    assert np.array_equal(r.tau_B, np.column_stack([r["tau_x"], r["tau_y"], r["tau_z"]]))
    for array in (r.x, r["x"], r.p_W, r.data):
        with pytest.raises(ValueError, match="read-only"):
            array[0] = 1.0
    names = dir(r)
    assert {"x", "theta", "w1_c", "p_W", "t_s", "euler", "metrics", "to_pandas"} <= set(names)
    for group, columns in bioquad.GROUPS.items():  # every group names columns that exist
        assert all(c in r.columns for c in columns), group
    with pytest.raises(AttributeError, match="no column or group 'nope'"):
        r.nope


def test_reprs_are_readable():
    assert repr(bioquad.PlantState([1, 2, 3], euler=[0, 0.5, 0])) == (
        "PlantState(p_W=[1, 2, 3], v_W=[0, 0, 0], euler=[0, 0.5, 0], w_B=[0, 0, 0])")
    assert repr(bioquad.ReferenceSample([0, 8, -8], psi=0.25)) == (
        "ReferenceSample(p_W=[0, 8, -8], v_W=[0, 0, 0], a_W=[0, 0, 0], psi=0.25)")
    assert repr(bioquad.Controller("bb-bsmc")) == "<bioquad.Controller 'bb-bsmc'>"
    r = bioquad.simulate("undisturbed", duration=0.1)
    assert repr(r) == "<bioquad.SimResult undisturbed / bb-bsmc: complete, 11 rows>"
    html = r._repr_html_()
    assert "<table>" in html and "rms_position_error_m" in html and "complete" in html


# --- bioquad.read_csv and bioquad.plot -------------------------------------------------------------------------
def test_read_csv_gives_the_cli_numbers_and_metadata(sim_exe, tmp_path):
    out = tmp_path / "run.csv"
    run_cli(sim_exe, "--scenario", "disturbed", "--duration", "0.3", "--out", out, "--quiet")
    back = bioquad.read_csv(out)
    flown = bioquad.simulate("disturbed", duration=0.3)
    assert back.columns == flown.columns
    assert np.array_equal(back.data, flown.data, equal_nan=True)
    assert back.metadata["scenario"] == "disturbed" and back.metadata["controller"] == "bb-bsmc"
    assert back.summary is None and back.status is None
    assert np.array_equal(back.p_W, flown.p_W)


def test_plot_draws_the_script_figures_from_results(tmp_path):
    pytest.importorskip("matplotlib")
    import matplotlib

    matplotlib.use("Agg")
    a = bioquad.simulate("disturbed", duration=0.3)
    b = bioquad.simulate("disturbed", controller="cb-bsmc", duration=0.3)
    figures = bioquad.plot([a, b], out=tmp_path / "figs")
    assert sorted(figures) == sorted(["trajectory", "commands", "thrust_torque", "disturbance", "attitude"])
    for name in figures:
        assert (tmp_path / "figs" / f"{name}.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # the thrust panel shows each result's thrust column, labelled by its controller
    lines = {line.get_label(): line for line in figures["thrust_torque"].axes[0].get_lines()}
    assert np.array_equal(lines["bb-bsmc"].get_ydata(), a.thrust)
    assert np.array_equal(lines["cb-bsmc"].get_ydata(), b.thrust)
    assert list(a.plot(only=["attitude"])) == ["attitude"]
    with pytest.raises(ValueError, match="unknown figure"):
        bioquad.plot(a, only=["nope"])


# --- run_campaign's progress bar (tqdm optional) ---------------------------------------------------------------
def test_run_campaign_shows_a_bar_with_tqdm_and_runs_without(tmp_path, capsys, monkeypatch):
    pytest.importorskip("pandas")
    pytest.importorskip("tqdm")
    path = tmp_path / "c.toml"
    path.write_text(CAMPAIGN)
    plain = bioquad.run_campaign(path, progress=False)
    assert capsys.readouterr().err == ""
    with_bar = bioquad.run_campaign(path, progress=True, shards=3)
    assert "campaign small" in capsys.readouterr().err
    assert with_bar.equals(plain)
    monkeypatch.setitem(sys.modules, "tqdm", None)  # as if tqdm were not installed
    monkeypatch.setitem(sys.modules, "tqdm.auto", None)
    assert bioquad.run_campaign(path, progress=True).equals(plain)
    assert capsys.readouterr().err == ""


# --- the Gymnasium env: rendering, one dtype, and a flyaway terminates ----------------------------------------
def test_gym_env_renders_and_uses_one_dtype():
    gym = pytest.importorskip("gymnasium")
    pytest.importorskip("matplotlib")
    import bioquad.gym  # noqa: F401

    assert set(bioquad.gym.QuadrotorEnv.metadata["render_modes"]) == {"rgb_array", "human"}
    assert bioquad.gym.QuadrotorEnv.metadata["render_fps"] > 0
    env = gym.make("bioquad/Quadrotor-v0", render_mode="rgb_array", duration=0.1, rate=200)
    obs, _ = env.reset(seed=2)
    assert obs.dtype == env.observation_space.dtype == env.action_space.dtype == np.float32
    first = env.render()
    for _ in range(10):
        obs, *_ = env.step(env.action_space.sample())
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3 and frame.shape == first.shape
    assert not np.array_equal(frame, first) and obs.dtype == np.float32
    with pytest.raises(ValueError, match="render_mode"):
        bioquad.gym.QuadrotorEnv(render_mode="video")
    env.close()


def test_gym_env_terminates_a_flyaway():
    gym = pytest.importorskip("gymnasium")
    import bioquad.gym  # noqa: F401

    env = gym.make("bioquad/Quadrotor-v0", duration=5.0, rate=200)
    env.reset(seed=0)
    steps = 0
    while True:
        _, reward, terminated, truncated, info = env.step(np.ones(4, dtype=np.float32))  # full throttle
        steps += 1
        if terminated or truncated:
            break
    assert terminated and not truncated, info
    assert info["fault_cause"] in ("altitude_limit", "tracking_error"), info
    assert steps < 5.0 * 200


# --- the built-in scenarios' default safety limits: a divergence is a fault ---------------------------------
def test_a_diverging_builtin_flight_is_a_fault():
    r = bioquad.simulate("disturbed", rate=1000)  # bb-bsmc at 1 kHz diverges (docs/results.md)
    assert r.status == "fault", r.summary
    assert r.t[-1] < 100.0
    ok = bioquad.simulate("disturbed", controller="bb-fbsmc", rate=1000)
    assert ok.status == "complete", ok.fault


# --- the RotorPy adapter: a copy of the caller's gains, and the period checked --------------------------
def test_rotorpy_controller_copies_the_params_and_checks_the_period():
    pytest.importorskip("rotorpy")
    from bioquad import rotorpy as brp

    vehicle = bioquad.preset("firmware").vehicle
    vehicle.mass_kg = 0.5
    params = brp.quad_params(vehicle, 1e-3)
    p = bioquad.preset("firmware").controller
    p.model.mass_kg = 0.18
    controller = brp.BioquadController(params, params=p)
    assert p.model.mass_kg == 0.18  # the caller's object is untouched
    assert controller.model.mass_kg == 0.5  # the controller's model is the vehicle's
    helix = bioquad.Helix()
    state = {"x": np.array([0.0, 0.0, -8.0]), "v": np.zeros(3), "q": np.array([0.0, 0.0, 0.0, 1.0]),
             "w": np.zeros(3)}

    def flat(t):
        ref = helix.sample(t)
        return {"x": ref.p_W, "x_dot": ref.v_W, "x_ddot": ref.a_W, "yaw": ref.psi}

    controller.update(0.0, state, flat(0.0))
    with pytest.raises(ValueError, match=r"RotorPy stepped 0\.01 s but dt is 0\.001 s"):
        controller.update(0.01, state, flat(0.01))  # RotorPy's default 100 Hz against dt = 1 ms
    taken = brp.BioquadController(params, dt=None)
    for k in range(3):
        taken.update(k * 0.01, state, flat(k * 0.01))
    assert taken.dt == pytest.approx(0.01, rel=1e-12)


def test_non_finite_metrics_read_back_as_floats():
    # GIVEN a summary as the simulator writes one with an infinite and a NaN metric (JSON has neither number,
    # so they are the strings "inf" and "nan") WHEN the package reads it THEN they are floats, the rest as is
    text = ('{"status": "fault", "fault": "inf", "t_end_s": "inf", "metrics": '
            '{"rms_position_error_m": "inf", "max_tilt_rad": "nan", "first_within_m_s": null, "n": 1.5}}')
    summary = bioquad._read_summary(text)
    m = summary["metrics"]
    assert m["rms_position_error_m"] == float("inf") and np.isnan(m["max_tilt_rad"])
    assert m["first_within_m_s"] is None and m["n"] == 1.5
    assert summary["t_end_s"] == float("inf")
    assert summary["fault"] == "inf"  # a text member stays text
