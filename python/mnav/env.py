"""Multi-agent environments on the C++ simulation (docs/python.md).

``ParallelEnv`` is a PettingZoo ``ParallelEnv`` with Gymnasium spaces (it
passes PettingZoo's own ``parallel_api_test`` and ``parallel_seed_test``, and
``api_test`` through ``parallel_to_aec``); ``BatchEnv`` runs many
scenes side by side with one array per field for all their robots. Both
run on ``mnav._mnav.Environment``: the scene, the observation exactly as the
learned policies see it, and the paper's reward, all in C++.
"""

from __future__ import annotations

import math
import os
from typing import Any, Dict, List, Optional, Tuple, Union

import numpy as np
import numpy.typing as npt
from gymnasium import spaces as _spaces
from pettingzoo.utils.env import ParallelEnv as _PettingZooParallelEnv

from . import _mnav

_STATUS_NAMES = {int(v): k.lower() for k, v in _mnav.AgentStatus.__members__.items()}
_ACTIVE = int(_mnav.AgentStatus.ACTIVE)
_ARRIVED = int(_mnav.AgentStatus.ARRIVED)
_COLLIDED = int(_mnav.AgentStatus.COLLIDED)
_STUCK = int(_mnav.AgentStatus.STUCK)

#: Where a scene comes from when it is not a generated family: a scenario
#: file's path or an mnav.Scenario.
ScenarioSource = Union[str, "os.PathLike[str]", _mnav.Scenario]
#: One robot's observation: {"scan", "goal", "velocity"[, "map"]} arrays.
Observation = Dict[str, np.ndarray]


def _scenario_source(family, agents, scenario):
    """How episodes get their scenario: ('family', name, agents) or ('fixed', Scenario)."""
    if (family is None) == (scenario is None):
        raise ValueError("give exactly one of family= (a generated family) and scenario= (a file or a Scenario)")
    if family is not None:
        if not isinstance(family, str):
            raise ValueError("family: expected a family name (mnav.scenario_families(), mnav.training_families())")
        if agents is None:
            counts = _mnav.paper_agent_counts(family)
            agents = counts[0]
        if isinstance(agents, bool) or not isinstance(agents, (int, np.integer)) or not 1 <= agents <= 100000:
            raise ValueError("agents: expected an integer in 1..100000")
        return ("family", family, int(agents))
    if agents is not None:
        raise ValueError("agents: only with family= (a scenario file fixes its robots)")
    if isinstance(scenario, (str, os.PathLike)):
        scenario = _mnav.load_scenario(os.fspath(scenario))
    if not isinstance(scenario, _mnav.Scenario):
        raise ValueError("scenario: expected a path or an mnav.Scenario")
    scenario.validate()
    return ("fixed", scenario)


def _make_scenario(source, seed):
    seed %= 2 ** 64  # episode seeds continue past 2^64 - 1 by wrapping
    if source[0] == "family":
        return _mnav.generate_scenario(source[1], source[2], seed)
    sc = source[1]
    # A copy with this episode's seed (policies' and noise streams).
    out = _mnav.parse_scenario(sc.to_yaml(), sc.source or "<scenario>")
    out.seed = seed
    return out


def _check_seed(seed, what="seed"):
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0 or seed >= 2 ** 64:
        raise ValueError(f"{what}: expected an integer in [0, 2^64)")
    return int(seed)


def _check_render(render_mode: Optional[str], render_size: Any) -> Tuple[Optional[str], Tuple[int, int]]:
    """(render_mode, (width, height)), checked: ValueError naming the argument."""
    if render_mode not in (None, "rgb_array"):
        raise ValueError(f"render_mode: {render_mode!r} is not one of None, 'rgb_array'")
    try:
        size = tuple(int(x) for x in render_size)
    except (TypeError, ValueError):
        size = ()
    if len(size) != 2 or not all(16 <= x <= 8192 for x in size):
        raise ValueError(f"render_size: expected (width, height) in 16..8192 pixels, got {render_size!r}")
    return render_mode, (size[0], size[1])


def _agent_spaces(env, params):
    """(observation space, action space) of one robot with these AgentParams."""
    f, b = env.frames, env.beams
    obs = {
        "scan": _spaces.Box(0.0, 1.0, (f, b), np.float32),
        "goal": _spaces.Box(np.array([0.0, -math.pi], np.float32), np.array([np.inf, math.pi], np.float32),
                            (2,), np.float32),
    }
    if params.kinematics == _mnav.Kinematics.DIFFERENTIAL:
        lo = np.array([0.0, -params.max_angular], np.float32)
        hi = np.array([params.max_speed, params.max_angular], np.float32)
        act = _spaces.Box(lo, hi, (2,), np.float32)
        obs["velocity"] = _spaces.Box(lo, hi, (2,), np.float32)
    else:
        # Holonomic: commands (vx, vy); the observation still reads (v, w),
        # the speed along the heading and the heading's turn rate (unbounded).
        lo = np.array([-params.max_speed, -params.max_speed], np.float32)
        act = _spaces.Box(lo, -lo, (2,), np.float32)
        obs["velocity"] = _spaces.Box(np.array([-params.max_speed, -np.inf], np.float32),
                                      np.array([params.max_speed, np.inf], np.float32), (2,), np.float32)
    if env.map_cells:
        c, n = env.map_channels, env.map_cells
        obs["map"] = _spaces.Box(-1.0, 4.0, (c, n, n), np.float32)
    return _spaces.Dict(obs), act


class _Buffers:
    """Fresh per-step observation arrays for n robots (one copy from C++)."""

    def __init__(self, env, n):
        self.scan = np.empty((n, env.frames, env.beams), np.float32)
        self.goal = np.empty((n, 2), np.float32)
        self.velocity = np.empty((n, 2), np.float32)
        self.map = (np.empty((n, env.map_channels, env.map_cells, env.map_cells), np.float32)
                    if env.map_cells else None)

    def fields(self):
        d = {"scan": self.scan, "goal": self.goal, "velocity": self.velocity}
        if self.map is not None:
            d["map"] = self.map
        return d


class ParallelEnv(_PettingZooParallelEnv):
    """PettingZoo parallel environment over one mnav scene.

    Robots are named ``robot_0`` .. ``robot_{n-1}`` (``possible_agents``);
    a robot leaves ``agents`` in the step it arrives or collides
    (``terminations``) or when the scene's time limit passes
    (``truncations``). Observations are dicts ``scan`` (frames x beams,
    range / max range, oldest frame first), ``goal`` (distance m, bearing
    rad), ``velocity`` (v m/s, w rad/s) and, with
    ``observation="deepmnavigate"``, ``map`` (channels x cells x cells).
    Actions are (v, w) in the robot's limits (commands outside are clipped
    by the integrator; a non-finite one is a ValueError). The reward is the
    paper's (``reward={"arrival": 15, "collision": -15, "approaching":
    2.5, "smooth": -0.1, "smooth_threshold": 0.7}`` are the defaults).
    Episode k after ``reset(seed=s)`` uses scenario seed s + k.
    """

    metadata: Dict[str, Any] = {"render_modes": ["rgb_array"], "name": "mnav_v0", "is_parallelizable": True}
    possible_agents: List[str]
    agents: List[str]

    def __init__(self, family: Optional[str] = None, agents: Optional[int] = None,
                 scenario: Optional[ScenarioSource] = None, seed: int = 0, observation: str = "local-drl",
                 params: Optional[Dict[str, Any]] = None, reward: Optional[Dict[str, float]] = None,
                 render_mode: Optional[str] = None, render_size: Tuple[int, int] = (600, 600)) -> None:
        self.render_mode, self._render_size = _check_render(render_mode, render_size)
        self._source = _scenario_source(family, agents, scenario)
        self._env = _mnav.Environment(observation, params, reward)
        self._seed = _check_seed(seed)
        self._episode = 0
        first = _make_scenario(self._source, self._seed)
        self._set_agents(first)
        self.agents = []
        self._started = False

    @staticmethod
    def _key(params):
        return (params.radius, params.max_speed, params.max_angular, int(params.kinematics))

    def _agents_of(self, scenario):
        """(possible_agents, index, observation spaces, action spaces) of a scenario; a robot
        whose parameters did not change keeps its space objects."""
        names = [f"robot_{i}" for i in range(len(scenario.agents))]
        obs_sp, act_sp, keys = {}, {}, {}
        old = getattr(self, "_space_keys", {})
        for a, spec in zip(names, scenario.agents):
            k = self._key(spec.params)
            if old.get(a) == k:
                obs_sp[a], act_sp[a] = self._obs_spaces[a], self._act_spaces[a]
            else:
                obs_sp[a], act_sp[a] = _agent_spaces(self._env, spec.params)
            keys[a] = k
        return names, {a: i for i, a in enumerate(names)}, obs_sp, act_sp, keys

    def _set_agents(self, scenario):
        (self.possible_agents, self._index, self._obs_spaces, self._act_spaces,
         self._space_keys) = self._agents_of(scenario)

    @property
    def num_agents(self) -> int:
        """Robots still driving (``len(agents)``)."""
        return len(self.agents)

    @property
    def max_num_agents(self) -> int:
        """Robots of the episode (``len(possible_agents)``)."""
        return len(self.possible_agents)

    def observation_space(self, agent: str) -> _spaces.Dict:
        """The robot's observation space: a Dict of ``scan``, ``goal``, ``velocity`` (and ``map``) Boxes.

        The same object on every call while the robot's parameters stay the
        same; ValueError for an unknown robot.
        """
        try:
            return self._obs_spaces[agent]
        except KeyError:
            raise ValueError(f"observation_space: unknown agent {agent!r}") from None

    def action_space(self, agent: str) -> _spaces.Box:
        """The robot's action space: Box([0, -w_max], [v_max, w_max]) of (v, w) (holonomic: (vx, vy)).

        ValueError for an unknown robot.
        """
        try:
            return self._act_spaces[agent]
        except KeyError:
            raise ValueError(f"action_space: unknown agent {agent!r}") from None

    @property
    def scene(self) -> _mnav.Scene:
        """The C++ scene (mnav.Scene): positions, statuses, queries."""
        return self._env.scene

    @property
    def environment(self) -> _mnav.Environment:
        """The underlying mnav._mnav.Environment (expert_actions, raw observation, state views)."""
        return self._env

    def reset(self, seed: Optional[int] = None,
              options: Optional[Dict[str, Any]] = None) -> Tuple[Dict[str, Observation], Dict[str, Dict[str, Any]]]:
        """Starts an episode: (observations, infos), keyed by every robot.

        Episode k after ``reset(seed=s)`` uses scenario seed s + k (without a
        seed: the next episode). ``options={"scenario": path or Scenario}``
        switches scenario from this episode on; other keys are ignored. A
        refused reset (ValueError) changes nothing.
        """
        # Everything is worked out first and committed only once the scene
        # has been reset: a refused reset changes nothing.
        base = self._seed if seed is None else _check_seed(seed)
        episode = self._episode if seed is None else 0
        options = options or {}
        if not isinstance(options, dict):
            raise ValueError("options: expected a dict")
        # Keys other than "scenario" are ignored: options are each
        # environment's own, and PettingZoo's API test passes keys of its own.
        source = _scenario_source(None, None, options["scenario"]) if "scenario" in options else self._source
        sc = _make_scenario(source, base + episode)
        agents = self._agents_of(sc)
        raw, maps = self._fresh(len(sc.agents))
        self._env.reset(sc, raw, maps)
        self._seed, self._episode, self._source = base, episode + 1, source
        (self.possible_agents, self._index, self._obs_spaces, self._act_spaces, self._space_keys) = agents
        self._started = True
        self.agents = list(self.possible_agents)
        self._live = np.ones(len(self.agents), bool)
        self._live_idx = np.arange(len(self.agents))
        obs = self._observations(self._live_idx, self.agents, raw, maps)
        infos = {a: {"status": "active"} for a in self.agents}
        return obs, infos

    @property
    def state_space(self) -> _spaces.Box:
        """The space of state(): every possible robot's x, y, theta, v, w."""
        return _spaces.Box(-np.inf, np.inf, (len(self.possible_agents), 5), np.float32)

    def _fresh(self, n):
        """New arrays the C++ side senses the next observation into (no copy)."""
        e = self._env
        raw = np.empty((n, e.vec_size), np.float32)
        maps = np.empty((n, e.map_size), np.float32) if e.map_size else None
        return raw, maps

    def _observations(self, live_idx, live, raw, maps):
        # Per robot a dict of views of the arrays sensed into (built in C++).
        e = self._env
        return _mnav._raw_observation_dicts(live, live_idx, raw, maps, e.frames, e.beams, e.map_channels,
                                            e.map_cells)

    def _commands(self, actions):
        """(n, 2) float64 commands from {agent: (v, w)}; finished robots' commands dropped."""
        if not isinstance(actions, dict):
            raise ValueError("actions: expected a dict {agent: (v, w)}")
        cmd = _mnav._parse_commands(actions, self._index, self._live)
        if cmd is None:  # some command is not a float32/float64 pair: the general path
            cmd = self._commands_general(actions)
        return cmd

    def _commands_general(self, actions):
        cmd = np.zeros((len(self.possible_agents), 2), np.float64)
        for a, act in actions.items():
            if a not in self._index:
                raise ValueError(f"actions: unknown agent {a!r}")
            i = self._index[a]
            if not self._live[i]:
                continue  # a finished robot's command is not used (nor read)
            try:
                arr = np.asarray(act)
                if arr.dtype.kind not in "biuf":
                    raise TypeError
                arr = arr.astype(np.float64).reshape(-1)
            except (TypeError, ValueError, OverflowError):
                raise ValueError(f"actions[{a!r}]: expected (v, w) numbers") from None
            if arr.shape != (2,):
                raise ValueError(f"actions[{a!r}]: expected 2 values (v, w), got {arr.size}")
            if not np.all(np.isfinite(arr)):
                raise ValueError(f"actions[{a!r}]: not a finite command ({arr[0]}, {arr[1]})")
            cmd[i] = arr
        return cmd

    def step(self, actions: Dict[str, Any]) -> Tuple[Dict[str, Observation], Dict[str, float], Dict[str, bool],
                                                      Dict[str, bool], Dict[str, Dict[str, Any]]]:
        """One step: (observations, rewards, terminations, truncations, infos).

        ``actions`` maps robots to (v, w) commands (arrays, tuples or lists
        of two numbers); a driving robot left out gets (0, 0), a finished
        one's command is ignored. Every returned dict is keyed by the robots
        driving before the step; ``infos[a]["status"]`` is "active",
        "arrived", "collided" or "stuck". ValueError, before anything moves,
        for an unknown robot or a command that is not two finite numbers.
        """
        if not self._started:
            raise ValueError("step: call reset() first")
        if not self.agents:
            raise ValueError("step: every robot has finished; call reset()")
        n = len(self.possible_agents)
        cmd = self._commands(actions)
        rewards = np.empty(n, np.float32)
        raw, maps = self._fresh(n)
        self._env.step(cmd, rewards, raw, maps)
        before, idx = self.agents, self._live_idx
        obs = self._observations(idx, before, raw, maps)
        rew, terminations, truncations, infos, still = _mnav._step_dicts(before, idx, rewards, self._env.status())
        if not still.all():
            self._live[idx[~still]] = False
            self._live_idx = idx[still]
            self.agents = [a for a, keep in zip(before, still.tolist()) if keep]
        return obs, rew, terminations, truncations, infos

    def expert_actions(self, policy: Union[str, _mnav.PolicySpec], **params: Any) -> Dict[str, np.ndarray]:
        """{agent: (v, w)} a registered policy (e.g. "nh-orca") gives the live robots now.

        float64, so that stepping with them reproduces the policy's own run
        (``mnav.run_episode``) exactly. Policies with a history (the learned
        ones) must be asked every step.
        """
        acts = self._env.expert_actions(policy, params or None)
        return {a: acts[self._index[a]] for a in self.agents}

    def state(self) -> np.ndarray:
        """Global state: (n, 5) float32 of x, y, theta, v, w for every possible robot."""
        st = self._env.state()
        out = np.stack([st[k] for k in ("x", "y", "theta", "v", "w")], axis=1).astype(np.float32)
        del st
        return out

    def render(self) -> Optional[np.ndarray]:
        """The scene as an (h, w, 3) uint8 RGB image with ``render_mode="rgb_array"``; None otherwise."""
        if self.render_mode is None:
            return None
        w, h = self._render_size
        return self._env.scene.render(w, h)

    def close(self) -> None:
        """Nothing to release (the scene goes with the environment)."""
        pass


def parallel_env(family: Optional[str] = None, agents: Optional[int] = None,
                 scenario: Optional[ScenarioSource] = None, seed: int = 0, **kwargs: Any) -> ParallelEnv:
    """mnav.parallel_env(family="circle", agents=30, seed=0) or mnav.parallel_env(scenario="file.yaml").

    Keyword arguments as ParallelEnv: observation ("local-drl" or
    "deepmnavigate"), params (the plugin's observation parameters, e.g.
    weights), reward (dict), render_mode (None or "rgb_array").
    """
    return ParallelEnv(family=family, agents=agents, scenario=scenario, seed=seed, **kwargs)


class BatchEnv:
    """Many scenes side by side, one array per field for all their robots.

    Rows are the robots of scene 0, then scene 1, ... (``scene_of``,
    ``offsets``). ``reset()`` and ``step(actions)`` (actions: float array
    (N, 2)) return ``obs`` = {"scan": (N, frames, beams), "goal": (N, 2),
    "velocity": (N, 2)[, "map": (N, C, h, w)]}, written by C++ straight
    into fresh arrays (one copy). ``step`` also returns rewards (N,),
    terminated (N,) (arrived or collided in this step), truncated (N,)
    (time limit in this step) and info: ``active`` (N,) robots that act
    next, ``reset`` (scenes,) scenes that finished in this step and, with
    ``autoreset`` (the default), were started again (their rows in ``obs``
    are the new episode's first observation; their last one is in
    ``info["final_observation"]``, rows ``info["final_rows"]``). Scene e's
    k-th episode uses scenario seed ``seed + k * num_envs + e``; ``reset()``
    without a seed starts every scene's next episode.
    """

    def __init__(self, num_envs: int = 4, family: Optional[str] = None, agents: Optional[int] = None,
                 scenario: Optional[ScenarioSource] = None, seed: int = 0, observation: str = "local-drl",
                 params: Optional[Dict[str, Any]] = None, reward: Optional[Dict[str, float]] = None,
                 autoreset: bool = True) -> None:
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)) or not 1 <= num_envs <= 4096:
            raise ValueError("num_envs: expected an integer in 1..4096")
        self.num_envs = int(num_envs)
        self.autoreset = bool(autoreset)
        self._source = _scenario_source(family, agents, scenario)
        self._seed = _check_seed(seed)
        self._envs = [_mnav.Environment(observation, params, reward) for _ in range(self.num_envs)]
        self._episode = [0] * self.num_envs
        counts = [len(_make_scenario(self._source, self._seed + e).agents) for e in range(self.num_envs)]
        self.offsets = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
        self.num_robots = int(self.offsets[-1])
        self.scene_of = np.repeat(np.arange(self.num_envs), counts)
        self._started = False

    @property
    def environments(self) -> List[_mnav.Environment]:
        """The scenes' C++ environments (mnav._mnav.Environment), one per scene, in row order."""
        return self._envs

    def _reset_scene(self, e):
        sc = _make_scenario(self._source, self._seed + self._episode[e] * self.num_envs + e)
        if len(sc.agents) != self.offsets[e + 1] - self.offsets[e]:
            raise ValueError("scenario: the number of robots changed between episodes")
        self._envs[e].reset(sc)
        self._episode[e] += 1

    def reset(self, seed: Optional[int] = None) -> Tuple[Dict[str, np.ndarray], Dict[str, np.ndarray]]:
        """Starts every scene's next episode (with seed: the first episodes of that seed).

        Returns (obs, info): obs as in the class docstring, info
        ``{"active": (N,) bool}``.
        """
        if seed is not None:
            self._seed = _check_seed(seed)
            self._episode = [0] * self.num_envs
        for e in range(self.num_envs):
            self._reset_scene(e)
        self._started = True
        self._mask = self._active()
        return self._observe(), {"active": self._mask.copy()}

    def _active(self):
        return np.concatenate([env.status() == _ACTIVE for env in self._envs])

    def _observe(self):
        buf = _Buffers(self._envs[0], self.num_robots)
        for e, env in enumerate(self._envs):
            a, b = self.offsets[e], self.offsets[e + 1]
            env.observe(buf.scan[a:b], buf.goal[a:b], buf.velocity[a:b], None if buf.map is None else buf.map[a:b])
        return buf.fields()

    def step(self, actions: npt.ArrayLike) -> Tuple[Dict[str, np.ndarray], np.ndarray, np.ndarray, np.ndarray,
                                                      Dict[str, Any]]:
        """One step of every scene: (obs, rewards, terminated, truncated, info).

        ``actions``: (N, 2) commands, one (v, w) per row (rows of robots not
        active are ignored). The returned fields are described in the class
        docstring. ValueError for a wrong shape or a non-finite command of an
        active robot, before anything moves.
        """
        if not self._started:
            raise ValueError("step: call reset() first")
        actions = np.ascontiguousarray(actions, dtype=np.float64)
        if actions.shape != (self.num_robots, 2):
            raise ValueError(f"actions: expected shape ({self.num_robots}, 2), got {actions.shape}")
        rewards = np.zeros(self.num_robots, np.float32)
        terminated = np.zeros(self.num_robots, bool)
        truncated = np.zeros(self.num_robots, bool)
        was = self._mask
        bad = was & ~np.isfinite(actions).all(axis=1)
        if bad.any():
            i = int(np.argmax(bad))
            raise ValueError(f"actions[{i}]: not a finite command ({actions[i, 0]}, {actions[i, 1]})")
        finished = np.zeros(self.num_envs, bool)
        mask = np.empty(self.num_robots, bool)
        for e, env in enumerate(self._envs):
            a, b = self.offsets[e], self.offsets[e + 1]
            if not was[a:b].any():
                mask[a:b] = False
                continue  # a finished scene without autoreset
            env.step(actions[a:b], rewards[a:b])
            st = env.status()
            terminated[a:b] = was[a:b] & ((st == _ARRIVED) | (st == _COLLIDED))
            truncated[a:b] = was[a:b] & (st == _STUCK)
            mask[a:b] = st == _ACTIVE
            finished[e] = not mask[a:b].any()
        info: Dict[str, Any] = {"reset": finished}
        if self.autoreset and finished.any():
            # The last observation of the robots whose scene starts again,
            # for bootstrapping truncated ones: rows info["final_rows"].
            done = np.flatnonzero(finished)
            rows = np.concatenate([np.arange(self.offsets[e], self.offsets[e + 1]) for e in done])
            final = _Buffers(self._envs[0], len(rows))
            k = 0
            for e in done:
                m = int(self.offsets[e + 1] - self.offsets[e])
                self._envs[e].observe(final.scan[k:k + m], final.goal[k:k + m], final.velocity[k:k + m],
                                      None if final.map is None else final.map[k:k + m])
                k += m
            info["final_rows"], info["final_observation"] = rows, final.fields()
            for e in done:
                self._reset_scene(e)
                a, b = self.offsets[e], self.offsets[e + 1]
                mask[a:b] = self._envs[e].status() == _ACTIVE
        self._mask = mask
        info["active"] = mask.copy()
        return self._observe(), rewards, terminated, truncated, info

    def expert_actions(self, policy: Union[str, _mnav.PolicySpec], **params: Any) -> np.ndarray:
        """(N, 2) commands of a registered policy for every robot of every scene."""
        return np.concatenate([env.expert_actions(policy, params or None) for env in self._envs])
