//! Serialized FMU states in a versioned, portable byte format.
//!
//! A state saved in one process must restore in another (even another build of the same model
//! declarations) and continue bit-identically, and a damaged or foreign byte string must be
//! refused rather than trusted. Layout, all integers little-endian:
//!
//! | bytes | content |
//! |---|---|
//! | 8 | magic `EFMUSNAP` |
//! | 4 | format version (`FORMAT_VERSION`) |
//! | 4 | length `n` of the instantiation token |
//! | n | the token (UTF-8): a state only restores into the model it came from |
//! | 8 | payload length `p` |
//! | p | payload: the instance core (postcard encoding; f64 as 8 little-endian bytes) |
//! | 4 | CRC-32 (IEEE) of all bytes before it |

use crate::instance::Core;
use crate::model::Model;

pub const MAGIC: &[u8; 8] = b"EFMUSNAP";
pub const FORMAT_VERSION: u32 = 1;

/// Encodes `core` for the model with instantiation token `token`.
pub fn serialize<M: Model>(token: &str, core: &Core<M>) -> Result<Vec<u8>, String> {
    let payload =
        postcard::to_stdvec(core).map_err(|e| format!("cannot encode the FMU state: {e}"))?;
    let mut out = Vec::with_capacity(28 + token.len() + payload.len());
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    out.extend_from_slice(&(token.len() as u32).to_le_bytes());
    out.extend_from_slice(token.as_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(&payload);
    let crc = crc32fast::hash(&out);
    out.extend_from_slice(&crc.to_le_bytes());
    Ok(out)
}

/// Reads bytes written by [`serialize`]; every inconsistency is an error that says what is wrong.
pub fn deserialize<M: Model>(token: &str, bytes: &[u8]) -> Result<Core<M>, String> {
    let mut r = Reader { bytes, pos: 0 };
    if r.take(8)? != MAGIC {
        return Err("not a serialized FMU state of elastic-fmu (wrong magic bytes)".into());
    }
    let version = r.u32()?;
    if version != FORMAT_VERSION {
        return Err(format!(
            "serialized FMU state has format version {version}; this FMU reads version {FORMAT_VERSION}"
        ));
    }
    let token_len = r.u32()? as usize;
    let their_token = r.take(token_len)?;
    let payload_len = usize::try_from(r.u64()?)
        .map_err(|_| "serialized FMU state: payload length does not fit in memory".to_string())?;
    let payload = r.take(payload_len)?;
    let body_end = r.pos;
    let stored_crc = r.u32()?;
    if r.pos != bytes.len() {
        return Err(format!(
            "serialized FMU state has {} trailing bytes",
            bytes.len() - r.pos
        ));
    }
    let crc = crc32fast::hash(&bytes[..body_end]);
    if crc != stored_crc {
        return Err(format!(
            "serialized FMU state is corrupt (CRC-32 {crc:08x}, stored {stored_crc:08x})"
        ));
    }
    if their_token != token.as_bytes() {
        return Err(format!(
            "serialized FMU state belongs to another model (token {}; this FMU is {token})",
            String::from_utf8_lossy(their_token)
        ));
    }
    let (core, rest): (Core<M>, &[u8]) = postcard::take_from_bytes(payload)
        .map_err(|e| format!("serialized FMU state payload cannot be decoded: {e}"))?;
    if !rest.is_empty() {
        return Err("serialized FMU state payload has unread bytes".into());
    }
    Ok(core)
}

struct Reader<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        let end = self
            .pos
            .checked_add(n)
            .filter(|&e| e <= self.bytes.len())
            .ok_or_else(|| {
                format!(
                    "serialized FMU state is truncated ({} bytes; needed at least {})",
                    self.bytes.len(),
                    self.pos.saturating_add(n)
                )
            })?;
        let s = &self.bytes[self.pos..end];
        self.pos = end;
        Ok(s)
    }
    fn u32(&mut self) -> Result<u32, String> {
        let b = self.take(4)?;
        Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }
    fn u64(&mut self) -> Result<u64, String> {
        let b = self.take(8)?;
        let mut a = [0u8; 8];
        a.copy_from_slice(b);
        Ok(u64::from_le_bytes(a))
    }
}
