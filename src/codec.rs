//! The framing of the byte encodings of saved states (the engine snapshot in
//! `src/engine/snapshot.rs`, the FMU state in `src/fmi/instance.rs`): a 4-byte magic, a layout
//! version (u32, little endian), the postcard encoding of a serde value, and optionally a CRC-32 of
//! everything before it (u32, little endian). Decoding refuses, with the reason, a wrong magic or
//! version, a checksum mismatch, a payload postcard cannot read, and trailing bytes; what the
//! decoded value must satisfy is the caller's to check.

use serde::{de::DeserializeOwned, Serialize};

/// One framed encoding: its magic, version, whether it carries a checksum, and its name in
/// messages ("FMU state").
#[derive(Debug, Clone, Copy)]
pub struct Frame {
    pub magic: &'static [u8; 4],
    pub version: u32,
    pub checksum: bool,
    pub what: &'static str,
}

impl Frame {
    const HEADER: usize = 8;

    /// Magic, version, payload (and checksum).
    pub fn encode<T: Serialize>(&self, value: &T) -> Vec<u8> {
        let mut out = Vec::new();
        out.extend_from_slice(self.magic);
        out.extend_from_slice(&self.version.to_le_bytes());
        let mut out = postcard::to_extend(value, out).expect("writing to a Vec cannot fail");
        if self.checksum {
            let crc = crc32fast::hash(&out);
            out.extend_from_slice(&crc.to_le_bytes());
        }
        out
    }

    /// Inverse of [`Frame::encode`].
    pub fn decode<T: DeserializeOwned>(&self, bytes: &[u8]) -> Result<T, String> {
        let what = self.what;
        let tail = if self.checksum { 4 } else { 0 };
        if bytes.len() < Self::HEADER + tail || &bytes[0..4] != self.magic {
            return Err(format!("not an InstrumentInTube {what} (bad magic)"));
        }
        let version = u32::from_le_bytes([bytes[4], bytes[5], bytes[6], bytes[7]]);
        if version != self.version {
            return Err(format!(
                "{what} version {version}, this FMU reads version {}",
                self.version
            ));
        }
        let (body, crc) = bytes.split_at(bytes.len() - tail);
        if self.checksum && crc32fast::hash(body).to_le_bytes()[..] != *crc {
            return Err(format!(
                "{what} is corrupt or truncated (checksum mismatch)"
            ));
        }
        let (value, rest) = postcard::take_from_bytes::<T>(&body[Self::HEADER..])
            .map_err(|e| format!("malformed {what}: {e}"))?;
        if !rest.is_empty() {
            return Err(format!("malformed {what}: {} trailing bytes", rest.len()));
        }
        Ok(value)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const F: Frame = Frame {
        magic: b"TEST",
        version: 7,
        checksum: true,
        what: "test state",
    };

    #[test]
    fn round_trip_and_refusals() {
        let v = (1.5f64, vec![Some(3u32), None], String::from("x"));
        let b = F.encode(&v);
        assert_eq!(F.decode::<(f64, Vec<Option<u32>>, String)>(&b), Ok(v));
        let mut bad = b.clone();
        bad[4] = 9;
        assert!(F
            .decode::<(f64, Vec<Option<u32>>, String)>(&bad)
            .unwrap_err()
            .contains("version 9"));
        let mut flipped = b.clone();
        flipped[10] ^= 4;
        assert!(F
            .decode::<(f64, Vec<Option<u32>>, String)>(&flipped)
            .unwrap_err()
            .contains("checksum"));
        assert!(F
            .decode::<(f64, Vec<Option<u32>>, String)>(&b[..3])
            .unwrap_err()
            .contains("bad magic"));
        let plain = Frame {
            checksum: false,
            ..F
        };
        let mut long = plain.encode(&1u8);
        long.push(0);
        assert!(plain.decode::<u8>(&long).unwrap_err().contains("trailing"));
    }
}
