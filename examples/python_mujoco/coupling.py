"""Two-way coupling of the isph component with MuJoCo's rigid-body dynamics.

A 2D box (a movable obstacle of the case) is a MuJoCo body with three planar joints:
sway (slide along x), heave (slide along MuJoCo's z, the case's y) and roll (hinge about
MuJoCo's −y, the case's z). Each coupling step of h seconds:

1. isph moves the box over [t, t + h] with the pose and velocities MuJoCo has at t
   (`set_body_motion`, held over the step) and returns the load on it averaged over the
   step (`body_mean_load`, the impulse over h);
2. MuJoCo integrates the box over the same step with that load (plus gravity and the
   floor contact it computes itself).

This is a conventional serial staggered scheme: the fluid sees the motion of the step's
start, the body the fluid's load of the step it has just taken. The lag can make it
unstable for light bodies, where the added mass m_a (the fluid's reaction to the body's
acceleration, here of the order of the body's own mass) exceeds what the lagged load can
carry. The remedy used here is the artificial added mass (Söding 2001): MuJoCo gives each
joint an extra inertia (`armature`) m_a, and the load handed to it is F + m_a a, a the
body's acceleration of the last step, so that in the converged motion the two terms
cancel and the dynamics are unchanged, while each step's lag now acts on the difference
only. The 2D loads are per metre of span; the MuJoCo box is 1 m deep, so forces in N/m
are forces in N.
"""

import math

import mujoco
import numpy as np

MJCF = """
<mujoco model="isph_box">
  <option timestep="{dt}" gravity="0 0 -9.81" integrator="implicitfast"/>
  <worldbody>
    <geom name="floor" type="plane" size="5 5 0.1" pos="0 0 {floor}"/>
    <geom name="left" type="plane" size="5 5 0.1" pos="{left} 0 0" zaxis="1 0 0"/>
    <geom name="right" type="plane" size="5 5 0.1" pos="{right} 0 0" zaxis="-1 0 0"/>
    <body name="box" pos="{x} 0 {y}">
      <joint name="sway" type="slide" axis="1 0 0" armature="{ma_x}" damping="{c_x}"/>
      <joint name="heave" type="slide" axis="0 0 1" armature="{ma_y}" damping="{c_y}"/>
      <joint name="roll" type="hinge" axis="0 -1 0" armature="{ia}" damping="{c_r}"/>
      <geom name="box" type="box" size="{hw} 0.5 {hh}" density="{density}"/>
    </body>
  </worldbody>
</mujoco>
"""


class MujocoBox:
    """The box as MuJoCo integrates it.

    `width`, `height`: the box (m), which must match the case's obstacle; `density`
    (kg/m³); `centre`: its initial centre (m, case axes); `h`: the coupling step (s);
    `added_mass`: the artificial added mass per joint (kg per metre of span; kg m for
    roll), 0 for none; `damping`: a dashpot per joint (N s/m² per metre of span; N m s
    for roll), the mooring or the damping a real rig has (a closed tank radiates no
    waves away, so a body in it would oscillate for long); `floor`, `walls`: the case's
    floor height and its side walls' x (m), which MuJoCo's contacts keep the box
    within; `mj_substeps`: MuJoCo steps per coupling step."""

    def __init__(self, width, height, density, centre, h, added_mass=(0.0, 0.0, 0.0),
                 damping=(0.0, 0.0, 0.0), floor=0.0, walls=(-1e3, 1e3), mj_substeps=10):
        self.h = h
        self.n = mj_substeps
        self.added_mass = np.array(added_mass, dtype=float)
        xml = MJCF.format(
            dt=h / mj_substeps, floor=floor, left=walls[0], right=walls[1],
            x=centre[0], y=centre[1],
            ma_x=added_mass[0], ma_y=added_mass[1], ia=added_mass[2],
            c_x=damping[0], c_y=damping[1], c_r=damping[2],
            hw=width / 2, hh=height / 2, density=density)
        self.model = mujoco.MjModel.from_xml_string(xml)
        self.data = mujoco.MjData(self.model)
        self.x0 = np.array([centre[0], centre[1]])
        self.acc = np.zeros(3)
        mujoco.mj_forward(self.model, self.data)

    @property
    def mass(self):
        """The box's mass per metre of span (kg/m)."""
        return float(self.model.body_mass[1])

    def state(self):
        """(x, y, θ) of the box's centre in case axes, and their rates."""
        q, v = self.data.qpos, self.data.qvel
        return (np.array([self.x0[0] + q[0], self.x0[1] + q[1], q[2]]),
                np.array([v[0], v[1], v[2]]))

    def motion(self):
        """The rigid motion isph takes: position, orientation (w, x, y, z), velocity and
        angular velocity of the centre, 3 components each (z = 0)."""
        (x, y, th), (vx, vy, w) = self.state()
        return ((x, y, 0.0), (math.cos(th / 2), 0.0, 0.0, math.sin(th / 2)),
                (vx, vy, 0.0), (0.0, 0.0, w))

    def advance(self, load):
        """Integrate one coupling step under the fluid's mean load (fx, fy, mz) of it."""
        # Generalised forces on (sway, heave, roll): the roll hinge turns about −y, so
        # the case's moment about +z is its torque.
        applied = np.asarray(load, dtype=float) + self.added_mass * self.acc
        v_before = self.data.qvel[:3].copy()
        for _ in range(self.n):
            self.data.qfrc_applied[:3] = applied
            mujoco.mj_step(self.model, self.data)
        self.acc = (self.data.qvel[:3] - v_before) / self.h


class BoxCoupling:
    """A MujocoBox coupled in-process to the movable obstacle `body` of an isph
    component (the `isph` Python package)."""

    def __init__(self, component, body, box):
        self.c = component
        self.body = body
        self.box = box

    def step(self):
        """One coupling step; returns the fluid's mean load (fx, fy, mz) on the box."""
        t = self.c.time
        pos, q, vel, omega = self.box.motion()
        self.c.set_body_motion(self.body, pos, orientation=q, velocity=vel,
                               angular_velocity=omega)
        self.c.do_step(t, self.box.h)
        (fx, fy, _), (_, _, mz) = self.c.body_mean_load(self.body)
        load = np.array([fx, fy, mz])
        self.box.advance(load)
        return load
