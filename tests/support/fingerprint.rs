//! A fingerprint of a trajectory that changes with any bit of any coordinate: FNV-1a over the
//! f32 bit patterns, as 16 hex digits. Shared by the native and the wasm parity tests.

/// The fingerprint of `[x0, y0, x1, y1, …]`.
pub fn of(points: &[f32]) -> String {
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    for value in points {
        for byte in value.to_bits().to_le_bytes() {
            hash = (hash ^ u64::from(byte)).wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    format!("{hash:016x}")
}

#[cfg(not(target_arch = "wasm32"))]
#[test]
fn one_bit_changes_the_fingerprint() {
    let a = of(&[1.0, 2.0]);
    assert_eq!(a, of(&[1.0, 2.0]));
    assert_ne!(a, of(&[1.0, f32::from_bits(2.0f32.to_bits() + 1)]));
    assert_ne!(a, of(&[2.0, 1.0]));
    // FNV-1a of no bytes is the offset basis.
    assert_eq!(of(&[]), "cbf29ce484222325");
}
