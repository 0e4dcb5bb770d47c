"""Campaigns from Python: the flights of ``bioquad_campaign`` (docs/campaign.md) as a pandas DataFrame, with
the shards run as tasks of any ``concurrent.futures.Executor`` or of a ``dask.distributed.Client``.

Every shard is flown by the C++ campaign runner that the CLI uses (``bioquad._core._campaign_shard``, the GIL
released), so the rows are the CLI's rows byte for byte, and flight i depends only on (master seed, i):
the DataFrame is the same whatever the executor and the number of shards.
"""

from __future__ import annotations

import io
import operator
import os
from pathlib import Path
from typing import TYPE_CHECKING, Any, List, Optional, Tuple, Union

from . import _core

if TYPE_CHECKING:
    import pandas as pd

SpecLike = Union[str, "os.PathLike[str]"]

#: The rows file's seed columns: integers up to 2^63 - 1, kept exact (a float64 holds only 53 bits).
#: noise_seed is in every rows file; the others when the campaign derives that seed (docs/campaign.md).
SEED_COLUMNS = ("noise_seed", "wind_seed", "imu_seed", "position_sensor_seed")


def _source(spec: SpecLike) -> Tuple[str, str, str]:
    """(text, origin, directory) of a campaign. A path object (pathlib.Path, os.PathLike) is a file, and so
    is a str of one line, whatever its suffix; a str of several lines is the TOML text itself (a campaign
    has several keys: one line is never a campaign). A file that cannot be read raises its OSError
    (FileNotFoundError, IsADirectoryError, PermissionError) as open() does."""
    if isinstance(spec, str) and "\n" in spec:
        return spec, "<string>", ""
    if not isinstance(spec, (str, os.PathLike)):
        raise TypeError(f"spec: expected a path or the TOML text, got {type(spec).__name__}")
    text = os.fspath(spec)
    path = Path(text)
    try:
        data = path.read_text(encoding="ascii")
    except UnicodeDecodeError as e:
        raise _core.ScenarioError(f"{text}: not an ASCII file ({e.reason} at byte {e.start})") from None
    return data, text, str(path.parent) if str(path.parent) != "." else ""


def shard_rows(text: str, origin: str, directory: str, k: int, m: int, threads: int = 1,
               engine: str = "scalar") -> str:
    """Shard k of m (1-based) of a campaign: the text of its rows file, as ``bioquad_campaign --shard k/m
    --engine ENGINE`` writes it. A module-level function so that executors (processes, dask workers) can
    pickle it."""
    return _core._campaign_shard(text, origin, directory, k, m, threads, engine)


def _progress_bar(progress: Optional[bool], total: int, name: str):
    """A tqdm bar over the shards, or None: ``progress`` None shows one when tqdm is installed and stderr
    is a terminal, True whenever tqdm is installed, False never. tqdm is optional: without it, no bar."""
    if progress is False:
        return None
    try:
        from tqdm.auto import tqdm
    except ImportError:
        return None
    return tqdm(total=total, desc=f"campaign {name}", unit="shard", disable=None if progress is None else False)


def _gather(executor: Any, futures: List[Any]) -> List[str]:
    gather = getattr(executor, "gather", None)  # dask.distributed.Client
    if callable(gather):
        return list(gather(futures))
    return [f.result() for f in futures]  # concurrent.futures


def _frame(texts: List[str], controllers: List[str]):
    import numpy as np
    import pandas as pd

    lines: List[str] = []
    header: Optional[str] = None
    for text in texts:
        for line in text.splitlines():
            if line.startswith("#"):
                continue
            if header is None:
                header = line
            elif line == header:
                continue
            else:
                lines.append(line)
    body = "\n".join([header or ""] + lines) + "\n"
    raw = pd.read_csv(io.StringIO(body), dtype=str, keep_default_na=False)
    # Every number is converted by Python's float(): the shortest round-trip text of the rows reads back
    # to the exact double the CLI wrote.
    df = pd.DataFrame(index=raw.index)
    for name in raw.columns:
        col = raw[name].tolist()
        if name in ("controller", "status", "fault_cause", "engine", "reason"):
            df[name] = col
        elif name == "pass":
            df[name] = np.array([x == "true" for x in col], dtype=bool)
        elif name in ("flight", "samples"):
            df[name] = np.array([int(x) for x in col], dtype=np.int64)
        elif name in SEED_COLUMNS:
            df[name] = np.array([int(x) for x in col], dtype=np.uint64)
        else:
            df[name] = np.array([float(x) if x else np.nan for x in col], dtype=np.float64)
    df["controller"] = pd.Categorical(df["controller"], categories=controllers, ordered=True)
    return df.sort_values(["flight", "controller"], kind="stable").reset_index(drop=True)


def run_campaign(spec: SpecLike, executor: Any = None, shards: Optional[int] = None, threads: int = 1,
                 parquet: Optional[SpecLike] = None, progress: Optional[bool] = None,
                 engine: str = "scalar") -> "pd.DataFrame":
    """Fly a campaign (docs/campaign.md) and return one row per (flight, controller) as a pandas DataFrame.

    ``spec``: a campaign file (a ``pathlib.Path`` or a one-line str, any suffix; a base scenario file it
    names is found relative to it, so dask workers on other machines need the same paths) or the TOML text
    (a str of several lines); a missing file raises FileNotFoundError. ``executor``: None (fly here, in
    ``threads`` threads), any ``concurrent.futures.Executor`` or a ``dask.distributed.Client``; the campaign is
    split into ``shards`` shards (default: 1 without an executor, else 4 per worker thread reported by the
    executor, at most the number of flights), each one task flown with ``threads`` threads. The columns are
    the rows file's (flight, controller, every sampled element, noise_seed, status, pass, fault_cause,
    fault_t_s, t_end_s, samples, every summary metric, reason; after noise_seed, wind_seed, imu_seed and
    position_sensor_seed when the campaign derives them), sorted by flight and controller (the
    campaign's order), as ``bioquad_campaign merge`` sorts them; ``df.attrs`` holds the campaign's name,
    fingerprint and number of flights. ``parquet``: also write the DataFrame there (pyarrow), replacing the
    file only once it is complete. ``progress``: a tqdm bar of the shards done (None: when tqdm is installed
    and stderr is a terminal; without an executor and without ``shards``, the campaign is then cut into up to
    100 shards so that the bar moves; the rows are the same for any number of shards). ``engine``: "scalar"
    or "batch", as ``bioquad_campaign --engine`` (docs/campaign.md, "Engines"; "batch" adds the ``engine``
    column). A campaign that is not valid raises ScenarioError with the CLI's one-line message.
    """
    # Arguments are checked before anything flies: a campaign can take hours, and a bad argument found
    # afterwards would throw its rows away.
    def whole(x):  # an int or anything that is one (numpy integers), not a bool: else None
        if isinstance(x, bool):
            return None
        try:
            return operator.index(x)
        except TypeError:
            return None

    if shards is not None:
        if whole(shards) is None or whole(shards) < 1:
            raise ValueError(f"shards: must be a whole number >= 1 or None (got {shards!r})")
        shards = whole(shards)
    if whole(threads) is None or whole(threads) < 1:
        raise ValueError(f"threads: must be a whole number >= 1 (got {threads!r})")
    threads = whole(threads)
    if engine not in ("scalar", "batch"):
        raise ValueError(f"engine: must be 'scalar' or 'batch' (got {engine!r})")
    target = None
    if parquet is not None:
        target = Path(os.fspath(parquet))
        parent = target.parent if str(target.parent) else Path(".")
        if not parent.is_dir():
            raise FileNotFoundError(f"parquet: directory '{parent}' does not exist")
        if target.is_dir():
            raise IsADirectoryError(f"parquet: '{target}' is a directory")
        if not os.access(parent, os.W_OK):
            raise PermissionError(f"parquet: directory '{parent}' is not writable")
        import pyarrow  # noqa: F401  (ImportError now, not after the flights)
    text, origin, directory = _source(spec)
    info = _core._campaign_info(text, origin, directory)
    flights = int(info["flights"])
    bar = _progress_bar(progress, 0, info["name"])
    if shards is None:
        if executor is None:
            shards = 1 if bar is None or bar.disable else 100
        else:
            workers = getattr(executor, "_max_workers", None)
            if workers is None and callable(getattr(executor, "nthreads", None)):
                workers = sum(executor.nthreads().values())
            shards = 4 * int(workers or 1)
    shards = max(1, min(int(shards), flights))
    if bar is not None:
        bar.reset(total=shards)
    try:
        if executor is None:
            texts = []
            for k in range(1, shards + 1):
                texts.append(shard_rows(text, origin, directory, k, shards, threads, engine))
                if bar is not None:
                    bar.update(1)
        else:
            futures = [executor.submit(shard_rows, text, origin, directory, k, shards, threads, engine)
                       for k in range(1, shards + 1)]
            if bar is not None:
                for f in futures:
                    f.add_done_callback(lambda _: bar.update(1))
            texts = _gather(executor, futures)
    finally:
        if bar is not None:
            bar.close()
    for t in texts:
        if f"# fingerprint={info['fingerprint']}\n" not in t:
            raise RuntimeError("a shard came back from another campaign (a worker with another bioquad?)")
    df = _frame(texts, list(info["controllers"]))
    expected = flights * len(info["controllers"])
    if len(df) != expected or df.duplicated(["flight", "controller"]).any():
        raise RuntimeError(f"the shards returned {len(df)} rows, not the campaign's {expected}")
    df.attrs.update(campaign=info["name"], fingerprint=info["fingerprint"], flights=flights)
    if target is not None:
        temp = target.with_name(f".{target.name}.{os.getpid()}.tmp")
        try:
            df.to_parquet(temp, engine="pyarrow", index=False)
            os.replace(temp, target)
        finally:
            if temp.exists():
                temp.unlink()
    return df
