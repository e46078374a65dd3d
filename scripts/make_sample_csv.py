#!/usr/bin/env python3
"""Generate assets/samples/wave.csv: a small synthetic mocap CSV (one arm, as the mocap files of the
importer's layout are) for the README's calls and their test.

Deterministic (no randomness, no clock). Python 3 standard library only.

    python3 scripts/make_sample_csv.py            # writes assets/samples/wave.csv
    python3 scripts/make_sample_csv.py --check    # exits 1 if the file on disk differs

Torso frame (upload it with `?frame=torso&mirror=true`): x forward out of the chest, y to the
signer's left, z up; metres and seconds. The left shoulder at (0, 0.18, 0), the elbow held still
0.30 m from it, the forearm 0.26 m long and rising from 0.1 to 0.9 rad above horizontal and back
down (a minimum-jerk wave, 2 s at 30 Hz). The hand's rigid body has its x axis along the forearm,
so the estimated hand-frame offset is the identity. Columns: t, the wrist position and quaternion
(w, x, y, z), the elbow position.
"""

import math
import pathlib
import sys

OUT = pathlib.Path(__file__).resolve().parent.parent / "assets" / "samples" / "wave.csv"
FRAMES = 61
DURATION = 2.0
ELBOW = (0.05, 0.22, -0.2948)
FOREARM = 0.26


def render() -> str:
    cols = ["t"] + [f"l_wrist_{c}" for c in "xyz"] + [f"l_wrist_q{c}" for c in "wxyz"]
    cols += [f"l_elbow_{c}" for c in "xyz"]
    lines = [",".join(cols)]
    for i in range(FRAMES):
        s = i / (FRAMES - 1)
        # Up and back down, each half minimum-jerk (zero velocity at the ends and the top).
        tau = 2 * s if s <= 0.5 else 2 - 2 * s
        lift = 0.1 + 0.8 * (10 * tau**3 - 15 * tau**4 + 6 * tau**5)
        wrist = (
            ELBOW[0] + FOREARM * math.cos(lift),
            ELBOW[1],
            ELBOW[2] + FOREARM * math.sin(lift),
        )
        # A rotation about y by -lift takes the body's x axis onto the forearm direction.
        quat = (math.cos(-lift / 2), 0.0, math.sin(-lift / 2), 0.0)
        row = [DURATION * s, *wrist, *quat, *ELBOW]
        lines.append(",".join(f"{v:.6f}" for v in row))
    return "\n".join(lines) + "\n"


def main() -> int:
    text = render()
    if sys.argv[1:] == ["--check"]:
        if OUT.read_text() != text:
            print(f"{OUT} differs from what scripts/make_sample_csv.py generates", file=sys.stderr)
            return 1
        return 0
    OUT.write_text(text)
    print(f"wrote {OUT} ({FRAMES} frames)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
