# The running estimate of the triad's errors (conventions §3, §5), in the axes of the input IMU
# messages: f_meas = f_true + mu x f_true + b (+ diag(s) f_true), and with the gyros
# omega_meas = omega + mu x omega + b_g. A state that is not estimated or not observable has a
# NaN 1-sigma and its flag false; a state not estimated at all is NaN. Written by
# `accalign replay` on /accalign/alignment.

# Stamp of the last IMU sample in the estimate; frame_id of the IMU.
std_msgs/Header header
# "FLU" or "FRD": the axes of every vector below.
string sensor_axes
# IMU samples in the estimate.
uint64 samples_used
# Accelerometer bias b (m/s^2).
float64[3] bias_mps2
float64[3] bias_sigma_mps2
bool[3] bias_observable
# Mounting misalignment mu, small angles (rad).
float64[3] misalignment_rad
float64[3] misalignment_sigma_rad
bool[3] misalignment_observable
# Scale-factor errors s (dimensionless), NaN when not estimated.
float64[3] scale_factor_error
float64[3] scale_factor_error_sigma
bool[3] scale_factor_observable
# RMS of the residual per axis (m/s^2).
float64[3] residual_rms_mps2
# Whether the gyros are in the estimate (attitude matching, theory §12); the states below are
# NaN when not.
bool gyros_used
# Gyro bias b_g (rad/s).
float64[3] gyro_bias_radps
float64[3] gyro_bias_sigma_radps
bool[3] gyro_bias_observable
# Time offset of the IMU stamps against the reference (s): t_imu = t_true + tau.
float64 time_offset_s
float64 time_offset_sigma_s
bool time_offset_observable
# Lever arm of the IMU from the reference point, IMU axes (m); the flags are true where it is
# estimated (false where held at the given value).
float64[3] lever_arm_m
float64[3] lever_arm_sigma_m
bool[3] lever_arm_estimated
