"""A Gymnasium environment with one learning robot (docs/python.md).

``mnav.gym_env(family="circle", agents=10, others="orca")`` or
``gymnasium.make("mnav/Navigate-v0", ...)``: the robot the agent controls
moves among robots driven by any registered policy (``orca``, ``nh-orca``,
the learned ``local-drl`` and ``deepmnavigate``, a plugin, a Python policy
registered with ``mnav.register_policy``). That is the setting of CrowdNav
and gym-collision-avoidance. Observation, action and reward are the
learning robot's entries of ``mnav.parallel_env``'s.
"""

from __future__ import annotations

from typing import Any, Dict, Optional, Tuple, Union

import gymnasium
import numpy as np

from . import _mnav
from .env import (_ACTIVE, _ARRIVED, _COLLIDED, _STATUS_NAMES, ScenarioSource, _agent_spaces, _check_render,
                  _check_seed, _make_scenario, _scenario_source)

ENV_ID = "mnav/Navigate-v0"


class NavigateEnv(gymnasium.Env):
    """One learning robot among others driven by a registered policy.

    Arguments: ``family`` and ``agents`` (a generated scene: a benchmark or
    training family, ``mnav.scenario_families()``), or ``scenario`` (a file
    or an ``mnav.Scenario``); ``others``: the policy of every other robot, a
    name, a variant (``"orca:time_horizon=5"``) or an ``mnav.PolicySpec``;
    ``learner``: the index of the robot the agent controls (default 0);
    ``observation``: ``"local-drl"`` (scans, goal, velocity) or
    ``"deepmnavigate"`` (with the motion-information map); ``params``,
    ``reward``: as ``mnav.parallel_env``; ``render_mode``: None or
    ``"rgb_array"``.

    The episode ends for the agent when its robot arrives or collides
    (``terminated``) or when the scene's time limit passes (``truncated``);
    ``info["status"]`` says which. Episode k after ``reset(seed=s)`` uses
    scenario seed s + k; the other robots' policy is started again with the
    scene, so that the same seed gives the same episode bit for bit.
    """

    metadata: Dict[str, Any] = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(self, family: Optional[str] = "circle", agents: Optional[int] = None,
                 scenario: Optional[ScenarioSource] = None, others: Union[str, _mnav.PolicySpec] = "orca",
                 learner: int = 0, seed: int = 0, observation: str = "local-drl",
                 params: Optional[Dict[str, Any]] = None, reward: Optional[Dict[str, float]] = None,
                 render_mode: Optional[str] = None, render_size: Tuple[int, int] = (480, 480)) -> None:
        if scenario is not None and family == "circle":
            family = None  # the default family gives way to an explicit scenario
        self.render_mode, self._render_size = _check_render(render_mode, render_size)
        self._source = _scenario_source(family, agents, scenario)
        self._others = others if isinstance(others, _mnav.PolicySpec) else _mnav.PolicySpec(str(others), {})
        _mnav._check_policy(self._others)
        self._env = _mnav.Environment(observation, params, reward)
        self._seed = _check_seed(seed)
        self._episode = 0
        first = _make_scenario(self._source, self._seed)
        if isinstance(learner, bool) or not isinstance(learner, (int, np.integer)) or \
                not 0 <= learner < len(first.agents):
            raise ValueError(f"learner: expected a robot index in 0..{len(first.agents) - 1}")
        self._learner = int(learner)
        self.observation_space, self.action_space = _agent_spaces(self._env, first.agents[self._learner].params)
        self._started = False
        self._done = False

    @property
    def environment(self) -> _mnav.Environment:
        """The underlying C++ environment (the whole scene, every robot)."""
        return self._env

    @property
    def scene(self) -> _mnav.Scene:
        """The C++ scene: positions, statuses, queries."""
        return self._env.scene

    def _observe(self) -> Dict[str, np.ndarray]:
        e = self._env
        n = e.num_agents
        scan = np.empty((n, e.frames, e.beams), np.float32)
        goal = np.empty((n, 2), np.float32)
        vel = np.empty((n, 2), np.float32)
        maps = np.empty((n, e.map_channels, e.map_cells, e.map_cells), np.float32) if e.map_cells else None
        e.observe(scan, goal, vel, maps)
        i = self._learner
        obs = {"scan": scan[i].copy(), "goal": goal[i].copy(), "velocity": vel[i].copy()}
        if maps is not None:
            obs["map"] = maps[i].copy()
        return obs

    def reset(self, *, seed: Optional[int] = None,
              options: Optional[Dict[str, Any]] = None) -> Tuple[Dict[str, np.ndarray], Dict[str, Any]]:
        """Starts an episode: (observation, info), info ``{"status": "active"}``.

        Episode k after ``reset(seed=s)`` uses scenario seed s + k (without a
        seed: the next episode). ``options={"scenario": path or Scenario}``
        switches scenario from this episode on; other keys are ignored.
        ValueError when the learner's robot is not in the new scene.
        """
        super().reset(seed=seed)
        options = options or {}
        if not isinstance(options, dict):
            raise ValueError("options: expected a dict")
        # options={"scenario": path or Scenario} changes the scene from this
        # episode on; other keys are ignored, as Gymnasium's are.
        source = _scenario_source(None, None, options["scenario"]) if "scenario" in options else self._source
        if seed is not None:
            self._seed, self._episode = _check_seed(seed), 0
        sc = _make_scenario(source, self._seed + self._episode)
        self._source = source
        if len(sc.agents) <= self._learner:
            raise ValueError(f"scenario: robot {self._learner} (learner) is not in this episode's scene")
        space = _agent_spaces(self._env, sc.agents[self._learner].params)
        self._env.reset(sc)
        self._episode += 1
        if space[0] != self.observation_space or space[1] != self.action_space:
            self.observation_space, self.action_space = space
        self._started, self._done = True, False
        return self._observe(), {"status": "active"}

    def step(self, action: Any) -> Tuple[Dict[str, np.ndarray], float, bool, bool, Dict[str, Any]]:
        """One step: (observation, reward, terminated, truncated, info).

        ``action`` is the learner's (v, w) (holonomic: (vx, vy)); the other
        robots get their policy's commands. ``terminated``: the robot
        arrived or collided; ``truncated``: the time limit passed;
        ``info["status"]`` says which. ValueError for an action that is not
        two finite numbers, before reset() or after the episode's end.
        """
        if not self._started:
            raise ValueError("step: call reset() first")
        if self._done:
            raise ValueError("step: the episode has ended; call reset()")
        a = np.asarray(action, dtype=np.float64).reshape(-1)
        if a.shape != (2,):
            raise ValueError(f"action: expected 2 values (v, w), got {a.size}")
        if not np.all(np.isfinite(a)):
            raise ValueError(f"action: not a finite command ({a[0]}, {a[1]})")
        # The other robots' commands come from their policy, asked every
        # step (the learned ones keep a history of scans).
        cmd = np.ascontiguousarray(self._env.expert_actions(self._others), dtype=np.float64)
        cmd[self._learner] = a
        rewards = np.zeros(self._env.num_agents, np.float32)
        self._env.step(cmd, rewards)
        status = int(self._env.status()[self._learner])
        terminated = status in (_ARRIVED, _COLLIDED)
        truncated = not terminated and status != _ACTIVE
        self._done = terminated or truncated
        info = {"status": _STATUS_NAMES[status]}
        return self._observe(), float(rewards[self._learner]), terminated, truncated, info

    # gymnasium.Env declares render() generic in its frame type; this one's frames are RGB arrays.
    def render(self) -> Optional[np.ndarray]:  # type: ignore[override]
        """The scene as an (h, w, 3) uint8 RGB image with ``render_mode="rgb_array"``; None otherwise."""
        if self.render_mode is None:
            return None
        w, h = self._render_size
        return self._env.scene.render(w, h)

    def close(self) -> None:
        """Nothing to release (the scene goes with the environment)."""
        pass


def gym_env(family: Optional[str] = "circle", agents: Optional[int] = None,
            others: Union[str, _mnav.PolicySpec] = "orca", seed: int = 0, **kwargs: Any) -> NavigateEnv:
    """mnav.gym_env(family="circle", agents=10, others="orca", seed=0): one learning robot
    among robots driven by ``others``; keyword arguments as ``NavigateEnv``."""
    return NavigateEnv(family=family, agents=agents, others=others, seed=seed, **kwargs)


def _register() -> None:
    if ENV_ID not in gymnasium.registry:
        gymnasium.register(id=ENV_ID, entry_point="mnav.gym_env:NavigateEnv", max_episode_steps=None,
                           disable_env_checker=False)
