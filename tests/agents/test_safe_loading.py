"""Loading a model runs no code from it; a model for another env, or a damaged one, is named as such."""

from __future__ import annotations

import base64
import json
import pickle
import shutil
import zipfile
from pathlib import Path

import gymnasium as gym
import pytest

import beam_agents.files.vecnormalize as vecnormalize
import beam_agents.learned.catalogue as catalogue
from beam_agents.files.safe_loading import (
    ModelFileError,
    SpaceMismatchError,
    UnsafeFileError,
    read_model_file,
)
from beam_agents.learned.catalogue import shipped_files
from beam_agents.learned.sb3_policy import WrongEnvError, load_sb3_policy

MASS = "beam_env/SlidingMassBeam-v0"
SUPPORT = "beam_env/MovableSupportBeam-v0"


class _Payload:
    """Unpickling this writes ``marker``: what a malicious model file could do."""

    def __init__(self, marker: Path) -> None:
        self.marker = marker

    def __reduce__(self):
        return (exec, (f"open({str(self.marker)!r}, 'w').write('ran')",))


def _serialized(marker: Path, **readable: object) -> dict:
    blob = base64.b64encode(pickle.dumps(_Payload(marker))).decode()
    return {":type:": "<class 'abc.ABCMeta'>", ":serialized:": blob, **readable}


def _rewrite_data(src: Path, dst: Path, change) -> None:
    """A copy of the model zip ``src`` with its data JSON passed through ``change``."""
    with zipfile.ZipFile(src) as a, zipfile.ZipFile(dst, "w") as b:
        for item in a.infolist():
            content = a.read(item.filename)
            if item.filename == "data":
                data = json.loads(content)
                change(data)
                content = json.dumps(data).encode()
            b.writestr(item, content)


@pytest.fixture()
def mass_zip(tmp_path: Path) -> Path:
    """The shipped PPO zip for SlidingMassBeam-v0 alone in a folder, with its JSON statistics."""
    model, stats = shipped_files("ppo", MASS)
    out = tmp_path / "agent"
    out.mkdir()
    shutil.copy(model, out / "model.zip")
    shutil.copy(stats, out / "model_vecnormalize.json")
    return out / "model.zip"


def test_a_payload_in_the_zip_data_is_never_unpickled(mass_zip: Path, tmp_path: Path) -> None:
    marker = tmp_path / "ran"
    # in an entry the loader replaces (the policy class, claiming to be SB3's own): loads, runs nothing
    evil = mass_zip.with_name("evil.zip")
    init = "<function ActorCriticPolicy.__init__ at 0x0>"
    _rewrite_data(
        mass_zip,
        evil,
        lambda d: d.update(
            policy_class=_serialized(marker, __module__="stable_baselines3.common.policies", __init__=init),
            _last_obs=_serialized(marker),
        ),
    )
    shutil.copy(mass_zip.with_name("model_vecnormalize.json"), evil.with_name("evil_vecnormalize.json"))
    policy = load_sb3_policy(evil, MASS)
    assert policy.model.policy_class.__name__ == "ActorCriticPolicy"
    assert not marker.exists()
    # in an entry it cannot replace: refused, naming the entry and the opt-in
    _rewrite_data(mass_zip, evil, lambda d: d.update(extra=_serialized(marker)))
    with pytest.raises(UnsafeFileError, match=r"evil\.zip: refused.*extra.*trust_pickle=True"):
        load_sb3_policy(evil, MASS)
    assert not marker.exists()
    # the opt-in is what it says: the pickle runs
    load_sb3_policy(evil, MASS, trust_pickle=True)
    assert marker.read_text() == "ran"


def test_pickled_statistics_beside_a_zip_are_refused_without_opt_in(mass_zip: Path) -> None:
    stats_json = mass_zip.with_name("model_vecnormalize.json")
    json_policy = load_sb3_policy(mass_zip, MASS)
    trusted = vecnormalize.load_vecnormalize_json(stats_json)
    stats_json.unlink()
    pkl = mass_zip.with_name("model_vecnormalize.pkl")
    pkl.write_bytes(pickle.dumps(trusted))
    with pytest.raises(UnsafeFileError, match=r"model_vecnormalize\.pkl: refused.*trust_pickle=True"):
        load_sb3_policy(mass_zip, MASS)
    policy = load_sb3_policy(mass_zip, MASS, trust_pickle=True)
    obs = gym.make(MASS).reset(seed=3)[0]
    assert (policy.normalize(obs) == json_policy.normalize(obs)).all()


def test_damaged_statistics_are_named(mass_zip: Path) -> None:
    stats = mass_zip.with_name("model_vecnormalize.json")
    for text in ("", '{"format": "other"}', stats.read_text()[:200]):
        stats.write_text(text)
        with pytest.raises(ModelFileError, match=r"model_vecnormalize\.json: damaged or foreign"):
            load_sb3_policy(mass_zip, MASS)


def test_shipped_agents_are_checked_against_their_sha256(tmp_path: Path, monkeypatch) -> None:
    model, stats = shipped_files("ppo", MASS)
    for path in (model, stats, model.with_suffix(".json")):
        shutil.copy(path, tmp_path / path.name)
    monkeypatch.setattr(catalogue, "PRETRAINED_DIR", tmp_path)
    assert load_sb3_policy("ppo", MASS).action_repeat == 10
    with zipfile.ZipFile(tmp_path / model.name, "a") as archive:  # a valid zip, but not the shipped one
        archive.writestr("extra.txt", "changed")
    with pytest.raises(ModelFileError, match=r"ppo-SlidingMassBeam-v0\.zip: sha256 .* differs"):
        load_sb3_policy("ppo", MASS)
    shutil.copy(model, tmp_path / model.name)
    (tmp_path / stats.name).write_text((tmp_path / stats.name).read_text().replace("10.0", "11.0"))
    with pytest.raises(ModelFileError, match=r"_vecnormalize\.json: sha256 differs"):
        load_sb3_policy("ppo", MASS)


def test_a_model_for_another_env_is_named(tmp_path: Path) -> None:
    support_zip, _ = shipped_files("ppo", SUPPORT)  # same spaces as SlidingMass: its provenance says
    with pytest.raises(WrongEnvError, match=r"made for beam_env/MovableSupportBeam-v0 .*not for .*Sliding"):
        load_sb3_policy(support_zip, MASS)
    from stable_baselines3 import PPO

    PPO("MlpPolicy", gym.make("Pendulum-v1"), n_steps=64, batch_size=64, device="cpu").save(
        tmp_path / "pendulum.zip"
    )
    with pytest.raises(
        SpaceMismatchError, match=r"pendulum\.zip: the model's observation space is Box.*\(3,\)"
    ):
        load_sb3_policy(tmp_path / "pendulum.zip", MASS)
    with pytest.raises(SpaceMismatchError, match=r"observation space is Box.*\(3,\)"):
        load_sb3_policy(tmp_path / "pendulum.zip", MASS, trust_pickle=True)  # trusted, still checked


@pytest.mark.parametrize("keep", [0, 100, 0.5, -100, -10])
def test_a_truncated_zip_is_reported_as_damaged(mass_zip: Path, keep: float) -> None:
    raw = mass_zip.read_bytes()
    n = int(len(raw) * keep) if isinstance(keep, float) else (keep if keep >= 0 else len(raw) + keep)
    mass_zip.write_bytes(raw[:n])
    with pytest.raises(ModelFileError, match=r"model\.zip: damaged model file") as info:
        load_sb3_policy(mass_zip, MASS)
    assert "not a Stable-Baselines3 model" not in str(info.value)


def test_a_flipped_bit_is_reported_as_damaged(mass_zip: Path) -> None:
    raw = bytearray(mass_zip.read_bytes())
    with zipfile.ZipFile(mass_zip) as archive:
        info = archive.getinfo("policy.pth")
    raw[info.header_offset + 30 + len(info.filename) + 40] ^= 0x10  # inside the entry's bytes
    mass_zip.write_bytes(bytes(raw))
    with pytest.raises(ModelFileError, match=r"damaged model file \(the entry 'policy.pth' fails its CRC"):
        read_model_file(mass_zip)


def test_a_zip_that_is_not_a_model_is_named(tmp_path: Path) -> None:
    path = tmp_path / "other.zip"
    with zipfile.ZipFile(path, "w") as archive:
        archive.writestr("readme.txt", "hello")
    with pytest.raises(ModelFileError, match=r"other\.zip: a zip file but not a Stable-Baselines3 model"):
        load_sb3_policy(path, MASS)


def test_trusted_pickled_statistics_convert_to_json(mass_zip: Path, capsys) -> None:
    from beam_agents.files.vecnormalize import main

    stats_json = mass_zip.with_name("model_vecnormalize.json")
    expected = load_sb3_policy(mass_zip, MASS)
    pkl = mass_zip.with_name("model_vecnormalize.pkl")
    pkl.write_bytes(pickle.dumps(vecnormalize.load_vecnormalize_json(stats_json)))
    stats_json.unlink()
    with pytest.raises(
        UnsafeFileError, match=r"python -m beam_agents\.files\.vecnormalize .*model_vecnormalize\.pkl"
    ):
        load_sb3_policy(mass_zip, MASS)
    assert main([str(pkl)]) == 0 and "model_vecnormalize.json" in capsys.readouterr().out
    pkl.unlink()
    policy = load_sb3_policy(mass_zip, MASS)
    obs = gym.make(MASS).reset(seed=4)[0]
    assert (policy.normalize(obs) == expected.normalize(obs)).all()


def test_evaluate_refuses_a_pickle_unless_trusted(mass_zip: Path, capsys) -> None:
    import sys

    sys.path.insert(0, str(Path(__file__).resolve().parents[2]))
    import evaluate

    stats_json = mass_zip.with_name("model_vecnormalize.json")
    mass_zip.with_name("model_vecnormalize.pkl").write_bytes(
        pickle.dumps(vecnormalize.load_vecnormalize_json(stats_json))
    )
    stats_json.unlink()
    argv = ["--policies", str(mass_zip), "--seeds", "0", "--no-plots"]
    with pytest.raises(SystemExit) as info:
        evaluate.main(argv)
    assert info.value.code == 2 and "--trust-pickle" in capsys.readouterr().err
    assert evaluate.main([*argv, "--trust-pickle"]) == 0
