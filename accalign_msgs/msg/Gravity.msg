# One epoch of the gravity profile along the track (theory §15). Written by `accalign gravity
# --mcap` on /accalign/gravity. Every term is filtered by the same zero-phase low-pass, so that
# disturbance_mgal = f_up_mgal - d_mgal - normal_gravity_mgal holds to rounding.

# Time of the epoch (the mean time of its samples); frame_id of the IMU.
std_msgs/Header header
# Geodetic latitude and longitude (deg), height of the sensor above the ellipsoid (m).
float64 latitude_deg
float64 longitude_deg
float64 height_m
# Distance along the track from the first epoch (km).
float64 distance_km
# The measured upward specific force, lag applied and ties removed (mGal).
float64 f_up_mgal
# D = hddot - E (mGal), the vertical acceleration hddot and the Eotvos correction E (mGal).
float64 d_mgal
float64 hddot_mgal
float64 eotvos_mgal
# WGS-84 normal gravity at the point (mGal).
float64 normal_gravity_mgal
# Free-air gravity disturbance f_up - D - gamma, filtered and unfiltered (mGal).
float64 disturbance_mgal
float64 disturbance_raw_mgal
# Predicted 1-sigma of disturbance_mgal from the log's own noise (mGal).
float64 sigma_mgal
# Within the filter's reach of an end of the data or of a gap: the filter is cut there.
bool edge
