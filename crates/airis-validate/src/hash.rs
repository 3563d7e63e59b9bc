//! FNV-1a 64: the one hash airis uses to identify stored bytes (a checkpoint's
//! payloads, a buildings file). It guards against accidents (a truncated file, a
//! flipped bit), not against a deliberate edit.

/// FNV-1a 64's offset basis.
pub const FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
/// FNV-1a 64's prime.
const FNV_PRIME: u64 = 0x100_0000_01b3;

/// FNV-1a 64 of `bytes`, continuing from the state `h` ([`FNV_OFFSET`] to start).
///
/// ```
/// use airis_validate::{fnv1a, fnv1a_from, FNV_OFFSET};
/// assert_eq!(fnv1a(b""), FNV_OFFSET);
/// assert_eq!(fnv1a(b"a"), 0xaf63_dc4c_8601_ec8c); // the published test vector
/// assert_eq!(fnv1a_from(fnv1a(b"ab"), b"c"), fnv1a(b"abc"));
/// ```
pub fn fnv1a_from(h: u64, bytes: &[u8]) -> u64 {
    bytes.iter().fold(h, |h, b| (h ^ *b as u64).wrapping_mul(FNV_PRIME))
}

/// FNV-1a 64 of `bytes`.
pub fn fnv1a(bytes: &[u8]) -> u64 {
    fnv1a_from(FNV_OFFSET, bytes)
}

/// FNV-1a 64 of `bytes` as 16 lowercase hex digits, the form airis stores.
///
/// ```
/// assert_eq!(airis_validate::fnv1a_hex(b"a"), "af63dc4c8601ec8c");
/// ```
pub fn fnv1a_hex(bytes: &[u8]) -> String {
    format!("{:016x}", fnv1a(bytes))
}
