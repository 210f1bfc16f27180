"""Every public call of a Simulation (and of the Scene it owns) made from a
second thread while run() runs in the first either works or raises the
documented ValueError ("in use by another thread"): never a crash, never a
torn read. docs/python.md, "Threads"; docs/reliability.md."""
import threading

import pytest

import mnav

IN_USE = "in use by another thread"


def calls(sim, scene):
    """(name, call) for every public method and property."""
    return [
        ("step", sim.step),
        ("run", sim.run),
        ("scene", lambda: sim.scene),
        ("state", sim.state),
        ("seed", lambda: sim.seed),
        ("wall_seconds", lambda: sim.wall_seconds),
        ("policy_label", lambda: sim.policy_label),
        ("warnings", lambda: sim.warnings),
        ("metrics", sim.metrics),
        ("trajectory", sim.trajectory),
        ("set_goal", lambda: sim.set_goal(0, (1.0, 1.0))),
        ("set_pose", lambda: sim.set_pose(0, (50.0, 50.0), 0.0)),
        ("set_velocity", lambda: sim.set_velocity(0, 0.1, 0.0)),
        ("set_params", lambda: sim.set_params(0, scene.params(0))),
        ("add_agent", lambda: sim.add_agent((80.0, 80.0), (81.0, 80.0))),
        ("remove_agent", lambda: sim.remove_agent(1)),
        ("set_policy", lambda: sim.set_policy(2, "straight")),
        ("on_event", lambda: sim.on_event(lambda e: None)),
        # The scene object taken before the run: its calls are guarded too.
        ("scene.num_agents", lambda: scene.num_agents),
        ("scene.time", lambda: scene.time),
        ("scene.steps", lambda: scene.steps),
        ("scene.done", lambda: scene.done),
        ("scene.active_count", lambda: scene.active_count),
        ("scene.obstacles", lambda: scene.obstacles),
        ("scene.positions", scene.positions),
        ("scene.radius", lambda: scene.radius(0)),
        ("scene.params", lambda: scene.params(0)),
        ("scene.status_name", lambda: scene.status_name(0)),
        ("scene.path_length", lambda: scene.path_length(0)),
        ("scene.end_time", lambda: scene.end_time(0)),
        ("scene.state_hash", scene.state_hash),
        ("scene.contacts", scene.contacts),
        ("scene.agents_within", lambda: scene.agents_within((0.0, 0.0), 2.0)),
        ("scene.nearest_agents", lambda: scene.nearest_agents((0.0, 0.0), 3)),
        ("scene.ray_cast", lambda: scene.ray_cast((0.0, 0.0), (1.0, 0.0), 5.0)),
        ("scene.render", lambda: scene.render(64, 64)),
    ]


def hammer(sim, scene, names, stop, outcome):
    """Calls every method in turn until run() has finished."""
    fs = [c for c in calls(sim, scene) if c[0] in names]
    while not stop.is_set():
        for name, f in fs:
            try:
                f()
                outcome[name][0] += 1
            except ValueError as e:
                if IN_USE not in str(e):
                    # Refused for what the call itself asks (a finished
                    # scene, a removed agent): allowed, but not this test's.
                    outcome[name][2] += 1
                else:
                    outcome[name][1] += 1


def one_episode(names, seed, record=False):
    sc = mnav.generate_scenario("circle", 12, seed)
    sim = mnav.Simulation(sc, policy="orca", record=record)
    scene = sim.scene
    stop = threading.Event()
    outcome = {n: [0, 0, 0] for n in names}
    t = threading.Thread(target=hammer, args=(sim, scene, names, stop, outcome))
    t.start()
    try:
        sim.run()
    except ValueError as e:
        # The hammering thread may have started a run() or step() of its own
        # first: then this one is the second caller, refused the same way.
        assert IN_USE in str(e)
    stop.set()
    t.join()
    return outcome


def all_names():
    class Dummy:
        def __getattr__(self, k):
            return None

    return [n for n, _ in calls(Dummy(), Dummy())]


def test_every_call_from_a_second_thread_works_or_is_refused():
    """1 000 episodes, every call hammered from a second thread during run().

    Not on_event: once a handler is registered, run() keeps the GIL (the
    handlers are Python), so no other call could land during a run; the
    next test hammers it alone."""
    names = [n for n in all_names() if n not in ("run", "step", "on_event")]
    total = {n: [0, 0, 0] for n in names}
    refused = 0
    for k in range(1000):
        out = one_episode(names, seed=k % 7)
        for n, (okc, inuse, other) in out.items():
            total[n][0] += okc
            total[n][1] += inuse
            total[n][2] += other
            refused += inuse
    # The guard was met (calls did land during runs), and every method was
    # called at all.
    assert refused > 0
    for n, (okc, inuse, other) in total.items():
        assert okc + inuse + other > 0, n
    # The reads that a run races with are among the refused ones.
    for n in ("scene.contacts", "scene.positions", "metrics", "state", "trajectory"):
        assert total[n][1] > 0, (n, total[n])


def test_on_event_during_a_run_works_or_is_refused():
    names = ["on_event"]
    total = [0, 0, 0]
    for k in range(50):
        out = one_episode(names, seed=k)
        total = [a + b for a, b in zip(total, out["on_event"])]
    assert total[2] == 0, total
    assert total[0] + total[1] > 0, total


def test_a_second_run_or_step_is_refused():
    names = ["run", "step"]
    for k in range(50):
        out = one_episode(names, seed=k)
        for n, (okc, inuse, other) in out.items():
            assert other == 0, (n, out)


def test_recorded_trajectory_during_run():
    names = ["trajectory", "state", "metrics"]
    for k in range(20):
        one_episode(names, seed=k, record=True)


@pytest.mark.parametrize("bad", [-1, 2 ** 64, 2 ** 32, 1.5, "0", True, None])
def test_bad_agent_ids_are_value_errors(bad):
    sim = mnav.Simulation(mnav.generate_scenario("circle", 4, 0), policy="orca")
    for f in (lambda: sim.set_goal(bad, (0.0, 0.0)), lambda: sim.set_pose(bad, (0.0, 0.0), 0.0),
              lambda: sim.set_velocity(bad, 0.0, 0.0), lambda: sim.remove_agent(bad),
              lambda: sim.set_policy(bad, "straight"), lambda: sim.scene.radius(bad)):
        with pytest.raises(ValueError, match="agent"):
            f()
