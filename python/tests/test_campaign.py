"""bioquad.run_campaign (docs/python.md, docs/campaign.md): the CLI's rows as a DataFrame, the same rows for
any executor and number of shards (a thread pool, a process pool, a dask LocalCluster with 2 workers),
Parquet, and the CLI's one-line errors as exceptions."""
import concurrent.futures
import os
import subprocess
from pathlib import Path

import pandas as pd
import pytest

import bioquad

SPEC = """schema_version = 1
name = "py"
scenario = "disturbed"
flights = {flights}
seed = 11
duration_s = 0.2
control_rate_hz = 500
controllers = ["bb-fbsmc", "cb-fbsmc"]
[[vary]]
key = "vehicle.mass_kg"
distribution = "uniform"
min = -0.2
max = 0.2
apply = "relative"
[[vary]]
key = "noise.rate_radps"
distribution = "log_uniform"
min = 1e-4
max = 1e-2
[pass]
max_position_error_m = {{ max = 8.000001 }}
"""


@pytest.fixture()
def spec(tmp_path):
    def make(flights):
        p = tmp_path / f"c{flights}.toml"
        p.write_text(SPEC.format(flights=flights))
        return p
    return make


def campaign_exe(sim_exe: Path) -> Path:
    return Path(os.environ.get("BIOQUAD_CAMPAIGN", sim_exe.parent / "bioquad_campaign"))


def test_rows_are_the_cli_rows(spec, sim_exe, tmp_path):
    path = spec(30)
    df = bioquad.run_campaign(path)
    assert len(df) == 60
    assert list(df.columns[:3]) == ["flight", "controller", "vehicle.mass_kg"]
    assert df.attrs["flights"] == 30 and len(df.attrs["fingerprint"]) == 16
    assert df["pass"].dtype == bool and 0 < df["pass"].sum() < 60
    exe = campaign_exe(sim_exe)
    subprocess.run([exe, path, "--out", tmp_path / "rows.csv", "--quiet"], check=True)
    subprocess.run([exe, "merge", "--out", tmp_path / "merged.csv", tmp_path / "rows.csv"], check=True)
    merged = (tmp_path / "merged.csv").read_text()
    # The shard's text is the CLI's rows file, byte for byte once sorted ...
    text = bioquad.campaign.shard_rows(path.read_text(), str(path), str(path.parent), 1, 1)
    rows = lambda t: sorted(l for l in t.splitlines() if not l.startswith("#"))
    assert rows(text) == rows(merged)
    # ... and the DataFrame is the merged file read back, every double exact.
    pd.testing.assert_frame_equal(bioquad.campaign._frame([merged], ["bb-fbsmc", "cb-fbsmc"]), df)
    assert df.loc[3, "vehicle.mass_kg"] == float(merged.splitlines()[7 + 3].split(",")[2])


def test_seed_columns_are_exact_integers(source_dir, tmp_path):
    # On a base scenario with turbulence and the estimator, each flight has its own wind, IMU and position
    # sensor seeds (docs/campaign.md, "Randomness"): integer columns, the rows file's digits exactly.
    base = (source_dir / "examples" / "scenarios" / "turbulence.toml").read_text()
    (tmp_path / "turbulence.toml").write_text(base.replace("rate_hz = 10000", "rate_hz = 500"))
    path = tmp_path / "t.toml"
    path.write_text('schema_version = 1\nscenario = "turbulence.toml"\nflights = 3\nseed = 2\nduration_s = 0.1\n'
                    'control_rate_hz = 500\ncontrollers = ["bb-fbsmc"]\n')
    df = bioquad.run_campaign(path)
    text = bioquad.campaign.shard_rows(path.read_text(), str(path), str(path.parent), 1, 1)
    lines = [l for l in text.splitlines() if not l.startswith("#")]
    header = lines[0].split(",")
    seeds = ["noise_seed", "wind_seed", "imu_seed", "position_sensor_seed"]
    assert header[header.index("noise_seed"):header.index("noise_seed") + 5] == seeds + ["status"]
    for name in seeds:
        assert df[name].dtype == "uint64", name
        assert [int(x) for x in df[name]] == [int(l.split(",")[header.index(name)]) for l in lines[1:]], name
    assert df["wind_seed"].nunique() == 3


def test_same_rows_for_any_executor_and_shards(spec):
    path = spec(40)
    local = bioquad.run_campaign(path)
    pd.testing.assert_frame_equal(bioquad.run_campaign(path, shards=7, threads=2), local)
    with concurrent.futures.ThreadPoolExecutor(2) as pool:
        pd.testing.assert_frame_equal(bioquad.run_campaign(path, executor=pool, shards=5), local)
    with concurrent.futures.ProcessPoolExecutor(2) as pool:
        pd.testing.assert_frame_equal(bioquad.run_campaign(path, executor=pool), local)


def test_dask_local_cluster_gives_the_rows_of_the_local_run(spec):
    distributed = pytest.importorskip("dask.distributed")
    path = spec(200)  # >= 200 flights, 400 rows
    local = bioquad.run_campaign(path)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            remote = bioquad.run_campaign(path, executor=client)
    assert len(remote) == 400
    pd.testing.assert_frame_equal(remote, local)


def test_parquet(spec, tmp_path):
    pytest.importorskip("pyarrow")
    out = tmp_path / "runs.parquet"
    df = bioquad.run_campaign(spec(10), parquet=out)
    back = pd.read_parquet(out)
    pd.testing.assert_frame_equal(back, df, check_categorical=False)
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]


def test_errors_are_the_cli_messages(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(SPEC.format(flights=3).replace('key = "vehicle.mass_kg"', 'key = "vehicle.mass"'))
    with pytest.raises(bioquad.ScenarioError, match=r'bad.toml:10:7: vary\[0\].key: "vehicle.mass" is not a numeric'):
        bioquad.run_campaign(bad)
    with pytest.raises(FileNotFoundError):  # an OSError as open() raises it (issue 25: not a ScenarioError)
        bioquad.run_campaign(tmp_path / "none.toml")
    text = SPEC.format(flights=3).replace("flights = 3", "flights = 0")
    with pytest.raises(bioquad.ScenarioError, match=r"<string>:4:11: flights: must be in \[1, 2\^40\]"):
        bioquad.run_campaign(text)


@pytest.mark.parametrize("kwargs, error, match", [
    ({"shards": 0}, ValueError, r"shards: must be a whole number >= 1 or None \(got 0\)"),
    ({"shards": -2}, ValueError, r"shards: must be a whole number >= 1 or None \(got -2\)"),
    ({"shards": 2.5}, ValueError, r"shards: must be a whole number >= 1 or None \(got 2.5\)"),
    ({"shards": True}, ValueError, r"shards: .*\(got True\)"),
    ({"threads": 0}, ValueError, r"threads: must be a whole number >= 1 \(got 0\)"),
    ({"threads": "2"}, ValueError, r"threads: must be a whole number >= 1 \(got '2'\)"),
])
def test_bad_arguments_are_refused_before_any_flight(spec, kwargs, error, match):
    with pytest.raises(error, match=match):
        bioquad.run_campaign(spec(3), **kwargs)


def test_a_parquet_target_that_cannot_be_written_is_refused_before_any_flight(spec, tmp_path, monkeypatch):
    pytest.importorskip("pyarrow")
    flown = []
    real = bioquad.campaign.shard_rows
    monkeypatch.setattr(bioquad.campaign, "shard_rows", lambda *a, **k: flown.append(a) or real(*a, **k))
    with pytest.raises(FileNotFoundError, match=r"parquet: directory '.*missing' does not exist"):
        bioquad.run_campaign(spec(3), parquet=tmp_path / "missing" / "runs.parquet")
    with pytest.raises(IsADirectoryError, match=r"parquet: '.*' is a directory"):
        bioquad.run_campaign(spec(3), parquet=tmp_path)
    assert flown == []  # nothing flew
    bioquad.run_campaign(spec(3), parquet=tmp_path / "runs.parquet")  # the same call with a good target flies
    assert len(flown) == 1


def test_numpy_integers_are_whole_numbers(spec):
    np = pytest.importorskip("numpy")
    df = bioquad.run_campaign(spec(3), shards=np.int64(2), threads=np.int32(1))
    pd.testing.assert_frame_equal(df, bioquad.run_campaign(spec(3)))


def test_the_batched_engine_flies_the_scalar_engines_rows(spec):
    # docs/campaign.md, "Engines": the same rows for any shards and threads, each equal to the scalar
    # engine's to docs/batch.md's bound (1e-9 relative), with the engine column; a bad engine is refused
    path = spec(10)
    scalar = bioquad.run_campaign(path)
    batch = bioquad.run_campaign(path, engine="batch")
    pd.testing.assert_frame_equal(bioquad.run_campaign(path, engine="batch", shards=3, threads=2), batch)
    assert list(batch.pop("engine")) == ["batch"] * len(scalar)
    pd.testing.assert_frame_equal(batch, scalar, check_exact=False, rtol=1e-9, atol=0)
    with pytest.raises(ValueError, match="engine: must be 'scalar' or 'batch'"):
        bioquad.run_campaign(path, engine="gpu")
    adams = path.with_name("adams.toml")  # CVODE's Adams method: the single-drone simulator's only
    adams.write_text(path.read_text().replace("control_rate_hz = 500\n", 'control_rate_hz = 500\nintegrator = "adams"\n'))
    with pytest.raises(ValueError, match="flies no flight of this campaign"):
        bioquad.run_campaign(adams, engine="batch")
