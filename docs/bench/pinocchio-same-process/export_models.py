"""Writes models/NAME.model: Pinocchio 4.1's import of each URDF (the free-flyer root for the
floating robots), one joint per line with its placement, inertia and armature at 17 digits,
which `pinocchio.cpp` rebuilds bit for bit without a URDF parser.

    /tmp/peers-venv/bin/python export_models.py   # the peers' venv (shared/peers/pinocchio)
"""
import pathlib

import pinocchio as pin

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parents[2]
ROBOTS = [
    ("ur5", ROOT / "examples/robots/ur5.urdf", False),
    ("panda_arm", ROOT / "examples/robots/panda_arm.urdf", False),
    ("solo12", ROOT / "tests/fixtures/example-robot-data/solo_description/robots/solo12.urdf", True),
    ("talos", ROOT / "tests/fixtures/example-robot-data/talos_data/robots/talos_reduced.urdf", True),
]
KINDS = {
    "JointModelFreeFlyer": "FF",
    "JointModelRX": "RX",
    "JointModelRY": "RY",
    "JointModelRZ": "RZ",
    "JointModelPX": "PX",
    "JointModelPY": "PY",
    "JointModelPZ": "PZ",
    "JointModelRevoluteUnaligned": "RU",
    "JointModelPrismaticUnaligned": "PU",
}


def nums(values):
    return "".join(" %.17g" % v for v in values)


for name, urdf, floating in ROBOTS:
    model = (
        pin.buildModelFromUrdf(str(urdf), pin.JointModelFreeFlyer())
        if floating
        else pin.buildModelFromUrdf(str(urdf))
    )
    lines = [f"model {name} nq {model.nq} nv {model.nv}", "gravity" + nums(model.gravity.linear)]
    for i in range(1, model.njoints):
        joint = model.joints[i]
        kind = KINDS[joint.shortname()]
        axis = joint.extract().axis if kind in ("RU", "PU") else [0.0, 0.0, 0.0]
        placement = model.jointPlacements[i]
        inertia = model.inertias[i]
        tensor = inertia.inertia
        # Symmetric3's storage order: (0,0), (1,0), (1,1), (2,0), (2,1), (2,2).
        sym = [tensor[0, 0], tensor[1, 0], tensor[1, 1], tensor[2, 0], tensor[2, 1], tensor[2, 2]]
        armature = model.armature[joint.idx_v : joint.idx_v + joint.nv]
        lines.append(
            f"joint {model.names[i]} {kind} {model.parents[i]}"
            + nums(axis)
            + nums(placement.rotation.flatten())
            + nums(placement.translation)
            + nums([inertia.mass])
            + nums(inertia.lever)
            + nums(sym)
            + nums(armature)
        )
    (HERE / "models" / f"{name}.model").write_text("\n".join(lines) + "\n")
    print(f"{name}: nq {model.nq}, nv {model.nv}, {model.njoints - 1} joints")
