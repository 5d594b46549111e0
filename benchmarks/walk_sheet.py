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
        path = f"docs/walking/clips/{mood}.mp4"
        n = imageio.get_reader(path).count_frames()
        wanted = {int(k) for k in np.linspace(n * 0.35, n - 1, 5)}
        # Keep only the picked frames (half size): a whole clip decoded at once does not fit a small machine.
        pick = [f[::2, ::2] for i, f in enumerate(imageio.get_reader(path)) if i in wanted]
        rows.append(np.concatenate(pick, axis=1))
    imageio.imwrite(sys.argv[1], np.concatenate(rows, axis=0))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
