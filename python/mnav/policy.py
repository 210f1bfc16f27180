"""Policies written in Python (docs/python.md, "Policies in Python").

    import numpy as np
    import mnav

    class Seek(mnav.Policy):                      # differential robots: (v, w) per robot
        def act(self, obs):                       # one call per step for the whole group
            to_goal = obs["goal"] - obs["position"]
            err = np.arctan2(to_goal[:, 1], to_goal[:, 0]) - obs["heading"]
            err = (err + np.pi) % (2 * np.pi) - np.pi
            w = np.clip(err / obs["dt"], -obs["max_angular"], obs["max_angular"])
            v = obs["max_speed"] * np.maximum(np.cos(err), 0.0)
            return np.stack([v, w], axis=1)

    mnav.register_policy("seek", Seek)            # or any callable obs -> actions
    mnav.run_episode(sc, policy="seek")           # Simulation, bench and scenario files too
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Callable, Dict, List, Protocol, Type, Union

from . import _mnav

if TYPE_CHECKING:
    import numpy.typing as npt


class Policy:
    """Base class of a policy written in Python.

    Register the class with :func:`register_policy`: every policy group (the
    agents that share the policy in one episode) gets an instance of its own,
    made with no arguments. mnav calls, with the GIL held only for the call:

    - ``reset(seed, agents)`` once per episode: the group's seed (derive any
      randomness from it to stay reproducible) and its agent ids;
    - ``act(obs)`` once per step, for the whole group: ``obs`` is a dict of
      numpy arrays, one row per agent of the group, in ``obs["agents"]``
      order: ``position``, ``velocity``, ``goal`` (n x 2, m and m/s, world
      frame), ``heading``, ``radius``, ``max_speed``, ``max_angular`` (n),
      ``holonomic`` and ``active`` (n, bool); and the scalars ``time``,
      ``dt``, ``step``, ``seed``. It returns an (n, 2) array: ``(v, w)`` for a
      differential robot, ``(vx, vy)`` for a holonomic one. The scene clips
      commands to each robot's limits; rows of inactive agents are ignored.
    """

    def reset(self, seed: int, agents: List[int]) -> None:
        """Called before the first step of an episode with the group's seed and agent ids."""

    def act(self, obs: Dict[str, Any]) -> npt.ArrayLike:
        """One command per agent of the group, an (n, 2) array; see the class docstring."""
        raise NotImplementedError("a mnav.Policy subclass must define act(obs)")


class _Acting(Protocol):
    """Anything with an ``act(obs)`` method."""

    def act(self, obs: Dict[str, Any]) -> npt.ArrayLike: ...


def register_policy(name: str, policy: Union[Type[Any], _Acting, Callable[[Dict[str, Any]], npt.ArrayLike]],
                    description: str = "") -> None:
    """Registers a Python policy under ``name`` for every runner of this process.

    ``policy`` is a :class:`Policy` subclass (an instance per policy group), an
    instance of one, or any callable ``obs -> actions`` (shared by every group).
    Then ``policy=name`` works wherever a registry policy does: ``Simulation``,
    ``run_episode``, ``bench``, and per-agent policies of a scenario. The name
    must be new (ValueError otherwise). Episodes that run Python policies in
    parallel threads take turns in the callback.
    """
    is_class = isinstance(policy, type)
    if isinstance(policy, type) and not callable(getattr(policy, "act", None)):
        raise ValueError(f"policy: the class {policy.__name__} has no act(obs)")
    if not is_class and not callable(policy) and not callable(getattr(policy, "act", None)):
        raise ValueError("policy: expected a mnav.Policy subclass, an object with act(obs), or a callable")
    _mnav._register_policy(str(name), policy, is_class, str(description))
