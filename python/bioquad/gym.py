"""A Gymnasium environment on :class:`bioquad.Simulator`: bioquad's plant, integrator, disturbances, sensor
noise and faults, driven one control period at a time by a policy (``pip install gymnasium``).

Spaces (all SI, frames as in bioquad: W z up, B x forward y left z up):

* **action** ``Box(-1, 1, (4,), float32)``: the four rotor speed commands, rotors 1 rear-left, 2 rear-right,
  3 front-right, 4 front-left, mapped affinely onto the vehicle's ``[rotor_speed_min_radps,
  rotor_speed_max_radps]`` (-1: the minimum, +1: the maximum); held for one control period.
* **observation** ``Box(-inf, inf, (12,), float32)`` (one dtype for both spaces, Gymnasium's default): what the controller would measure (the state plus
  the scenario's sensor noise), relative to the reference: ``p_W - p_d`` [m], ``v_W - v_d`` [m/s],
  ``euler`` (phi, theta, psi) [rad], ``w_B`` [rad/s].
* **reward**: ``-|p_W - p_d|`` [m] at the sample reached (the true position's tracking error), minus
  ``fault_penalty`` when the step ends in a fault.
* **terminated**: the simulator stopped on a fault (a safety limit of the scenario, the Euler singularity,
  a non-finite state, the integrator); ``info["fault"]`` holds the one-line reason. The built-in scenarios
  carry default safety limits (docs/scenarios.md), so a flyaway ends the episode: full throttle is
  terminated 20 m from the reference, not merely truncated; a scenario file without ``[limits]`` has none.
* **truncated**: the scenario's duration was reached.
* **render**: ``render_mode="rgb_array"`` returns an RGB image (top view and altitude of the flight so far,
  with the reference); ``"human"`` draws the same in a matplotlib window at every step.
* **reset(seed)**: the flight restarts from the scenario's initial state, offset by a uniform draw of
  ``initial_offset_m`` per axis from the environment's generator, and with the sensor noise (if the
  scenario has any) reseeded from it; the same seed gives the same episode.
"""

from __future__ import annotations

from typing import Any, Dict, List, Optional

import numpy as np

try:
    import gymnasium as gymnasium_module
    from gymnasium import spaces
    from gymnasium.vector import AutoresetMode, VectorEnv
    from gymnasium.vector.utils import batch_space
except ImportError as error:  # pragma: no cover - exercised only without gymnasium
    raise ImportError("bioquad.gym needs gymnasium: pip install gymnasium") from error

import bioquad


class QuadrotorEnv(gymnasium_module.Env):
    """Fly a bioquad scenario with rotor speed commands (see the module docstring for the spaces).

    ``scenario``: a built-in name, a ``.toml`` path or a :class:`bioquad.Scenario`; ``duration`` and ``rate``
    override it (the control period is ``1 / rate``); ``initial_offset_m``: half-width of the uniform
    initial position offset drawn at each reset; ``fault_penalty``: subtracted from the reward of a step
    that ends in a fault.
    """

    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 30}

    def __init__(self, scenario="undisturbed", duration: Optional[float] = 5.0, rate: Optional[float] = 500.0,
                 initial_offset_m: float = 0.5, fault_penalty: float = 100.0, render_mode: Optional[str] = None):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode: {render_mode!r} is not one of {self.metadata['render_modes']} or None")
        self.render_mode = render_mode
        self._scenario = bioquad._as_scenario(scenario)
        self._duration, self._rate = duration, rate
        self._trail: List[np.ndarray] = []
        self._figure = None
        self.initial_offset_m = float(initial_offset_m)
        self.fault_penalty = float(fault_penalty)
        self.sim = bioquad.Simulator(self._scenario, duration=duration, rate=rate)
        vehicle = self._scenario.vehicle
        self._w_min, self._w_max = vehicle.rotor_speed_min_radps, vehicle.rotor_speed_max_radps
        self.action_space = spaces.Box(-1.0, 1.0, shape=(4,), dtype=np.float32)
        self.observation_space = spaces.Box(-np.inf, np.inf, shape=(12,), dtype=np.float32)

    def rotor_speeds(self, action) -> np.ndarray:
        """The rotor speeds [rad/s] an action commands."""
        a = np.clip(np.asarray(action, dtype=np.float64), -1.0, 1.0)
        return self._w_min + (a + 1.0) * 0.5 * (self._w_max - self._w_min)

    def action_for(self, rotor_speed_radps) -> np.ndarray:
        """The action that commands the given rotor speeds [rad/s]."""
        w = np.asarray(rotor_speed_radps, dtype=np.float64)
        return (2.0 * (w - self._w_min) / (self._w_max - self._w_min) - 1.0).astype(np.float32)

    def _observation(self) -> np.ndarray:
        m, ref = self.sim.measured, self.sim.reference
        return np.concatenate([m.p_W - ref.p_W, m.v_W - ref.v_W, m.euler, m.w_B]).astype(np.float32)

    def _info(self) -> Dict[str, Any]:
        return {"t": self.sim.t_s, "status": self.sim.status, "fault": self.sim.fault,
                "fault_cause": self.sim.fault_cause, "state": self.sim.state.pack()}

    def reset(self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None):
        super().reset(seed=seed)
        offset = self.np_random.uniform(-self.initial_offset_m, self.initial_offset_m, size=3)
        noise_seed = int(self.np_random.integers(0, 2**63 - 1)) if self.sim.has_noise else None
        self.sim.reset(initial_offset_m=offset, seed=noise_seed)
        self._trail = [self._positions()]
        if self.render_mode == "human":
            self.render()
        return self._observation(), self._info()

    def _positions(self) -> np.ndarray:
        return np.concatenate([[self.sim.t_s], self.sim.state.p_W, self.sim.reference.p_W])

    def _draw(self, figure) -> None:
        trail = np.array(self._trail)
        figure.clf()
        top, side = figure.subplots(1, 2)
        top.plot(trail[:, 4], trail[:, 5], "k--", lw=1, label="reference")
        top.plot(trail[:, 1], trail[:, 2], "C0", lw=1.5, label="vehicle")
        top.plot(trail[-1:, 1], trail[-1:, 2], "C0o")
        top.set(xlabel="x [m]", ylabel="y [m]", title=f"t = {self.sim.t_s:.2f} s ({self.sim.status})")
        top.set_aspect("equal", adjustable="datalim")
        top.legend(fontsize="small")
        side.plot(trail[:, 0], trail[:, 6], "k--", lw=1)
        side.plot(trail[:, 0], trail[:, 3], "C0", lw=1.5)
        side.set(xlabel="t [s]", ylabel="z [m]")

    def render(self):
        """``rgb_array``: the frame as an (H, W, 3) uint8 array; ``human``: draws it in a window; None else."""
        if self.render_mode == "rgb_array":
            from matplotlib.backends.backend_agg import FigureCanvasAgg
            from matplotlib.figure import Figure

            if self._figure is None:
                self._figure = Figure(figsize=(6.4, 3.2), dpi=100, layout="constrained")
                FigureCanvasAgg(self._figure)
            self._draw(self._figure)
            self._figure.canvas.draw()
            return np.asarray(self._figure.canvas.buffer_rgba())[..., :3].copy()
        if self.render_mode == "human":
            import matplotlib.pyplot as plt

            if self._figure is None:
                plt.ion()
                self._figure = plt.figure(figsize=(6.4, 3.2), layout="constrained")
            self._draw(self._figure)
            self._figure.canvas.draw_idle()
            plt.pause(1.0 / self.metadata["render_fps"])
        return None

    def close(self):
        if self._figure is not None and self.render_mode == "human":
            import matplotlib.pyplot as plt

            plt.close(self._figure)
        self._figure = None

    def step(self, action):
        self.sim.step(self.rotor_speeds(action))
        ref, x = self.sim.reference, self.sim.state
        reward = -float(np.linalg.norm(x.p_W - ref.p_W))
        terminated = self.sim.status == "fault"
        if terminated:
            reward -= self.fault_penalty
        truncated = self.sim.status == "complete"
        observation = self._observation()
        if not np.all(np.isfinite(observation)):
            observation = np.nan_to_num(observation, nan=0.0, posinf=1e6, neginf=-1e6)
        self._trail.append(self._positions())
        if self.render_mode == "human":
            self.render()
        return observation, reward, terminated, truncated, self._info()


class QuadrotorVectorEnv(VectorEnv):
    """``num_envs`` drones of one scenario stepped by one C++ call (the batched engine, docs/batch.md).

    The spaces are :class:`QuadrotorEnv`'s, batched: observations ``(num_envs, 12)`` float32 (``p_W - p_d``,
    ``v_W - v_d``, ``euler``, ``w_B``: the true state; the scenario's sensor noise is not applied), actions
    ``(num_envs, 4)`` in ``[-1, 1]``:

    * ``action="rotor_speeds"``: the four rotor speeds, as :class:`QuadrotorEnv`'s;
    * ``action="thrust_rates"``: collective thrust ``(a_0 + 1) / 2`` of the model's maximum, then the body
      rates ``a_1..3 * max_rate_radps`` [rad/s], tracked by the scenario's firmware-rate sliding mode (fbsmc).

    Reward ``-|p_W - p_d| - 0.1 |w_B|`` per step; terminated when a drone leaves the scenario's safety
    limits (altitude, tilt, tracking error) or its state is not finite; truncated at ``duration``. Autoreset
    is Gymnasium 1.x's next-step mode: the step after a drone's episode ended resets it (its action is
    ignored, its reward is 0). ``reset(seed=s)`` seeds drone i with ``s + i`` (a list: one seed each); the
    seed draws the start, uniform within ``initial_offset_m`` of the scenario's per axis. The plant is
    integrated by RK4 at the scenario's substeps, one control period ``1 / rate`` per step.

    The arrays returned by ``reset`` and ``step`` are read-only views of the engine's buffers, rewritten by
    the next call (no copy per step); copy them to keep them, or pass ``copy=True`` (fresh arrays at every
    call, as ``gymnasium.vector.SyncVectorEnv``'s default). ``threads`` is accepted for the engine's
    worker threads; the environment steps its drones on the calling thread today.
    """

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(self, num_envs: int = 1024, scenario="undisturbed", action: str = "rotor_speeds",
                 duration: Optional[float] = 5.0, rate: Optional[float] = 500.0, initial_offset_m: float = 0.5,
                 max_rate_radps: float = 10.0, threads: int = 1, copy: bool = False):
        super().__init__()
        self.copy = bool(copy)
        if int(num_envs) < 1:
            raise ValueError(f"num_envs: must be >= 1 (got {num_envs})")
        self.num_envs = int(num_envs)
        self._scenario = bioquad._as_scenario(scenario)
        self._core = bioquad._core._BatchEnv(self._scenario, self.num_envs, action, duration, rate,
                                             float(initial_offset_m), float(max_rate_radps), int(threads))
        self.action_kind = action
        self.single_action_space = spaces.Box(-1.0, 1.0, shape=(4,), dtype=np.float32)
        self.single_observation_space = spaces.Box(-np.inf, np.inf, shape=(12,), dtype=np.float32)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self._obs, self._reward, self._terminated, self._truncated, self._t = self._core._views()

    def reset(self, *, seed=None, options: Optional[Dict[str, Any]] = None):
        """Resets every drone, or those of ``options["reset_mask"]`` (a bool array)."""
        super().reset(seed=seed if isinstance(seed, (int, np.integer)) else None)
        n = self.num_envs
        if seed is None:
            seeds = self.np_random.integers(0, 2**63 - 1, size=n, dtype=np.uint64)
        elif isinstance(seed, (int, np.integer)):
            seeds = (np.uint64(int(seed)) + np.arange(n, dtype=np.uint64)).astype(np.uint64)
        else:
            seeds = np.asarray([0 if s is None else int(s) for s in seed], dtype=np.uint64)
            if seeds.shape != (n,):
                raise ValueError(f"seed: expected {n} seeds, got {len(seeds)}")
        mask = None
        if options is not None and "reset_mask" in options:
            mask = np.ascontiguousarray(options["reset_mask"], dtype=np.uint8)
        self._core.reset(mask, np.ascontiguousarray(seeds, dtype=np.uint64))
        return (self._obs.copy() if self.copy else self._obs), {}

    def step(self, actions):
        self._core.step(np.ascontiguousarray(actions, dtype=np.float32))
        if self.copy:
            return self._obs.copy(), self._reward.copy(), self._terminated.copy(), self._truncated.copy(), {}
        return self._obs, self._reward, self._terminated, self._truncated, {}

    @property
    def times(self) -> np.ndarray:
        """Each drone's time in its episode [s] (a view)."""
        return self._t


gymnasium_module.register(id="bioquad/Quadrotor-v0", entry_point="bioquad.gym:QuadrotorEnv",
                          vector_entry_point="bioquad.gym:QuadrotorVectorEnv")
