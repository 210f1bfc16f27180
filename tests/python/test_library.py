"""The library from Python: scenarios, the simulation and its live changes,
state views, metrics, registries and plugins, the episode runner, bench."""

import math
import os
import subprocess
import sys

import numpy as np
import pytest

import mnav

MNAV_BIN = os.environ.get("MNAV_BIN")
PLUGIN_DIR = os.environ.get("MNAV_TEST_PLUGIN_DIR")


def test_generated_scenario_is_deterministic_and_round_trips_yaml():
    a = mnav.generate_scenario("room", 10, seed=3)
    b = mnav.generate_scenario("room", 10, seed=3)
    assert a.to_yaml() == b.to_yaml()
    assert a.to_yaml() != mnav.generate_scenario("room", 10, seed=4).to_yaml()
    c = mnav.parse_scenario(a.to_yaml())
    assert c.to_yaml() == a.to_yaml()
    assert len(c.agents) == 10 and len(c.obstacles) == len(a.obstacles) > 0


def test_scenario_built_in_code(tmp_path):
    sc = mnav.Scenario("two", seed=5)
    sc.add_agent((-2.0, 0.0), (2.0, 0.0))
    sc.add_agent((2.0, 0.5), (-2.0, 0.5), theta=math.pi)
    sc.add_obstacle([(-0.2, -3), (0.2, -3), (0.2, -1), (-0.2, -1)])
    sc.validate()
    path = tmp_path / "two.yaml"
    sc.save(str(path))
    back = mnav.load_scenario(str(path))
    assert back.to_yaml() == sc.to_yaml()
    # A scenario the loader would refuse is not saved: ValueError, no file.
    bad = mnav.Scenario("far")
    bad.add_agent((0.0, 0.0), (1e7, 0.0))
    with pytest.raises(ValueError, match="goal"):
        bad.save(str(tmp_path / "far.yaml"))
    assert not (tmp_path / "far.yaml").exists()
    # Clockwise input is normalised to counter-clockwise.
    sc.add_obstacle([(-0.2, 1), (-0.2, 3), (0.2, 3), (0.2, 1)])
    poly = sc.obstacles[-1]
    area = 0.5 * sum(poly[i][0] * poly[(i + 1) % len(poly)][1] - poly[(i + 1) % len(poly)][0] * poly[i][1]
                     for i in range(len(poly)))
    assert area > 0


def test_bad_scenarios_raise_value_error_naming_the_field(tmp_path):
    with pytest.raises(ValueError, match="agents"):
        mnav.parse_scenario("agents: 3\n")
    sc = mnav.Scenario()
    sc.add_agent((0, 0), (1, 0))
    sc.add_agent((0.1, 0), (1, 1))  # overlapping starts
    with pytest.raises(ValueError, match=r"agents\[1\]"):
        sc.validate()
    with pytest.raises(ValueError, match=r"obstacles\[0\]: polygon is not simple"):
        sc.add_obstacle([(0, 0), (1, 1), (1, 0), (0, 1)])
    with pytest.raises(ValueError, match="family"):
        mnav.generate_scenario("nope", 3)
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: [\n")
    with pytest.raises(ValueError, match="bad.yaml"):
        mnav.load_scenario(str(bad))


def _cli_message(args):
    """The message part of the CLI's one-line error (after 'mnav: error: FIELD: ')."""
    r = subprocess.run([MNAV_BIN] + args, capture_output=True, text=True)
    assert r.returncode == 2, r.stderr
    line = r.stderr.strip().splitlines()[-1]
    assert line.startswith("mnav: error: ")
    return line[len("mnav: error: "):].split(": ", 1)[1]


def _py_message(fn):
    with pytest.raises(ValueError) as e:
        fn()
    return str(e.value).split(": ", 1)[1]


@pytest.mark.skipif(not MNAV_BIN, reason="MNAV_BIN (the mnav tool) not given")
def test_errors_read_as_the_command_line_reads_them(tmp_path):
    sc = tmp_path / "s.yaml"
    mnav.generate_scenario("circle", 4, 0).save(str(sc))
    assert _py_message(lambda: mnav.make_policy("nope")) == _cli_message(["run", str(sc), "--policy", "nope"])
    assert (_py_message(lambda: mnav.make_policy("orca", bogus=1))
            == _cli_message(["run", str(sc), "--policy", "orca:bogus=1"]))
    assert (_py_message(lambda: mnav.make_policy("orca", time_horizon=-1))
            == _cli_message(["run", str(sc), "--policy", "orca:time_horizon=-1"]))
    assert (_py_message(lambda: mnav.generate_scenario("nope", 4))
            == _cli_message(["bench", "--families", "nope", "--policies", "orca"]))


def test_make_policy_and_registries():
    names = {e["name"] for e in mnav.policies()}
    assert {"straight", "orca", "nh-orca", "local-drl", "deepmnavigate"} <= names
    orca = next(e for e in mnav.policies() if e["name"] == "orca")
    th = next(p for p in orca["params"] if p["name"] == "time_horizon")
    assert th["type"] == "double" and th["unit"] == "s" and th["min"] > 0
    spec = mnav.make_policy("nh-orca", time_horizon=5, roadmap=True)
    assert spec.type == "nh-orca" and spec.params == {"time_horizon": "5", "roadmap": "true"}
    assert {e["name"] for e in mnav.map_encoders()} >= {"global-map", "local-map"}
    assert any(e["name"] == "laser2d" for e in mnav.sensors())
    with pytest.raises(ValueError, match="not a finite|nan|inf"):
        mnav.make_policy("orca", time_horizon=float("nan"))


def test_run_episode_equals_stepping_a_simulation_and_the_cli(tmp_path):
    # nh-orca, ORCA for differential robots: its robots arrive, so every
    # metric is a number (plain orca's robots collide on this circle).
    sc = mnav.generate_scenario("circle", 12, seed=1)
    m = mnav.run_episode(sc, policy="nh-orca")
    sim = mnav.Simulation(sc, policy="nh-orca")
    steps = 0
    while not sim.scene.done:
        sim.step()
        steps += 1
    m2 = sim.metrics()
    assert m.to_dict() == m2.to_dict() and m.steps == steps
    assert sim.wall_seconds > 0
    # Threads do not change results.
    assert mnav.run_episode(sc, policy="nh-orca", threads=2).to_dict() == m.to_dict()
    if MNAV_BIN:
        path = tmp_path / "c.yaml"
        sc.save(str(path))
        subprocess.run([MNAV_BIN, "run", str(path), "--policy", "nh-orca", "--out", str(tmp_path / "out")],
                       check=True, capture_output=True)
        import json
        cli = json.load(open(tmp_path / "out" / "metrics.json"))
        assert cli["success_rate"] == m.success_rate and cli["steps"] == m.steps
        assert cli["extra_time"] == pytest.approx(m.extra_time, abs=1e-9)


def test_state_views_are_views_read_only_and_guarded():
    sc = mnav.generate_scenario("circle", 6, seed=0)
    sim = mnav.Simulation(sc, policy="straight")
    st = sim.state()
    x0 = st["x"].copy()
    sim.step()
    assert not np.array_equal(st["x"], x0)  # the same array shows the new state
    assert np.array_equal(st["x"], sim.scene.positions()[:, 0])
    with pytest.raises(ValueError):
        st["x"][0] = 1.0
    assert st["status"].dtype == np.uint8
    assert int(st["status"][0]) == int(mnav.AgentStatus.ACTIVE)
    with pytest.raises(ValueError, match="views"):
        sim.add_agent((0.0, 0.0), (1.0, 0.0))
    del st
    i = sim.add_agent((0.0, 0.0), (0.5, 0.0))
    assert i == 6 and sim.scene.num_agents == 7
    assert sim.state()["x"].shape == (7,)


def test_live_changes_and_events():
    sc = mnav.Scenario("tour")
    sc.add_agent((0.0, 0.0), (1.0, 0.0))
    sim = mnav.Simulation(sc, policy="straight")
    stops = [(3.0, 0.0), (3.0, 2.0)]
    events = []

    def on_event(e):
        events.append((e.agent, e.status, e.time))
        if e.status == mnav.AgentStatus.ARRIVED and stops:
            sim.set_goal(e.agent, stops.pop(0))

    sim.on_event(on_event)
    sim.run()
    assert [s for _, s, _ in events] == [mnav.AgentStatus.ARRIVED] * 3
    assert math.dist(sim.scene.positions()[0], (3.0, 2.0)) < 0.1
    t = [t for _, _, t in events]
    assert t == sorted(t) and len(set(t)) == 3
    with pytest.raises(ValueError, match="agent"):
        sim.set_goal(5, (0, 0))
    with pytest.raises(ValueError):
        sim.set_velocity(0, 10.0, 0.0)  # beyond max_speed


def test_trajectory_is_recorded():
    sc = mnav.generate_scenario("circle", 4, seed=0)
    sim = mnav.Simulation(sc, policy="orca", record=True)
    sim.run()
    tr = sim.trajectory()
    assert tr["x"].shape == (len(tr["t"]), 4)
    assert tr["t"][0] == 0.0 and tr["t"][-1] == pytest.approx(sim.scene.time)
    assert np.allclose(tr["x"][-1], sim.scene.positions()[:, 0], atol=1e-6)


def test_scene_queries_against_brute_force():
    sc = mnav.generate_scenario("random", 20, seed=2)
    sim = mnav.Simulation(sc)
    s = sim.scene
    p = s.positions()
    q = (0.3, -0.7)
    d = np.hypot(p[:, 0] - q[0], p[:, 1] - q[1])
    assert s.nearest_agents(q, 5) == [int(i) for i in np.argsort(d, kind="stable")[:5]]
    assert sorted(s.agents_within(q, 3.0)) == sorted(int(i) for i in np.flatnonzero(d <= 3.0))
    kind, idx, dist = s.ray_cast(tuple(p[0]), (1.0, 0.0), 100.0, exclude=0)
    assert kind in ("agent", "obstacle", "none") and 0 <= dist <= 100.0


def test_render_frame_shows_the_robots():
    sc = mnav.Scenario("one")
    sc.add_agent((0.0, 0.0), (3.0, 0.0), params=mnav.AgentParams(radius=0.5))
    sim = mnav.Simulation(sc)
    img = sim.scene.render(200, 200)
    assert img.shape == (200, 200, 3) and img.dtype == np.uint8
    # The robot (orange, active) is left of the centre, the goal cross right.
    orange = (img[:, :, 0] > 200) & (img[:, :, 1] > 100) & (img[:, :, 1] < 180) & (img[:, :, 2] < 60)
    cols = np.flatnonzero(orange.any(axis=0))
    assert cols.size and cols.max() < 100
    with pytest.raises(ValueError, match="render"):
        sim.scene.render(4, 4)


@pytest.mark.skipif(not PLUGIN_DIR, reason="MNAV_TEST_PLUGIN_DIR (built plugins) not given")
def test_plugins_load_and_run():
    files = mnav.load_plugin_path(PLUGIN_DIR)
    assert any(f.endswith("mnav_template_seek.so") for f in files)
    entry = next(e for e in mnav.policies() if e["name"] == "template-seek")
    assert entry["origin"].endswith("mnav_template_seek.so")
    sc = mnav.generate_scenario("circle", 4, seed=0)
    m = mnav.run_episode(sc, policy=mnav.make_policy("template-seek", caution=0.5))
    assert m.agents == 4
    with pytest.raises(ValueError, match="nope.so"):
        mnav.load_plugin("/nonexistent/nope.so")


@pytest.mark.skipif(not MNAV_BIN, reason="MNAV_BIN (the mnav tool) not given")
def test_bench_equals_the_command_lines(tmp_path):
    """mnav.bench against `mnav bench`'s episodes.csv: the same episodes, the same numbers."""
    import csv
    rows = mnav.bench(policies=["orca", "straight"], families=["circle", "room"], agents=[6], seeds=2, threads=2)
    assert len(rows) == 8
    subprocess.run([MNAV_BIN, "bench", "--policies", "orca,straight", "--families", "circle,room", "--agents", "6",
                    "--seeds", "2", "--no-progress", "--out", str(tmp_path)], check=True, capture_output=True)
    cli = {(r["policy"], r["family"], int(r["seed"])): r for r in csv.DictReader(open(tmp_path / "episodes.csv"))}
    assert len(cli) == 8
    for r in rows:
        c = cli[(r["policy"], r["family"], r["seed"])]
        assert int(c["steps"]) == r["steps"]
        for k in ("success_rate", "collision_rate", "stuck_rate"):
            assert float(c[k]) == pytest.approx(r[k], abs=1e-6), k
        if c["extra_time"] not in ("", "-", "nan", "null"):
            assert float(c["extra_time"]) == pytest.approx(r["extra_time"], abs=1e-5)
    summary = mnav.summarize(rows)
    assert {(s["policy"], s["family"], s["episodes"]) for s in summary} == {
        (p, f, 2) for p in ("orca", "straight") for f in ("circle", "room")}
    with pytest.raises(ValueError, match="no parameter"):
        mnav.bench(policies=["orca:bogus=1"], families=["circle"], agents=[6])
    # Rows that are not bench()'s: a ValueError naming the row, not a KeyError.
    with pytest.raises(ValueError, match="row 0 lacks family"):
        mnav.summarize([{"a": 1}])
    with pytest.raises(ValueError, match="row 1 is a int"):
        mnav.summarize([rows[0], 3])


def test_invalid_scenarios_built_in_code_are_refused_not_run():
    sc = mnav.generate_scenario("circle", 4, 0)
    sc.config.dt = float("nan")
    with pytest.raises(ValueError, match="dt"):
        mnav.run_episode(sc)
    with pytest.raises(ValueError, match="dt"):
        mnav.Simulation(sc)
    sc = mnav.generate_scenario("circle", 4, 0)
    agents = sc.agents
    agents[1].start = agents[0].start  # overlapping starts
    sc.agents = agents
    with pytest.raises(ValueError, match=r"agents\[1\]"):
        mnav.run_episode(sc)


def test_bad_indices_and_seeds_raise_value_error():
    s = mnav.Simulation(mnav.generate_scenario("circle", 4, 0)).scene
    for f in (s.radius, s.params, s.path_length, s.end_time, s.status_name):
        with pytest.raises(ValueError, match="no agent 10"):
            f(10)
    sc = mnav.generate_scenario("circle", 4, 0)
    for bad in (-1, 2 ** 64, 1.5, True):
        with pytest.raises(ValueError, match="seed"):
            mnav.run_episode(sc, seed=bad)
    assert mnav.run_episode(sc, seed=2 ** 64 - 1).agents == 4


def test_one_call_at_a_time_per_object():
    """A second thread using a simulation or environment while a call runs
    without the GIL gets ValueError, not a crash."""
    import threading
    sc = mnav.generate_scenario("circle", 60, 0)
    sim = mnav.Simulation(sc, policy="orca")
    errors = []
    t = threading.Thread(target=sim.run)
    t.start()
    while t.is_alive():
        try:
            sim.add_agent((100.0, 100.0), (101.0, 100.0))
        except ValueError as e:
            errors.append(str(e))
            if "in use" in str(e):
                break
    t.join()
    assert sim.scene.done
    assert any("in use" in e for e in errors)


@pytest.mark.skipif(not PLUGIN_DIR, reason="MNAV_TEST_PLUGIN_DIR (built plugins) not given")
def test_plugin_path_from_the_environment():
    code = "import mnav; print(sorted(e['name'] for e in mnav.policies()))"
    env = dict(os.environ, MNAV_PLUGIN_PATH=PLUGIN_DIR)
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True).stdout
    assert "template-seek" in out
    env["MNAV_PLUGIN_PATH"] = os.path.join(os.path.dirname(PLUGIN_DIR), "fixtures")  # broken plugins
    r = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert r.returncode != 0 and "ValueError" in r.stderr and ".so" in r.stderr


def test_live_calls_hold_the_file_limits():
    """The probe's crashes: far coordinates reached FCL's tree through the
    live API, a heading of inf gave the state NaN. Both are refused, and the
    simulation steps on unchanged."""
    import math
    sim = mnav.Simulation(mnav.generate_scenario("circle", 10, seed=0), policy="straight")
    h = sim.scene.state_hash()
    for far in (1e300, -1e300, 2e6, math.inf, math.nan):
        with pytest.raises(ValueError, match="position"):
            sim.set_pose(0, (far, far), 0)
        with pytest.raises(ValueError, match="start"):
            sim.add_agent((far, far), (0, 0))
        with pytest.raises(ValueError, match="goal"):
            sim.set_goal(0, (far, 0.0))
    with pytest.raises(ValueError, match="theta"):
        sim.add_agent((20.0, 20.0), (21.0, 20.0), theta=math.inf)
    assert sim.scene.state_hash() == h and sim.scene.num_agents == 10
    sim.step()
    assert not sim.warnings


def test_reprs_show_every_field():
    m = mnav.run_episode(mnav.generate_scenario("circle", 4, 0), policy="straight")
    r = repr(m)
    for field in ("agents", "steps", "success_rate", "collision_rate", "stuck_rate", "extra_time", "average_speed",
                  "makespan", "sim_time"):
        assert field + "=" in r, r
    space = mnav.parallel_env(family="circle", agents=2).action_space("robot_0")
    assert repr(space).startswith("Box([ 0. -1.]"), repr(space)  # Gymnasium's, with the real low bound
