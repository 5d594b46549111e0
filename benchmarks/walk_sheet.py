"""Contact sheet of walking clips: five frames (from 35 % of each clip to its end) per mood, one row each.

    python benchmarks/walk_sheet.py docs/walking/moods.png calm tired nervous alert bored curious

(clips from docs/walking/clips/MOOD.mp4, made by `robot-idle sim --headless --video`).
"""

from __future__ import annotations

import sys

import imageio
import numpy as np


def main() -> int:
    rows = []
    for mood in sys.argv[2:]:
        frames = list(imageio.get_reader(f"docs/walking/clips/{mood}.mp4"))
        n = len(frames)
        pick = [frames[int(k)] for k in np.linspace(n * 0.35, n - 1, 5)]
        rows.append(np.concatenate([f[::2, ::2] for f in pick], axis=1))
    imageio.imwrite(sys.argv[1], np.concatenate(rows, axis=0))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
