//! The number types of VTK XML data arrays (`Float32`, `Int64`, …) and their decoding.

/// A VTK XML number type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    I64,
    U64,
    F32,
    F64,
}

impl Scalar {
    /// The type of a `type` attribute (`Float32`, `Int64`, the old `Int` names too).
    pub(super) fn parse(s: &str) -> Option<Self> {
        Some(match s {
            "Int8" | "Char" | "SignedChar" => Scalar::I8,
            "UInt8" | "UnsignedChar" | "Bit" => Scalar::U8,
            "Int16" | "Short" => Scalar::I16,
            "UInt16" | "UnsignedShort" => Scalar::U16,
            "Int32" | "Int" => Scalar::I32,
            "UInt32" | "UnsignedInt" => Scalar::U32,
            "Int64" | "Long" | "LongLong" | "IdType" => Scalar::I64,
            "UInt64" | "UnsignedLong" | "UnsignedLongLong" => Scalar::U64,
            "Float32" | "Float" => Scalar::F32,
            "Float64" | "Double" => Scalar::F64,
            _ => return None,
        })
    }

    /// Bytes per number.
    pub(super) fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::I64 | Scalar::U64 | Scalar::F64 => 8,
        }
    }

    /// Decodes one number of `self.size()` bytes, little- or big-endian.
    pub(super) fn decode(self, b: &[u8], big_endian: bool) -> f64 {
        let mut x = [0u8; 8];
        let n = self.size();
        x[..n].copy_from_slice(&b[..n]);
        if big_endian {
            x[..n].reverse();
        }
        let [a0, a1, a2, a3, ..] = x;
        match self {
            Scalar::I8 => a0 as i8 as f64,
            Scalar::U8 => a0 as f64,
            Scalar::I16 => i16::from_le_bytes([a0, a1]) as f64,
            Scalar::U16 => u16::from_le_bytes([a0, a1]) as f64,
            Scalar::I32 => i32::from_le_bytes([a0, a1, a2, a3]) as f64,
            Scalar::U32 => u32::from_le_bytes([a0, a1, a2, a3]) as f64,
            Scalar::F32 => f32::from_le_bytes([a0, a1, a2, a3]) as f64,
            Scalar::I64 => i64::from_le_bytes(x) as f64,
            Scalar::U64 => u64::from_le_bytes(x) as f64,
            Scalar::F64 => f64::from_le_bytes(x),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_decode_in_both_byte_orders() {
        assert_eq!(Scalar::F32.decode(&1.5f32.to_le_bytes(), false), 1.5);
        assert_eq!(Scalar::F32.decode(&1.5f32.to_be_bytes(), true), 1.5);
        assert_eq!(Scalar::I64.decode(&(-7i64).to_be_bytes(), true), -7.0);
        assert_eq!(Scalar::U8.decode(&[200], false), 200.0);
        assert_eq!(Scalar::parse("Float64"), Some(Scalar::F64));
        assert_eq!(Scalar::parse("Complex"), None);
    }
}
