"""The gsj arm as a URDF, for the peer IK libraries of bench_peers.py (a small writer kept in benchmarks/).

Universal joint i becomes two revolute joints, ``b{i}`` about y (beta) then ``g{i}`` about x (gamma)
(Eq. 1: A_i = R_y(beta) R_x(gamma) R_z(alpha) T_z(l)); the constant R_z(alpha_{i-1}) T_z(l_{i-1}) of the
link before it is the origin of ``b{i}`` (T_z(l) R_z(alpha) = R_z(alpha) T_z(l)); the tool frame is a
fixed joint ``tool_joint`` (child link ``tool``) with origin R_z(alpha_n) T_z(l_n). Joint limits are the chain's box.
"""

from __future__ import annotations

from gsj_core import Chain

__all__ = ["urdf_text", "joint_order"]


def joint_order(chain: Chain) -> list[str]:
    """Names of the 2n revolute joints in chain order: b1, g1, b2, g2, ..."""
    return [f"{k}{i + 1}" for i in range(chain.n) for k in ("b", "g")]


def urdf_text(chain: Chain, name: str = "gsj_arm") -> str:
    """The URDF of ``chain`` (module doc); links carry a small inertia so that every parser accepts them."""
    inertial = ('<inertial><mass value="0.1"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" '
                'izz="1e-4"/></inertial>')
    out = [f'<?xml version="1.0"?>', f'<robot name="{name}">', f'  <link name="base">{inertial}</link>']
    parent = "base"
    prev_l, prev_a = 0.0, 0.0
    for i in range(chain.n):
        for kind, axis, lo, hi in (("b", "0 1 0", chain.beta_lo[i], chain.beta_hi[i]),
                                   ("g", "1 0 0", chain.gamma_lo[i], chain.gamma_hi[i])):
            child = f"{kind}{i + 1}_link"
            xyz, rpy = (f"0 0 {prev_l!r}", f"0 0 {prev_a!r}") if kind == "b" else ("0 0 0", "0 0 0")
            out += [f'  <link name="{child}">{inertial}</link>',
                    f'  <joint name="{kind}{i + 1}" type="revolute">',
                    f'    <parent link="{parent}"/><child link="{child}"/>',
                    f'    <origin xyz="{xyz}" rpy="{rpy}"/><axis xyz="{axis}"/>',
                    f'    <limit lower="{float(lo)!r}" upper="{float(hi)!r}" effort="1" velocity="1"/>',
                    '  </joint>']
            parent = child
        prev_l, prev_a = float(chain.lengths[i]), float(chain.twists[i])
    out += [f'  <link name="tool">{inertial}</link>',
            '  <joint name="tool_joint" type="fixed">',
            f'    <parent link="{parent}"/><child link="tool"/>',
            f'    <origin xyz="0 0 {prev_l!r}" rpy="0 0 {prev_a!r}"/>',
            '  </joint>', '</robot>']
    return "\n".join(out) + "\n"
