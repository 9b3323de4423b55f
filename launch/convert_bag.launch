<!-- Converts rosbags to a D4RL-layout HDF5 dataset with bag_to_hdf5 (no ROS master needed; the
     converter reads only the bags):
       roslaunch corimp convert_bag.launch bags:="/tmp/a.bag /tmp/b.bag" output:=/tmp/robot.hdf5
     Every setting is in the converter config (config/converter.yaml documents each key).
     The launch ends when the conversion does; the output appears only if it succeeded. -->
<launch>
  <arg name="bags" doc="bag files, converted together in record-time order (space-separated)"/>
  <arg name="output" doc="dataset to write (.hdf5)"/>
  <arg name="config" default="$(find corimp)/config/converter.yaml"/>
  <arg name="json" default="" doc="also write the conversion report as JSON to this file"/>

  <node pkg="corimp" type="bag_to_hdf5" name="bag_to_hdf5" output="screen" required="true"
        args="$(eval arg('bags') + ' -o ' + arg('output') + ' --config ' + arg('config') + (' --json ' + arg('json') if arg('json') else ''))"/>
</launch>
