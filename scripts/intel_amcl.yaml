laser_model_type: likelihood_field_prob
# Filter alphas 2.5 x the variance of the replay's odometry noise (--odom-alpha 0.02).
odom_alpha1: 0.05
odom_alpha2: 0.05
odom_alpha3: 0.05
odom_alpha4: 0.05
