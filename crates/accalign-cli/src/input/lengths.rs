//! Length prefixes inside an MCAP record, checked against the record before mcap parses it.
//!
//! mcap 0.26 (through binrw) reserves the length a string, byte array or map claims before it
//! reads the bytes: a 100-byte record whose string claims 4 GiB makes it allocate 4 GiB (found
//! by the `replay` fuzz target). Every record the reader hands to `mcap::parse_record` passes
//! [`check`] first; the layouts are those of the MCAP specification.

use mcap::McapError;
use mcap::records::{Record, op};

/// A cursor over a record body that only moves forward within it.
struct Fields<'a> {
    rest: &'a [u8],
}

fn too_short(what: &str, claimed: u64, available: usize) -> McapError {
    McapError::Io(std::io::Error::new(
        std::io::ErrorKind::InvalidData,
        format!("a record's {what} claims {claimed} bytes, {available} remain in the record"),
    ))
}

impl<'a> Fields<'a> {
    fn take(&mut self, what: &str, n: u64) -> Result<&'a [u8], McapError> {
        let n_usize = usize::try_from(n).ok().filter(|n| *n <= self.rest.len());
        let n_usize = n_usize.ok_or_else(|| too_short(what, n, self.rest.len()))?;
        let (head, tail) = self.rest.split_at(n_usize);
        self.rest = tail;
        Ok(head)
    }

    fn u32(&mut self, what: &str) -> Result<u64, McapError> {
        let b = self.take(what, 4)?;
        Ok(u64::from(u32::from_le_bytes([b[0], b[1], b[2], b[3]])))
    }

    fn u64(&mut self, what: &str) -> Result<u64, McapError> {
        let b = self.take(what, 8)?;
        Ok(u64::from_le_bytes(b.try_into().unwrap_or_default()))
    }

    fn skip(&mut self, n: u64) -> Result<(), McapError> {
        self.take("fixed fields", n).map(drop)
    }

    /// A string or byte array with a 4-byte length.
    fn prefixed(&mut self, what: &str) -> Result<&'a [u8], McapError> {
        let n = self.u32(what)?;
        self.take(what, n)
    }

    /// A byte array with an 8-byte length.
    fn long_bytes(&mut self, what: &str) -> Result<(), McapError> {
        let n = self.u64(what)?;
        self.take(what, n).map(drop)
    }

    /// A map of strings to strings: its byte length, then every string inside it.
    fn string_map(&mut self) -> Result<(), McapError> {
        let mut inner = Fields {
            rest: self.prefixed("map")?,
        };
        while !inner.rest.is_empty() {
            inner.prefixed("map key")?;
            inner.prefixed("map value")?;
        }
        Ok(())
    }
}

/// `mcap::parse_record` after [`check`].
pub(crate) fn parse(opcode: u8, body: &[u8]) -> Result<Record<'_>, McapError> {
    check(opcode, body)?;
    mcap::parse_record(opcode, body)
}

/// `Err` when a length inside the record with `opcode` claims more than the record holds.
pub(crate) fn check(opcode: u8, body: &[u8]) -> Result<(), McapError> {
    let mut f = Fields { rest: body };
    match opcode {
        op::HEADER => {
            f.prefixed("profile")?;
            f.prefixed("library")?;
        }
        op::SCHEMA => {
            f.skip(2)?;
            f.prefixed("schema name")?;
            f.prefixed("schema encoding")?;
            f.prefixed("schema data")?;
        }
        op::CHANNEL => {
            f.skip(4)?;
            f.prefixed("topic")?;
            f.prefixed("message encoding")?;
            f.string_map()?;
        }
        op::CHUNK => {
            f.skip(28)?;
            f.prefixed("compression")?;
            f.long_bytes("chunk records")?;
        }
        op::MESSAGE_INDEX => {
            f.skip(2)?;
            f.prefixed("message index")?;
        }
        op::CHUNK_INDEX => {
            f.skip(32)?;
            f.prefixed("message index offsets")?;
            f.skip(8)?;
            f.prefixed("compression")?;
        }
        op::ATTACHMENT => {
            f.skip(16)?;
            f.prefixed("attachment name")?;
            f.prefixed("media type")?;
            f.long_bytes("attachment data")?;
        }
        op::ATTACHMENT_INDEX => {
            f.skip(40)?;
            f.prefixed("attachment name")?;
            f.prefixed("media type")?;
        }
        op::STATISTICS => {
            f.skip(42)?;
            f.prefixed("channel message counts")?;
        }
        op::METADATA => {
            f.prefixed("metadata name")?;
            f.string_map()?;
        }
        op::METADATA_INDEX => {
            f.skip(16)?;
            f.prefixed("metadata name")?;
        }
        _ => {}
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn string(s: &[u8]) -> Vec<u8> {
        let mut out = (s.len() as u32).to_le_bytes().to_vec();
        out.extend_from_slice(s);
        out
    }

    #[test]
    fn a_well_formed_channel_passes_and_every_overclaim_fails() {
        let mut map = string(b"k");
        map.extend(string(b"v"));
        let mut body = vec![1, 0, 1, 0];
        body.extend(string(b"/imu"));
        body.extend(string(b"cdr"));
        body.extend(string(&map));
        assert!(check(op::CHANNEL, &body).is_ok());
        // The topic's length claims 4 GiB − 1, the map's key one byte more than the map holds.
        let mut topic = body.clone();
        topic[4..8].copy_from_slice(&u32::MAX.to_le_bytes());
        match check(op::CHANNEL, &topic) {
            Err(McapError::Io(e)) => {
                assert!(e.to_string().contains("topic claims 4294967295"), "{e}")
            }
            other => panic!("{other:?}"),
        }
        let mut key = body.clone();
        let key_at = body.len() - map.len();
        key[key_at..key_at + 4].copy_from_slice(&2u32.to_le_bytes());
        assert!(check(op::CHANNEL, &key).is_err());
        assert!(check(op::CHANNEL, &body[..body.len() - 1]).is_err());
    }

    #[test]
    fn a_header_string_claiming_4_gib_fails() {
        let mut body = string(b"ros2");
        body.extend(string(b"lib"));
        assert!(check(op::HEADER, &body).is_ok());
        body[0..4].copy_from_slice(&u32::MAX.to_le_bytes());
        assert!(check(op::HEADER, &body).is_err());
    }
}
