"""Loading scenes, their diagnostics, cases and patches, and bad input."""
import json
import math

import pytest

import offdyn
from conftest import CRANE, REPO, run_cli


def test_load_file_gives_cases_and_channels():
    scene = offdyn.load(CRANE)
    assert scene.path == str(CRANE)
    contract = {"LC-1", "LC-1-no-absorber", "LC-2", "LC-2-no-absorber", "LC-2-flexible",
                "LC-2-flexible-no-absorber", "LC-1-winch-torque", "LC-2-frozen"}  # issue 14's case names
    assert contract <= set(scene.cases)
    assert len(scene.cases) == len(set(scene.cases))
    names = {c["name"]: c for c in scene.channels()}
    assert names["hoist.tension"]["unit"] == "N"
    assert names["load.position"]["columns"] == ["load.position.x", "load.position.y", "load.position.z"]


def test_load_dict(hook_dict):
    scene = offdyn.load(hook_dict)
    assert scene.path is None and scene.name == "<dict>"
    assert scene.doc == json.loads(json.dumps(hook_dict))
    scene.validate()


def test_diagnostic_has_the_pointer_line_and_column_the_cli_prints(tmp_path, hook_dict, exe):
    hook_dict["bodies"][1]["mass"] = -5
    hook_dict["forces"][0]["EA"] = "lots"
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(hook_dict, indent=2))
    scene = offdyn.load(path)
    with pytest.raises(offdyn.SceneError) as info:
        scene.validate()
    diags = info.value.diagnostics
    by_pointer = {d.pointer: d for d in diags}
    assert set(by_pointer) == {"/bodies/1/mass", "/forces/0/EA"}
    mass = by_pointer["/bodies/1/mass"]
    line = path.read_text().splitlines()[mass.line - 1]
    assert line[mass.column - 1:].startswith("-5"), (line, mass)
    assert "found -5" in mass.message
    # the same lines as `offdyn validate` (which tags the base scene's lines once for all cases)
    cli = run_cli(exe, "validate", path)
    assert cli.returncode == 2
    assert [d.text for d in diags] == cli.stderr.strip().splitlines()
    assert str(info.value) == cli.stderr.strip()


def test_diagnostic_of_a_dict_points_into_its_json_text(hook_dict):
    hook_dict["bodies"][1]["mass"] = 0
    with pytest.raises(offdyn.SceneError) as info:
        offdyn.load(hook_dict).validate()
    (d,) = info.value.diagnostics
    assert d.pointer == "/bodies/1/mass"
    text = offdyn.load(hook_dict).text
    assert text.splitlines()[d.line - 1][d.column - 1:].startswith("0")
    assert isinstance(info.value, ValueError)


def test_syntax_error_has_its_position(tmp_path):
    path = tmp_path / "broken.json"
    path.write_text('{\n  "format": "offdyn/1",\n  "bodies": [,]\n}\n')
    with pytest.raises(offdyn.SceneError) as info:
        offdyn.load(path)
    (d,) = info.value.diagnostics
    assert (d.line, d.column) == (3, 14) and "not valid JSON" in d.message


def test_missing_file():
    with pytest.raises(FileNotFoundError):
        offdyn.load(REPO / "no" / "such.json")


@pytest.mark.parametrize("value, error, where", [
    ({"bodies": {1, 2}}, TypeError, "/bodies"),
    ({"parameters": {"m": float("nan")}}, ValueError, "/parameters/m"),
    ({"parameters": {3: 1}}, TypeError, "/parameters"),
    ({"bodies": [{"name": "b", "mass": object()}]}, TypeError, "/bodies/0/mass"),
])
def test_a_dict_that_is_not_json_data_raises_naming_where(value, error, where):
    with pytest.raises(error, match="^" + where + ":"):
        offdyn.load(value)


def test_wrong_types_in_a_dict_are_scene_errors(hook_dict):
    hook_dict["bodies"][1]["mass"] = "heavy"
    hook_dict["analysis"] = {"type": "static"}
    with pytest.raises(offdyn.SceneError) as info:
        offdyn.load(hook_dict).run()
    pointers = {d.pointer for d in info.value.diagnostics}
    assert "/bodies/1/mass" in pointers and "/analysis" in pointers
    with pytest.raises(TypeError):
        offdyn.load(42)
    with pytest.raises(TypeError):
        offdyn.load(hook_dict).run(t_end="long")


def test_unknown_case_suggests_the_closest():
    scene = offdyn.load(CRANE)
    with pytest.raises(offdyn.SceneError, match="did you mean 'LC-2-flexible'") as info:
        scene.case("LC-2-flexble")
    assert info.value.diagnostics[0].pointer == "/cases"
    with pytest.raises(offdyn.SceneError, match="no case named"):
        scene.run(case="LC-22x")


def test_case_resolves_as_the_cli_expands_it(exe):
    scene = offdyn.load(CRANE)
    cli = run_cli(exe, "validate", CRANE, "--expand", "LC-2-no-absorber")
    assert cli.returncode == 0
    expanded = scene.case("LC-2-no-absorber").expand()
    expanded.pop("cases", None)
    assert expanded == json.loads(cli.stdout)
    assert scene.case("LC-2").case_name == "LC-2"


def test_patch_by_name_and_its_diagnostics(hook_dict):
    scene = offdyn.load(hook_dict)
    stiff = scene.patch({"forces": {"hoist": {"EA": 1.3e8}}, "parameters": {"m_hook": 2000}})
    doc = stiff.doc
    assert doc["forces"][0]["EA"] == 1.3e8 and doc["parameters"]["m_hook"] == 2000
    assert scene.doc["forces"][0]["EA"] == "=EA"  # the original is unchanged
    removed = scene.patch({"forces": {"hoist": None}, "output": {"channels": ["hook.position.z"]}})
    assert removed.doc["forces"] == []
    with pytest.raises(offdyn.SceneError) as info:
        scene.patch({"forces": {"hoistt": {"EA": 1}}})
    (d,) = info.value.diagnostics
    assert d.pointer == "/forces/hoistt" and "did you mean 'hoist'" in d.message
    with pytest.raises(TypeError):
        scene.patch(["not", "a", "dict"])


def test_patch_equals_the_case_with_the_same_patch():
    scene = offdyn.load(CRANE)
    patch = scene.doc["cases"]["LC-1-no-absorber"]
    a = scene.patch(patch).run(t_end=2)
    b = scene.run(case="LC-1-no-absorber", t_end=2)
    assert a.columns == b.columns
    for c in a.columns:
        assert (a[c] == b[c]).all(), c


def test_patch_may_add_a_case(hook_dict):
    scene = offdyn.load(hook_dict).patch({"cases": {"heavy": {"parameters": {"m_hook": 3000}}}})
    assert scene.cases == ["heavy"]
    r = scene.run(case="heavy", t_end=0)
    assert math.isclose(r.static["hoist.tension"], 3000 * 9.81, rel_tol=1e-6)


def test_types_gives_the_registry():
    t = offdyn.types()
    rope = t["force"]["rope"]
    ea = next(p for p in rope["params"] if p["name"] == "EA")
    assert ea["unit"] == "N" and ea["type"] == "number" and ea["doc"]
    assert {o["quantity"] for o in rope["outputs"]} >= {"tension"}
    assert "generalized_alpha" in t["solver"] and "point_mass" in t["body"]
    assert t["environment"]["params"]
