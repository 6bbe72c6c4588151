"""URDF export of a Chain: the arm of Eq. (1)-(3) as a kinematic tree other tools load (pybullet, Robotics
Toolbox, ROS).

Universal joint i (i = 1..n) and link i become, in the order of Eq. (1)
``A_i = R_y(beta_i) R_x(gamma_i) R_z(alpha_i) T_z(l_i)``:

* revolute joint ``uj{i}_beta`` about y, parent frame i-1 (``base_link`` for i = 1, else ``frame{i-1}``),
  child ``uj{i}_cross`` (a massless cross piece), limits ``[beta_lo, beta_hi]`` of joint i;
* revolute joint ``uj{i}_gamma`` about x, child ``link{i}``: the link's body, origin O_{i-1}, z along
  the link; its collision and visual geometry is the link's capsule (radius ``link_radius``, axis the
  segment O_{i-1} O_i, the envelope of Eq. 16) written as a cylinder and two end spheres, because
  URDF's ``<capsule>`` is an extension that Robotics Toolbox's parser does not read; its inertial is the
  solid capsule's at a uniform density;
* fixed joint ``link{i}_end`` with origin ``xyz = 0 0 l_i``, ``rpy = 0 0 alpha_i`` (``T_z(l) R_z(alpha)
  = R_z(alpha) T_z(l)``), child ``frame{i}``: frame i of Eq. (3), origin the joint centre O_i;
* fixed joint ``tool_joint``, child ``tool``: the tool frame, equal to frame n (origin O_n).

So the URDF frame ``frame{i}`` equals ``gsj_core.forward(chain, beta, gamma)[..., i, :, :]`` when joint
``uj{k}_beta`` is at beta_k and ``uj{k}_gamma`` at gamma_k. Every number is written with ``repr`` (the
shortest string that reads back to the same double).
"""

from __future__ import annotations

import os
import re

import numpy as np

from .atomic import write_text_atomic
from .chain import Chain

__all__ = ["chain_to_urdf", "write_urdf", "capsule_inertia", "urdf_joint_names", "urdf_frame_names"]

_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_.-]*$")


def _f(x: float) -> str:
    return repr(float(x))


def capsule_inertia(radius: float, length: float, density: float = 1.0) -> tuple[float, float, float]:
    """Mass and principal moments of a solid capsule about its centre (axis z).

    The capsule is a cylinder of radius r and length h with a half ball of radius r on each end:
    ``m_c = rho pi r^2 h``, ``m_s = rho 4/3 pi r^3`` (both half balls),
    ``I_zz = m_c r^2 / 2 + m_s 2 r^2 / 5`` and
    ``I_xx = I_yy = m_c (h^2/12 + r^2/4) + m_s (2 r^2/5 + h^2/4 + 3 h r / 8)``.

    Parameters
    ----------
    radius : float
        r > 0.
    length : float
        h >= 0, the length of the cylinder (the distance of the two ball centres).
    density : float, default 1.0
        rho > 0, mass per unit volume.

    Returns
    -------
    mass, i_xx, i_zz : float
        The mass and the moments about the centre (``i_yy = i_xx``).
    """
    for name, value, ok in (("radius", radius, radius > 0), ("length", length, length >= 0),
                            ("density", density, density > 0)):
        if not (np.isfinite(value) and ok):
            raise ValueError(f"{name}: expected a finite number {'>= 0' if name == 'length' else '> 0'}, "
                             f"got {value!r}")
    r, h, rho = float(radius), float(length), float(density)
    m_c = rho * np.pi * r * r * h
    m_s = rho * 4.0 / 3.0 * np.pi * r ** 3
    i_zz = m_c * r * r / 2.0 + m_s * 2.0 * r * r / 5.0
    i_xx = m_c * (h * h / 12.0 + r * r / 4.0) + m_s * (2.0 * r * r / 5.0 + h * h / 4.0 + 3.0 * h * r / 8.0)
    return float(m_c + m_s), float(i_xx), float(i_zz)


def urdf_joint_names(chain: Chain) -> list[str]:
    """Names of the 2n revolute joints in the order ``beta_1, gamma_1, beta_2, ...`` (the URDF's order).

    Parameters
    ----------
    chain : Chain

    Returns
    -------
    list of str
    """
    return [f"uj{i}_{a}" for i in range(1, chain.n + 1) for a in ("beta", "gamma")]


def urdf_frame_names(chain: Chain) -> list[str]:
    """Names of the links that carry the frames 0..n of Eq. (3): ``base_link``, ``frame1`` .. ``frame{n}``.

    Parameters
    ----------
    chain : Chain

    Returns
    -------
    list of str
    """
    return ["base_link"] + [f"frame{i}" for i in range(1, chain.n + 1)]


def _inertial(mass: float, ixx: float, izz: float, z: float, pad: str) -> str:
    return (f'{pad}<inertial>\n'
            f'{pad}  <origin xyz="0 0 {_f(z)}" rpy="0 0 0"/>\n'
            f'{pad}  <mass value="{_f(mass)}"/>\n'
            f'{pad}  <inertia ixx="{_f(ixx)}" ixy="0" ixz="0" iyy="{_f(ixx)}" iyz="0" izz="{_f(izz)}"/>\n'
            f'{pad}</inertial>\n')


def _massless(name: str) -> str:
    return (f'  <link name="{name}">\n'
            + _inertial(0.0, 0.0, 0.0, 0.0, "    ")
            + '  </link>\n')


def _capsule_parts(length: float, radius: float, tag: str) -> str:
    """A cylinder from z = 0 to z = length and balls at both ends, as ``<collision>`` or ``<visual>``."""
    material = '      <material name="gsj_link"/>\n' if tag == "visual" else ""
    parts = [(length / 2.0, f'<cylinder radius="{_f(radius)}" length="{_f(length)}"/>'),
             (0.0, f'<sphere radius="{_f(radius)}"/>'),
             (length, f'<sphere radius="{_f(radius)}"/>')]
    return "".join(f'    <{tag}>\n'
                   f'      <origin xyz="0 0 {_f(z)}" rpy="0 0 0"/>\n'
                   f'      <geometry>{geom}</geometry>\n'
                   f'{material}'
                   f'    </{tag}>\n' for z, geom in parts)


def _joint(name: str, kind: str, parent: str, child: str, xyz: str = "0 0 0", rpy: str = "0 0 0",
           axis: str | None = None, limits: tuple[float, float] | None = None,
           effort: float = 1.0, velocity: float = 1.0) -> str:
    text = (f'  <joint name="{name}" type="{kind}">\n'
            f'    <parent link="{parent}"/>\n'
            f'    <child link="{child}"/>\n'
            f'    <origin xyz="{xyz}" rpy="{rpy}"/>\n')
    if axis is not None:
        text += f'    <axis xyz="{axis}"/>\n'
    if limits is not None:
        text += (f'    <limit lower="{_f(limits[0])}" upper="{_f(limits[1])}" effort="{_f(effort)}" '
                 f'velocity="{_f(velocity)}"/>\n')
    return text + '  </joint>\n'


def chain_to_urdf(chain: Chain, name: str = "gsj_arm", density: float = 1.0, effort: float = 1.0,
                  velocity: float = 1.0) -> str:
    """The URDF text of ``chain`` (module docstring: joints about y then x, the fixed twist about z and
    the link along z of Eq. 1, a capsule per link, frames ``frame{i}`` of Eq. 3, a ``tool`` frame at O_n).

    Parameters
    ----------
    chain : Chain
        The arm; lengths and ``link_radius`` in the URDF's length unit (meters for ROS tools).
    name : str, default "gsj_arm"
        The robot's name: a letter or underscore, then letters, digits, ``_``, ``.``, ``-``.
    density : float, default 1.0
        Mass per unit volume of the links (the inertials; the kinematics does not use them).
    effort, velocity : float, default 1.0
        The ``<limit>`` effort and velocity URDF requires of a revolute joint (placeholders: the arm
        model has no dynamics).

    Returns
    -------
    str
        The URDF document.
    """
    if not isinstance(chain, Chain):
        raise ValueError(f"chain: expected a gsj_core.Chain, got {type(chain).__name__}")
    if not isinstance(name, str) or not _NAME.match(name):
        raise ValueError(f"name: expected a letter or '_' then letters, digits, '_', '.', '-', got {name!r}")
    for key, value in (("effort", effort), ("velocity", velocity)):
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not (np.isfinite(value) and value > 0):
            raise ValueError(f"{key}: expected a finite number > 0, got {value!r}")
    r = chain.link_radius
    out = ['<?xml version="1.0"?>\n',
           f'<!-- {chain.n}-joint (2n = {2 * chain.n} DOF) universal-joint arm written by gsj_core.urdf: '
           f'A_i = Ry(beta_i) Rx(gamma_i) Rz(alpha_i) Tz(l_i) (Lou et al. 2021, Eq. 1) -->\n',
           f'<robot name="{name}">\n',
           '  <material name="gsj_link"><color rgba="0.2 0.4 0.8 1"/></material>\n',
           _massless("base_link")]
    for i in range(1, chain.n + 1):
        length, alpha = float(chain.lengths[i - 1]), float(chain.twists[i - 1])
        parent = "base_link" if i == 1 else f"frame{i - 1}"
        mass, ixx, izz = capsule_inertia(r, length, density)
        out.append(_joint(f"uj{i}_beta", "revolute", parent, f"uj{i}_cross", axis="0 1 0",
                          limits=(chain.beta_lo[i - 1], chain.beta_hi[i - 1]), effort=effort, velocity=velocity))
        out.append(_massless(f"uj{i}_cross"))
        out.append(_joint(f"uj{i}_gamma", "revolute", f"uj{i}_cross", f"link{i}", axis="1 0 0",
                          limits=(chain.gamma_lo[i - 1], chain.gamma_hi[i - 1]), effort=effort, velocity=velocity))
        out.append(f'  <link name="link{i}">\n'
                   + _inertial(mass, ixx, izz, length / 2.0, "    ")
                   + _capsule_parts(length, r, "visual")
                   + _capsule_parts(length, r, "collision")
                   + '  </link>\n')
        out.append(_joint(f"link{i}_end", "fixed", f"link{i}", f"frame{i}", xyz=f"0 0 {_f(length)}",
                          rpy=f"0 0 {_f(alpha)}"))
        out.append(_massless(f"frame{i}"))
    out.append(_joint("tool_joint", "fixed", f"frame{chain.n}", "tool"))
    out.append(_massless("tool"))
    out.append('</robot>\n')
    return "".join(out)


def write_urdf(chain: Chain, path: str | os.PathLike, name: str = "gsj_arm", density: float = 1.0) -> str:
    """Write :func:`chain_to_urdf` to ``path`` (overwritten).

    Parameters
    ----------
    chain : Chain
    path : str or os.PathLike
        The file to write.
    name : str, default "gsj_arm"
    density : float, default 1.0
        As in :func:`chain_to_urdf`.

    Returns
    -------
    str
        The path written, as given.

    Raises
    ------
    ValueError
        Bad arguments (as :func:`chain_to_urdf`) or a file that cannot be written (naming it).
    """
    text = chain_to_urdf(chain, name=name, density=density)
    try:
        write_text_atomic(os.fspath(path), text)
    except OSError as exc:
        raise ValueError(f"{os.fspath(path)}: cannot write the URDF ({exc.strerror or exc})") from None
    return os.fspath(path)
