"""Offscreen videos of a policy walking: ``prosthenv render --policy pd --out walk.mp4``.

The env renders with its ``side`` camera (tracks the walker's centre of mass, so the walker stays in
frame and the ground/terrain passes by). One frame is kept every ``round(control_hz / fps)`` control
steps; frames go to an MP4 (H.264 through imageio-ffmpeg) or, for a ``.gif`` path, a GIF. Offscreen
OpenGL on a machine without a display: ``MUJOCO_GL=osmesa`` (Debian ``libosmesa6``) or ``egl``.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym


def record(policy_name: str, out: str, env_id: str = "prosthenv/TransfemoralWalk-v0",
           env_kwargs: dict[str, Any] | None = None, seed: int = 0, strides: int = 5, fps: int = 50,
           width: int = 640, height: int = 480) -> dict[str, Any]:
    """Run one seeded episode of at most ``strides`` strides and write its video to ``out``."""
    import imageio.v2 as imageio

    from prosthenv.baselines import make_policy

    if fps < 1:
        raise ValueError(f"fps must be >= 1, got {fps}")
    from prosthenv.baselines import policy_env_kwargs

    kwargs = {**policy_env_kwargs(policy_name), **(env_kwargs or {}), "max_strides": strides, "render_mode": "rgb_array",
              "width": width, "height": height}
    env = gym.make(env_id, **kwargs)
    frames = 0
    try:
        policy = make_policy(policy_name, env)
        obs, info = env.reset(seed=seed)
        policy.reset()
        every = max(int(round(1.0 / (env.unwrapped.dt * fps))), 1)
        writer_kw = {"fps": fps} if out.endswith(".gif") else {"fps": fps, "codec": "libx264", "quality": 7,
                                                               "macro_block_size": 8}
        with imageio.get_writer(out, **writer_kw) as writer:
            writer.append_data(env.render())
            frames, step, terminated, truncated = 1, 0, False, False
            while not (terminated or truncated):
                action, _ = policy.predict(obs, deterministic=True)
                obs, _, terminated, truncated, info = env.step(action)
                step += 1
                if step % every == 0:
                    writer.append_data(env.render())
                    frames += 1
    finally:
        env.close()  # closes the renderer too
    return {"out": out, "frames": frames, "fps": fps, "strides": info["strides"], "fell": bool(terminated),
            "duration_s": info["time"]}
