"""MkDocs hook: a rendered frame of each env id for the Environments page, made at build time.

The frames come from ``env.render()`` (``render_mode="rgb_array"``) after a few hundred control
steps under the mid-range command, so the picture shows what the code draws today. They are
added to the site as generated files (``assets/render-<name>.png``), not committed.
"""

from __future__ import annotations

import io
from typing import Any

#: (file stem, registered id) of the pictures.
RENDERS = (("render-paper", "frictiongym/FrictionDamper-v0"), ("render-ideal", "frictiongym/FrictionDamperIdeal-v0"))
#: control steps before the frame is taken (0.15 s at 2 kHz: the motion has built up)
STEPS = 300


def render_png(env_id: str) -> bytes:
    """One rgb_array frame of ``env_id`` after :data:`STEPS` steps at the mid command, as PNG bytes."""
    import gymnasium as gym
    import numpy as np
    from matplotlib.image import imsave

    import frictiongym  # noqa: F401  (registers the ids)

    env = gym.make(env_id, render_mode="rgb_array")
    env.reset(seed=0)
    env.render()  # the renderer records every step from its first frame on (the loop trace)
    for _ in range(STEPS):
        env.step(np.zeros(1, np.float32))
    frame = env.render()
    env.close()
    buf = io.BytesIO()
    imsave(buf, frame, format="png")
    return buf.getvalue()


def on_files(files: Any, config: Any) -> Any:
    from mkdocs.structure.files import File

    for stem, env_id in RENDERS:
        files.append(File.generated(config, f"assets/{stem}.png", content=render_png(env_id)))
    return files
