"""Config tests: conf/ composes, params.yaml agrees with it, the dvc.yaml files name only real keys."""

from __future__ import annotations

import dataclasses
import json
import logging
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from meansend.config import Config, ConfigError, load_params
from meansend.config.action import ACTION_SCHEMAS, PourConfig
from meansend.config.compose import compose_params, key_diff

ROOT = Path(__file__).resolve().parents[1]
ACTIONS = ["pull", "push", "lift", "pour", "take", "put", "unobstruct", "rake-pull", "rake-push"]
STEPS = ["simulate", "render", "segment", "featurize", "balance", "train"]


@pytest.fixture(scope="module")
def composed() -> str:
    return compose_params(ROOT / "conf", plugins_path=ROOT)


def test_params_yaml_agrees_with_conf(composed):
    assert (ROOT / "params.yaml").read_text(encoding="utf-8") == composed, \
        "params.yaml is out of date: run `meansend params`"


def test_all_nine_actions_compose_with_their_schemas(composed, tmp_path):
    path = tmp_path / "params.yaml"
    path.write_text(composed)
    cfg = load_params(path)
    assert list(cfg.actions) == ACTIONS
    assert type(cfg.actions["lift"]).__name__ == "LiftConfig"
    assert cfg.action("lift").lift_height == pytest.approx(0.2)


@pytest.mark.parametrize("profile", ["tiny", "default", "paper"])
def test_profiles_compose_and_validate(profile, tmp_path):
    path = tmp_path / "params.yaml"
    path.write_text(compose_params(ROOT / "conf", [f"profile={profile}"], plugins_path=ROOT))
    cfg = load_params(path)
    assert cfg.profile == profile


def _composed(tmp_path: Path, *overrides: str) -> Config:
    path = tmp_path / "params.yaml"
    path.write_text(compose_params(ROOT / "conf", list(overrides), plugins_path=ROOT))
    return load_params(path)


def test_profiles_scale_the_run(tmp_path):
    trials = {}
    for profile in ("tiny", "default", "paper"):
        cfg = _composed(tmp_path, f"profile={profile}")
        trials[profile] = sorted(cfg.trials(action) for action in cfg.actions)
    assert trials["tiny"][-1] < trials["default"][0] <= trials["default"][-1] < trials["paper"][0]


def test_an_action_s_own_trials_override_simulate_trials(tmp_path):
    cfg = _composed(tmp_path, "simulate.trials=7", "actions.pour.trials=11")
    assert cfg.trials("pour") == 11 and cfg.trials("lift") == 7


@pytest.mark.parametrize(("override", "message"), [
    ("actions.lift.lift_height=abc", "actions.lift.lift_height"),
    ("actions.lift.no_such_key=1", "actions.lift.no_such_key"),
    ("simulate.trials=many", "simulate.trials"),
    ("profile=huge", "profile"),
])
def test_bad_override_fails_composition_naming_the_key(override, message):
    with pytest.raises(ConfigError) as info:
        compose_params(ROOT / "conf", [override], plugins_path=ROOT)
    text = str(info.value)
    assert "\n" not in text
    assert message in text


@pytest.mark.parametrize(("edit", "message"), [
    (("actions", "lift", "lift_height"), -1.0),
    (("simulate", "trials"), 0),
    (("actions", "unobstruct", "partner"), "table"),
    (("actions", "pull", "program"), "dance"),
    (("seed",), "zero"),
])
def test_bad_values_in_params_yaml_fail_naming_the_key(edit, message, tmp_path):
    data = yaml.safe_load((ROOT / "params.yaml").read_text())
    node = data
    for part in edit[:-1]:
        node = node[part]
    node[edit[-1]] = message
    path = tmp_path / "params.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ConfigError) as info:
        load_params(path)
    assert str(info.value).startswith(".".join(edit) + ": ")
    assert "\n" not in str(info.value)


def test_unknown_action_is_a_clear_error():
    cfg = load_params(ROOT / "params.yaml")
    with pytest.raises(ConfigError, match="actions.dance: unknown action"):
        cfg.action("dance")


def test_missing_and_broken_params_files(tmp_path):
    with pytest.raises(ConfigError, match="no such params file"):
        load_params(tmp_path / "missing.yaml")
    broken = tmp_path / "broken.yaml"
    broken.write_text("seed: [unclosed\n")
    with pytest.raises(ConfigError, match="not valid YAML"):
        load_params(broken)
    binary = tmp_path / "binary.yaml"
    binary.write_bytes(b"\xff\xfe seed: 0\n")
    with pytest.raises(ConfigError, match=r"binary\.yaml: not UTF-8 text \(byte 0\)$"):
        load_params(binary)


def _resolve(node, key: str):
    for part in key.split("."):
        if not isinstance(node, dict) or part not in node:
            raise KeyError(key)
        node = node[part]
    return node


def _pipeline() -> dict:
    """Every stage definition of the root dvc.yaml and the step files, by name."""
    stages = dict(yaml.safe_load((ROOT / "dvc.yaml").read_text())["stages"])
    for path in sorted((ROOT / "pipeline").glob("*/dvc.yaml")):
        stages.update(yaml.safe_load(path.read_text())["stages"])
    return stages


def test_each_step_file_runs_its_step_in_the_root():
    files = sorted((ROOT / "pipeline").glob("*/dvc.yaml"))
    assert [f.parent.name for f in files] == sorted(STEPS)
    for path in files:
        dvc = yaml.safe_load(path.read_text())
        assert dvc["vars"] == ["../../params.yaml"], path
        assert list(dvc["stages"]) == [path.parent.name], path
        assert dvc["stages"][path.parent.name]["do"]["wdir"] == "../..", path


def _stage_instances(stages: dict, params: dict):
    """Each stage with foreach expanded, as (name, definition, substitutions)."""
    for name, stage in stages.items():
        if "foreach" in stage:
            items = _resolve(params, stage["foreach"].strip("${}"))
            for key in items:
                yield f"{name}@{key}", stage["do"], {"key": key}
        else:
            yield name, stage, {}


def test_every_params_key_and_path_dvc_yaml_names_exists():
    params = yaml.safe_load((ROOT / "params.yaml").read_text())
    checked = 0
    for _name, stage, subs in _stage_instances(_pipeline(), params):
        for entry in stage.get("params", []):
            key = entry if isinstance(entry, str) else next(iter(entry))
            key = key.replace("${key}", subs.get("key", ""))
            _resolve(params, key)  # KeyError names the missing key
            checked += 1
        text = yaml.safe_dump(stage)
        for ref in re.findall(r"\$\{([^}]+)\}", text):
            if ref not in subs and ref != "item":
                _resolve(params, ref)
    assert checked > 0


def test_per_action_stages_read_only_their_own_action():
    for stage in _pipeline().values():
        if "foreach" not in stage:
            continue
        keys = [p if isinstance(p, str) else next(iter(p)) for p in stage["do"].get("params", [])]
        assert "actions" not in keys
        assert all(k == "actions.${key}" for k in keys if k.startswith("actions"))


def test_render_lists_the_simulate_keys_its_simulator_reads():
    from meansend.world.simulator import SIMULATOR_KEYS

    params = _pipeline()["render"]["do"]["params"]
    assert sorted(p for p in params if p.startswith("simulate")) == \
        sorted(f"simulate.{k}" for k in SIMULATOR_KEYS)


def _defaults_of(cls: type) -> dict:
    """A dataclass's defaults as plain data (Config's actions have no default)."""
    out = {}
    for f in dataclasses.fields(cls):
        if f.default_factory is not dataclasses.MISSING:
            value = f.default_factory()
            out[f.name] = dataclasses.asdict(value) if dataclasses.is_dataclass(value) else value
        elif f.default is not dataclasses.MISSING:
            out[f.name] = f.default
    return out


def test_schema_defaults_agree_with_conf(composed):
    # conf/ is the source of every value; the dataclasses' defaults (which tests and one-section
    # code use) must say the same, section by section and action by action
    conf = yaml.safe_load(composed)
    conf.pop("conf_digest")  # made at composition, not a value of conf/
    code = _defaults_of(Config)
    code.pop("conf_digest")
    code.pop("actions")
    code["actions"] = {name: dataclasses.asdict(ACTION_SCHEMAS[action["program"]]())
                       for name, action in conf["actions"].items()}
    numbers = json.loads(json.dumps(conf), parse_float=float, parse_int=float)
    differ = key_diff(json.loads(json.dumps(code), parse_int=float), numbers, ("code", "conf/"))
    assert differ == [], "; ".join(differ)


def test_pour_waits_as_conf_says():
    assert PourConfig().wait_steps == 180


def test_a_key_missing_from_params_yaml_is_an_error(tmp_path):
    data = yaml.safe_load((ROOT / "params.yaml").read_text())
    del data["actions"]["lift"]["placement"]
    path = tmp_path / "params.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    with pytest.raises(ConfigError, match=r"^actions\.lift\.placement: missing key"):
        load_params(path)
    del data["actions"]["pour"]["wait_steps"]
    data["actions"]["lift"]["placement"] = {"ontop": 1.0}
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    with pytest.raises(ConfigError, match=r"^actions\.lift\.placement\.inside: missing key"):
        load_params(path)


def test_a_key_missing_from_conf_fails_composition(tmp_path):
    conf = tmp_path / "conf"
    shutil.copytree(ROOT / "conf", conf)
    pour = conf / "action" / "pour.yaml"
    pour.write_text("".join(line for line in pour.read_text().splitlines(keepends=True)
                            if not line.startswith("wait_steps:")))
    with pytest.raises(ConfigError) as info:
        compose_params(conf, plugins_path=ROOT)
    assert str(info.value).startswith("actions.pour.wait_steps: missing from conf/")


@pytest.mark.parametrize(("override", "message"), [
    ("actions.lift.lift_height=-1", "actions.lift.lift_height: must be > 0, got -1.0"),
    ("simulate.trials=0", "simulate.trials: must be >= 1, got 0"),
    ("actions.pour.trials=0", "actions.pour.trials: must be >= 1"),
    ("actions.unobstruct.partner=table", "actions.unobstruct.partner: must be one of"),
    ("actions.lift.partner=rake", "actions.lift.partner: must not be 'rake' for program 'lift'"),
    ("actions.rake-pull.partner=base", "actions.rake-pull.partner: must be 'rake'"),
])
def test_range_errors_fail_composition(override, message):
    # the Hydra schema validates what it composed, so `dvc exp run -S` fails before it writes
    with pytest.raises(ConfigError) as info:
        compose_params(ROOT / "conf", [override], plugins_path=ROOT)
    assert str(info.value).startswith(message) and "\n" not in str(info.value)


def test_every_profile_validates_its_composition():
    for path in sorted((ROOT / "conf" / "profile").glob("*.yaml")):
        text = path.read_text()
        assert f"profile: ${{meansend_checked:{path.stem}}}" in text, path


def _meansend(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([str(Path(sys.executable).parent / "meansend"), *args], cwd=ROOT,
                          capture_output=True, text=True, check=False)


def test_params_check_names_the_keys_that_differ(tmp_path):
    data = yaml.safe_load((ROOT / "params.yaml").read_text())
    data["actions"]["pour"]["wait_steps"] = 60
    del data["actions"]["lift"]["placement"]["near"]
    path = tmp_path / "params.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    result = _meansend("params", "--check", "--out", str(path))
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1
    assert "actions.lift.placement.near: missing from" in lines[0]
    assert "(and 1 more)" in lines[0]
    differ = key_diff(data, yaml.safe_load((ROOT / "params.yaml").read_text()),
                      ("params.yaml", "conf/"))
    assert differ == ["actions.lift.placement.near: missing from params.yaml",
                      "actions.pour.wait_steps: 60 in params.yaml, 180 in conf/"]
    assert _meansend("params", "--check").returncode == 0


def test_params_validates_before_it_writes(tmp_path):
    path = tmp_path / "params.yaml"
    path.write_text("seed: 0\n")
    result = _meansend("params", "actions.lift.lift_height=-1", "--out", str(path))
    assert result.returncode == 2
    assert result.stderr.strip() == "error: actions.lift.lift_height: must be > 0, got -1.0"
    assert path.read_text() == "seed: 0\n"


def test_params_composed_from_another_conf_are_refused(tmp_path, capsys, caplog):
    from stage_scripts import load_stage

    from meansend.config.digest import conf_digest

    conf = tmp_path / "conf"
    shutil.copytree(ROOT / "conf", conf)
    params = tmp_path / "params.yaml"
    params.write_text(compose_params(conf, ["profile=tiny"], plugins_path=ROOT), encoding="utf-8")
    # composed from the conf/ beside it, an override included: accepted
    assert load_params(params).conf_digest == conf_digest(conf) == conf_digest(ROOT / "conf")
    train = conf / "train" / "default.yaml"
    train.write_text("# a comment, which changes no value\n" + train.read_text())
    (conf / "train" / ".#default.yaml").write_text("an editor's lock file")
    assert load_params(params).profile == "tiny"
    tiny = conf / "profile" / "tiny.yaml"
    package = tiny.read_text()
    assert package.startswith("# @package _global_\n")
    tiny.write_text(package.replace("# @package _global_", "# @package _global_.train", 1))
    with pytest.raises(ConfigError, match="not composed from"):  # a Hydra directive counts
        load_params(params)
    tiny.write_text(package)
    train.write_text(train.read_text().replace("n_estimators: 50", "n_estimators: 60"))
    expected = (f"{params}: not composed from {conf}/ as it is now (edited since?): run "
                "`meansend params profile=tiny` (and an experiment's other -S overrides) to "
                "compose it again")
    with pytest.raises(ConfigError) as info:
        load_params(params)
    assert str(info.value) == expected
    stage = load_stage("balance")  # a stage says so before it reads anything
    with pytest.raises(SystemExit) as exit_info:
        stage.run_stage(stage.main, stage.parser(), [
            "--params", str(params), "--action", "lift", "--features", str(tmp_path / "no.parquet"),
            "--trials", str(tmp_path / "no.parquet"), "--out", str(tmp_path / "split.parquet"),
            "--report", str(tmp_path / "b.json")])
    assert exit_info.value.code == 2
    assert capsys.readouterr().err.strip() == f"error: {expected}"
    check = load_stage("conf")  # the stage that makes dvc status and dvc repro see conf/
    mark = tmp_path / "reports" / "conf" / "checked.txt"
    argv = ["--params", str(params), "--out", str(mark)]
    with pytest.raises(SystemExit) as exit_info:
        check.run_stage(check.main, check.parser(), argv)
    assert exit_info.value.code == 2
    assert capsys.readouterr().err.strip() == f"error: {expected}"
    assert not mark.exists()
    params.write_text(compose_params(conf, ["profile=tiny"], plugins_path=ROOT), encoding="utf-8")
    assert load_params(params).conf_digest == conf_digest(conf) != conf_digest(ROOT / "conf")
    with caplog.at_level(logging.INFO, logger="conf"):
        check.run_stage(check.main, check.parser(), argv)
    assert f"composed from {conf}/ as it is now (profile tiny, digest {conf_digest(conf)})" \
        in caplog.text
    assert mark.read_bytes() == check.MARK.encode()  # whatever the digest: nothing below reruns


def test_the_conf_stage_refuses_a_params_file_without_conf_beside_it(tmp_path, capsys):
    from stage_scripts import load_stage

    params = tmp_path / "params.yaml"
    shutil.copy(ROOT / "params.yaml", params)
    check = load_stage("conf")
    with pytest.raises(SystemExit) as exit_info:
        check.run_stage(check.main, check.parser(),
                        ["--params", str(params), "--out", str(tmp_path / "checked.txt")])
    assert exit_info.value.code == 2
    assert capsys.readouterr().err.strip() == \
        f"error: {tmp_path / 'conf'}/config.yaml: no such file (params.yaml is composed from conf/)"


def test_the_conf_stage_depends_on_conf_and_its_digest_alone():
    stage = yaml.safe_load((ROOT / "dvc.yaml").read_text())["stages"]["conf"]
    assert "conf" in stage["deps"] and stage["params"] == ["conf_digest"]
    # one output, a mark whose bytes never change (a new digest reruns the check alone), that
    # the first stage of every action's chain depends on, so a targeted repro runs the check
    mark = "${paths.reports}/conf/checked.txt"  # in git: a fresh clone has it
    assert stage["outs"] == [{mark: {"persist": True, "cache": False}}]
    stages = _pipeline()
    assert [name for name, other in stages.items()
            if mark in other.get("do", other).get("deps", [])] == ["simulate"]
    assert [name for name, other in stages.items() if "conf_digest" in
            (other.get("do", other).get("params") or [])] == ["conf"]


def test_a_damaged_conf_file_or_override_is_one_line(tmp_path):
    conf = tmp_path / "conf"
    shutil.copytree(ROOT / "conf", conf)
    segment = conf / "segment" / "default.yaml"
    good = segment.read_text()
    line = len(good.splitlines()) + 1
    segment.write_text(good + "min_points: [\n")
    with pytest.raises(ConfigError) as info:
        compose_params(conf, plugins_path=ROOT)
    where = re.fullmatch(rf"{re.escape(str(segment))}: not valid YAML at line (\d+) \(.+\)",
                         str(info.value))
    assert where and int(where[1]) in (line, line + 1), info.value  # where the parser stopped
    (conf / ".#config.yaml").symlink_to("user@host.1:1")  # an editor's lock: left out
    config = conf / "config.yaml"
    config.write_text(config.read_text() + "seed: 1\nseed: 2\n")
    segment.write_text(good)
    with pytest.raises(ConfigError) as info:
        compose_params(conf, plugins_path=ROOT)
    assert re.fullmatch(rf"{re.escape(str(config))}: not valid YAML at line \d+ \(found duplicate "
                        r"key seed\)", str(info.value)), info.value
    config.write_text(config.read_text().replace("seed: 1\nseed: 2\n", ""))
    segment.write_bytes(b"\xff\xfe" + good.encode())
    with pytest.raises(ConfigError) as info:
        compose_params(conf, plugins_path=ROOT)
    assert str(info.value) == f"{segment}: not UTF-8 text (byte 0)"
    with pytest.raises(ConfigError, match="^overrides =1: Config group override must be"):
        compose_params(ROOT / "conf", ["=1"], plugins_path=ROOT)


@pytest.mark.parametrize(("override", "message"), [
    ("simulate.workspace_radius=nan", "simulate.workspace_radius: expected a finite number, got nan"),
    ("render.noise.axial.base=inf", "render.noise.axial.base: expected a finite number, got inf"),
    ("paths.segment=", "paths.segment: must be a path (relative to the repository root), got an "
                       "empty string"),
])
def test_non_finite_numbers_and_empty_paths_are_refused(override, message):
    with pytest.raises(ConfigError) as info:
        compose_params(ROOT / "conf", [override], plugins_path=ROOT)
    assert str(info.value) == message


@pytest.mark.parametrize(("overrides", "message"), [
    (["render.light.direction=[0.0,0.0,0.0]"], "render.light.direction: must not be the zero vector"),
    (["render.light.ambient=0.7"], "render.light.ambient + diffuse + specular: must be <= 1, got "
                                   "0.7 + 0.4 + 0.0"),
    (["render.light.specular=0.2"], "render.light.ambient + diffuse + specular: must be <= 1, got "
                                    "0.6 + 0.4 + 0.2"),
    # 43.5 / (4.0 * 21.75) = 0.5 rounds to level 0 at far
    (["render.noise.quantisation.subpixel=21.75"], "render.noise.quantisation.subpixel: too large: "
                                                   "the disparity at camera.far=4.0 rounds to level 0"),
])
def test_lighting_and_quantisation_that_would_leave_no_object_pixels_are_refused(overrides, message):
    # each rendered every object's pixels black, saturated or without depth: segment dropped
    # every scene, or a fraction, and no stage failed
    with pytest.raises(ConfigError) as info:
        compose_params(ROOT / "conf", overrides, plugins_path=ROOT)
    assert str(info.value).startswith(message)
    for fine in (["render.light.ambient=0.33", "render.light.diffuse=0.56", "render.light.specular=0.11"],
                 ["render.noise.quantisation.subpixel=21.7"],  # level 1 at far
                 ["render.noise.quantisation.enabled=false", "render.noise.quantisation.subpixel=50.0"]):
        compose_params(ROOT / "conf", fine, plugins_path=ROOT)


def test_correlate_space_must_be_one_of_the_trained_spaces():
    # refused when composed, not by correlate after every action has trained
    with pytest.raises(ConfigError) as info:
        compose_params(ROOT / "conf", ["train.spaces=[pca,2d]"], plugins_path=ROOT)
    assert str(info.value) == "correlate.space: '1d' is not one of train.spaces (pca, 2d)"
    compose_params(ROOT / "conf", ["train.spaces=[pca,2d]", "correlate.space=2d"],
                   plugins_path=ROOT)


def test_params_check_of_an_empty_file_is_one_line(tmp_path, capsys):
    from meansend.cli import main

    empty = tmp_path / "params.yaml"
    empty.write_text("")
    with pytest.raises(SystemExit) as info:
        main(["params", "--check", "--conf", str(ROOT / "conf"), "--out", str(empty)])
    assert info.value.code == 2
    assert capsys.readouterr().err.strip() == \
        f"error: {empty}: expected a mapping of params sections (run `meansend params`)"
