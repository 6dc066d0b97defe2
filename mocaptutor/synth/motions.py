"""Motions of the synthetic performer: joint angles as functions of time.

Every motion takes the frame times, a seeded :class:`numpy.random.Generator` and
the :class:`~mocaptutor.synth.body.Body`, and returns a
:class:`~mocaptutor.synth.body.Pose`: the root's lab position and, for each joint,
three angles in degrees in the order of the ``'ZXY'`` sequence (about z, then x,
then y), written in anatomical terms with the signs documented in
:mod:`mocaptutor.synth.body` (knee flexion is a negative x angle).

=================  ==========================================================
``frankenstein``   all angles zero (the chapter's rest pose, 13.5)
``calibration``    a static pose a real actor can hold (13.5.6)
``walk``           a gait cycle: hip, knee, ankle, pelvis, trunk and arm swing
``squat``          half squats with the feet planted
``rom``            range of motion: hip and shoulder circles, knee and elbow bends
``straight_leg``   the right knee reaches full extension and stays there (13.5.3)
``random``         smooth random angles within joint limits
=================  ==========================================================

Middle (x) angles stay well inside +-90 degrees so that the ``'ZXY'`` sequence is
never near gimbal lock.
"""
from __future__ import annotations

import numpy as np

from scipy.spatial.transform import Rotation

from .body import Body, Pose, forward_kinematics

__all__ = ["MOTIONS", "DEFAULT_SECONDS", "make_pose", "LIMITS", "CALIBRATION_POSE"]

#: Height of the ankle joints above the floor when the feet are planted, inches.
ANKLE_HEIGHT = 3.0


def _side_sign(side: str) -> float:
    return 1.0 if side == "r" else -1.0


def _zxy(F, z=0.0, x=0.0, y=0.0) -> np.ndarray:
    out = np.zeros((F, 3))
    out[:, 0], out[:, 1], out[:, 2] = z, x, y
    return out


def limb(F, side, flex=0.0, abd=0.0, rot=0.0) -> np.ndarray:
    """ZXY angles (F, 3) of a hip, shoulder, ankle, elbow or wrist from anatomical terms.

    Parameters
    ----------
    F : int
    side : {'r', 'l'}
    flex : float or array (F,)
        Flexion (forward swing; dorsiflexion at the ankle), degrees, +x.
    abd : float or array (F,)
        Abduction (out to the side), degrees; +z on the right, -z on the left.
    rot : float or array (F,)
        Internal rotation (or pronation), degrees; +y on the right, -y on the left.
    """
    s = _side_sign(side)
    return _zxy(F, z=s * np.asarray(abd), x=flex, y=s * np.asarray(rot))


def knee(F, side, flex=0.0, abd=0.0, rot=0.0) -> np.ndarray:
    """ZXY angles (F, 3) of a knee: flexion moves the foot backwards, so x = -flex."""
    s = _side_sign(side)
    return _zxy(F, z=s * np.asarray(abd), x=-np.asarray(flex), y=s * np.asarray(rot))


def _bump(s, centre, width):
    """Periodic Gaussian bump over the cycle fraction s in [0, 1)."""
    d = (s - centre + 0.5) % 1.0 - 0.5
    return np.exp(-0.5 * (d / width) ** 2)


def _flat_feet(ang: dict, toe_out: float = 0.0) -> dict:
    """Set the ankle angles so that both feet are level (y up), toes turned out by ``toe_out`` degrees."""
    def R(name):
        a = ang.get(name)
        return None if a is None else Rotation.from_euler("ZXY", a, degrees=True)

    for sd in "rl":
        chain = [R(n) for n in ("root", f"{sd}hips", f"{sd}knee")]
        F = next(len(a) for a in ang.values())
        lab = Rotation.identity(F)
        for r in chain:
            if r is not None:
                lab = lab * r
        target = Rotation.from_euler("y", np.full((F, 1), -_side_sign(sd) * toe_out), degrees=True)
        ang[f"{sd}ankle"] = (lab.inv() * target).as_euler("ZXY", degrees=True)
    return ang


def _plant(body: Body, pose: Pose, where=(0.0, ANKLE_HEIGHT, 0.0)) -> Pose:
    """Shift the root so that the midpoint of the ankles stays at ``where``."""
    pos, _ = forward_kinematics(body, pose)
    mid = 0.5 * (pos["rankle"] + pos["lankle"]) - pose.root_position
    pose.root_position = np.asarray(where, dtype=float) - mid
    return pose


# --------------------------------------------------------------------------------------------
def frankenstein(t, rng, body: Body) -> Pose:
    """All joint angles zero, root standing still (ankles 3 in above the floor)."""
    F = len(t)
    h = body.dimensions["thigh"] + body.dimensions["shin"] + ANKLE_HEIGHT
    return Pose(np.tile([0.0, h, 0.0], (F, 1)), {})


#: The calibration pose in anatomical terms (degrees): standing with the feet hip-width
#: apart and level, hips and knees slightly flexed, arms a little out with the palms turned
#: towards the thighs and the elbows slightly bent. The hips neither abduct nor rotate and
#: the knees do not rotate, so each leg's joints and its RHIP, RKNE and RANK markers lie in
#: planes normal to the pelvis x axis: the planar-leg rules of 13.5.2 hold exactly, which
#: is what a calibration pose is for (13.5.6). The knees stay bent so that the leg plane is
#: not singular (13.5.3).
CALIBRATION_POSE = {
    "hip_flex": 3.0, "hip_abd": 0.0, "hip_rot": 0.0, "knee_flex": 8.0,
    "shoulder_abd": 12.0, "shoulder_flex": 5.0, "elbow_flex": 12.0, "pronation": 80.0,
}


def calibration(t, rng, body: Body) -> Pose:
    """A static pose a performer can hold: see :data:`CALIBRATION_POSE`."""
    F = len(t)
    c = CALIBRATION_POSE
    ang = {}
    for sd in "rl":
        ang[f"{sd}hips"] = limb(F, sd, c["hip_flex"], c["hip_abd"], c["hip_rot"])
        ang[f"{sd}knee"] = knee(F, sd, c["knee_flex"])
        ang[f"{sd}shoulder"] = limb(F, sd, c["shoulder_flex"], c["shoulder_abd"])
        ang[f"{sd}elbow"] = limb(F, sd, c["elbow_flex"], 0.0, c["pronation"])
    return _plant(body, Pose(np.zeros((F, 3)), _flat_feet(ang)))


def walk(t, rng, body: Body, speed: float = 50.0, period: float = 1.1) -> Pose:
    """Walking forward along -Z.

    Parameters
    ----------
    speed : float
        Inches per second (50 in/s is 1.27 m/s).
    period : float
        Seconds per gait cycle (two steps).

    Notes
    -----
    Ranges (degrees): hip flexion about -12..28, knee flexion about 5..60 with the
    loading-response bump, ankle -18..11, pelvic obliquity and rotation +-4..5, arm
    swing opposite to the legs, elbows 10..30 with the forearms pronated 70.
    """
    F = len(t)
    s0 = rng.uniform(0.0, 1.0)
    k = rng.normal(1.0, 0.05, size=12)
    s = (t / period + s0) % 1.0
    w = 2 * np.pi
    ang = {}
    for sd, sh in (("r", 0.0), ("l", 0.5)):
        u = (s + sh) % 1.0
        hip = 8 + 20 * k[0] * np.cos(w * u)
        kn = (5 + 13 * k[1] * _bump(u, 0.15, 0.06) + 55 * k[2] * _bump(u, 0.72, 0.10)
              - 0.6 * _bump(u, 0.45, 0.2))
        ank = (2 - 7 * _bump(u, 0.06, 0.04) + 10 * k[3] * _bump(u, 0.45, 0.12)
               - 20 * k[4] * _bump(u, 0.62, 0.05))
        ang[f"{sd}hips"] = limb(F, sd, hip, -2 + 4 * np.cos(w * (u - 0.1)), 4 * np.sin(w * u))
        ang[f"{sd}knee"] = knee(F, sd, np.maximum(kn, 5.0))
        ang[f"{sd}ankle"] = limb(F, sd, ank, 2 * np.sin(w * u))
        ang[f"{sd}shoulder"] = limb(F, sd, 5 - 12 * k[5] * np.cos(w * u), 8.0)
        ang[f"{sd}elbow"] = limb(F, sd, 20 - 10 * k[6] * np.cos(w * u), 0.0, 70.0)
        ang[f"{sd}wrist"] = limb(F, sd, 5 - 3 * np.cos(w * u))
    ang["root"] = _zxy(F, z=4 * k[7] * np.sin(w * s), x=-(2 + 1.5 * np.cos(2 * w * s)),
                       y=5 * k[8] * np.cos(w * s))
    ang["spine"] = _zxy(F, z=-2 * np.sin(w * s), x=-3 + np.cos(2 * w * s),
                        y=-4 * k[9] * np.cos(w * s))
    ang["neck"] = _zxy(F, x=3 - np.cos(2 * w * s), y=2 * np.cos(w * s))
    d = body.dimensions
    h = d["thigh"] + d["shin"] + ANKLE_HEIGHT - 1.0
    root = np.stack([0.8 * np.sin(w * s), h + 0.7 * k[10] * np.cos(2 * w * s),
                     -speed * t], axis=1)
    return Pose(root, ang)


def squat(t, rng, body: Body, period: float = 3.0, depth: float = 1.0) -> Pose:
    """Half squats with the feet planted: knees to about 80 degrees at the bottom.

    Parameters
    ----------
    period : float
        Seconds per squat.
    depth : float
        Fraction of the full depth (0..1).
    """
    F = len(t)
    ph = rng.uniform(-0.05, 0.05)
    d = depth * 0.5 * (1 - np.cos(2 * np.pi * (t / period + ph)))
    tilt = 2 + 13 * d          # anterior pelvic tilt
    hip = 3 + 67 * d
    kn = 5 + 75 * d
    ang = {"root": _zxy(F, x=-tilt), "spine": _zxy(F, x=-10 * d), "neck": _zxy(F, x=8 * d)}
    for sd in "rl":
        ang[f"{sd}hips"] = limb(F, sd, hip, 5.0, -10.0)
        ang[f"{sd}knee"] = knee(F, sd, kn)
        ang[f"{sd}shoulder"] = limb(F, sd, 70 * d, 5.0)
        ang[f"{sd}elbow"] = limb(F, sd, 10 + 20 * d, 0.0, 60.0)
    return _plant(body, Pose(np.zeros((F, 3)), _flat_feet(ang, toe_out=10.0)))


def rom(t, rng, body: Body) -> Pose:
    """Range of motion for functional joint centres (13.5.6): circles and bends of every limb.

    Hips and shoulders trace circles, knees and elbows bend between about 10 and 80
    degrees, the trunk and neck bend and twist, the pelvis sways gently.
    """
    F = len(t)
    f = rng.uniform(0.9, 1.1, size=8)
    w1, w2, w3, w4 = (2 * np.pi / p * fk for p, fk in zip((2.5, 1.7, 3.1, 2.2), f))
    ang = {}
    for sd, ph in (("r", 0.0), ("l", np.pi / 2)):
        ang[f"{sd}hips"] = limb(F, sd, 20 + 25 * np.sin(w1 * t + ph), 10 + 15 * np.cos(w1 * t + ph),
                                12 * np.sin(w3 * t + ph))
        ang[f"{sd}knee"] = knee(F, sd, 45 - 35 * np.cos(w2 * t + ph))
        ang[f"{sd}ankle"] = limb(F, sd, 15 * np.sin(w4 * t + ph), 10 * np.cos(w3 * t + ph))
        ang[f"{sd}shoulder"] = limb(F, sd, 30 + 40 * np.sin(w1 * t - ph), 35 + 25 * np.cos(w1 * t - ph),
                                    20 * np.sin(w3 * t))
        ang[f"{sd}elbow"] = limb(F, sd, 50 - 35 * np.cos(w2 * t - ph), 0.0,
                                 45 + 40 * np.sin(w4 * t))
        ang[f"{sd}wrist"] = limb(F, sd, 30 * np.sin(w3 * t + ph), 10 * np.cos(w2 * t))
    ang["root"] = _zxy(F, z=3 * np.sin(w3 * t), x=-3 + 3 * np.sin(w4 * t), y=10 * np.sin(0.5 * w1 * t))
    ang["spine"] = _zxy(F, z=12 * np.sin(w4 * t), x=-10 + 12 * np.sin(w3 * t), y=15 * np.sin(w2 * t))
    ang["neck"] = _zxy(F, z=10 * np.sin(w2 * t), x=15 * np.sin(w4 * t), y=25 * np.sin(w3 * t))
    h = body.dimensions["thigh"] + body.dimensions["shin"] + ANKLE_HEIGHT + 2.0
    root = np.stack([np.sin(w3 * t), h + 0.5 * np.sin(w4 * t), np.zeros(F)], axis=1)
    return Pose(root, ang)


def straight_leg(t, rng, body: Body, hold: float = 0.4, bent: float = 25.0) -> Pose:
    """The right knee straightens fully (0 degrees), stays straight, then bends again.

    Parameters
    ----------
    hold : float
        Fraction of the trial during which the right knee is exactly straight.
    bent : float
        Right knee flexion at the start and end, degrees.

    Notes
    -----
    The right hip neither abducts nor rotates, so at full extension RHIP, RKNE and
    RANK are exactly collinear: the chapter's knee ``orient`` is singular there
    (13.5.3, 13.5.4). The hip keeps flexing and the pelvis keeps turning (up to
    +-5 degrees about y) while the knee is straight, so a policy that holds an old
    direction is measurably, but boundedly, wrong.
    """
    F = len(t)
    T = t[-1] if F > 1 else 1.0
    u = t / T if T > 0 else np.zeros(F)
    a = (1 - hold) / 2
    ramp = np.where(u < a, 0.5 * (1 + np.cos(np.pi * np.clip(u / a, 0, 1))), 0.0)
    ramp = np.where(u > 1 - a, 0.5 * (1 - np.cos(np.pi * np.clip((u - 1 + a) / a, 0, 1))), ramp)
    kr = bent * ramp
    ph = rng.uniform(0, 2 * np.pi)
    hip_r = 5 + 0.5 * kr + 6 * np.sin(2 * np.pi * u + ph)
    ang = {
        "root": _zxy(F, y=5 * np.sin(2 * np.pi * u + ph)),
        "rhips": limb(F, "r", hip_r),
        "rknee": knee(F, "r", kr),
        "rankle": limb(F, "r", kr - hip_r),
        "lhips": limb(F, "l", 12.0, 3.0),
        "lknee": knee(F, "l", 15.0),
        "lankle": limb(F, "l", 3.0),
    }
    for sd in "rl":
        ang[f"{sd}shoulder"] = limb(F, sd, 5.0, 10.0)
        ang[f"{sd}elbow"] = limb(F, sd, 15.0, 0.0, 70.0)
    return _plant(body, Pose(np.zeros((F, 3)), ang))


#: Joint limits of the ``random`` motion: (z, x, y) ranges in degrees, right side
#: (the left side mirrors z and y).
LIMITS = {
    "root": ((-15, 15), (-20, 20), (-120, 120)),
    "rhips": ((-15, 35), (-20, 80), (-30, 30)),
    "rknee": ((-3, 3), (-80, -5), (-8, 8)),
    "rankle": ((-15, 15), (-30, 25), (-10, 10)),
    "spine": ((-20, 20), (-35, 15), (-30, 30)),
    "neck": ((-25, 25), (-30, 30), (-60, 60)),
    "rshoulder": ((-10, 80), (-40, 80), (-40, 40)),
    "relbow": ((0, 0), (5, 85), (-10, 90)),
    "rwrist": ((-15, 15), (-50, 50), (0, 0)),
}


def _smooth(rng, t, n=4, fmin=0.1, fmax=0.8) -> np.ndarray:
    """A smooth random signal in [-1, 1] (sum of sinusoids of random frequency and phase)."""
    f = rng.uniform(fmin, fmax, size=n)
    ph = rng.uniform(0, 2 * np.pi, size=n)
    a = rng.uniform(0.3, 1.0, size=n)
    return (a[:, None] * np.sin(2 * np.pi * f[:, None] * t[None, :] + ph[:, None])).sum(0) / a.sum()


def random(t, rng, body: Body, speed: float = 1.0) -> Pose:
    """Smooth random angles within :data:`LIMITS`, the root wandering in a 40 in box.

    Parameters
    ----------
    speed : float
        Scales the frequencies (1: between 0.1 and 0.8 Hz).
    """
    ts = t * speed
    ang = {}
    for name, lim in LIMITS.items():
        targets = [name] if name in ("root", "spine", "neck") else [name, "l" + name[1:]]
        for tgt in targets:
            s = -1.0 if tgt.startswith("l") else 1.0
            cols = []
            for c, (lo, hi) in enumerate(lim):
                v = 0.5 * (lo + hi) + 0.5 * (hi - lo) * _smooth(rng, ts)
                cols.append(s * v if c in (0, 2) else v)
            ang[tgt] = np.stack(cols, axis=1)
    d = body.dimensions
    h = d["thigh"] + d["shin"] + ANKLE_HEIGHT
    root = np.stack([20 * _smooth(rng, ts, fmax=0.3), h + 3 * _smooth(rng, ts),
                     20 * _smooth(rng, ts, fmax=0.3)], axis=1)
    return Pose(root, ang)


#: Motion name -> function(t, rng, body, **options) -> Pose.
MOTIONS = {
    "frankenstein": frankenstein,
    "calibration": calibration,
    "walk": walk,
    "squat": squat,
    "rom": rom,
    "straight_leg": straight_leg,
    "random": random,
}

#: Default durations, seconds.
DEFAULT_SECONDS = {
    "frankenstein": 0.5, "calibration": 1.0, "walk": 2.2, "squat": 3.0, "rom": 6.0,
    "straight_leg": 2.0, "random": 4.0,
}


def make_pose(motion: str, t: np.ndarray, rng: np.random.Generator, body: Body, **options) -> Pose:
    """Run the motion called ``motion`` at times ``t`` (s, shape (F,))."""
    try:
        fn = MOTIONS[motion]
    except KeyError:
        raise ValueError(f"unknown motion {motion!r}; choose one of {', '.join(MOTIONS)}") from None
    return fn(np.asarray(t, dtype=float), rng, body, **options)
