"""The package documents and types itself: a docstring on every public name,
stubs of the extension that match it (python/stubs.py), the examples
type-checked by mypy against those stubs, and help(mnav.Simulation) that
reads as documentation."""

import glob
import inspect
import os
import pydoc
import re
import subprocess
import sys

import pytest

import mnav

SOURCE = os.environ.get("MNAV_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
STUBS_SCRIPT = os.path.join(SOURCE, "python", "stubs.py")
COMMITTED_STUBS = os.path.join(SOURCE, "python", "mnav", "_mnav.pyi")
MYPY_CONFIG = os.path.join(SOURCE, "python", "mypy.ini")
EXAMPLES = sorted(glob.glob(os.path.join(SOURCE, "examples", "python", "*.py")))


def has_doc(obj):
    """Whether obj has a docstring of its own: pybind11's generated signature
    lines ("f(self: X, a: int) -> None", "Overloaded function.") do not count."""
    d = inspect.getdoc(obj) or ""
    lines = [line for line in d.splitlines()
             if line.strip() and not line.lstrip().startswith(tuple(f"{i}. " for i in range(1, 9)))]
    text = [line for line in lines if not (("(" in line and ") ->" in line) or line.strip() == "Overloaded function.")]
    return bool(text)


def is_pybind11_enum(cls):
    return inspect.isclass(cls) and hasattr(cls, "__members__") and "__entries" in vars(cls)


def undocumented():
    """Public names of mnav (and the public members of its classes) without a docstring."""
    missing = []
    for name in mnav.__all__:
        obj = getattr(mnav, name)
        if not has_doc(obj):
            missing.append(name)
        if not inspect.isclass(obj):
            continue
        for k, v in vars(obj).items():
            if k.startswith("_"):
                continue
            # The `name` and `value` properties of enums are pybind11's own; it gives no way to document them.
            if is_pybind11_enum(obj) and k in ("name", "value"):
                continue
            f = v.fget if isinstance(v, property) else v
            if callable(f) or isinstance(v, property) or type(v).__name__ == "property":
                if not has_doc(getattr(obj, k) if not isinstance(v, property) else v):
                    missing.append(f"{name}.{k}")
    return missing


def test_every_public_name_has_a_docstring():
    missing = undocumented()
    assert not missing, f"{len(missing)} public names without a docstring:\n" + "\n".join(missing)


def test_enum_values_are_documented():
    for enum in (mnav.AgentStatus, mnav.Kinematics):
        doc = inspect.getdoc(enum)
        for member in enum.__members__:
            assert re.search(rf"^\s*{member} : \S", doc, re.M), f"{enum.__name__}.{member} has no description"


def test_public_python_functions_are_annotated():
    # The pure-Python API (environments, bench, policies): every parameter and
    # the return value carry a type hint.
    def check(label, f):
        sig = inspect.signature(f)
        for p in list(sig.parameters.values()):
            if p.name in ("self", "cls"):
                continue
            assert p.annotation is not inspect.Parameter.empty, f"{label}: parameter {p.name} has no type hint"
        assert sig.return_annotation is not inspect.Signature.empty, f"{label}: no return type hint"

    modules = ("mnav.env", "mnav.bench", "mnav.policy", "mnav.gym_env")
    checked = 0
    for name in mnav.__all__:
        obj = getattr(mnav, name)
        if getattr(obj, "__module__", None) not in modules:
            continue
        if inspect.isclass(obj):
            for k, v in vars(obj).items():
                if k.startswith("_") and k != "__init__":
                    continue
                f = v.fget if isinstance(v, property) else v.__func__ if isinstance(v, staticmethod) else v
                if inspect.isfunction(f):
                    check(f"{name}.{k}", f)
                    checked += 1
        elif inspect.isfunction(obj):
            check(name, obj)
            checked += 1
    assert checked > 30


def test_committed_stubs_are_current():
    pytest.importorskip("pybind11_stubgen", reason="pybind11-stubgen (python/requirements-dev.txt)")
    r = subprocess.run([sys.executable, STUBS_SCRIPT, "--check"], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, (
        "python/mnav/_mnav.pyi differs from the stubs of the built extension; regenerate them with "
        "`PYTHONPATH=build/python python3 python/stubs.py`:\n" + r.stdout[-20000:] + r.stderr)


def test_package_ships_the_stubs_beside_the_extension():
    # The package under test (the build tree's, or an installed one) has the
    # stubs as committed: mypy and editors find them there.
    shipped = os.path.join(os.path.dirname(mnav._mnav.__file__), "_mnav.pyi")
    assert os.path.exists(shipped), f"{shipped}: missing (python/CMakeLists.txt, MNAV_PY_SOURCES)"
    with open(shipped) as a, open(COMMITTED_STUBS) as b:
        assert a.read() == b.read(), f"{shipped}: not the committed stubs (rebuild to copy them)"


# A few misuses that mypy must find: evidence that it read mnav's stubs
# rather than treating the package as untyped.
MISUSE = '''\
import mnav
sim = mnav.Simulation(mnav.generate_scenario("circle", "ten"))
sim.stepp()
label: str = mnav.run_episode(mnav.generate_scenario("circle", 4))
env = mnav.parallel_env(family="circle", agents=4)
obs, infos = env.reset(seed="0")
'''
MISUSE_LINES = {2: "generate_scenario", 3: "stepp", 4: "Metrics", 6: "reset"}


@pytest.fixture(scope="module")
def mypy_report(tmp_path_factory):
    api = pytest.importorskip("mypy.api", reason="mypy (python/requirements-dev.txt)")
    tmp = tmp_path_factory.mktemp("mypy")
    misuse = tmp / "misuse.py"
    misuse.write_text(MISUSE)
    assert EXAMPLES, f"no examples in {SOURCE}/examples/python"
    stdout, stderr, status = api.run(["--config-file", MYPY_CONFIG, "--cache-dir", str(tmp / "cache"),
                                      "--no-error-summary", "--show-error-codes", *EXAMPLES, str(misuse)])
    assert not stderr, stderr
    return stdout, str(misuse)


def test_examples_type_check_with_mypy(mypy_report):
    stdout, misuse = mypy_report
    others = [line for line in stdout.splitlines() if line.strip() and not line.startswith(misuse + ":")]
    assert not others, "mypy finds errors in the examples or the package:\n" + "\n".join(others)


def test_mypy_reads_the_package_types(mypy_report):
    stdout, misuse = mypy_report
    errors = {}
    for line in stdout.splitlines():
        m = re.match(re.escape(misuse) + r":(\d+): error: (.*)", line)
        if m:
            errors.setdefault(int(m.group(1)), []).append(m.group(2))
    for lineno, word in MISUSE_LINES.items():
        assert any(word in e for e in errors.get(lineno, [])), \
            f"mypy did not flag line {lineno} of:\n{MISUSE}\nits output:\n{stdout}"


def test_help_of_simulation_reads_well():
    text = pydoc.render_doc(mnav.Simulation, renderer=pydoc.plaintext)
    lines = [line[4:] if line.startswith(" |  ") else line for line in text.splitlines()]
    header = next(i for i, line in enumerate(lines) if line.startswith("class Simulation("))
    doc = inspect.getdoc(mnav.Simulation).splitlines()
    # The class docstring comes first, whole, usage example included.
    assert lines[header + 1:header + 1 + len(doc)] == doc
    assert any("sim.step()" in line for line in doc) and any("mnav.Simulation(" in line for line in doc)
    # Then the main methods and properties, each with its own text.
    for name in ("step", "run", "state", "metrics", "trajectory", "add_agent", "remove_agent", "set_goal",
                 "set_pose", "set_velocity", "set_params", "set_policy", "on_event"):
        assert re.search(rf"^ \|  {name}\(", text, re.M), f"help(mnav.Simulation) does not list {name}()"
        assert has_doc(getattr(mnav.Simulation, name)), name
    for name in ("scene", "seed", "warnings", "wall_seconds", "policy_label"):
        assert re.search(rf"^ \|  {name}$", text, re.M), f"help(mnav.Simulation) does not list {name}"
    # Signatures name the class and the arguments: no `self: object`, no arg0.
    assert "self: object" not in text and "arg0" not in text
