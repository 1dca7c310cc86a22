"""prosthenv/TranstibialWalk-v0 (Heidarzadeh et al. 2019 geometry, optional SEA) and rmraic."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from prosthenv.baselines import make_policy
from prosthenv.envs.observation import INTENT_FIELDS, index
from prosthenv.evaluate import evaluate
from prosthenv.params import TranstibialProsthesis, build_transtibial_body, make_subject
from prosthenv.sea import SeriesElasticActuator, SpringTorqueLoop, h19_motor_torques

TT = "prosthenv/TranstibialWalk-v0"


@pytest.mark.parametrize("sea,command", [(False, "motor"), (True, "motor"), (True, "torque")])
def test_check_env_and_spaces(sea, command):
    env = gym.make(TT, sea=sea, sea_command=command)
    check_env(env.unwrapped, skip_render_check=True)
    assert env.action_space.shape == (1,)
    motor = sea and command == "motor"
    assert env.observation_space.shape == ((21,) if motor else (19,))
    p = TranstibialProsthesis()
    assert env.action_space.high[0] == pytest.approx(p.motor_torque_limit if motor else p.torque_peak)
    with pytest.raises(ValueError, match=r"shape \(1,\)"):
        env.reset(seed=0)
        env.step(np.zeros(2))
    env.close()


def test_body_uses_the_published_prosthesis_and_the_human_drives_the_knee(make_env):
    b = build_transtibial_body(make_subject("S1"))
    p = TranstibialProsthesis()
    assert b.body("p_shank").mass == p.shank_mass == 1.74 and b.body("p_foot").mass == 1.09
    assert b.body("p_foot").pos == (0.0, -0.24)
    env = gym.make(TT, subject="S1")
    u = env.unwrapped
    assert list(u.human.human_dof) == [3, 4, 5, 6, 7] and list(u.human.pros_dof) == [8]
    env.reset(seed=0)
    _, _, _, _, info = env.step(np.array([5.0], dtype=np.float32))
    assert info["torque"][0] == 0.0 and info["torque"][1] == 5.0  # the knee is the human's
    env.close()


def test_sea_spring_law_and_motor_dynamics():
    p = TranstibialProsthesis()
    sea = SeriesElasticActuator(p)
    sea.reset(0.1)
    assert sea.spring_torque(0.1) == 0.0
    sea.theta = 0.11
    assert sea.spring_torque(0.1) == pytest.approx(p.sea_k_flexion * p.sea_r**2 * np.tan(0.01))
    sea.theta = 0.09
    assert sea.spring_torque(0.1) == pytest.approx(p.sea_k_extension * p.sea_r**2 * np.tan(-0.01))
    sea.reset(0.0)  # a constant motor torque settles where the spring holds it: τ_s = η N T_m
    for _ in range(100000):  # 10 s: the lightly damped spring–motor mode has decayed
        sea.step(0.5, 0.0, 1e-4)
    assert sea.spring_torque(0.0) == pytest.approx(p.sea_efficiency * p.sea_ratio * 0.5, rel=1e-3)


def test_spring_torque_loop_settles_a_spring_torque_step():
    """The device's spring-torque loop (:class:`prosthenv.sea.SpringTorqueLoop`): with the ankle held, a commanded
    −50 N·m spring moment settles within 1 N·m, and at rest the motor carries τ*/(η N) — a series spring does not
    lower the static motor torque."""
    p = TranstibialProsthesis()
    sea = SeriesElasticActuator(p)
    sea.reset(0.0)
    loop = SpringTorqueLoop(p, 0.005)
    limit = p.motor_torque_limit
    for _ in range(40):  # 200 ms at 200 Hz, five 1 ms motor steps per command (the env's physics rate)
        u = float(np.clip(loop(-50.0, 0.0, 0.0, sea.theta, sea.omega), -limit, limit))
        for _ in range(5):
            sea.step(u, 0.0, 0.001)
    assert sea.spring_torque(0.0) == pytest.approx(-50.0, abs=1.0)
    assert u == pytest.approx(-50.0 / (p.sea_efficiency * p.sea_ratio), rel=0.02)


def test_sea_torque_command_runs_an_ankle_torque_controller_on_the_series_elastic_device():
    """``sea=True, sea_command="torque"``: the action is the ankle's spring-torque command and the device's own loop
    drives the motor, so a controller written for the stiff drive (``pushoff``) walks on the SEA unchanged; the
    springs, not the command, reach the ankle (``info["torque"]`` is the spring moment, ``info["motor_torque"]``
    the loop's output, within the motor's limit)."""
    env = gym.make(TT, subject="S1", sea=True, sea_command="torque", max_strides=6)
    assert env.unwrapped.obs_mode == "prosthesis" and not env.unwrapped.sea_enabled
    pol = make_policy("pushoff", env)
    obs, _ = env.reset(seed=0)
    pol.reset()
    cmd, applied, motor = [], [], []
    term = trunc = False
    while not (term or trunc):
        a, _ = pol.predict(obs)
        obs, _, term, trunc, info = env.step(a)
        cmd.append(float(a[0]))
        applied.append(info["torque"][1])
        motor.append(info["motor_torque"])
    env.close()
    assert not term and info["strides"] >= 6
    cmd, applied = np.asarray(cmd), np.asarray(applied)
    assert np.max(np.abs(motor)) <= TranstibialProsthesis().motor_torque_limit + 1e-9
    assert 0.0 < np.sqrt(np.mean((applied - cmd) ** 2)) < 0.5 * np.sqrt(np.mean(cmd**2))  # rendered, with a lag


def test_sea_command_is_checked_and_sets_the_actuation():
    from prosthenv.baselines import supports

    with pytest.raises(ValueError, match="sea_command must be one of"):
        gym.make(TT, sea=True, sea_command="position")
    with pytest.raises(ValueError, match="needs sea=True"):
        gym.make(TT, sea_command="torque")
    env = gym.make(TT, sea=True, sea_command="torque", obs_mode="intent")  # pd-mode's observation is allowed
    assert env.observation_space.shape == (19 + len(INTENT_FIELDS),)
    env.close()
    torque = {"sea": True, "sea_command": "torque"}
    assert supports("pd", TT, torque) and supports("pushoff", TT, torque) and supports("rmraic", TT, torque)
    assert not supports("pd", TT, {"sea": True}) and supports("rmraic", TT, {"sea": True})


def test_h19_after_the_fact_motor_torque_cuts_the_stance_torque_only_through_its_theta_l_estimate():
    """H19 eqs. 8–10 with their θ_L estimate (spring moment = ground moment in stance): in swing T_m is the
    stiff drive's τ/(η N); in stance (τ + τ_ext)/(η N). On a walk, where the loaded foot is nearly in moment
    balance (τ ≈ −τ_ext), that removes most of the stance motor torque — the "cut" of H19's Fig. 12."""
    p = TranstibialProsthesis()
    en = p.sea_efficiency * p.sea_ratio
    assert h19_motor_torques(p, 40.0, -30.0, False) == pytest.approx((40.0 / en, 40.0 / en))
    assert h19_motor_torques(p, 40.0, -30.0, True) == pytest.approx((40.0 / en, 10.0 / en))
    env = gym.make(TT, subject="S1", max_strides=3)
    pol = make_policy("rmraic-pushoff", env)
    obs, _ = env.reset(seed=0)
    pol.reset()
    i_fz = index("insole_fz", env.unwrapped.obs_mode)  # the ideal sensors of the base id: the true foot load
    nse, tm, loaded = [], [], []
    for _ in range(600):
        obs, _, term, trunc, info = env.step(pol.predict(obs)[0])
        nse.append(info["motor_torque_h19_nse"])
        tm.append(info["motor_torque_h19"])
        loaded.append(obs[i_fz] > 0.0)
        if term or trunc:
            break
    env.close()
    nse, tm, loaded = np.asarray(nse), np.asarray(tm), np.asarray(loaded)
    assert loaded.any() and (~loaded).any()
    np.testing.assert_allclose(tm[~loaded], nse[~loaded])
    rms = lambda x: float(np.sqrt(np.mean(x**2)))  # noqa: E731
    assert rms(tm[loaded]) < 0.3 * rms(nse[loaded])


def test_rmraic_walks_and_tracks_its_impedance_model():
    doc = evaluate("rmraic", TT, {"subject": "S1"}, episodes=1, strides=6, seed=0)
    s = doc["summary"]
    assert s["fall_rate"] == 0.0 and s["rmse_ankle"] < 0.2


def test_rmraic_drives_the_sea_in_the_loop():
    """With the SEA the walker gets through its first stride under the motor-torque command and the ankle
    stays near its reference — it is not fall-free (rmraic with the SEA falls within 20 strides on every
    seed measured, results/STATUS.md), so this checks the actuator loop, not the walk."""
    doc = evaluate("rmraic", TT, {"subject": "S1", "sea": True}, episodes=1, strides=6, seed=0)
    s = doc["summary"]
    assert s["strides_mean"] >= 1 and s["rmse_ankle"] < 0.2 and s["torque_rms_ankle"] > 1.0


def test_rmraic_refuses_the_transfemoral_env(make_env):
    with pytest.raises(ValueError, match="TranstibialWalk"):
        make_policy("rmraic", make_env())
    with pytest.raises(ValueError, match="SEA motor torque"):
        make_policy("pd", gym.make(TT, sea=True))


def test_pushoff_walks_the_sine_profile_where_pd_falls():
    """The phase-gated push-off law (stop 27) walks Heidarzadeh's 0.04 sin(2x) profile on a seed where
    ``pd`` — whose ankle does net negative work — falls within 8 strides (suite seed 4; seed 3 until the
    stop-29 weight fix)."""
    kwargs = {"subject": "S1", "terrain": "heidarzadeh"}
    assert evaluate("pd", TT, kwargs, episodes=1, strides=8, seed=4)["summary"]["fall_rate"] == 1.0
    s = evaluate("pushoff", TT, kwargs, episodes=1, strides=8, seed=4)["summary"]
    assert s["fall_rate"] == 0.0 and s["strides_mean"] == 8
    with pytest.raises(ValueError, match="transtibial ankle alone"):
        make_policy("pushoff", gym.make(TT, sea=True))


def _impedance_errors(policy, seed: int, strides: int, **env_kwargs) -> tuple[bool, np.ndarray]:
    """(fell, |φ − φ_m| per control step after the first stride) of an rmraic policy (a registered name, or a
    function of the env that builds one)."""
    env = gym.make(TT, subject="S1", max_strides=strides, **env_kwargs)
    pol = make_policy(policy, env) if isinstance(policy, str) else policy(env)
    obs, _ = env.reset(seed=seed)
    pol.reset()
    errors, term, trunc = [], False, False
    while not (term or trunc):
        obs, _, term, trunc, info = env.step(pol.predict(obs)[0])
        if info["strides"] >= 1:
            errors.append(abs(pol.last_diagnostics["impedance_error"]))
    env.close()
    return term, np.asarray(errors)


def test_rmraic_with_a_push_off_model_walks_the_sine_profile_and_tracks_its_model():
    """``rmraic-pushoff`` (stop 28): H19's law tracking a reference impedance model whose stance part is
    ``pushoff``'s springs. On the sine profile it walks a seed on which ``rmraic`` falls, and the ankle
    follows its impedance model to H19's 0.02 rad in RMS after the first stride."""
    fell, _ = _impedance_errors("rmraic", 0, 8, terrain="heidarzadeh")
    assert fell
    fell, err = _impedance_errors("rmraic-pushoff", 0, 8, terrain="heidarzadeh")
    assert not fell and np.sqrt(np.mean(err**2)) < 0.02 and err.max() < 0.05


def test_rmraic_with_a_push_off_model_meets_h19s_bound_on_a_1khz_loop():
    """H19 simulated in continuous time. On a 1 kHz device loop (the human re-planning at its usual 200 Hz)
    ``rmraic-pushoff`` keeps |φ − φ_m| below H19's 0.02 rad at every control step after the first stride
    (at 200 Hz the maximum is ≈ 0.03, a sampling limit: results/STATUS.md "Stop 31", "Stop 32")."""
    fell, err = _impedance_errors("rmraic-pushoff", 0, 4, control_hz=1000.0, human_hz=200.0)
    assert not fell and len(err) > 1000 and err.max() < 0.02


def test_rmraic_with_a_push_off_model_renders_its_springs_through_the_sea():
    """Stop 40: with the SEA in the loop (the motor torque as the action) ``rmraic-pushoff``'s stance law renders its
    springs, and the ankle follows the impedance model to about H19's 0.02 rad in RMS after the first stride. The
    stance model of stops 28–39 (I_s 0.2 and H19's λ''' term: the law cancels the measured ground moment through the
    spring's lag) misses it by about twice as much on the same seeds."""
    from dataclasses import replace

    from prosthenv.baselines.rmraic import RMRAIC_PUSHOFF, RMRAICPolicy

    def rms(policy) -> float:
        err = []
        for seed in (0, 1):
            fell, e = _impedance_errors(policy, seed, 6, sea=True)
            assert not fell
            err.append(e)
        return float(np.sqrt(np.mean(np.concatenate(err) ** 2)))

    new = rms("rmraic-pushoff")
    old = rms(lambda env: RMRAICPolicy(env, replace(RMRAIC_PUSHOFF, pushoff_inertia=0.2, stance_lam3=True)))
    assert new < 0.025 and old > 0.03 and new < 0.6 * old


def test_rmraic_config_rejects_a_reference_model_with_too_little_stiffness():
    from prosthenv.baselines import RMRAICConfig
    from prosthenv.baselines.pushoff import PushOffConfig

    with pytest.raises(ValueError, match="K_d/I_d"):
        RMRAICConfig(pushoff=PushOffConfig(k_pushoff=10.0))
    with pytest.raises(ValueError, match="pushoff_inertia"):
        RMRAICConfig(pushoff=PushOffConfig(), pushoff_inertia=0.0)
    with pytest.raises(ValueError, match="a number > 0 or 'drive'"):
        RMRAICConfig(pushoff=PushOffConfig(), pushoff_inertia="motor")
    from prosthenv.baselines.rmraic import RMRAICPolicy

    soft = RMRAICConfig(pushoff=PushOffConfig(k_pushoff=10.0), pushoff_inertia="drive")  # I_s known with the env
    with pytest.raises(ValueError, match="K_d/I_d"):
        RMRAICPolicy(gym.make(TT), soft)
    with pytest.raises(ValueError, match="phase_rate_smoothing"):
        RMRAICConfig(phase_rate_smoothing=0.0)
    with pytest.raises(ValueError, match="law must be one of"):
        RMRAICConfig(law="a19")
    with pytest.raises(ValueError, match="ground_feedforward must be True"):
        RMRAICConfig(law="a18", ground_feedforward=False)


def test_h19s_comparison_law_walks_the_sine_profile_and_tracks_its_model():
    """``mraic-grf-pushoff`` (the earlier law of Azimi et al. 2018, H19 eqs. 25–29, on the push-off stance model):
    it walks the 0.04 sin(2x) profile and follows its impedance model to an RMS under H19's 0.02 rad after the
    first stride; the published numbers (``mraic-grf-a18``) fall, as H19's own (``rmraic-h19``) do."""
    env = gym.make(TT, subject="S1", terrain="heidarzadeh", max_strides=6)
    pol = make_policy("mraic-grf-pushoff", env)
    assert pol.config.law == "a18"
    obs, _ = env.reset(seed=0)
    pol.reset()
    err, term, trunc = [], False, False
    while not (term or trunc):
        obs, _, term, trunc, info = env.step(pol.predict(obs)[0])
        if info["strides"] >= 1:
            err.append(pol.last_diagnostics["impedance_error"])
    env.close()
    assert not term and info["strides"] >= 6
    assert np.sqrt(np.mean(np.square(err))) < 0.02
    doc = evaluate("mraic-grf-a18", TT, {"subject": "S1"}, episodes=1, strides=6, seed=0)
    assert doc["summary"]["fall_rate"] == 1.0


@pytest.mark.parametrize("policy", ["pushoff-mode", "rmraic-pushoff-mode"])
def test_mode_aware_push_off_walks_up_a_ramp_where_pushoff_falls(policy):
    """``pushoff-mode`` and ``rmraic-pushoff-mode`` (stop 28): on a ramp up the first stance spring follows
    the ground angle and the push-off is stronger; on +5° both walk a training seed on which ``pushoff``
    falls within 6 strides (seed 100: with stop 37's continuous toe-off phase ``pushoff`` walks +3° for 6 strides
    on training seeds 100–111, and falls on +5° on 4 of 100–105, where both mode-aware ankles walk all 6)."""
    kwargs = {"subject": "S1", "terrain": {"type": "slope", "angle_deg": 5}}
    assert evaluate("pushoff", TT, kwargs, episodes=1, strides=6, seed=100)["summary"]["fall_rate"] == 1.0
    s = evaluate(policy, TT, kwargs, episodes=1, strides=6, seed=100)["summary"]
    assert s["fall_rate"] == 0.0 and s["strides_mean"] == 6
    with pytest.raises(ValueError, match="obs_mode=.intent."):
        make_policy(policy, gym.make(TT))
