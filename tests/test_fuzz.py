"""Protocol fuzzing: random strings never raise, and the controller's state keeps its invariants."""
from __future__ import annotations

import gymnasium
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from rhino_gym.controller import COUNTER_MAX, COUNTER_MIN, MarkIII, ServoTiming

# Mostly near-misses of real commands, plus arbitrary text, so the parser's corners get hit.
ALPHABET = st.sampled_from(list("ABCDEFGHIJKLMNOPQRSTXYZ?+-0123456789 \r\n\t") +
                           [chr(c) for c in (0, 7, 27, 127, 200, 0x2603)])
command_text = st.text(alphabet=ALPHABET, max_size=12) | st.text(max_size=12)
motion = st.lists(st.integers(-3, 3), min_size=8, max_size=8)


def check_invariants(ctl: MarkIII) -> None:
    for state in ctl.channels:
        assert COUNTER_MIN <= state.error <= COUNTER_MAX
        assert not (state.stalled and state.thermal)
        assert state.still_time >= 0 and state.stall_time >= 0
    assert len(ctl.outputs) == 8 and all(isinstance(v, bool) for v in ctl.outputs)
    assert len(ctl.aux) == 2


sequences = st.lists(st.tuples(command_text, motion), min_size=1, max_size=6)


@settings(max_examples=500, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(sequences)
def test_random_command_sequences_never_raise(sequence):
    """The short fuzz of the fast tier; the full tier runs the ten thousand below too."""
    run_sequence(sequence)


@pytest.mark.slow
@settings(max_examples=10_000, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(sequences)
def test_ten_thousand_random_command_sequences_never_raise(sequence):
    run_sequence(sequence)


def run_sequence(sequence) -> None:
    ctl = MarkIII("ABCDEF", ServoTiming())
    for text, deltas in sequence:
        result = ctl.execute(text)
        assert all(32 <= b <= 127 for b in result.reply)
        assert len(result.reply) <= 1
        if result.error:
            assert result.reply == b""
        ctl.process(0.05, deltas)
        check_invariants(ctl)


_ENV = {}


def fuzz_env():
    if "env" not in _ENV:
        _ENV["env"] = gymnasium.make("RhinoGym/Grasp-v0", obs_mode="state")
        _ENV["env"].reset(seed=0)
    return _ENV["env"]


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.text(alphabet=ALPHABET, max_size=40))
def test_random_action_strings_through_the_env_never_raise(text):
    env = fuzz_env()
    obs, reward, terminated, truncated, info = env.step(text)
    assert env.observation_space.contains(obs)
    assert isinstance(info["protocol_errors"], list)
    check_invariants(env.unwrapped.rig.controller)
    if terminated or truncated:
        env.reset(seed=1)
