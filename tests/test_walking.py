"""The benchmark tells a working prosthesis from a dead one."""

import pytest

from prosthenv.evaluate import evaluate


def test_passive_falls_quickly():
    doc = evaluate("passive", "prosthenv/TransfemoralWalk-v0", {}, episodes=5, strides=10, seed=0)
    falls_within_10 = [e["fell"] and e["strides"] < 10 for e in doc["episodes"]]
    assert sum(falls_within_10) >= 4


def test_pd_walks_several_strides_and_beats_passive():
    pd = evaluate("pd", "prosthenv/TransfemoralWalk-v0", {}, episodes=2, strides=4, seed=0)
    passive = evaluate("passive", "prosthenv/TransfemoralWalk-v0", {}, episodes=2, strides=4, seed=0)
    assert pd["summary"]["strides_mean"] > passive["summary"]["strides_mean"]
    assert pd["summary"]["rmse_knee"] < passive["summary"]["rmse_knee"]
    assert pd["summary"]["strides_mean"] >= 3


@pytest.mark.slow
@pytest.mark.parametrize("subject", ["S1", "S2"])
def test_pd_walks_100_strides(subject):
    doc = evaluate("pd", "prosthenv/TransfemoralWalk-v0", {"subject": subject}, episodes=5, strides=100, seed=0)
    assert doc["summary"]["fall_rate"] == 0.0
    assert abs(doc["summary"]["speed_mps"] / doc["target_speed_mps"] - 1.0) <= 0.10


def test_virtual_human_brakes_by_foot_placement_when_too_fast():
    """`pd` on S2 walks faster than its target; the human's foot-placement speed integral
    (HumanConfig.fp_ki) must bring it back towards the target — without it the speed stays high."""
    kw = {"subject": "S2"}
    on = evaluate("pd", "prosthenv/TransfemoralWalk-v0", kw, episodes=1, strides=20, seed=0)
    off = evaluate("pd", "prosthenv/TransfemoralWalk-v0", {**kw, "human_config": {"fp_ki": 0.0}},
                   episodes=1, strides=20, seed=0)
    target = on["target_speed_mps"]
    assert on["summary"]["fall_rate"] == off["summary"]["fall_rate"] == 0.0
    assert off["summary"]["speed_mps"] > 1.08 * target  # the walker over-propels without the integral
    assert on["summary"]["speed_mps"] < off["summary"]["speed_mps"] - 0.02  # measured: 1.334 vs 1.374 m/s (target 1.236)
