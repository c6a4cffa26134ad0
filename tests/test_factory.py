"""Env construction errors name the user's kwarg, the env id and the allowed kwargs, never the registration's
internal ``task_factory`` (biped_envs.factory)."""

from __future__ import annotations

import pickle

import gymnasium as gym
import pytest

import biped_envs  # noqa: F401  (registers the ids)
from biped_envs.config import ConfigTypeError
from biped_envs.factory import user_error

TEO = "biped_envs/TEOBalance-v0"


@pytest.mark.parametrize("make", [lambda **kw: gym.make(TEO, **kw), lambda **kw: gym.make_vec(TEO, num_envs=2, **kw)],
                         ids=["make", "make_vec"])
def test_unknown_kwarg_names_it_the_env_and_the_allowed_ones(make):
    with pytest.raises(TypeError) as info:
        make(bogus=1)
    message = str(info.value)
    assert message.startswith(f"{TEO}: unknown argument(s) bogus; allowed: ")
    assert "episode_seconds" in message and "push_impulse" in message
    assert "task_factory" not in message and "environment creator" not in message and "platforms" not in message


def test_a_wrong_type_keeps_its_class_and_message():
    with pytest.raises(TypeError) as info:
        gym.make("biped_envs/AnklePrototype-v0", mass="heavy")
    assert "mass='heavy'" in str(info.value) and "task_factory" not in str(info.value)


def test_the_cli_error_is_the_same_line(capsys):
    from agents.cli import main

    with pytest.raises(SystemExit) as info:
        main(["eval", "--env", TEO, "--env-kwargs", "bogus=1", "--episodes", "1", "--quiet"])
    assert str(info.value).startswith(f"error: {TEO}: unknown argument(s) bogus; allowed: ")
    assert "task_factory" not in str(info.value)


def test_user_error_keeps_the_class_and_pickles_as_it():
    exc = user_error(ConfigTypeError("x=1 must be a string"))
    assert isinstance(exc, ConfigTypeError) and type(exc).__name__ == "ConfigTypeError"
    wrapped = type(exc)("x=1 must be a string was raised from the environment creator for E with kwargs ({})")
    assert str(wrapped) == "x=1 must be a string"
    back = pickle.loads(pickle.dumps(wrapped))
    assert type(back) is ConfigTypeError and str(back) == "x=1 must be a string"
    assert type(user_error(exc)) is type(exc)  # idempotent
