<!-- Records the simulated robot with ROS's own `rosbag record`, for bag_to_hdf5:
       roslaunch corimp record_sim.launch bag:=/tmp/sim.bag duration:=60 [dropper:=true]
     sim_node runs on its own clock (/clock, use_sim_time), so header stamps, record times and
     `duration` are all sim time, and real_time_factor only changes how long the recording takes.
     The launch ends when the recording does (duration reached). Convert the bag with
     launch/convert_bag.launch or bag_to_hdf5 and config/converter.yaml. With dropper:=true, add the dropper's output topics
     (input/<joint>_effort_controller/command, truth/...) to `topics` to record the faults.
     For a dataset equal to the env's (scripts/record_sim_dataset.sh): a sim_config with `episodes`,
     `wait_for_subscribers`, `linger` and queue_size 0, real_time_factor:=0, and config/converter_sim_<env>.yaml;
     sim_node then ends the launch after its last episode. -->
<launch>
  <arg name="bag" default="/tmp/corimp_sim.bag" doc="bag file to write (rosbag record -O)"/>
  <arg name="duration" default="60" doc="seconds of sim time to record"/>
  <arg name="topics" default="/joint_states /sim/bthigh_effort_controller/command /sim/bshin_effort_controller/command
                              /sim/bfoot_effort_controller/command /sim/fthigh_effort_controller/command
                              /sim/fshin_effort_controller/command /sim/ffoot_effort_controller/command
                              /sim/step_outcome"
       doc="topics to record (the default: what config/sim.yaml publishes)"/>
  <arg name="sim_config" default="$(find corimp)/config/sim.yaml"/>
  <arg name="real_time_factor" default="1.0" doc="sim speed relative to wall time (0 = as fast as possible)"/>
  <arg name="dropper" default="false" doc="also start the fault injector (config/dropper.yaml)"/>
  <arg name="dropper_config" default="$(find corimp)/config/dropper.yaml"/>
  <arg name="record_required" default="true" doc="end the launch when the recording ends"/>

  <param name="use_sim_time" value="true"/>

  <arg name="sim_prefix" default="" doc="launch-prefix of sim_node (e.g. 'chrt --idle 0': the recorder goes first)"/>

  <node pkg="corimp" type="sim_node" name="sim_node" output="screen" required="true" clear_params="true"
        launch-prefix="$(arg sim_prefix)">
    <rosparam command="load" file="$(arg sim_config)"/>
    <param name="publish_clock" value="true"/>
    <param name="real_time_factor" value="$(arg real_time_factor)"/>
  </node>

  <node if="$(arg dropper)" pkg="corimp" type="channel_dropper_node" name="channel_dropper" output="screen"
        clear_params="true">
    <rosparam command="load" file="$(arg dropper_config)"/>
  </node>

  <node pkg="rosbag" type="record" name="record" output="screen" required="$(arg record_required)"
        args="-O $(arg bag) --duration=$(arg duration) $(arg topics)"/>
</launch>
