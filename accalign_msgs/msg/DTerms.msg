# The motion terms of one IMU sample (theory §3): D^n = (D1, D2, -D), NED, with the
# navigation inputs they were computed from. Written by `accalign replay` on /accalign/d_terms.

uint8 VELOCITY_CHANNEL=0
uint8 VELOCITY_DERIVED_FROM_POSITION=1
uint8 VELOCITY_ZERO=2

# Stamp of the IMU sample; frame_id of the IMU.
std_msgs/Header header
# D1 = D_N, north horizontal term (m/s^2).
float64 d1_mps2
# D2 = D_E, east horizontal term (m/s^2).
float64 d2_mps2
# D = -D_D, vertical term (m/s^2).
float64 d_mps2
float64 d1_mgal
float64 d2_mgal
float64 d_mgal
# Eotvos term E, D = hddot - E (m/s^2).
float64 eotvos_mps2
float64 eotvos_mgal
# WGS-84 normal gravity at the point (m/s^2).
float64 normal_gravity_mps2
# Geodetic latitude and longitude (deg), height above the ellipsoid (m).
float64 latitude_deg
float64 longitude_deg
float64 height_m
# Velocity relative to the Earth (m/s) and its derivative dv^n/dt (m/s^2), NED.
geometry_msgs/Vector3 velocity_ned
geometry_msgs/Vector3 acceleration_ned
# One of the VELOCITY_* constants.
uint8 velocity_source
