<mujoco model="two_axle_uic_link">
  <compiler angle="radian"/>

  <option timestep="0.00025" integrator="RK4">
    <flag contact="disable" island="disable"/>
  </option>

  <worldbody>
    <body name="wheelset0" pos="4.5 0 0.46">
      <inertial pos="0 0 0" mass="316" diaginertia="300 16.4 314.4"/>
      <joint name="wheelset0" type="free"/>
      <geom size="0.15 0.1 0.15" pos="0 1 0" type="box" contype="0" conaffinity="0" group="1" rgba="0.2 0.25 0.6 1"/>
      <geom size="0.15 0.1 0.15" pos="0 -1 0" type="box" contype="0" conaffinity="0" group="1" rgba="0.2 0.25 0.6 1"/>
      <geom size="0.6 0.05 0.03" pos="0 1 0.25" type="box" contype="0" conaffinity="0" group="1" rgba="0.3 0.6 0.3 1"/>
      <geom size="0.6 0.05 0.03" pos="0 -1 0.25" type="box" contype="0" conaffinity="0" group="1" rgba="0.3 0.6 0.3 1"/>
      <body name="axle0">
        <inertial pos="0 0 0" mass="1100" diaginertia="560 80 560"/>
        <joint name="spin0" axis="0 1 0"/>
        <geom size="0.08 0.95" quat="0.707107 0.707107 0 0" type="cylinder" contype="0" conaffinity="0" group="1" rgba="0.5 0.5 0.55 1"/>
        <geom size="0.46 0.07" pos="0 0.75 0" quat="0.707107 0.707107 0 0" type="cylinder" contype="0" conaffinity="0" group="1" rgba="0.35 0.35 0.4 1"/>
        <geom size="0.368 0.072 0.03" pos="0 0.75 0" type="box" contype="0" conaffinity="0" group="1" rgba="0.8 0.6 0.2 1"/>
        <geom size="0.46 0.07" pos="0 -0.75 0" quat="0.707107 0.707107 0 0" type="cylinder" contype="0" conaffinity="0" group="1" rgba="0.35 0.35 0.4 1"/>
        <geom size="0.368 0.072 0.03" pos="0 -0.75 0" type="box" contype="0" conaffinity="0" group="1" rgba="0.8 0.6 0.2 1"/>
      </body>
    </body>
    <body name="wheelset1" pos="-4.5 0 0.46">
      <inertial pos="0 0 0" mass="316" diaginertia="300 16.4 314.4"/>
      <joint name="wheelset1" type="free"/>
      <geom size="0.15 0.1 0.15" pos="0 1 0" type="box" contype="0" conaffinity="0" group="1" rgba="0.2 0.25 0.6 1"/>
      <geom size="0.15 0.1 0.15" pos="0 -1 0" type="box" contype="0" conaffinity="0" group="1" rgba="0.2 0.25 0.6 1"/>
      <geom size="0.6 0.05 0.03" pos="0 1 0.25" type="box" contype="0" conaffinity="0" group="1" rgba="0.3 0.6 0.3 1"/>
      <geom size="0.6 0.05 0.03" pos="0 -1 0.25" type="box" contype="0" conaffinity="0" group="1" rgba="0.3 0.6 0.3 1"/>
      <body name="axle1">
        <inertial pos="0 0 0" mass="1100" diaginertia="560 80 560"/>
        <joint name="spin1" axis="0 1 0"/>
        <geom size="0.08 0.95" quat="0.707107 0.707107 0 0" type="cylinder" contype="0" conaffinity="0" group="1" rgba="0.5 0.5 0.55 1"/>
        <geom size="0.46 0.07" pos="0 0.75 0" quat="0.707107 0.707107 0 0" type="cylinder" contype="0" conaffinity="0" group="1" rgba="0.35 0.35 0.4 1"/>
        <geom size="0.368 0.072 0.03" pos="0 0.75 0" type="box" contype="0" conaffinity="0" group="1" rgba="0.8 0.6 0.2 1"/>
        <geom size="0.46 0.07" pos="0 -0.75 0" quat="0.707107 0.707107 0 0" type="cylinder" contype="0" conaffinity="0" group="1" rgba="0.35 0.35 0.4 1"/>
        <geom size="0.368 0.072 0.03" pos="0 -0.75 0" type="box" contype="0" conaffinity="0" group="1" rgba="0.8 0.6 0.2 1"/>
      </body>
    </body>
    <body name="carbody" pos="0 0 1.4">
      <inertial pos="0 0 0" mass="10032" diaginertia="11300 124800 126500"/>
      <joint name="carbody" type="free"/>
      <geom size="6 1.4 0.6" pos="0 0 -0.178" type="box" contype="0" conaffinity="0" group="2" rgba="0.55 0.15 0.1 0.18"/>
      <geom size="6 0.08 0.12" pos="0 1 -0.868" type="box" contype="0" conaffinity="0" group="2" rgba="0.15 0.15 0.15 1"/>
      <geom size="6 0.08 0.12" pos="0 -1 -0.868" type="box" contype="0" conaffinity="0" group="2" rgba="0.15 0.15 0.15 1"/>
      <geom size="0.015 0.144" pos="5.1 1 -0.784" quat="0 1 0 0" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.9 0.8 0.1 1"/>
      <geom size="0.015 0.144" pos="3.9 1 -0.784" quat="0 1 0 0" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.9 0.8 0.1 1"/>
      <geom size="0.015 0.144" pos="5.1 -1 -0.784" quat="0 1 0 0" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.9 0.8 0.1 1"/>
      <geom size="0.015 0.144" pos="3.9 -1 -0.784" quat="0 1 0 0" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.9 0.8 0.1 1"/>
      <geom size="0.015 0.144" pos="-3.9 1 -0.784" quat="0 1 0 0" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.9 0.8 0.1 1"/>
      <geom size="0.015 0.144" pos="-5.1 1 -0.784" quat="0 1 0 0" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.9 0.8 0.1 1"/>
      <geom size="0.015 0.144" pos="-3.9 -1 -0.784" quat="0 1 0 0" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.9 0.8 0.1 1"/>
      <geom size="0.015 0.144" pos="-5.1 -1 -0.784" quat="0 1 0 0" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.9 0.8 0.1 1"/>
    </body>
  </worldbody>

  <actuator>
    <general name="friction_states" joint="carbody" ctrllimited="false" dyntype="user" actdim="24" gainprm="0"/>
  </actuator>
</mujoco>
