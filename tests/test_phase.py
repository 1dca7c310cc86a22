"""The prosthesis phase estimate: state-based progression (thesis eq. 3.27)."""

from prosthenv.phase import STANCE, PhaseEstimator


def _estimator() -> PhaseEstimator:
    # phase_at: 1.2 m of hip progression per gait cycle, from the domain's start phase
    return PhaseEstimator(lambda s0, dx: s0 + dx / 1.2, toe_off=0.6, weight=600.0, dt=0.005)


def test_phase_follows_hip_progression():
    est = _estimator()
    est.reset(0.0, hip_x=0.0)
    for k in range(1, 41):  # 0.2 s at 1.2 m/s: the hip does 0.24 m
        est.update(hip_x=1.2 * 0.005 * k, foot_fz=600.0)
    assert est.domain == STANCE and abs(est.s - 0.2) < 1e-9
    for k in range(41, 61):  # the hip stops, then steps back: the phase holds, never runs backwards
        est.update(hip_x=0.24 - 0.001 * (k - 40), foot_fz=600.0)
    assert abs(est.s - 0.2) < 1e-9
    for k in range(200):  # unloaded after mid-stance: toe-off opens the swing where the stance phase was
        s_before = est.s
        if est.update(hip_x=0.24 + 0.006 * k, foot_fz=0.0) == "toe_off":
            break
    assert est.domain != STANCE and abs(est.s - s_before) < 1e-9 and est.s >= est.min_stance


def test_an_early_toe_off_neither_jumps_the_phase_nor_shortens_the_swing():
    # A foot that leaves the ground before the reference's toe-off (0.6 here) must not step every reference indexed
    # by the phase to the toe-off posture; the swing still takes the reference's swing progression to reach 1.
    est = _estimator()
    est.reset(0.0, hip_x=0.0)
    x = 0.0
    while est.s < 0.5:
        x += 0.006
        est.update(hip_x=x, foot_fz=600.0)
    s_before, x_toe = est.s, x
    assert est.update(hip_x=x, foot_fz=0.0) == "toe_off"
    assert est.domain != STANCE and abs(est.s - s_before) < 1e-9
    last = est.s
    while est.s < 1.0 - 1e-9:
        x += 0.006
        est.update(hip_x=x, foot_fz=0.0)
        assert est.s >= last  # continuous and monotone through the swing
        last = est.s
    assert abs((x - x_toe) - (1.0 - 0.6) * 1.2) <= 0.006
