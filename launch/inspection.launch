<?xml version="1.0"?>
<!-- The main entry: the inspection stack for one drone.
     roslaunch wind_turbine_inspection inspection.launch drone:=sim|bebop2|ardrone2|tum_sim
       rviz:=true        watch it in rviz (rviz/inspection.rviz)
       record:=true      rosbag of all mission topics into output_dir
       output_dir:=DIR   where photos, logs, bags and the report go
       config:=FILE      YAML of parameter overrides, loaded after the defaults
     With a real drone, start its driver first (see README.md). Nodes join this file as they are
     built (docs/architecture.md lists what exists). -->
<launch>
  <arg name="drone" default="sim" doc="sim (built-in simulator), bebop2, ardrone2 or tum_sim"/>
  <arg name="sim_interface" default="bebop2"
       doc="drone:=sim only: which driver's conventions the simulator speaks (bebop2, ardrone2, tum_sim)"/>
  <arg name="rviz" default="false" doc="start rviz with rviz/inspection.rviz"/>
  <arg name="record" default="false" doc="record the mission topics (config/record.yaml) into output_dir"/>
  <arg name="output_dir" default="$(env HOME)/.ros/wind_turbine_inspection" doc="folder for the run's outputs"/>
  <arg name="config" default="" doc="optional YAML file of parameter overrides, loaded last"/>
  <arg name="scenario" default="paper_sim" doc="drone:=sim only: config/scenarios/NAME.yaml, a path, or random:SEED"/>
  <arg name="speed" default="1.0" doc="drone:=sim only: simulated seconds per wall second (0 = as fast as possible)"/>

  <arg name="localisation" default="slam"
       doc="slam (synthetic depth + the RGB-D SLAM node), truth (simulator only: ground truth stands in for
            SLAM, to test the rest apart from its errors) or none (an external localiser publishes map TF)"/>
  <arg name="depth_mode" default="scene" doc="localisation:=slam: synthetic depth mode (constant, init_only, scene)"/>
  <arg name="true_depth" default="false"
       doc="drone:=sim, localisation:=slam: feed SLAM the simulator's true depth (an ideal RGB-D camera)"/>
  <arg name="faults" default="" doc="drone:=sim only: YAML of faults the simulator injects (sim/faults.py)"/>
  <arg name="distance_to_hub" default="10.0" doc="D, the takeoff-to-hub distance estimate (m)"/>
  <arg name="auto_start" default="false" doc="start the mission at once (else: rosservice call /inspection/start)"/>
  <arg name="mission_config" default="" doc="the mission executive's YAML (default config/mission.yaml)"/>
  <arg name="sync_topics" default="[]"
       doc="drone:=sim only: stamped topics the simulator waits for after each camera frame (lockstep)"/>
  <arg name="sync_timeout" default="2.0" doc="drone:=sim only: wall seconds the lockstep waits at most per frame"/>
  <arg name="sync_lag" default="0.1"
       doc="drone:=sim only: simulated seconds the sync topics' stamps may trail a frame (at least their period)"/>
  <arg name="detection_config" default="$(eval 'sim' if drone in ('sim', 'tum_sim') else 'outdoor')"
       doc="config/detection/NAME.yaml or a path"/>

  <arg name="remote_access" default="false"
       doc="true: the nodes also listen on the network (an onboard computer with a ground station; docs/reliability.md)"/>

  <!-- Exposure: unless told otherwise every node listens on localhost only (rospy and roscpp bind to
       ROS_IP when it is a loopback address), so nothing on the network reaches the drone's graph. -->
  <env unless="$(arg remote_access)" name="ROS_IP" value="127.0.0.1"/>

  <!-- The adapter the flight code uses: the real drone's, or the one the simulator impersonates. -->
  <arg name="interface" value="$(eval sim_interface if drone == 'sim' else drone)"/>
  <arg name="drone_config" value="$(find wind_turbine_inspection)/config/drones/$(arg interface).yaml"/>

  <param name="/inspection/drone" value="$(arg drone)"/>
  <param name="/inspection/output_dir" value="$(arg output_dir)"/>
  <!-- the mission sets it when it first leaves IDLE; a respawned mission node reads it and never
       starts on its own again (roslaunch sets parameters at launch only, not at a respawn) -->
  <param name="/inspection/mission_started" value="false"/>
  <rosparam command="load" file="$(arg drone_config)" ns="/drone"/>

  <!-- drone:=sim: the built-in simulator stands in for the driver. -->
  <include if="$(eval drone == 'sim')" file="$(dirname)/include/simulator.launch.xml">
    <arg name="scenario" value="$(arg scenario)"/>
    <arg name="speed" value="$(arg speed)"/>
    <arg name="sync_topics" value="$(arg sync_topics)"/>
    <arg name="sync_timeout" value="$(arg sync_timeout)"/>
    <arg name="sync_lag" value="$(arg sync_lag)"/>
    <arg name="faults" value="$(arg faults)"/>
  </include>

  <!-- Perception: hub and blades from the camera (HSV + Hough on simulator images, Lab + LSD outdoors). -->
  <node pkg="wind_turbine_inspection" type="detector_node" name="detector" output="log">
    <param name="config" value="$(arg detection_config)"/>
  </node>

  <!-- Planning: back-projection at D, the paper's pattern, safety checks; latched plan. -->
  <node pkg="wind_turbine_inspection" type="planner_node" name="planner" output="log">
    <param name="distance_to_hub" value="$(arg distance_to_hub)"/>
    <param name="detection_config" value="$(arg detection_config)"/>  <!-- the close views' segmentation -->
  </node>

  <!-- The mission: the executive flying the plan through the drone adapter; photos into output_dir. -->
  <!-- respawned if it dies: a mission node that starts while the drone flies never takes off again
       and flies no old plan; it returns home and lands (control/executive.py). -->
  <node pkg="wind_turbine_inspection" type="mission_node" name="mission" output="log" respawn="true"
        respawn_delay="1">
    <param name="auto_start" value="$(arg auto_start)"/>
    <param name="output_dir" value="$(arg output_dir)"/>
    <param name="mission_config" value="$(arg mission_config)"/>
  </node>

  <!-- Localisation: synthetic depth + RGB-D SLAM (TF map -> odom or base_link), or in the simulator
       its ground truth standing in (truth_localiser refuses to run without the simulator). -->
  <include if="$(eval localisation == 'slam')" file="$(dirname)/slam.launch">
    <arg name="drone" value="$(arg interface)"/>
    <arg name="load_drone" value="false"/>
    <arg name="depth_mode" value="$(arg depth_mode)"/>
    <arg name="distance" value="$(arg distance_to_hub)"/>
    <arg name="depth" value="$(arg true_depth)"/>
  </include>
  <node if="$(eval localisation == 'truth')" pkg="wind_turbine_inspection" type="truth_localiser"
        name="truth_localiser" output="log"/>

  <group if="$(arg record)">
    <rosparam command="load" file="$(find wind_turbine_inspection)/config/record.yaml"/>
    <node pkg="wind_turbine_inspection" type="mission_recorder" name="mission_recorder" output="log"
          required="false">
      <param name="output_dir" value="$(arg output_dir)"/>
    </node>
  </group>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz"
        args="-d $(find wind_turbine_inspection)/rviz/inspection.rviz"/>

  <!-- Overrides last, so they win over every default above. -->
  <rosparam if="$(eval config != '')" command="load" file="$(arg config)"/>
</launch>
