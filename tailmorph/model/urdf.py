"""URDF export of a :class:`~tailmorph.model.config.TailDesign`.

Kinematic tree (a chain), with stable names:

======================  =====  ==========================================
joint                   axis   notes
======================  =====  ==========================================
``torso_yaw``           Z      world → ``torso_yaw_link`` (massless), at the torso centre
``torso_pitch``         X      → ``torso_pitch_link`` (massless)
``torso_roll``          Y      → ``torso`` (the torso box)
``tail_<i>_pitch``      X      parent → ``tail_<i>_pitch_link`` (massless), at the proximal end of link i
``tail_<i>_yaw``        Z      → ``tail_<i>`` (the link box, centre at −l_i/2 along Y)
``tail_tip_joint``      fixed  ``tail_n`` → ``tail_tip`` at −l_n along Y
======================  =====  ==========================================

``i`` runs 1…n from the torso to the tip. The torso joints are unactuated:
they carry ``effort="0"`` and the state bounds (±180°, ±360°/s) as limits, since
URDF requires limits on revolute joints. Tail joints carry the range of motion,
velocity and torque limits of :class:`~tailmorph.model.config.Limits`.
Pinocchio orders the joints in exactly this sequence (nq = 3 + 2n).
"""

from __future__ import annotations

from xml.sax.saxutils import escape

import numpy as np

from .config import Limits, TailDesign, box_inertia

TORSO_JOINTS = ("torso_yaw", "torso_pitch", "torso_roll")
#: Indices in q of the tracked (roll, pitch, yaw): the torso joints come in (yaw, pitch, roll) order.
TORSO_SELECT = (2, 1, 0)


def tail_joint_names(n_links: int) -> list[str]:
    """Tail joint names in actuation order: pitch then yaw, base to tip."""
    return [f"tail_{i}_{dof}" for i in range(1, n_links + 1) for dof in ("pitch", "yaw")]


def joint_names(n_links: int) -> list[str]:
    """All joint names in Pinocchio/URDF configuration order."""
    return list(TORSO_JOINTS) + tail_joint_names(n_links)


def _inertial(mass: float, box, origin_xyz) -> str:
    ixx, iyy, izz = box_inertia(mass, box)
    ox, oy, oz = origin_xyz
    return (
        "    <inertial>\n"
        f'      <origin xyz="{ox:.17g} {oy:.17g} {oz:.17g}" rpy="0 0 0"/>\n'
        f'      <mass value="{mass:.17g}"/>\n'
        f'      <inertia ixx="{ixx:.17g}" ixy="0" ixz="0" iyy="{iyy:.17g}" iyz="0" izz="{izz:.17g}"/>\n'
        "    </inertial>\n"
    )


def _box_visual(box, origin_xyz) -> str:
    ox, oy, oz = origin_xyz
    return (
        "    <visual>\n"
        f'      <origin xyz="{ox:.17g} {oy:.17g} {oz:.17g}" rpy="0 0 0"/>\n'
        f'      <geometry><box size="{box[0]:.17g} {box[1]:.17g} {box[2]:.17g}"/></geometry>\n'
        "    </visual>\n"
    )


def _joint(name, parent, child, axis, xyz, lower, upper, effort, velocity) -> str:
    ax = {"X": "1 0 0", "Y": "0 1 0", "Z": "0 0 1"}[axis]
    return (
        f'  <joint name="{name}" type="revolute">\n'
        f'    <parent link="{parent}"/>\n'
        f'    <child link="{child}"/>\n'
        f'    <origin xyz="{xyz[0]:.17g} {xyz[1]:.17g} {xyz[2]:.17g}" rpy="0 0 0"/>\n'
        f'    <axis xyz="{ax}"/>\n'
        f'    <limit lower="{lower:.17g}" upper="{upper:.17g}" effort="{effort:.17g}" velocity="{velocity:.17g}"/>\n'
        "  </joint>\n"
    )


def design_to_urdf(design: TailDesign, limits: Limits | None = None, name: str | None = None) -> str:
    """URDF text for ``design``; limits default to :class:`Limits`()."""
    limits = limits or Limits()
    body = design.body
    robot = escape(name or f"tailmorph_{design.n_links}link")
    parts = [f'<?xml version="1.0"?>\n<robot name="{robot}">\n', '  <link name="world"/>\n']
    parts.append('  <link name="torso_yaw_link"/>\n  <link name="torso_pitch_link"/>\n')
    parts.append('  <link name="torso">\n')
    parts.append(_inertial(body.torso_mass, body.torso_box, (0, 0, 0)))
    parts.append(_box_visual(body.torso_box, (0, 0, 0)))
    parts.append("  </link>\n")
    tr, tv = limits.torso_range, limits.torso_velocity
    parts.append(_joint("torso_yaw", "world", "torso_yaw_link", "Z", (0, 0, 0), -tr, tr, 0, tv))
    parts.append(_joint("torso_pitch", "torso_yaw_link", "torso_pitch_link", "X", (0, 0, 0), -tr, tr, 0, tv))
    parts.append(_joint("torso_roll", "torso_pitch_link", "torso", "Y", (0, 0, 0), -tr, tr, 0, tv))

    jr, jv, jt = limits.joint_range, limits.joint_velocity, limits.torque
    parent, offset = "torso", tuple(body.attachment)
    for i, (length, mass) in enumerate(zip(design.lengths, design.link_masses), start=1):
        box = (body.tail_box[0], length, body.tail_box[2])
        parts.append(f'  <link name="tail_{i}_pitch_link"/>\n')
        parts.append(f'  <link name="tail_{i}">\n')
        parts.append(_inertial(mass, box, (0, -length / 2, 0)))
        parts.append(_box_visual(box, (0, -length / 2, 0)))
        parts.append("  </link>\n")
        parts.append(_joint(f"tail_{i}_pitch", parent, f"tail_{i}_pitch_link", "X", offset, -jr, jr, jt, jv))
        parts.append(_joint(f"tail_{i}_yaw", f"tail_{i}_pitch_link", f"tail_{i}", "Z", (0, 0, 0), -jr, jr, jt, jv))
        parent, offset = f"tail_{i}", (0.0, -length, 0.0)
    parts.append('  <link name="tail_tip"/>\n')
    parts.append(
        '  <joint name="tail_tip_joint" type="fixed">\n'
        f'    <parent link="{parent}"/>\n    <child link="tail_tip"/>\n'
        f'    <origin xyz="0 {offset[1]:.17g} 0" rpy="0 0 0"/>\n'
        "  </joint>\n"
    )
    parts.append("</robot>\n")
    return "".join(parts)


def design_from_urdf(text: str, source: str = "URDF") -> TailDesign:
    """Read a tail design back from a URDF with tailmorph's naming (see the module docstring).

    Link lengths come from the ``tail_<i>`` box sizes (Y), masses from their
    ``<mass>``, the torso from the ``torso`` link, the attachment from the
    ``tail_1_pitch`` joint origin. The tail must have uniform linear density
    (masses ∝ lengths within 1e-6), as the model assumes. Errors name ``source``.
    """
    import xml.etree.ElementTree as ET

    from .config import BodyPlan, DesignError

    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        raise DesignError(f"{source}: not valid XML ({exc})") from exc
    links = {l.get("name"): l for l in root.findall("link")}
    joints = {j.get("name"): j for j in root.findall("joint")}

    def box_and_mass(name):
        link = links.get(name)
        if link is None:
            raise DesignError(f"{source}: no link named {name!r} (tailmorph URDFs name links torso, tail_1 … tail_n)")
        box = link.find("visual/geometry/box")
        if box is None:
            box = link.find("collision/geometry/box")
        mass = link.find("inertial/mass")
        if box is None or mass is None:
            raise DesignError(f"{source}: link {name!r} needs a <box> geometry and an <inertial><mass>")
        return tuple(float(v) for v in box.get("size").split()), float(mass.get("value"))

    torso_box, torso_mass = box_and_mass("torso")
    n = 0
    while f"tail_{n + 1}" in links:
        n += 1
    if n == 0:
        raise DesignError(f"{source}: no tail links (expected tail_1 … tail_n)")
    boxes, masses = zip(*(box_and_mass(f"tail_{i}") for i in range(1, n + 1)))
    lengths = [b[1] for b in boxes]
    density = np.asarray(masses) / np.asarray(lengths)
    if np.ptp(density) > 1e-6 * density.mean():
        raise DesignError(f"{source}: tail link masses are not proportional to their lengths (non-uniform density)")
    j1 = joints.get("tail_1_pitch")
    origin = j1.find("origin") if j1 is not None else None
    attachment = tuple(float(v) for v in origin.get("xyz").split()) if origin is not None else None
    body = BodyPlan(
        torso_mass=torso_mass,
        torso_box=torso_box,
        tail_mass=float(sum(masses)),
        tail_box=(boxes[0][0], float(sum(lengths)), boxes[0][2]),
        tail_attachment=None if attachment is None or np.allclose(attachment, (0, -torso_box[1] / 2, 0)) else attachment,
    )
    return TailDesign(lengths=tuple(lengths), body=body)
