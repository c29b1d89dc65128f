//! The checksum that tells a sweep's files from edited ones: FNV-1a, 64
//! bits. Not cryptographic (a resume guards against accidents: an edit, a
//! truncated copy, a stale road table, not an adversary), but the same on
//! every machine and every Rust release, unlike `std`'s hasher.

/// FNV-1a of `bytes`, continuing from `state` (start with [`START`]).
pub(crate) fn fnv1a(state: u64, bytes: &[u8]) -> u64 {
    bytes.iter().fold(state, |h, &b| (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3))
}

/// FNV-1a's offset basis.
pub(crate) const START: u64 = 0xcbf2_9ce4_8422_2325;

/// The checksum of `bytes` as 16 hexadecimal digits.
pub(crate) fn checksum(bytes: &[u8]) -> String {
    format!("{:016x}", fnv1a(START, bytes))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv1a_matches_its_published_values() {
        // The reference values of the FNV-1a 64-bit test suite.
        assert_eq!(checksum(b""), "cbf29ce484222325");
        assert_eq!(checksum(b"a"), "af63dc4c8601ec8c");
        assert_eq!(checksum(b"foobar"), "85944171f73967e8");
    }
}
