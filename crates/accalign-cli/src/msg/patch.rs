//! In-place patching of canonical `sensor_msgs/msg/Imu` CDR bytes (conventions §8.5): the
//! replay's compensated IMU message is its input message with only the linear acceleration
//! replaced, and its motion acceleration a `geometry_msgs/msg/Vector3Stamped` with the same
//! header. For a message exactly as [`super::RosMessage::encode`] writes it, both are built by
//! copying bytes, with the same result as decode, replace, encode, and no allocation.

use super::ros::Vector3;

/// Byte offsets in the CDR body of a canonical little-endian `sensor_msgs/msg/Imu`.
pub struct ImuLayout {
    /// End of the header (stamp and frame_id with its NUL).
    pub header_end: usize,
    /// Start of `angular_velocity`.
    pub angular_velocity: usize,
    /// Start of `linear_acceleration`.
    pub linear_acceleration: usize,
}

/// The layout of `data` if it is exactly what [`super::RosMessage::encode`] writes for an `Imu`
/// (`00 01 00 00`, a NUL-terminated UTF-8 frame_id, zero padding, no trailing bytes): then
/// patching `linear_acceleration` in place gives the same bytes as decode, replace, encode
/// (the byte layout of conventions §8.5).
pub fn canonical_imu_layout(data: &[u8]) -> Option<ImuLayout> {
    let body = data.strip_prefix(&[0x00, 0x01, 0x00, 0x00])?;
    let len = u32::from_le_bytes(body.get(8..12)?.try_into().ok()?) as usize;
    let header_end = 12usize.checked_add(len)?;
    let (nul, text) = body.get(12..header_end)?.split_last()?;
    let padded = header_end.div_ceil(8) * 8;
    let canonical = *nul == 0
        && std::str::from_utf8(text).is_ok()
        && body.get(header_end..padded)?.iter().all(|&b| b == 0)
        // orientation 32, its covariance 72, angular velocity 24, its covariance 72, then the
        // linear acceleration 24 and its covariance 72.
        && body.len() == padded + 296;
    canonical.then_some(ImuLayout {
        header_end: 4 + header_end,
        angular_velocity: 4 + padded + 104,
        linear_acceleration: 4 + padded + 200,
    })
}

fn put_vector3(out: &mut [u8], v: &Vector3) {
    for (chunk, x) in out.chunks_exact_mut(8).zip([v.x, v.y, v.z]) {
        chunk.copy_from_slice(&x.to_le_bytes());
    }
}

/// The vectors of a compensated IMU message, in the message's axes.
#[derive(Clone, Copy, Debug)]
pub struct Compensation {
    /// The compensated specific force (m/s²), replacing `linear_acceleration`.
    pub f: Vector3,
    /// The angular rate with the gyro bias removed (rad/s), replacing `angular_velocity`;
    /// `None` keeps the input's.
    pub rate: Option<Vector3>,
    /// The motion acceleration (m/s²) of the `Vector3Stamped`.
    pub motion: Vector3,
}

/// For a canonical `raw` Imu message: `raw` with its linear acceleration (and angular velocity,
/// when given) replaced into `imu_out`, and the `Vector3Stamped` of the motion acceleration with
/// `raw`'s header into `motion_out`; `false` (outputs untouched) for any other message.
pub fn compensated_imu(
    raw: &[u8],
    c: &Compensation,
    imu_out: &mut Vec<u8>,
    motion_out: &mut Vec<u8>,
) -> bool {
    let Some(layout) = canonical_imu_layout(raw) else {
        return false;
    };
    imu_out.clear();
    imu_out.extend_from_slice(raw);
    let at = layout.linear_acceleration;
    put_vector3(&mut imu_out[at..at + 24], &c.f);
    if let Some(rate) = &c.rate {
        let at = layout.angular_velocity;
        put_vector3(&mut imu_out[at..at + 24], rate);
    }
    motion_out.clear();
    motion_out.extend_from_slice(&raw[..layout.header_end]);
    let padded = 4 + (layout.header_end - 4).div_ceil(8) * 8;
    motion_out.resize(padded + 24, 0);
    put_vector3(&mut motion_out[padded..], &c.motion);
    true
}
