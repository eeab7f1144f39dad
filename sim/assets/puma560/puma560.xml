<!--
  PUMA 560 for the nudge project, built from the modified-DH (Craig) table and the inertial
  parameters of Armstrong, Khatib & Burdick (ICRA 1986). See README.md in this folder for the
  source of every figure and the values chosen here.

  Frame i sits on joint i: body i is placed in body i-1 at
  (a_{i-1}, -d_i sin(alpha_{i-1}), d_i cos(alpha_{i-1})) with orientation Rx(alpha_{i-1}),
  and joint i turns about its local z axis. q = 0 is the AKB zero (upper arm horizontal
  along +x, forearm pointing straight up). q = q_toolbox + (180, 180, 180, 0, 0, 0) deg
  maps the Robotics Toolbox's standard-DH Puma560 angles onto these (README.md).

  Joint friction: viscous (damping = B G^2) and Coulomb (frictionloss = mean |Tc| |G|), both link
  side, with a stiff friction constraint so that a joint below its breakaway torque sticks.
  Joint ranges are the arm's mechanical stops, made as stiff (solreflimit 2 ms) as the
  friction: a joint driven into one by a push beyond the motors stops within a degree of
  it. The controller keeps the joints out of them (sim/opspace.py, JointLimitGuard).

  Units: m, kg, kg m^2, N m, N m s/rad, degrees for angles.
  Every body has an explicit <inertial> (Pinocchio gives zero mass to bodies without one).
  No contacts: every geom has contype = conaffinity = 0.
-->
<mujoco model="puma560">
  <compiler angle="degree" autolimits="true"/>
  <option timestep="0.001" gravity="0 0 -9.81" integrator="Euler"/>

  <default>
    <geom contype="0" conaffinity="0" group="1" rgba="0.75 0.75 0.78 1"/>
    <joint type="hinge" axis="0 0 1" limited="true" actuatorfrclimited="true"
           solreffriction="0.002 1" solimpfriction="0.99 0.999 0.001"
           solreflimit="0.002 1" solimplimit="0.99 0.999 0.001"/>
    <motor gear="1" ctrllimited="false"/>
  </default>

  <visual>
    <global offwidth="1280" offheight="960"/>
  </visual>

  <worldbody>
    <light name="top" pos="0.5 -1.5 2.5" dir="-0.2 0.6 -1"/>
    <geom name="floor" type="plane" size="2 2 0.01" rgba="0.55 0.6 0.65 1"/>
    <!-- Pedestal: floor to the bottom of the shoulder housing (shoulder at 0.672 m). -->
    <geom name="pedestal" type="cylinder" fromto="0 0 0 0 0 0.52" size="0.09"
          rgba="0.3 0.3 0.35 1"/>

    <!-- Link 1: alpha0 = 0, a0 = 0, d1 = 0; frame 1 at the shoulder height. -->
    <body name="link1" pos="0 0 0.672">
      <!-- Mass not measured by AKB86; 1 kg chosen (no dynamic effect: COM on the fixed
           joint-1 axis). Izz = 0.35 about the axis (AKB86); Ixx = Iyy = 0.2 chosen to
           satisfy the triangle inequality, they never act (link 1 only turns about z). -->
      <inertial pos="0 0 0" mass="1.0" diaginertia="0.2 0.2 0.35"/>
      <joint name="j1" range="20 340" armature="1.1408" damping="5.802" frictionloss="25.98"
             actuatorfrcrange="-97.6 97.6"/>
      <geom name="column" type="cylinder" fromto="0 0 -0.152 0 0 0.0" size="0.08"/>

      <!-- Link 2: alpha1 = -90, a1 = 0, d2 = 0.2435. -->
      <body name="link2" pos="0 0.2435 0" euler="-90 0 0">
        <inertial pos="0.068 0.006 -0.016" mass="17.4" diaginertia="0.13 0.524 0.539"/>
        <joint name="j2" range="135 405" armature="4.7542" damping="9.497" frictionloss="10.62"
               actuatorfrcrange="-186.4 186.4"/>
        <geom name="shoulder" type="cylinder" fromto="0 0 -0.28 0 0 0.04" size="0.075"/>
        <geom name="upper_arm" type="capsule" fromto="0 0 0 0.4318 0 0" size="0.06"/>

        <!-- Link 3: alpha2 = 0, a2 = 0.4318, d3 = -0.0934. -->
        <body name="link3" pos="0.4318 0 -0.0934">
          <inertial pos="0 -0.070 0.014" mass="4.8" diaginertia="0.066 0.0125 0.066"/>
          <joint name="j3" range="-45 225" armature="0.8624" damping="3.980" frictionloss="6.364"
                 actuatorfrcrange="-89.4 89.4"/>
          <geom name="elbow" type="cylinder" fromto="0 0 -0.06 0 0 0.06" size="0.06"/>
          <geom name="forearm" type="capsule" fromto="0 0 0 -0.0203 -0.38 0" size="0.045"/>

          <!-- Link 4: alpha3 = 90, a3 = -0.0203, d4 = 0.4331. -->
          <body name="link4" pos="-0.0203 -0.4331 0" euler="90 0 0">
            <inertial pos="0 0 -0.019" mass="0.82" diaginertia="1.8e-3 1.8e-3 1.3e-3"/>
            <joint name="j4" range="-110 170" armature="0.2024" damping="0.4116" frictionloss="1.068"
                   actuatorfrcrange="-24.2 24.2"/>
            <geom name="wrist4" type="cylinder" fromto="0 0 -0.05 0 0 -0.02" size="0.04"/>

            <!-- Link 5: alpha4 = -90, a4 = 0, d5 = 0. -->
            <body name="link5" pos="0 0 0" euler="-90 0 0">
              <inertial pos="0 0 0" mass="0.34" diaginertia="0.3e-3 0.3e-3 0.4e-3"/>
              <joint name="j5" range="-100 100" armature="0.1811" damping="0.4273" frictionloss="0.8545"
                     actuatorfrcrange="-20.1 20.1"/>
              <geom name="wrist5" type="cylinder" fromto="0 0 -0.035 0 0 0.035" size="0.03"/>

              <!-- Link 6: alpha5 = 90, a5 = 0, d6 = 0 (flange at z6 = 0.05625). -->
              <body name="link6" pos="0 0 0" euler="90 0 0">
                <inertial pos="0 0 0.032" mass="0.09" diaginertia="0.15e-3 0.15e-3 0.04e-3"/>
                <joint name="j6" range="-266 266" armature="0.2058" damping="0.2158" frictionloss="0.5544"
                       actuatorfrcrange="-21.3 21.3"/>
                <geom name="flange" type="cylinder" fromto="0 0 0.02 0 0 0.05625" size="0.025"
                      rgba="0.2 0.2 0.2 1"/>

                <!-- Tool, welded to the flange (no joint): 0.3 kg cylinder, radius 0.02 m,
                     length 0.10 m; COM at its middle, 0.05 m out along z. The F/T sensor
                     site sits on the flange face; the tool tip is the operational point. -->
                <body name="tool" pos="0 0 0.05625">
                  <inertial pos="0 0 0.05" mass="0.3" diaginertia="2.8e-4 2.8e-4 6.0e-5"/>
                  <geom name="tool" type="cylinder" fromto="0 0 0 0 0 0.10" size="0.02"
                        rgba="0.85 0.45 0.1 1"/>
                  <site name="ft_site" pos="0 0 0" size="0.01" rgba="0 0.6 1 1"/>
                  <site name="tool_tip" pos="0 0 0.10" size="0.008" rgba="1 0 0 1"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor name="m1" joint="j1"/>
    <motor name="m2" joint="j2"/>
    <motor name="m3" joint="j3"/>
    <motor name="m4" joint="j4"/>
    <motor name="m5" joint="j5"/>
    <motor name="m6" joint="j6"/>
  </actuator>

  <sensor>
    <force name="wrist_force" site="ft_site"/>
    <torque name="wrist_torque" site="ft_site"/>
  </sensor>
</mujoco>
