# AMCL as ROBOTIS ships it for the TurtleBot3 on ROS 1 (turtlebot3_navigation/launch/amcl.launch),
# the robot and the ROS generation of the paper's Gazebo experiments (section 4). The keys
# not listed there keep ROS 1 amcl's own defaults where semloc's follow nav2 (kld_z,
# resample_interval are the launch file's or ROS 1's; see localization/amcl_params.h).
# Use: semloc experiment ... --params params/turtlebot3_ros1_amcl.yaml
min_particles: 500
kld_err: 0.02
kld_z: 0.99
update_min_d: 0.20
update_min_a: 0.20
resample_interval: 1
recovery_alpha_slow: 0.0
recovery_alpha_fast: 0.0
laser_max_range: 3.5
laser_max_beams: 180
laser_z_hit: 0.5
laser_z_short: 0.05
laser_z_max: 0.05
laser_z_rand: 0.5
laser_sigma_hit: 0.2
laser_lambda_short: 0.1
laser_likelihood_max_dist: 2.0
laser_model_type: likelihood_field
odom_alpha1: 0.1
odom_alpha2: 0.1
odom_alpha3: 0.1
odom_alpha4: 0.1
