<?xml version="1.0"?>
<!-- The built-in simulator node, on simulated time. Included by sim.launch and inspection.launch;
     /drone (the impersonated driver's conventions) must be loaded by the includer. -->
<launch>
  <arg name="scenario" default="paper_sim"/>
  <arg name="speed" default="1.0"/>
  <arg name="sync_topics" default="[]"/>
  <arg name="sync_timeout" default="2.0"/>
  <arg name="sync_lag" default="0.1"/>
  <arg name="auto_takeoff" default="false"/>
  <arg name="duration" default="0" doc="simulated seconds to run, 0 = until shut down"/>
  <arg name="stats_file" default=""/>
  <arg name="wait_for_subscribers" default="[]"/>
  <arg name="faults" default="" doc="YAML of faults to inject (sim/faults.py)"/>
  <param name="/use_sim_time" value="true"/>
  <node pkg="wind_turbine_inspection" type="sim_node" name="sim" output="log" required="true">
    <param name="scenario" value="$(arg scenario)"/>
    <param name="speed" value="$(arg speed)"/>
    <rosparam param="sync_topics" subst_value="true">$(arg sync_topics)</rosparam>
    <param name="sync_timeout" value="$(arg sync_timeout)"/>
    <param name="sync_lag" value="$(arg sync_lag)"/>
    <param name="auto_takeoff" value="$(arg auto_takeoff)"/>
    <param name="duration" value="$(arg duration)"/>
    <param name="stats_file" value="$(arg stats_file)"/>
    <param name="faults" value="$(arg faults)"/>
    <rosparam param="wait_for_subscribers" subst_value="true">$(arg wait_for_subscribers)</rosparam>
  </node>
</launch>
