#!/usr/bin/env python3
"""Generate the sign dictionary in assets/signs/ from hand-authored keyframes.

Deterministic (no randomness, no clock): running it twice gives byte-identical files.
Python 3.11 standard library only.

    python3 scripts/make_signs.py            # writes assets/signs/*.json
    python3 scripts/make_signs.py --check    # exits 1 if the files on disk differ from the output

Model
-----
Torso frame (the Demonstration's "torso" frame): origin midway between the shoulders, x forward out
of the chest, y to the signer's left, z up; metres and seconds. Shoulders at (0, +-0.18, 0), upper arm
0.30 m, forearm 0.26 m.

Each arm is authored as keyframes of the wrist (position, hand orientation given by two directions:
where the fingers point and where the back of the hand faces), the elbow swivel angle and the hand
closure. Between keyframes every quantity follows the minimum-jerk profile
s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5 (zero velocity and acceleration at each keyframe); a segment
may follow an arc about an axis instead of a straight line (circles, book opening). The elbow is then
solved from the wrist: it lies on the circle of points 0.30 m from the shoulder and 0.26 m from the
wrist; the swivel angle picks the point on that circle, measured from a reference direction pointing
down and out, positive = elbow away from the body. So both bone lengths are constant to rounding
error in every frame.

Canonical hand frame (see crates/core/src/demo/mod.rs): x along the fingers (wrist to middle-finger
base), z out of the back of the hand, y = z cross x. Quaternions [w, x, y, z].
"""

from __future__ import annotations

import argparse
import json
import math
import pathlib
import sys

# ----------------------------------------------------------------------------- body model

SHOULDER_Y = 0.18
UPPER_ARM = 0.30
FOREARM = 0.26
FPS = 20.0
# Hand geometry used only to place hands relative to contact points (m).
FINGER_TIP = 0.18  # wrist to middle fingertip, flat hand
PALM = 0.08  # wrist to palm centre along the fingers
THICK = 0.015  # palm centre to the palm's skin surface (half the hand's thickness)
FIST = 0.035  # half the thickness of a fist, thumb side to little-finger side is ~0.09

# Torso box for plausibility checks (elbows and forearms must stay outside it).
TORSO_MIN = (-0.12, -0.14, -0.60)
TORSO_MAX = (0.09, 0.14, 0.02)

# Handshapes: closure of little, ring, middle, index, thumb bend, thumb rotation (0 open .. 1 closed;
# thumb rotation 0 = thumb beside the index in the palm's plane, 1 = opposed, under the fingers).
SHAPES = {
    "B": [0.0, 0.0, 0.0, 0.0, 0.35, 0.55],  # flat hand, fingers together, thumb folded alongside
    "open_B": [0.0, 0.0, 0.0, 0.0, 0.1, 0.2],  # flat hand, thumb out
    "5": [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],  # spread hand
    "claw_5": [0.55, 0.55, 0.55, 0.55, 0.35, 0.3],  # spread hand, fingers bent
    "claw_5_closed": [0.8, 0.8, 0.8, 0.8, 0.5, 0.4],
    "S": [1.0, 1.0, 1.0, 1.0, 0.7, 0.9],  # fist, thumb across the fingers
    "A": [1.0, 1.0, 1.0, 1.0, 0.0, 0.15],  # fist, thumb up alongside the index
    "1": [1.0, 1.0, 1.0, 0.0, 0.65, 0.9],  # index extended
    "X": [1.0, 1.0, 1.0, 0.6, 0.65, 0.9],  # index hooked
    "H_thumb": [1.0, 1.0, 0.0, 0.0, 0.0, 0.35],  # index and middle extended, thumb out
    "H_closed": [1.0, 1.0, 0.55, 0.55, 0.45, 0.95],  # index and middle closed onto the thumb
    "flat_O": [0.55, 0.55, 0.55, 0.55, 0.5, 1.0],  # fingertips together on the thumb
    "relaxed": [0.3, 0.3, 0.3, 0.3, 0.2, 0.2],
}

# ----------------------------------------------------------------------------- vector helpers


def add(a, b):
    return [a[0] + b[0], a[1] + b[1], a[2] + b[2]]


def sub(a, b):
    return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]


def mul(a, k):
    return [a[0] * k, a[1] * k, a[2] * k]


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def norm(a):
    return math.sqrt(dot(a, a))


def unit(a):
    n = norm(a)
    if n < 1e-12:
        raise ValueError(f"zero vector {a}")
    return mul(a, 1.0 / n)


def mirror(v):
    """Reflect through the sagittal plane (y -> -y): right-hand data to the left hand."""
    return [v[0], -v[1], v[2]]


def rotate(v, axis, angle):
    """Rodrigues rotation of v about the unit axis."""
    k = unit(axis)
    c, s = math.cos(angle), math.sin(angle)
    return add(add(mul(v, c), mul(cross(k, v), s)), mul(k, dot(k, v) * (1.0 - c)))


# ----------------------------------------------------------------------------- quaternions [w, x, y, z]


def quat_from_axes(fingers, back):
    """Hand orientation from the fingers' direction (x) and the back of the hand (z, orthogonalised)."""
    x = unit(fingers)
    z = unit(sub(back, mul(x, dot(back, x))))
    y = cross(z, x)
    # Rotation matrix columns x, y, z -> quaternion (Shepperd's method).
    m00, m01, m02 = x[0], y[0], z[0]
    m10, m11, m12 = x[1], y[1], z[1]
    m20, m21, m22 = x[2], y[2], z[2]
    tr = m00 + m11 + m22
    if tr > 0:
        s = math.sqrt(tr + 1.0) * 2
        q = [0.25 * s, (m21 - m12) / s, (m02 - m20) / s, (m10 - m01) / s]
    elif m00 > m11 and m00 > m22:
        s = math.sqrt(1.0 + m00 - m11 - m22) * 2
        q = [(m21 - m12) / s, 0.25 * s, (m01 + m10) / s, (m02 + m20) / s]
    elif m11 > m22:
        s = math.sqrt(1.0 + m11 - m00 - m22) * 2
        q = [(m02 - m20) / s, (m01 + m10) / s, 0.25 * s, (m12 + m21) / s]
    else:
        s = math.sqrt(1.0 + m22 - m00 - m11) * 2
        q = [(m10 - m01) / s, (m02 + m20) / s, (m12 + m21) / s, 0.25 * s]
    return qnormalize(q)


def qnormalize(q):
    n = math.sqrt(sum(c * c for c in q))
    return [c / n for c in q]


def qdot(a, b):
    return sum(x * y for x, y in zip(a, b))


def slerp(a, b, s):
    d = qdot(a, b)
    if d < 0:
        b = [-c for c in b]
        d = -d
    if d > 0.9999995:
        return qnormalize([x + (y - x) * s for x, y in zip(a, b)])
    th = math.acos(min(1.0, d))
    sa = math.sin((1 - s) * th) / math.sin(th)
    sb = math.sin(s * th) / math.sin(th)
    return qnormalize([sa * x + sb * y for x, y in zip(a, b)])


def qrotate(q, v):
    w, x, y, z = q
    # R * v via the rotation matrix of q.
    r = [
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ]
    return [dot(r[0], v), dot(r[1], v), dot(r[2], v)]


# ----------------------------------------------------------------------------- keyframes


class Key:
    """One keyframe of one arm.

    t: time (s); pos: wrist position; fingers/back: hand orientation directions; swivel: elbow swivel
    (degrees, positive = elbow away from the body); hand: closure (6 values or a SHAPES name);
    arc: (centre, axis, angle_rad) to reach this key from the previous one along an arc about `axis`
    through `centre` instead of a straight line (then `pos` is computed from the arc).
    """

    def __init__(self, t, pos=None, fingers=None, back=None, swivel=None, hand=None, arc=None):
        self.t = t
        self.pos = pos
        self.fingers = fingers
        self.back = back
        self.swivel = swivel
        self.hand = SHAPES[hand] if isinstance(hand, str) else hand
        self.arc = arc


def resolve(side, keys):
    """Fill each key's missing fields from the previous key; compute arc end points and quaternions."""
    out = []
    prev = None
    for k in keys:
        if prev is not None:
            if k.t <= prev.t:
                raise ValueError("keyframe times must increase")
            for f in ("fingers", "back", "hand"):
                if getattr(k, f) is None:
                    setattr(k, f, getattr(prev, f))
            if k.arc is not None:
                centre, axis, angle = k.arc
                k.pos = add(centre, rotate(sub(prev.pos, centre), axis, angle))
            elif k.pos is None:
                k.pos = prev.pos
        k.quat = quat_from_axes(k.fingers, k.back)
        if prev is not None and qdot(prev.quat, k.quat) < 0:
            k.quat = [-c for c in k.quat]
        if k.swivel is None:
            k.swivel = best_swivel(side, k.pos, k.quat)
        out.append(k)
        prev = k
    return out


def min_jerk(tau):
    tau = min(1.0, max(0.0, tau))
    return tau * tau * tau * (10 - 15 * tau + 6 * tau * tau)


def sample(keys, t):
    """Wrist position, quaternion, swivel (deg) and hand closure of one arm at time t."""
    if t <= keys[0].t:
        k = keys[0]
        return k.pos, k.quat, k.swivel, k.hand
    for a, b in zip(keys, keys[1:]):
        if t <= b.t:
            s = min_jerk((t - a.t) / (b.t - a.t))
            if b.arc is not None:
                centre, axis, angle = b.arc
                pos = add(centre, rotate(sub(a.pos, centre), axis, angle * s))
            else:
                pos = add(a.pos, mul(sub(b.pos, a.pos), s))
            quat = slerp(a.quat, b.quat, s)
            swivel = a.swivel + (b.swivel - a.swivel) * s
            hand = [x + (y - x) * s for x, y in zip(a.hand, b.hand)]
            return pos, quat, swivel, hand
    k = keys[-1]
    return k.pos, k.quat, k.swivel, k.hand


# ----------------------------------------------------------------------------- arm model


def shoulder(side):
    return [0.0, SHOULDER_Y if side == "left" else -SHOULDER_Y, 0.0]


def elbow_from_wrist(side, wrist, swivel_deg):
    """Elbow on the circle of constant bone lengths, at the given swivel angle."""
    s = shoulder(side)
    d_vec = sub(wrist, s)
    d = norm(d_vec)
    if not (abs(UPPER_ARM - FOREARM) + 0.02 < d < UPPER_ARM + FOREARM - 0.015):
        raise ValueError(f"{side} wrist {wrist} out of reach (distance {d:.3f} m from the shoulder)")
    u = mul(d_vec, 1.0 / d)
    a = (UPPER_ARM**2 - FOREARM**2 + d * d) / (2 * d)
    r = math.sqrt(UPPER_ARM**2 - a * a)
    centre = add(s, mul(u, a))
    out_y = 1.0 if side == "left" else -1.0
    ref = unit([0.0, 0.5 * out_y, -1.0])  # down and a little out: a relaxed elbow
    n1 = sub(ref, mul(u, dot(ref, u)))
    if norm(n1) < 0.2:
        raise ValueError(f"{side} wrist {wrist}: shoulder-wrist line too close to the swivel reference")
    n1 = unit(n1)
    # n2 points away from the body (+y for the left arm, -y for the right) for forward reaches.
    n2 = cross(u, n1) if side == "left" else cross(n1, u)
    phi = math.radians(swivel_deg)
    return add(centre, add(mul(n1, r * math.cos(phi)), mul(n2, r * math.sin(phi))))


# ----------------------------------------------------------------------------- plausibility checks


def torso_distance(p):
    """Distance from p to the torso box (0 inside)."""
    d = [max(lo - c, 0.0, c - hi) for c, lo, hi in zip(p, TORSO_MIN, TORSO_MAX)]
    return norm(d)


def inside_torso(p):
    return all(lo < c < hi for c, lo, hi in zip(p, TORSO_MIN, TORSO_MAX))


def seg_dist(p1, q1, p2, q2):
    """Distance between segments p1-q1 and p2-q2 (sampled; good enough for a report)."""
    best = float("inf")
    for i in range(11):
        a = add(p1, mul(sub(q1, p1), i / 10))
        for j in range(11):
            b = add(p2, mul(sub(q2, p2), j / 10))
            best = min(best, norm(sub(a, b)))
    return best


def wrist_angles(side, wrist, elbow, quat):
    """(flexion, radial deviation) in degrees of the hand relative to the forearm."""
    # Forearm direction in the hand frame: the wrist's flexion (+, towards the palm) / extension (-)
    # and its radial (+, towards the thumb) / ulnar (-) deviation. Human ranges are about 80 deg
    # flexion, 70 extension, 25 radial, 40 ulnar; the checks leave a little slack.
    f = unit(sub(wrist, elbow))
    w, x, y, z = quat
    conj = [w, -x, -y, -z]
    fh = qrotate(conj, f)
    thumb = 1.0 if side == "right" else -1.0  # canonical y is the thumb side of a right hand
    flex = math.degrees(math.atan2(fh[2], fh[0]))
    radial = math.degrees(math.atan2(-thumb * fh[1], fh[0]))
    return flex, radial


def arm_problem(side, wrist, elbow):
    """Why this elbow placement is implausible, or None."""
    for p in (elbow, add(elbow, mul(sub(wrist, elbow), 0.5)), wrist):
        if inside_torso(p):
            return f"{side} arm point {[round(c, 3) for c in p]} inside the torso"
    if elbow[2] > 0.12:
        return f"{side} elbow raised above the shoulder ({elbow[2]:.3f})"
    return None


def check_arm(slug, side, wrist, elbow, quat, hand, i):
    problem = arm_problem(side, wrist, elbow)
    if problem:
        raise ValueError(f"{slug} frame {i}: {problem}")
    flex, radial = wrist_angles(side, wrist, elbow, quat)
    if not (-75.0 <= flex <= 85.0 and -45.0 <= radial <= 30.0):
        raise ValueError(
            f"{slug} frame {i}: {side} wrist flexion {flex:.0f} deg, radial deviation {radial:.0f} deg "
            "outside the human range"
        )
    bend = max(abs(flex), abs(radial))
    if any(not (0.0 <= h <= 1.0) for h in hand):
        raise ValueError(f"{slug} frame {i}: {side} hand closure outside [0, 1]")
    return bend


def best_swivel(side, wrist, quat):
    """The elbow swivel (whole degrees in [-25, 100]) that best keeps the arm comfortable.

    Used for every keyframe that does not set its swivel: the elbow goes where a person's would to
    hold that hand pose comfortably (least wrist flexion and deviation, elbow outside the torso).
    """
    best, best_cost = None, float("inf")
    for deg in range(-25, 101):
        elbow = elbow_from_wrist(side, wrist, deg)
        if arm_problem(side, wrist, elbow):
            continue
        flex, radial = wrist_angles(side, wrist, elbow, quat)
        # A relaxed elbow hangs near the reference (down and a little out); deviation is the wrist's tighter
        # range; an elbow brushing the torso is penalised.
        clearance = torso_distance(elbow)
        cost = (deg / 40.0) ** 2 + (flex / 60.0) ** 2 + (radial / 25.0) ** 2
        cost += max(0.0, (0.04 - clearance) / 0.02) ** 2
        if cost < best_cost:
            best, best_cost = deg, cost
    if best is None:
        raise ValueError(f"{side} wrist {wrist}: no elbow placement outside the torso")
    return float(best)


# ----------------------------------------------------------------------------- authoring helpers

REST_R = dict(pos=[0.20, -0.22, -0.36], fingers=[1.0, 0.15, -0.3], back=[0.0, -0.3, 1.0], hand="relaxed")


def rest(side, t=0.0):
    """The non-dominant arm at rest, forearm forward, hand relaxed (one-handed signs)."""
    r = dict(REST_R)
    if side == "left":
        r = dict(pos=mirror(r["pos"]), fingers=mirror(r["fingers"]), back=mirror(r["back"]), hand="relaxed")
    return [Key(t, **r)]


def tip_reach(hand):
    """Wrist to fingertips (m) along the fingers' direction for a hand closure: flat 0.18, fist 0.07."""
    return FINGER_TIP - 0.11 * sum(hand[:4]) / 4


def wrist_from_tip(tip, fingers, length=FINGER_TIP):
    return sub(tip, mul(unit(fingers), length))


def wrist_from_palm(point, fingers, back, along=PALM):
    """Wrist position whose palm skin (palm centre, palm side) is at `point`."""
    x = unit(fingers)
    z = unit(sub(back, mul(x, dot(back, x))))
    return add(sub(point, mul(x, along)), mul(z, THICK))


def m(keys):
    """Mirror a right-arm key list to the left arm (same times, swivel and hand)."""
    out = []
    for k in keys:
        arc = None
        if k.arc is not None:
            c, ax, ang = k.arc
            arc = (mirror(c), mirror(ax), -ang)  # a reflection reverses the sense of rotation
        out.append(
            Key(
                k.t,
                pos=None if k.pos is None else mirror(k.pos),
                fingers=None if k.fingers is None else mirror(k.fingers),
                back=None if k.back is None else mirror(k.back),
                swivel=k.swivel,
                hand=k.hand,
                arc=arc,
            )
        )
    return out


# ----------------------------------------------------------------------------- the signs
# All signs are American Sign Language (ASL), signed by a right-handed (right-dominant) signer.
# Descriptions follow the common citation forms in ASL dictionaries; the motions are simplified.

SIGNS = []


def sign(slug, gloss, meaning, tags, duration, description, right, left):
    SIGNS.append(dict(slug=slug, gloss=gloss, meaning=meaning, tags=tags, duration=duration,
                      description=description, right=right, left=left))


# HELLO: flat hand, fingertips at the side of the forehead, palm forward; moves out and forward
# (a salute-like greeting).
_f0, _b0 = [0.1, 0.3, 1.0], [-1.0, -0.3, 0.0]
_f1, _b1 = [0.35, -0.15, 1.0], [-1.0, 0.1, 0.3]
sign(
    "hello", "HELLO", "hello; a greeting", ["greeting", "one-handed", "near-face"], 1.6,
    "B hand, fingertips touching the right side of the forehead, palm forward; the hand moves out "
    "to the right and forward, away from the head.",
    right=[
        Key(0.0, pos=wrist_from_tip([0.10, -0.05, 0.29], _f0), fingers=_f0, back=_b0, hand="B"),
        Key(0.3),
        Key(1.3, pos=wrist_from_tip([0.30, -0.30, 0.22], _f1), fingers=_f1, back=_b1),
    ],
    left=rest("left"),
)

# THANK-YOU: flat hand, fingertips at the chin, palm towards the face; moves forward and down,
# ending palm up.
_f0, _b0 = [-0.2, 0.0, 1.0], [1.0, 0.0, 0.2]
_f1, _b1 = [1.0, 0.05, 0.3], [0.3, 0.0, -1.0]
sign(
    "thank-you", "THANK-YOU", "thank you; thanks", ["politeness", "one-handed", "near-face"], 1.7,
    "B hand, fingertips touching the chin, palm towards the face; the hand moves forward and down "
    "while turning palm up.",
    right=[
        Key(0.0, pos=wrist_from_tip([0.12, -0.01, 0.16], _f0), fingers=_f0, back=_b0, hand="B"),
        Key(0.3),
        Key(1.4, pos=[0.36, -0.12, -0.08], fingers=_f1, back=_b1),
    ],
    left=rest("left"),
)

# YES: S hand (fist) in front of the shoulder, nodding at the wrist three times like a head.
_up, _bu = [1.0, 0.0, 1.1], [-1.1, 0.0, 1.0]
_dn, _bd = [1.0, 0.0, 0.15], [-0.15, 0.0, 1.0]
_p_up, _p_dn = [0.30, -0.14, -0.04], [0.30, -0.14, -0.07]
sign(
    "yes", "YES", "yes; agreement", ["answer", "one-handed", "repeated"], 2.2,
    "S hand (fist), palm forward and down, in front of the right shoulder; the fist nods down and up "
    "at the wrist three times.",
    right=[Key(0.0, pos=_p_up, fingers=_up, back=_bu, hand="S")]
    + [
        Key(0.3 + 0.6 * n + d, pos=p, fingers=f, back=b)
        for n in range(3)
        for d, p, f, b in ((0.0, _p_dn, _dn, _bd), (0.3, _p_up, _up, _bu))
    ]
    + [Key(2.2)],
    left=rest("left"),
)

# NO: index and middle fingers with the thumb extended snap closed onto the thumb, twice.
_f, _b = [1.0, 0.1, 0.5], [-0.3, -0.4, 1.0]
_p0, _p1 = [0.28, -0.15, -0.02], [0.285, -0.15, -0.035]
sign(
    "no", "NO", "no; refusal", ["answer", "one-handed", "repeated", "handshape-change"], 1.5,
    "Index and middle fingers extended together with the thumb out, palm down, in front of the right "
    "shoulder; fingers and thumb snap shut together twice.",
    right=[
        Key(0.0, pos=_p0, fingers=_f, back=_b, hand="H_thumb"),
        Key(0.35, pos=_p1, hand="H_closed"),
        Key(0.7, pos=_p0, hand="H_thumb"),
        Key(1.05, pos=_p1, hand="H_closed"),
        Key(1.5),
    ],
    left=rest("left"),
)

# PLEASE: flat hand on the chest, rubbing two circles.
_f, _b = [0.0, 1.0, 0.4], [1.0, 0.0, 0.0]
_w0 = wrist_from_palm([0.11, -0.03, -0.11], _f, _b)
sign(
    "please", "PLEASE", "please", ["politeness", "one-handed", "body-contact", "circular"], 2.6,
    "B hand, palm flat on the upper chest, fingers pointing left and up; the hand rubs two circles on "
    "the chest.",
    right=[
        Key(0.0, pos=_w0, fingers=_f, back=_b, hand="B"),
        Key(0.2),
        Key(2.4, arc=(add(_w0, [0.0, 0.0, -0.05]), [1.0, 0.0, 0.0], -4 * math.pi)),
        Key(2.6),
    ],
    left=rest("left"),
)

# MORE: both flat-O hands, fingertips tap together twice in front of the chest.
_fr, _br = [0.3, 1.0, 0.0], [0.0, 0.0, 1.0]
_tip_r = tip_reach(SHAPES["flat_O"])  # wrist to the gathered fingertips


def _more(y_gap):
    """Right wrist with the fingertips y_gap/2 right of the midline."""
    return add(wrist_from_tip([0.30, 0.0, -0.14], _fr, _tip_r), [0.0, -y_gap / 2, 0.0])


_more_r = [
    Key(0.0, pos=_more(0.14), fingers=_fr, back=_br, hand="flat_O"),
    Key(0.45, pos=_more(0.006)),
    Key(0.8, pos=_more(0.07)),
    Key(1.15, pos=_more(0.006)),
    Key(1.5),
]
sign(
    "more", "MORE", "more; again, additional", ["quantity", "two-handed", "contact", "repeated"], 1.5,
    "Both flat-O hands (fingertips gathered on the thumb), palms down and fingers pointing at each "
    "other in front of the chest; the fingertips tap together twice.",
    right=_more_r,
    left=m(_more_r),
)

# HELP: right A hand resting on the left flat palm; both rise together.
_P = [0.30, 0.01, -0.20]
_fl, _bl = [1.0, -0.35, 0.0], [0.0, 0.0, -1.0]
_fr, _br = [1.0, 0.3, 0.0], [0.3, -1.0, 0.0]
_wl = wrist_from_palm(_P, _fl, _bl)
_wr = add(_P, add(mul(unit(_fr), -0.05), [0.0, -0.005, 0.045 + 0.002]))
_lift = [0.03, 0.0, 0.13]
sign(
    "help", "HELP", "help; to help, assist", ["action", "two-handed", "contact"], 1.6,
    "Right A hand (fist, thumb up) resting on the upturned left flat palm; both hands rise together.",
    right=[Key(0.0, pos=_wr, fingers=_fr, back=_br, hand="A"), Key(0.3), Key(1.3, pos=add(_wr, _lift))],
    left=[Key(0.0, pos=_wl, fingers=_fl, back=_bl, hand="B"), Key(0.3), Key(1.3, pos=add(_wl, _lift))],
)

# BOOK: palms together, fingers forward; the hands open about their little-finger edges like a book.
_f = [1.0, 0.0, 0.15]
_wr0 = [0.30, -(THICK + 0.002), -0.14]
_hinge = add(_wr0, [0.0, THICK + 0.002, -0.045])  # little-finger edges, on the midline
_open = math.radians(80)
_book_r = [
    Key(0.0, pos=_wr0, fingers=_f, back=[0.0, -1.0, 0.0], hand="B"),
    Key(0.3),
    Key(1.2, arc=(_hinge, [1.0, 0.0, 0.0], _open), back=rotate([0.0, -1.0, 0.0], [1.0, 0.0, 0.0], _open)),
    Key(1.5),
]
sign(
    "book", "BOOK", "book", ["object", "two-handed", "contact"], 1.5,
    "Both B hands, palms pressed together, fingers forward; the hands open about their little-finger "
    "edges like the covers of a book, ending palms up.",
    right=_book_r,
    left=m(_book_r),
)

# SIGN (language): both index fingers pointing up, alternately circling back towards the body.
_fr, _br = [0.25, 0.2, 1.0], [-1.0, 0.0, 0.25]
_c_r = [0.30, -0.075, -0.08]
_rad = 0.05
_sign_r = [
    Key(0.0, pos=add(_c_r, [0.0, 0.0, _rad]), fingers=_fr, back=_br, hand="1"),
    Key(0.2),
    Key(2.2, arc=(_c_r, [0.0, 1.0, 0.0], -4 * math.pi)),
    Key(2.4),
]
_sign_l = [
    Key(0.0, pos=add(mirror(_c_r), [0.0, 0.0, -_rad]), fingers=mirror(_fr), back=mirror(_br), hand="1"),
    Key(0.2),
    Key(2.2, arc=(mirror(_c_r), [0.0, 1.0, 0.0], -4 * math.pi)),
    Key(2.4),
]
sign(
    "sign", "SIGN", "sign; sign language, to sign", ["language", "two-handed", "circular", "alternating"], 2.4,
    "Both 1 hands (index fingers up), palms forward, close together in front of the chest; the hands "
    "alternately circle back towards the body, half a turn apart.",
    right=_sign_r,
    left=_sign_l,
)

# FRIEND: hooked index fingers; right on top, then the hands swap and hook again, left on top.
_C = [0.30, 0.0, -0.10]
_fr = [0.25, 1.0, 0.0]
_fl = mirror(_fr)
_hook = 0.105  # wrist to the hooked index finger's bend


def _friend_r(above, apart):
    return add(wrist_from_tip(_C, _fr, _hook), [0.0, -apart, 0.025 if above else -0.025])


def _friend_l(above, apart):
    return add(wrist_from_tip(_C, _fl, _hook), [0.0, apart, 0.025 if above else -0.025])


sign(
    "friend", "FRIEND", "friend", ["people", "two-handed", "contact", "interlocked"], 2.2,
    "Both X hands (index fingers hooked): the right index hooks over the left, right palm down; the "
    "hands separate, turn over and hook again with the left index on top.",
    right=[
        Key(0.0, pos=_friend_r(True, 0.0), fingers=_fr, back=[0.0, 0.0, 1.0], hand="X"),
        Key(0.3),
        Key(0.75, pos=_friend_r(True, 0.06)),
        Key(1.15, pos=_friend_r(False, 0.07), back=[1.0, 0.0, 0.0]),
        Key(1.55, pos=_friend_r(False, 0.06), back=[0.0, 0.0, -1.0]),
        Key(2.0, pos=_friend_r(False, 0.0)),
        Key(2.2),
    ],
    left=[
        Key(0.0, pos=_friend_l(False, 0.0), fingers=_fl, back=[0.0, 0.0, -1.0], hand="X"),
        Key(0.3),
        Key(0.75, pos=_friend_l(False, 0.06)),
        Key(1.15, pos=_friend_l(True, 0.07), back=[1.0, 0.0, 0.0]),
        Key(1.55, pos=_friend_l(True, 0.06), back=[0.0, 0.0, 1.0]),
        Key(2.0, pos=_friend_l(True, 0.0)),
        Key(2.2),
    ],
)

# TOGETHER: both A hands, palm sides touching, move together in a horizontal circle.
_f, _b = [1.0, 0.3, 0.05], [0.3, -1.0, 0.0]
_w = [0.32, -(FIST + 0.012), -0.12]
_together_r = [
    Key(0.0, pos=_w, fingers=_f, back=_b, hand="A"),
    Key(0.2),
    Key(1.6, arc=(add(_w, [-0.045, 0.0, 0.0]), [0.0, 0.0, 1.0], 2 * math.pi)),
    Key(1.8),
]
_together_l = [
    Key(0.0, pos=mirror(_w), fingers=mirror(_f), back=mirror(_b), hand="A"),
    Key(0.2),
    Key(1.6, arc=(add(mirror(_w), [-0.045, 0.0, 0.0]), [0.0, 0.0, 1.0], 2 * math.pi)),
    Key(1.8),
]
sign(
    "together", "TOGETHER", "together; with each other", ["relation", "two-handed", "contact", "circular"], 1.8,
    "Both A hands (fists, thumbs up), palm sides pressed together in front of the chest; the joined "
    "hands move in one horizontal circle.",
    right=_together_r,
    left=_together_l,
)

# SCHOOL: the right flat hand claps down on the upturned left palm twice.
_P = [0.30, 0.0, -0.17]
_fl, _bl = [1.0, -0.45, 0.0], [0.0, 0.0, -1.0]
_fr, _br = [1.0, 0.45, 0.0], [0.0, 0.0, 1.0]
_wl = wrist_from_palm(_P, _fl, _bl)
_wr_down = wrist_from_palm(add(_P, [0.0, 0.0, 0.002]), _fr, _br)
_wr_up = add(_wr_down, [-0.01, 0.0, 0.10])
sign(
    "school", "SCHOOL", "school", ["place", "two-handed", "contact", "repeated"], 1.5,
    "Left B hand palm up; the right B hand, palm down and crossing it, claps down on the left palm "
    "twice.",
    right=[
        Key(0.0, pos=_wr_up, fingers=_fr, back=_br, hand="B"),
        Key(0.4, pos=_wr_down),
        Key(0.75, pos=_wr_up),
        Key(1.15, pos=_wr_down),
        Key(1.5),
    ],
    left=[Key(0.0, pos=_wl, fingers=_fl, back=_bl, hand="B")],
)

# WANT: both claw hands, palms up, pull towards the body while the fingers bend.
_f0, _b0 = [1.0, -0.1, 0.25], [0.0, 0.0, -1.0]
_f1 = [1.0, -0.1, 0.5]
_want_r = [
    Key(0.0, pos=[0.38, -0.15, -0.14], fingers=_f0, back=_b0, hand="claw_5"),
    Key(0.2),
    Key(1.1, pos=[0.26, -0.16, -0.10], fingers=_f1, hand="claw_5_closed"),
    Key(1.5),
]
sign(
    "want", "WANT", "want; to want, desire", ["feeling", "two-handed", "symmetric", "handshape-change"], 1.5,
    "Both 5 hands with bent fingers, palms up, in front of the body; the hands pull back towards the "
    "body while the fingers bend further.",
    right=_want_r,
    left=m(_want_r),
)

# FINISH: both 5 hands, palms towards the body, twist outward so the palms face forward.
_finish_r = [
    Key(0.0, pos=[0.26, -0.15, -0.08], fingers=[0.2, 0.0, 1.0], back=[1.0, 0.0, -0.2], hand="5"),
    Key(0.3),
    Key(0.7, pos=[0.29, -0.19, -0.08], fingers=[0.3, -0.3, 0.9], back=[0.0, 1.0, 0.0]),
    Key(1.1, pos=[0.32, -0.23, -0.09], fingers=[0.45, -0.6, 0.6], back=[-1.0, 0.0, 0.3]),
    Key(1.5),
]
sign(
    "finish", "FINISH", "finished; done, already", ["time", "two-handed", "symmetric", "twist"], 1.5,
    "Both 5 hands, fingers up and palms towards the body; the forearms twist so the hands flip "
    "outward, ending palms forward with the fingers spread out to the sides.",
    right=_finish_r,
    left=m(_finish_r),
)

# NICE: the right flat palm slides along the upturned left palm, from its heel off past the fingers.
_P = [0.29, 0.02, -0.18]
_fl, _bl = [1.0, -0.3, 0.0], [0.0, 0.0, -1.0]
_fr, _br = [1.0, 0.7, 0.0], [0.0, 0.0, 1.0]
_wl = wrist_from_palm(_P, _fl, _bl)
_start = wrist_from_palm(add(add(_P, mul(unit(_fl), -0.04)), [0.0, 0.0, 0.002]), _fr, _br)
_end = wrist_from_palm(add(add(_P, mul(unit(_fl), 0.11)), [0.0, 0.0, 0.004]), _fr, _br)
sign(
    "nice", "NICE", "nice; clean", ["quality", "two-handed", "contact", "sliding"], 1.5,
    "Left B hand palm up; the right B hand, palm down, slides along the left palm from its heel past "
    "the fingertips and lifts off.",
    right=[
        Key(0.0, pos=_start, fingers=_fr, back=_br, hand="B"),
        Key(0.2),
        Key(1.0, pos=_end),
        Key(1.5, pos=add(_end, [0.05, -0.02, 0.05])),
    ],
    left=[Key(0.0, pos=_wl, fingers=_fl, back=_bl, hand="B")],
)


# ----------------------------------------------------------------------------- output


def build(s):
    n = int(round(s["duration"] * FPS)) + 1
    if not 30 <= n <= 61:
        raise ValueError(f"{s['slug']}: {n} frames")
    arms = {"right": resolve("right", s["right"]), "left": resolve("left", s["left"])}
    frames = []
    prev_q = {"left": None, "right": None}
    min_gap = float("inf")
    max_bend = 0.0
    for i in range(n):
        t = i / FPS
        fr = {"t": round(t, 6)}
        tips = {}
        for side in ("left", "right"):
            pos, q, swivel, hand = sample(arms[side], t)
            if prev_q[side] is not None and qdot(prev_q[side], q) < 0:
                q = [-c for c in q]
            prev_q[side] = q
            elbow = elbow_from_wrist(side, pos, swivel)
            max_bend = max(max_bend, check_arm(s["slug"], side, pos, elbow, q, hand, i))
            tips[side] = (pos, add(pos, qrotate(q, [tip_reach(hand), 0.0, 0.0])))
            fr[side] = {
                # "+ 0.0" turns -0.0 into 0.0 for tidier files.
                "wrist": [c + 0.0 for c in pos],
                "wrist_quat": [c + 0.0 for c in q],
                "elbow": [c + 0.0 for c in elbow],
                "shoulder": shoulder(side),
                "hand": [round(h, 6) for h in hand],
            }
        min_gap = min(min_gap, seg_dist(*tips["left"], *tips["right"]))
        frames.append(fr)
    demo = {
        "format": "signmotion.demonstration/v1",
        "name": s["gloss"],
        "frame": "torso",
        "body": {"upper_arm_length": UPPER_ARM, "forearm_length": FOREARM},
        "source": "synthetic",
        "frames": frames,
    }
    doc = {
        "slug": s["slug"],
        "gloss": s["gloss"],
        "language": "ASL",
        "meaning": s["meaning"],
        "tags": s["tags"],
        "provenance": "synthetic",
        "description": (
            f"{s['description']} Authored as keyframes of a human arm model (shoulders at y = +-0.18 m, "
            f"upper arm 0.30 m, forearm 0.26 m) with minimum-jerk interpolation, {n} frames at "
            f"{FPS:g} fps; elbows solved from the wrists at a chosen swivel angle so the bone lengths stay "
            "constant; generated by scripts/make_signs.py. American Sign Language (ASL), right-dominant "
            "signer; a simplified citation form, not a recording of a signer."
        ),
        "demonstration": demo,
    }
    return doc, min_gap, max_bend


def dumps(doc):
    """JSON with one frame per line: readable diffs, full float precision (repr round-trips)."""
    demo = dict(doc["demonstration"])
    frames = demo.pop("frames")
    head = json.dumps({**doc, "demonstration": {**demo, "frames": []}}, indent=2)
    body = ",\n".join("      " + json.dumps(f, separators=(",", ":")) for f in frames)
    head = head.replace('"frames": []', '"frames": [\n' + body + "\n    ]")
    return head + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default=str(pathlib.Path(__file__).resolve().parent.parent / "assets" / "signs"))
    ap.add_argument("--check", action="store_true", help="compare with the files on disk, write nothing")
    args = ap.parse_args()
    out = pathlib.Path(args.out)
    slugs = [s["slug"] for s in SIGNS]
    if len(set(slugs)) != len(slugs):
        raise SystemExit("duplicate slug")
    stale = []
    for s in SIGNS:
        doc, gap, bend = build(s)
        text = dumps(doc)
        path = out / f"{s['slug']}.json"
        hands = "both" if "two-handed" in doc["tags"] else "right"
        print(f"{s['slug']:10} {hands:5} frames={len(doc['demonstration']['frames']):2} "
              f"min finger-line gap={gap * 100:5.1f} cm  max wrist bend={bend:3.0f} deg", file=sys.stderr)
        if args.check:
            if not path.exists() or path.read_text() != text:
                stale.append(path.name)
        else:
            out.mkdir(parents=True, exist_ok=True)
            path.write_text(text)
    if args.check and stale:
        raise SystemExit(f"out of date (run scripts/make_signs.py): {', '.join(stale)}")


if __name__ == "__main__":
    main()
