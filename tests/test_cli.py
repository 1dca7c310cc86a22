import json
import subprocess
import sys


def _run(*args):
    return subprocess.run([sys.executable, "-m", "prosthenv.cli", *args], capture_output=True, text=True)


def test_evaluate_writes_json(tmp_path):
    out = tmp_path / "run.json"
    r = _run("evaluate", "--policy", "passive", "--episodes", "2", "--strides", "2", "--seed", "7", "--out", str(out))
    assert r.returncode == 0, r.stderr
    doc = json.loads(out.read_text())
    for key in ("policy", "env_id", "env_kwargs", "seeds", "versions", "episodes", "summary"):
        assert key in doc
    assert doc["seeds"] == [7, 8]
    ep = doc["episodes"][0]
    for key in ("seed", "fell", "strides", "duration_s", "distance_m", "rmse"):
        assert key in ep
    assert set(ep["rmse"]) == {"knee", "ankle"} and set(ep["rmse"]["knee"]) == {"stance", "swing", "all"}
    for key in ("fall_rate", "strides_mean", "rmse_knee", "rmse_ankle"):
        assert key in doc["summary"]
    assert {"python", "prosthenv", "mujoco", "gymnasium"} <= set(doc["versions"])


def test_evaluate_errors(tmp_path):
    out = tmp_path / "x.json"
    for args in (["--policy", "nope"], ["--policy", "pd", "--env", "Nope-v0"],
                 ["--policy", "pd", "--env-kwargs", "{bad json"], ["--policy", "pd", "--env-kwargs", "[1]"],
                 ["--policy", "pd", "--env-kwargs", '{"subject": "S9"}']):
        r = _run("evaluate", *args, "--episodes", "1", "--strides", "1", "--out", str(out))
        assert r.returncode != 0 and "error" in r.stderr.lower(), args
        assert not out.exists()


def test_leaderboard_and_list_errors(tmp_path):
    r = _run("leaderboard", "--suite", "nope", "--out", str(tmp_path))
    assert r.returncode == 2 and "unknown suite" in r.stderr
    r = _run("leaderboard", "--suite", "quick", "--policies", "pd,nope", "--out", str(tmp_path))
    assert r.returncode == 2 and "unknown policy" in r.stderr
    assert not (tmp_path / "leaderboard.md").exists()
    r = _run("list")
    assert r.returncode == 0 and "quick" in r.stdout and "idclfqp-sensor" in r.stdout


def test_render_writes_a_video(tmp_path):
    """``prosthenv render`` records a short episode offscreen (MUJOCO_GL=osmesa in CI)."""
    import os

    import pytest

    imageio = pytest.importorskip("imageio.v2")
    out = tmp_path / "walk.gif"
    env = {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "osmesa")}
    r = subprocess.run([sys.executable, "-m", "prosthenv.cli", "render", "--policy", "pd", "--strides", "1",
                        "--fps", "10", "--width", "96", "--height", "72", "--out", str(out)],
                       capture_output=True, text=True, env=env)
    if r.returncode != 0 and ("OSMesa" in r.stderr or "gladLoadGL" in r.stderr or "mjr_" in r.stderr):
        pytest.skip(f"offscreen rendering unavailable: {r.stderr[-300:]}")
    assert r.returncode == 0, r.stderr
    frames = imageio.mimread(str(out))
    assert len(frames) >= 5 and frames[0].shape[:2] == (72, 96)
    assert max(f.std() for f in frames) > 0  # not blank
    bad = _run("render", "--policy", "pd", "--out", str(tmp_path / "x.avi"))
    assert bad.returncode == 2 and ".mp4 or .gif" in bad.stderr


def test_intact_human_probe_walks_flat_ground_with_the_human_driving_the_prosthesis():
    """``scripts/intact_human_probe.py`` (diagnosis tool): with the virtual human's QP driving the prosthesis
    joints (the action ignored: the `passive` policy alone falls at once) the walker walks two strides on
    flat ground. Also guards the script's anchors in ``VirtualHuman.torques`` (it exits if they are gone)."""
    from pathlib import Path

    script = Path(__file__).resolve().parents[1] / "scripts" / "intact_human_probe.py"
    r = subprocess.run([sys.executable, str(script), "--episodes", "1", "--strides", "2"], capture_output=True,
                       text=True)
    assert r.returncode == 0, r.stderr
    assert "falls 0 / 1, strides [2]" in r.stdout, r.stdout


def test_landing_probe_lists_alternating_landings_and_its_slope_assist_is_off_on_flat_ground():
    """``scripts/landing_probe.py`` (diagnosis tool): on flat ground `pd`'s landings alternate between the
    feet, each heel lands ahead of the centre of mass, and the diagnostic slope assist pushes nothing there
    (the events are identical with and without it)."""
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "scripts"))
    from landing_probe import landings

    events, info = landings("pd", {"subject": "S1"}, seed=0, strides=3)
    lands = [e for e in events if e["event"] == "land"]
    assert not info["fall"] and len(lands) >= 5
    assert all(a["foot"] != b["foot"] for a, b in zip(lands, lands[1:]))
    assert all(e["heel_ahead_of_com"] > 0.05 for e in lands[1:])
    assisted, _ = landings("pd", {"subject": "S1"}, seed=0, strides=3, assist=1.0)
    assert assisted == events


def test_trace_episode_script_prints_the_end_of_a_fall():
    """``scripts/trace_episode.py`` (diagnosis tool): the passive leg falls within a stride, and the trace
    ends at the fall with one row per printed step."""
    from pathlib import Path

    script = Path(__file__).resolve().parents[1] / "scripts" / "trace_episode.py"
    r = subprocess.run([sys.executable, str(script), "--policy", "passive", "--strides", "2", "--last", "0.2",
                        "--every", "1"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    assert "fell: True" in lines[0] and lines[1].split()[:2] == ["t", "stride"]
    assert 35 <= len(lines) - 2 <= 45  # 0.2 s at 200 Hz, every step


def test_gait_profile_script_bins_the_walk_against_the_reference(tmp_path):
    """``scripts/gait_profile.py`` (diagnosis tool): ten phase bins with the prosthetic foot on the ground
    in stance and off it in swing, the reference walk's foot pitch beside the simulated one, prosthetic
    heel strikes at phase ≈ 0, and the device ankle doing positive work (push-off)."""
    import json
    from pathlib import Path

    script = Path(__file__).resolve().parents[1] / "scripts" / "gait_profile.py"
    out = tmp_path / "profile.json"
    r = subprocess.run([sys.executable, str(script), "--policy", "pd", "--strides", "5", "--json", str(out)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    doc = json.loads(out.read_text())
    bins = doc["bins"]
    assert [b["phase"][0] for b in bins] == [round(0.1 * k, 3) for k in range(10)]
    stance, swing = bins[2], bins[8]  # phase 0.2–0.3 (prosthesis stance) and 0.8–0.9 (its swing)
    assert stance["contact"]["pros_heel"] + stance["contact"]["pros_toe"] > 0.9 and stance["fz_bw"]["prosthesis"] > 0.3
    assert swing["contact"]["pros_heel"] == swing["contact"]["pros_toe"] == 0.0 and swing["fz_bw"]["prosthesis"] == 0.0
    assert bins[6]["foot_pitch"]["prosthesis_ref"] < -0.5  # reference walk: toe down just after toe-off
    pros = doc["landings"]["prosthesis"]
    assert pros["n"] >= 2 and (pros["phase"] < 0.15 or pros["phase"] > 0.9)
    assert doc["work_per_stride_J_per_kg"]["p_ankle"][0] > 0.1
    assert "sound heel strikes" in r.stdout and "work per stride" in r.stdout


def test_gait_events_script_finds_double_support_and_no_flight_in_pds_walk(tmp_path):
    """``scripts/gait_events.py`` (diagnosis tool): `pd`'s walk is a walk — both feet on the ground for part
    of every stride, never neither — and the sound foot lands after the reference's 0.50."""
    import json
    from pathlib import Path

    script = Path(__file__).resolve().parents[1] / "scripts" / "gait_events.py"
    out = tmp_path / "events.json"
    r = subprocess.run([sys.executable, str(script), "--policies", "pd", "--subjects", "S1", "--seeds", "1",
                        "--strides", "5", "--out", str(out)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    (row,) = json.loads(out.read_text())["summary"]
    assert row["falls"] == 0 and row["flight"] == 0.0 and row["double"] > 0.08
    assert 0.50 < row["sound_landing"] < 0.62  # before the prosthesis's toe-off
    assert "| `pd` | S1 | 0/1 |" in r.stdout


def test_rate_probe_script_shows_the_unscaled_knee_chattering_at_the_thesis_rate():
    """``scripts/rate_probe.py`` (diagnosis tool): one line per seed and a summary; at 166 Hz ``rsac`` with its
    K_d unscaled has a larger high-frequency knee torque than with the shipped rate-scaled K_d."""
    from pathlib import Path

    script = Path(__file__).resolve().parents[1] / "scripts" / "rate_probe.py"

    def median_hf(*extra: str) -> float:
        r = subprocess.run([sys.executable, str(script), "--policy", "rsac", "--loop", "ideal", "--control-hz",
                            str(1000.0 / 6), "--seeds", "0-0", "--strides", "2", *extra], capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        assert r.stdout.startswith("seed 0: walked 2") and "falls 0/1" in r.stdout
        return float(r.stdout.rsplit("median hf ", 1)[1].split()[0])

    assert median_hf() < median_hf("--config", '{"kd_scaling": "none"}')


def test_phase_consistency_script_compares_device_and_geometric_phase():
    """``scripts/phase_consistency.py`` (diagnosis tool): one row per 0.05 bin of the stance phase, with the
    geometric phase rising through stance, and the mean offset between the two phases."""
    from pathlib import Path

    script = Path(__file__).resolve().parents[1] / "scripts" / "phase_consistency.py"
    r = subprocess.run([sys.executable, str(script), "--policy", "pd", "--strides", "4"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    rows = [line.split("|")[1:-1] for line in r.stdout.splitlines() if line.startswith("| 0.")]
    assert len(rows) >= 10
    geo = [float(c[1]) for c in rows]
    assert geo[-1] > geo[0] + 0.3 and all(b >= a for a, b in zip(geo, geo[1:]))  # monotone over the stance
    assert "mean device − geometric phase:" in r.stdout


def test_adaptive_sweep_script_reports_each_variant_and_rejects_unknown_overrides():
    """``scripts/adaptive_sweep.py`` (tuning tool): one line per variant with its falls; a misspelt override is a clear
    error naming what is allowed."""
    from pathlib import Path

    script = Path(__file__).resolve().parents[1] / "scripts" / "adaptive_sweep.py"

    def sweep(variants: str) -> subprocess.CompletedProcess:
        return subprocess.run([sys.executable, str(script), "--law", "rsc", "--seed", "0", "--episodes", "1",
                               "--strides", "1", "--variants", variants], capture_output=True, text=True)

    ok = sweep('{"a": {}, "b": {"swing": {"lam": 20.0}}}')
    assert ok.returncode == 0, ok.stderr
    lines = [ln for ln in ok.stdout.splitlines() if ln.startswith("rsc ")]
    assert [ln.split(":")[0] for ln in lines] == ["rsc a", "rsc b"] and all("falls 0/1" in ln for ln in lines)
    bad = sweep('{"a": {"swing": {"lamda": 20.0}}}')
    assert bad.returncode != 0 and "lam" in bad.stderr and "takes a dict" in bad.stderr
