"""The built FMU as a file: validation, modelDescription.xml, bundle and documentation.

Nothing here executes the FMU; the FMUs are built once per session (``fmu_helpers``).
"""
import subprocess
import sys
import zipfile

import pytest
from lxml import etree

from fmu_helpers import REPO, fmu2d, fmu2d_16, fmu2d_pythonfmu, fmu3d  # noqa: F401

#: the parameter table of the issue: name -> (unit, default)
DEFAULTS_2D = {
    "length": ("m", 1.2), "area": ("m2", 0.0018), "second_moment": ("m4", 1.215e-8),
    "youngs_modulus": ("Pa", 0.7e6), "density": ("kg/m3", 5540.0), "damping": ("s", 0.0),
    "gravity_x": ("m/s2", 0.0), "gravity_y": ("m/s2", -9.81), "root_x": ("m", 0.0),
    "root_y": ("m", 0.0), "angle": ("rad", 0.0), "max_internal_step": ("s", 1e-4),
    "rho_inf": ("1", 1.0),
}


def _xml(path):
    with zipfile.ZipFile(path) as fmu:
        return etree.fromstring(fmu.read("modelDescription.xml"))


def _scalars(root):
    return {sv.get("name"): sv for sv in root.iter("ScalarVariable")}


@pytest.mark.parametrize("name", ["fmu2d", "fmu3d", "fmu2d_16", "fmu2d_pythonfmu"])
def test_validate_fmu_finds_no_problems(name, request):
    from fmpy.validation import validate_fmu

    path = request.getfixturevalue(name)
    assert validate_fmu(str(path)) == []
    cli = subprocess.run([sys.executable, "-m", "fmpy.cli", "validate", str(path)],
                         capture_output=True, text=True, timeout=120)
    assert cli.returncode == 0 and "No problems found" in cli.stdout


def test_fmpy_info_lists_variables_with_units(fmu2d):
    cli = subprocess.run([sys.executable, "-m", "fmpy.cli", "info", str(fmu2d)],
                         capture_output=True, text=True, timeout=120)
    assert cli.returncode == 0
    rows = {line.split()[0]: line.split() for line in cli.stdout.splitlines()
            if line.startswith("  ") and len(line.split()) > 2}
    assert rows["tip.x"][1:3] == ["output", "m"]
    assert rows["tip.v_y"][1:3] == ["output", "m/s"]
    assert rows["node[9].F_y"][1:4] == ["input", "0.0", "N"]
    assert rows["energy.strain"][1:3] == ["output", "J"]


def test_model_identifiers_and_capabilities(fmu2d, fmu3d):
    for path, identifier in ((fmu2d, "AncfBeam2D"), (fmu3d, "AncfBeam3D")):
        assert path.name == f"{identifier}.fmu"
        cosim = _xml(path).find("CoSimulation")
        assert cosim.get("modelIdentifier") == identifier
        for flag in ("canHandleVariableCommunicationStepSize", "canGetAndSetFMUstate",
                     "canSerializeFMUstate"):
            assert cosim.get(flag) == "true"


def test_every_real_has_a_defined_unit(fmu2d, fmu3d):
    for path in (fmu2d, fmu3d):
        root = _xml(path)
        units = {u.get("name") for u in root.find("UnitDefinitions")}
        reals = [sv for sv in root.iter("ScalarVariable") if sv.find("Real") is not None]
        assert reals and all(sv.find("Real").get("unit") in units for sv in reals)
        assert all(sv.get("description") for sv in root.iter("ScalarVariable"))


def test_parameters_match_the_specification(fmu2d):
    scalars = _scalars(_xml(fmu2d))
    for name, (unit, default) in DEFAULTS_2D.items():
        real = scalars[name].find("Real")
        assert scalars[name].get("causality") == "parameter"
        assert scalars[name].get("variability") == "fixed"
        assert real.get("unit") == unit and float(real.get("start")) == default
    support = scalars["support"].find("Integer")
    assert (support.get("start"), support.get("min"), support.get("max")) == ("1", "0", "2")
    n_elements = scalars["n_elements"]
    assert n_elements.get("variability") == "constant"
    assert n_elements.find("Integer").get("start") == "8"


def test_ranges_where_physics_demands(fmu2d):
    scalars = _scalars(_xml(fmu2d))
    for name in ("length", "area", "second_moment", "youngs_modulus", "density"):
        low = float(scalars[name].find("Real").get("min"))
        assert low > 0.0 and low == 5e-324  # x >= 5e-324 is exactly x > 0 for doubles
    # below 1e-8 s round-off swamps the accelerations (fmu_src/variables.py)
    assert float(scalars["max_internal_step"].find("Real").get("min")) == 1e-8
    steps = scalars["max_internal_steps"].find("Integer")
    assert (steps.get("start"), steps.get("min"), steps.get("max")) == ("100000", "1", None)
    assert float(scalars["damping"].find("Real").get("min")) == 0.0
    rho = scalars["rho_inf"].find("Real")
    assert (float(rho.get("min")), float(rho.get("max"))) == (0.0, 1.0)
    assert scalars["gravity_y"].find("Real").get("min") is None


def test_3d_variables(fmu3d):
    scalars = _scalars(_xml(fmu3d))
    for name in ("gravity_z", "root_z", "direction_x", "direction_y", "direction_z",
                 "tip.z", "tip.v_z", "root.F_z", "node[5].F_z", "node[5].z"):
        assert name in scalars
    for axis in "xyz":  # the tip force inputs of every build (issue 8), 3D with F_z
        tip = scalars[f"tip.F_{axis}"]
        assert tip.get("causality") == "input" and tip.find("Real").get("unit") == "N"
    assert "angle" not in scalars and "node[6].x" not in scalars
    assert float(scalars["direction_x"].find("Real").get("start")) == 1.0


def test_inputs_and_outputs_per_node(fmu2d_16):
    scalars = _scalars(_xml(fmu2d_16))
    names = set(scalars)
    for i in range(1, 18):
        assert {f"node[{i}].F_x", f"node[{i}].F_y", f"node[{i}].x", f"node[{i}].y"} <= names
        assert scalars[f"node[{i}].F_y"].get("causality") == "input"
        assert float(scalars[f"node[{i}].F_y"].find("Real").get("start")) == 0.0
    assert "node[18].x" not in names and "node[0].x" not in names
    outputs = {"tip.x", "tip.y", "tip.v_x", "tip.v_y", "root.F_x", "root.F_y",
               "energy.kinetic", "energy.strain", "energy.potential"}
    assert all(scalars[n].get("causality") == "output" for n in outputs)


def test_model_structure(fmu2d):
    root = _xml(fmu2d)
    variables = list(root.iter("ScalarVariable"))
    outputs = [str(i + 1) for i, sv in enumerate(variables)
               if sv.get("causality") == "output"]
    structure = root.find("ModelStructure")
    listed = structure.find("Outputs").findall("Unknown")
    assert [u.get("index") for u in listed] == outputs
    assert all(u.get("dependencies") == "" for u in listed)  # no direct feed-through
    initial = structure.find("InitialUnknowns").findall("Unknown")
    assert [u.get("index") for u in initial] == outputs


def test_bundle_contents(fmu2d, fmu2d_16):
    with zipfile.ZipFile(fmu2d) as fmu:
        names = set(fmu.namelist())
        module = fmu.read("resources/slavemodule.txt").decode().strip()
        requirements = fmu.read("resources/requirements.txt").decode()
        page = fmu.read("documentation/index.html").decode()
    package = "_ancf_fmu_" + module.removeprefix("ancf_beam_")
    assert f"resources/{module}.py" in names
    assert f"resources/{package}/ancf_model/__init__.py" in names
    assert f"resources/{package}/beam.py" in names
    assert not any(n.startswith("resources/ancf_model/") for n in names)
    assert not any("__pycache__" in n for n in names)
    assert "numpy" in requirements and "scipy" in requirements
    for text in ("youngs_modulus", "node[9].F_y", "energy.potential", "0.0018"):
        assert text in page
    with zipfile.ZipFile(fmu2d_16) as fmu:
        other = fmu.read("resources/slavemodule.txt").decode().strip()
    assert other != module  # two FMUs never share a slave module name


def test_pythonfmu_binary_facts_are_recorded(fmu2d_pythonfmu):
    """The unload work-around needs the address of the binary's static ``pyState``."""
    import hashlib
    import json

    from fmu_src.pythonfmu_binary import KNOWN_SHA256

    with zipfile.ZipFile(fmu2d_pythonfmu) as fmu:
        config = json.loads(fmu.read("resources/ancf_fmu.json"))
        binary = fmu.read("binaries/linux64/AncfBeam2D.so")
    fix = config["pystate_fix"]
    assert config["binary"] == "pythonfmu" and fix["offset"] > 0
    assert fix["sha256"] == hashlib.sha256(binary).hexdigest() == KNOWN_SHA256


def test_pythonfmu_patches_refuse_an_unknown_binary(tmp_path, monkeypatch):
    """The work-arounds patch one known build: any other binary stops the build."""
    import build_fmu
    from fmu_src.pythonfmu_binary import UnknownBinary, pystate_fix

    other = tmp_path / "libpythonfmu-export.so"
    data = bytearray(build_fmu.LINUX_BINARY.read_bytes())
    data[-1] ^= 1  # one bit differs: a different build for all the patches know
    other.write_bytes(bytes(data))
    with pytest.raises(UnknownBinary, match="sha256"):
        pystate_fix(other)
    monkeypatch.setattr(build_fmu, "LINUX_BINARY", other)
    with pytest.raises(UnknownBinary, match="binary='native'"):
        build_fmu.build(output=tmp_path / "out", binary="pythonfmu")


def test_native_binary_exports_the_fmi2_co_simulation_api(fmu2d, tmp_path):
    """The default linux64 binary is the project's own: every FMI 2.0 CS function, no
    libpython dependency (it uses the host's interpreter), no PythonFMU patches."""
    import ctypes
    import json

    from fmu_src.native_binary import EXPORTS

    with zipfile.ZipFile(fmu2d) as fmu:
        config = json.loads(fmu.read("resources/ancf_fmu.json"))
        (tmp_path / "b.so").write_bytes(fmu.read("binaries/linux64/AncfBeam2D.so"))
    assert config["binary"] == "native" and config["pystate_fix"] is None
    library = ctypes.CDLL(str(tmp_path / "b.so"))
    assert all(hasattr(library, name) for name in EXPORTS)
    needed = subprocess.run(["readelf", "-d", str(tmp_path / "b.so")], capture_output=True,
                            text=True, check=True).stdout
    assert "libpython" not in needed


def test_build_is_deterministic_in_its_names(fmu2d, tmp_path_factory):
    """Same sources and options -> same module name; the FMU is rebuilt from scratch."""
    import build_fmu

    before = set(sys.modules)
    again = build_fmu.build("beam2d", 8, tmp_path_factory.mktemp("again"))
    added = set(sys.modules) - before
    with zipfile.ZipFile(fmu2d) as a, zipfile.ZipFile(again) as b:
        module = a.read("resources/slavemodule.txt").decode()
        assert module == b.read("resources/slavemodule.txt").decode()
        assert a.read("resources/ancf_fmu.json") == b.read("resources/ancf_fmu.json")
    package = "_ancf_fmu_" + module.removeprefix("ancf_beam_")
    # the build imports the slave to describe it, but leaves none of the FMU's modules
    assert not [m for m in added if m.split(".")[0] in (module, package)]


def test_command_line_prints_the_path(tmp_path):
    cli = subprocess.run([sys.executable, str(REPO / "build_fmu.py"), "--element",
                          "beam3d", "--elements", "2", "--output", str(tmp_path)],
                         capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert cli.returncode == 0, cli.stderr
    assert cli.stdout.strip() == str(tmp_path / "AncfBeam3D.fmu")
    assert (tmp_path / "AncfBeam3D.fmu").is_file()


@pytest.mark.parametrize("kwargs, match", [
    ({"element": "plate"}, "element"), ({"n_elements": 0}, "n_elements"),
    ({"n_elements": 2.5}, "n_elements"), ({"n_elements": True}, "n_elements"),
])
def test_bad_build_arguments(kwargs, match, tmp_path):
    import build_fmu

    with pytest.raises(ValueError, match=match):
        build_fmu.build(output=tmp_path, **kwargs)


def test_native_fmu_carries_the_fmi_headers_notice(fmu2d, fmu2d_pythonfmu):
    """The native binary is compiled against the FMI 2.0 headers, whose 2-clause BSD
    licence asks binary redistributions to reproduce the notice; PythonFMU's does not."""
    name = "documentation/licenses/FMI2-headers-LICENSE.txt"
    with zipfile.ZipFile(fmu2d) as fmu:
        notice = fmu.read(name).decode()
        page = fmu.read("documentation/index.html").decode()
    assert "Modelica Association" in notice and "2-Clause BSD" in notice
    assert "FMI2-headers-LICENSE.txt" in page
    with zipfile.ZipFile(fmu2d_pythonfmu) as fmu:
        assert name not in fmu.namelist()
