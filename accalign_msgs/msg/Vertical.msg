# The apparent vertical of one IMU sample (theory §3, §7). Written by `accalign replay` on
# /accalign/vertical.

# Stamp of the IMU sample; frame_id of the IMU.
std_msgs/Header header
# Angle of the raw specific force from the ellipsoid normal (rad), and its north and east
# components (rad).
float64 theta_rad
float64 theta_north_rad
float64 theta_east_rad
# The same angle after compensation (rad).
float64 theta_compensated_rad
# |f_h|, the horizontal specific force (m/s^2).
float64 horizontal_specific_force_mps2
# Tilt epsilon of the body's down axis from the local vertical (rad).
float64 epsilon_rad
# Gamma = epsilon |f_h| (m/s^2, mGal).
float64 gamma_mps2
float64 gamma_mgal
