//! The generic ROS 2 CDR codec: the 4-byte encapsulation header plus `cdr-encoding` for the body.
//!
//! ROS 2 (rmw_fastrtps, rmw_cyclonedds) writes plain CDR (XCDR1): encapsulation `00 01 00 00`
//! (little endian) or `00 00 00 00` (big endian), alignment counted from the byte after the
//! header. XCDR2 and the parameter-list variants lay fields out differently and are rejected.
//! Trailing padding after the last field is tolerated (the consumed length is not checked).
//! The decoder never allocates from a length field: a string length claiming more bytes than
//! the message holds is an error (`cdr-encoding` slices the input, it does not pre-allocate).

use serde::Serialize;
use serde::de::DeserializeOwned;

use super::{DecodeError, EncodeError};

/// Byte order of a CDR body (the representation identifier of the encapsulation header).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Endianness {
    /// `00 01`: CDR_LE, what every ROS 2 recorder on x86/ARM writes.
    #[default]
    Little,
    /// `00 00`: CDR_BE.
    Big,
}

impl Endianness {
    /// The four encapsulation bytes of this byte order (options = 0).
    pub const fn header(self) -> [u8; 4] {
        match self {
            Endianness::Little => [0x00, 0x01, 0x00, 0x00],
            Endianness::Big => [0x00, 0x00, 0x00, 0x00],
        }
    }
}

/// Name of a CDR representation identifier, for error messages.
fn representation_name(id: u16) -> &'static str {
    match id {
        0x0002 => "PL_CDR_BE",
        0x0003 => "PL_CDR_LE",
        0x0004 => "XML",
        0x0006 => "CDR2_BE (XCDR2)",
        0x0007 => "CDR2_LE (XCDR2)",
        0x0008 => "D_CDR2_BE (XCDR2)",
        0x0009 => "D_CDR2_LE (XCDR2)",
        0x000a => "PL_CDR2_BE (XCDR2)",
        0x000b => "PL_CDR2_LE (XCDR2)",
        _ => "unknown",
    }
}

/// Splits a CDR message into its byte order and body (alignment origin).
pub fn split_encapsulation(data: &[u8]) -> Result<(Endianness, &[u8]), DecodeError> {
    let Some((head, body)) = data.split_first_chunk::<4>() else {
        return Err(DecodeError::TooShort { len: data.len() });
    };
    match u16::from_be_bytes([head[0], head[1]]) {
        0x0001 => Ok((Endianness::Little, body)),
        0x0000 => Ok((Endianness::Big, body)),
        id => Err(DecodeError::UnsupportedEncapsulation {
            id,
            name: representation_name(id),
        }),
    }
}

/// Decodes a whole CDR message (encapsulation header + body) into `T`.
pub fn decode<T: DeserializeOwned>(data: &[u8]) -> Result<T, DecodeError> {
    let (order, body) = split_encapsulation(data)?;
    let decoded = match order {
        Endianness::Little => cdr_encoding::from_bytes::<T, byteorder::LittleEndian>(body),
        Endianness::Big => cdr_encoding::from_bytes::<T, byteorder::BigEndian>(body),
    };
    decoded
        .map(|(value, _consumed)| value)
        .map_err(|e| DecodeError::Cdr(e.to_string()))
}

/// Encodes `value` as a CDR message with the encapsulation header of `order`.
pub fn encode<T: Serialize>(value: &T, order: Endianness) -> Result<Vec<u8>, EncodeError> {
    let mut out = Vec::new();
    encode_into(value, order, &mut out)?;
    Ok(out)
}

/// [`encode`] into `out` (cleared first), so that a caller encoding many messages reuses
/// one buffer. Alignment is counted from the first byte after the header, as in [`encode`].
pub fn encode_into<T: Serialize>(
    value: &T,
    order: Endianness,
    out: &mut Vec<u8>,
) -> Result<(), EncodeError> {
    out.clear();
    out.extend_from_slice(&order.header());
    match order {
        Endianness::Little => {
            cdr_encoding::to_writer::<T, byteorder::LittleEndian, _>(&mut *out, value)
        }
        Endianness::Big => cdr_encoding::to_writer::<T, byteorder::BigEndian, _>(&mut *out, value),
    }
    .map_err(|e| EncodeError(e.to_string()))
}
