#!/usr/bin/env python3
"""End-link frame + derivative reference values for the derivative benchmarks.

    /tmp/peers-venv/bin/python make_endframe.py [robot ...]   (default: ur5 panda_arm)

For each robot (URDF path from robots.txt, model from the same
pinocchio.buildModelFromUrdf import as make_robots.py) this writes
robots/<robot>.endframe, read by endframe.hpp (bench.cpp, casadi_gen.cpp,
bench_casadi.cpp):

  * the end-link frame: the BODY frame whose parent frame is the JOINT frame of
    the last movable joint (the child link of that joint, e.g. wrist_3_link
    for ur5, panda_link7 for panda_arm), its parent joint and its placement
    in the joint frame;
  * Python-Pinocchio reference values at the .pinmodel reference state
    (check_q/v/a/tau of robots/<robot>.pinmodel):
      J      computeFrameJacobian(q, frame, LOCAL_WORLD_ALIGNED)  6 x nv
      acc    forwardKinematics(q, v, 0) + getFrameClassicalAcceleration(
             frame, LOCAL_WORLD_ALIGNED)  [linear(3), angular(3)]
      dtau_dq, dtau_dv   computeRNEADerivatives(q, v, a)
      ddq_dq, ddq_dv, Minv   computeABADerivatives(q, v, tau)
                         (Minv symmetrised from its upper triangle)
    Matrices are written row-major.
"""
from __future__ import annotations

import os
import sys

import numpy as np
import pinocchio as pin

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import oracle  # noqa: E402


def f17(x) -> str:
    return repr(float(x))


def read_check(path: str) -> dict:
    out = {}
    with open(path) as f:
        for line in f:
            t = line.split()
            if t and t[0].startswith("check_"):
                out[t[0][6:]] = np.array([float(x) for x in t[1:]])
    return out


def urdf_path(name: str) -> str:
    with open(os.path.join(HERE, "robots.txt")) as f:
        for line in f:
            t = line.split()
            if t and t[0] == name:
                return t[3]
    raise KeyError(f"{name} not in robots.txt (run make_robots.py)")


def end_frame(model: pin.Model) -> int:
    moving = [i for i in range(1, model.njoints) if model.joints[i].nv > 0]
    last = moving[-1]
    # must be a leaf of the kinematic tree (no child joint)
    assert all(model.parents[i] != last for i in range(1, model.njoints)), "last joint not a leaf"
    jf = [k for k, f in enumerate(model.frames)
          if f.type == pin.FrameType.JOINT and f.parentJoint == last]
    assert len(jf) == 1
    bf = [k for k, f in enumerate(model.frames)
          if f.type == pin.FrameType.BODY and f.parentFrame == jf[0]]
    assert len(bf) == 1, f"no unique child link of joint {model.names[last]}"
    return bf[0]


def main(argv) -> int:
    robots = argv or ["ur5", "panda_arm"]
    for name in robots:
        model = oracle.load_model(urdf_path(name))
        data = model.createData()
        fid = end_frame(model)
        fr = model.frames[fid]
        chk = read_check(os.path.join(HERE, "robots", f"{name}.pinmodel"))
        q, v, a, tau = chk["q"], chk["v"], chk["a"], chk["tau"]
        LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        J = pin.computeFrameJacobian(model, data, q, fid, LWA)
        pin.forwardKinematics(model, data, q, v, np.zeros(model.nv))
        acc = pin.getFrameClassicalAcceleration(model, data, fid, LWA)
        dtau_dq, dtau_dv, _ = pin.computeRNEADerivatives(model, data, q, v, a)
        dtau_dq, dtau_dv = np.array(dtau_dq), np.array(dtau_dv)
        ddq_dq, ddq_dv, Minv = pin.computeABADerivatives(model, data, q, v, tau)
        ddq_dq, ddq_dv = np.array(ddq_dq), np.array(ddq_dv)
        Minv = np.triu(np.array(Minv))
        Minv = Minv + np.triu(Minv, 1).T
        # sanity: Minv is the inverse of the (symmetrised) CRBA mass matrix
        M = pin.crba(model, data, q)
        M = np.triu(M) + np.triu(M, 1).T
        minv_res = np.abs(Minv @ M - np.eye(model.nv)).max()
        lines = [
            "endframe 1", f"robot {name}",
            f"frame {fr.name} {model.names[fr.parentJoint]} {fr.parentJoint}",
            "placement " + " ".join(f17(x) for x in np.asarray(fr.placement.rotation).reshape(-1))
            + " " + " ".join(f17(x) for x in fr.placement.translation),
            "check_J " + " ".join(map(f17, np.asarray(J).reshape(-1))),
            "check_acc " + " ".join(map(f17, np.concatenate([acc.linear, acc.angular]))),
        ]
        for k, m in (("dtau_dq", dtau_dq), ("dtau_dv", dtau_dv), ("ddq_dq", ddq_dq),
                     ("ddq_dv", ddq_dv), ("Minv", Minv)):
            lines.append(f"check_{k} " + " ".join(map(f17, m.reshape(-1))))
        lines.append("end")
        dst = os.path.join(HERE, "robots", f"{name}.endframe")
        with open(dst, "w") as f:
            f.write("\n".join(lines) + "\n")
        print(f"{name}: end frame '{fr.name}' (model frame {fid}, type BODY) on joint "
              f"{fr.parentJoint} '{model.names[fr.parentJoint]}', placement "
              f"p={np.round(fr.placement.translation, 6).tolist()} "
              f"R=I:{np.allclose(fr.placement.rotation, np.eye(3))}; "
              f"|Minv M - I|={minv_res:.1e} -> {dst}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
