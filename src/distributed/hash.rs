//! FNV-1a fingerprints of a rank's input, compared across ranks before any work.

use isoscatter_core::ScatteredData;

const OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
const PRIME: u64 = 0x0000_0100_0000_01b3;

/// An FNV-1a hasher.
#[derive(Clone, Copy, Debug)]
pub struct Fnv(u64);

impl Default for Fnv {
    fn default() -> Self {
        Self(OFFSET)
    }
}

impl Fnv {
    /// Hashes `bytes`.
    pub fn bytes(mut self, bytes: &[u8]) -> Self {
        for &b in bytes {
            self.0 = (self.0 ^ b as u64).wrapping_mul(PRIME);
        }
        self
    }
    /// Hashes the bits of `v`.
    pub fn f64(self, v: f64) -> Self {
        self.bytes(&v.to_bits().to_le_bytes())
    }
    /// The fingerprint.
    pub fn finish(self) -> u64 {
        self.0
    }
}

/// The fingerprint of the data: every position and value, bit for bit, in order.
pub fn data_fingerprint(data: &ScatteredData) -> u64 {
    let mut h = Fnv::default().bytes(&(data.len() as u64).to_le_bytes());
    for (p, &v) in data.positions().iter().zip(data.values()) {
        h = h.f64(p.x).f64(p.y).f64(p.z).f64(v);
    }
    h.finish()
}

/// The fingerprint of a list of numbers, bit for bit.
pub fn f64s_fingerprint(values: &[f64]) -> u64 {
    values
        .iter()
        .fold(
            Fnv::default().bytes(&(values.len() as u64).to_le_bytes()),
            |h, &v| h.f64(v),
        )
        .finish()
}

/// The fingerprint of a text (the parameters' `Debug` form, whose numbers round-trip).
pub fn text_fingerprint(text: &str) -> u64 {
    Fnv::default().bytes(text.as_bytes()).finish()
}

#[cfg(test)]
mod tests {
    use super::*;
    use isoscatter_core::Point3;

    #[test]
    fn fingerprints_see_one_bit() {
        let pts = vec![
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(1.0, 0.0, 0.0),
            Point3::new(0.0, 1.0, 0.0),
            Point3::new(0.0, 0.0, 1.0),
        ];
        let a = ScatteredData::new(pts.clone(), vec![0.0, 1.0, 2.0, 3.0]).unwrap();
        let b = ScatteredData::new(pts, vec![0.0, 1.0, 2.0, f64::from_bits(3f64.to_bits() + 1)])
            .unwrap();
        assert_ne!(data_fingerprint(&a), data_fingerprint(&b));
        assert_eq!(data_fingerprint(&a), data_fingerprint(&a.clone()));
        assert_ne!(f64s_fingerprint(&[0.0]), f64s_fingerprint(&[-0.0]));
        assert_ne!(f64s_fingerprint(&[]), f64s_fingerprint(&[0.0]));
        assert_ne!(text_fingerprint("a"), text_fingerprint("b"));
    }
}
