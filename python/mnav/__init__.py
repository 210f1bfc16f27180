"""mnav: multi-robot navigation -- DeepMNavigate, the local DRL policy of
Long et al. 2018, ORCA and NH-ORCA -- with exact sensing, at C++ speed.

    import mnav
    sc = mnav.generate_scenario("circle", 30, seed=0)
    print(mnav.run_episode(sc, policy="nh-orca"))          # metrics
    env = mnav.parallel_env(family="circle", agents=30)    # a PettingZoo ParallelEnv
    obs, infos = env.reset(seed=0)
    env = gymnasium.make("mnav/Navigate-v0", others="orca")  # one learning robot

`python -m mnav` is the mnav command-line tool.

See docs/python.md.
"""

from ._mnav import (AgentEvent, AgentParams, AgentSpec, AgentStatus, Environment, Kinematics, Metrics,
                    Observer, PolicySpec, Scenario, Scene, SceneConfig, Simulation, compute_metrics,
                    default_weights, generate_scenario, load_plugin, load_plugin_path, load_scenario,
                    map_encoders, paper_agent_counts, parse_scenario, policies, render_frame, run_episode,
                    scenario_families, sensors, training_families)
from . import _mnav
from .bench import bench, summarize
from .env import BatchEnv, ParallelEnv, parallel_env
from .gym_env import NavigateEnv, gym_env
from .gym_env import _register as _register_gym_envs
from .policy import Policy, register_policy

__version__ = "0.2.0"


def make_policy(name, **params):
    """A checked PolicySpec: mnav.make_policy("nh-orca", time_horizon=5).

    The name must be registered (built-ins and plugins from MNAV_PLUGIN_PATH
    or load_plugin) and every parameter declared and valid; ValueError
    names the one that is not, as the command line does.
    """
    spec = PolicySpec(name, params)
    _mnav._check_policy(spec)
    return spec


_register_gym_envs()

__all__ = [
    "AgentEvent", "AgentParams", "AgentSpec", "AgentStatus", "BatchEnv", "Environment", "Kinematics", "Metrics",
    "NavigateEnv", "Observer", "ParallelEnv", "Policy", "PolicySpec", "Scenario", "Scene", "SceneConfig", "Simulation", "bench",
    "compute_metrics", "default_weights", "generate_scenario", "gym_env", "load_plugin", "load_plugin_path", "load_scenario",
    "make_policy", "map_encoders", "paper_agent_counts", "parallel_env", "parse_scenario", "policies",
    "register_policy", "render_frame", "run_episode", "scenario_families", "sensors", "summarize", "training_families",
]
