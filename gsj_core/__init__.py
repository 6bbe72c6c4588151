"""gsj_core: closed-form inverse kinematics of 2n-DOF hyper-redundant arms of n universal joints.

Lou et al., "A Closed-Form Solution for the Inverse Kinematics of the 2n-DOF Hyper-Redundant
Manipulator Based on General Spherical Joint", Appl. Sci. 2021, 11, 1277. Numpy, and numba for the
compiled kernels of the closed form (``cache=True``: compiled once per machine).

Where each equation lives:
  Eq. (1)-(3)   forward.py   link_transform, forward, joint_centres
  Eq. (4)       solve.py     (last joint from the tip pose); kernels.py solve_target
  Eq. (5)-(6)   gsj.py       gsj_angles, approach_angles
  Eq. (7)-(9)   spheres.py   sphere_intersection (robust), sphere_intersection_paper (as printed);
                kernels.py   intersect, place_section (compiled, per section)
  Eq. (10)-(11) distances.py distance_bounds, lO_interval, lv2_interval
  paths         continuity.py solve_continuous: Eq. (4), (7)-(9) with each root nearest a reference
                             configuration (the branch by continuity, MATH.md)
  Eq. (17)-(19) solve.py     angles_from_joints, solve; kernels.py angles_target
  roll          roll.py      zero_roll (beyond the paper)
  free-space IK ik.py        ik: distances and branches chosen, the roll closed (beyond the paper)
  baseline      numerical.py dls_ik: damped least squares, the speed yardstick (not in the paper)
  arm files     chain.py     Chain.from_dict / to_dict / from_file / to_file (docs/arms.md)
  URDF          urdf.py      chain_to_urdf, write_urdf (Eq. 1 as URDF joints)
  summary       arm_summary.py arm_summary, format_arm_summary (n, reach, Eq. 11 bounds), arm_label,
                             arm_record, arm_title (the arm in reports)
"""

from .arm_summary import arm_label, arm_record, arm_summary, arm_title, format_arm_summary
from .chain import ARM_DEFAULTS, ARM_KEYS, Chain
from .continuity import ContinuousSolution, solve_continuous
from .distances import (DistanceBounds, distance_bounds, distance_index, distance_names, distances_from_joints,
                        lO_bounds, lO_interval, lv2_interval, lv_bounds, placing_circle)
from .forward import forward, joint_centres, link_transform
from .gsj import approach_angles, gsj_angles
from .ik import IKSolution, ik, ik_bounds
from .numerical import DLSResult, dls_ik, dls_seed
from .roll import RollFix, zero_roll
from .rotations import gsj_rotation, rot_x, rot_y, rot_z
from .solve import Solution, angles_from_joints, roll_angle, solve
from .urdf import chain_to_urdf, urdf_frame_names, urdf_joint_names, write_urdf
from .spheres import (SphereCircle, SphereIntersection, circle_angle, circle_distance_range, point_on_circle,
                      sphere_circle, sphere_intersection, sphere_intersection_paper)

__all__ = [
    "Chain", "forward", "joint_centres", "link_transform", "solve", "Solution", "angles_from_joints",
    "distances_from_joints", "distance_bounds", "DistanceBounds", "distance_index", "distance_names",
    "lv_bounds", "lO_bounds", "lO_interval", "lv2_interval", "placing_circle", "approach_angles",
    "gsj_angles", "zero_roll", "RollFix", "roll_angle", "gsj_rotation", "rot_x", "rot_y", "rot_z",
    "sphere_intersection", "sphere_intersection_paper", "SphereIntersection", "SphereCircle",
    "sphere_circle", "circle_distance_range", "point_on_circle", "circle_angle", "dls_ik", "dls_seed",
    "DLSResult", "ARM_KEYS", "ARM_DEFAULTS", "chain_to_urdf", "write_urdf", "urdf_joint_names", "urdf_frame_names",
    "arm_summary", "format_arm_summary", "arm_label", "arm_record", "arm_title",
    "ik", "IKSolution", "ik_bounds", "solve_continuous", "ContinuousSolution",
]
