//! A base64 decoder for VTK XML payloads, read a few bytes at a time: VTK writes a block's
//! header and data either as one base64 stream or as two (each padded), and both decode here
//! as one byte stream (padding ends a quantum, not the stream). White space is skipped.

/// The value of a base64 digit.
fn digit(c: u8) -> Option<u32> {
    Some(match c {
        b'A'..=b'Z' => (c - b'A') as u32,
        b'a'..=b'z' => (c - b'a') as u32 + 26,
        b'0'..=b'9' => (c - b'0') as u32 + 52,
        b'+' => 62,
        b'/' => 63,
        _ => return None,
    })
}

/// Base64 text decoded on demand.
#[derive(Debug)]
pub(super) struct Base64<'a> {
    text: &'a [u8],
    pos: usize,
    pending: Vec<u8>,
}

impl<'a> Base64<'a> {
    /// A decoder of `text` from its start.
    pub(super) fn new(text: &'a [u8]) -> Self {
        Self {
            text,
            pos: 0,
            pending: Vec::new(),
        }
    }

    /// Decodes the next quantum (four digits, padding allowed) into `pending`; false at the
    /// end of the text or at a character that is no base64 digit.
    fn quantum(&mut self) -> Result<bool, String> {
        let mut q = [0u32; 4];
        let mut n = 0;
        let mut pad = 0;
        while n < 4 {
            let Some(&c) = self.text.get(self.pos) else {
                return if n == 0 {
                    Ok(false)
                } else {
                    Err("base64 data ends inside a quantum".into())
                };
            };
            if c.is_ascii_whitespace() {
                self.pos += 1;
                continue;
            }
            if c == b'=' && n >= 2 {
                pad += 1;
                q[n] = 0;
                n += 1;
                self.pos += 1;
                continue;
            }
            match digit(c) {
                Some(d) if pad == 0 => {
                    q[n] = d;
                    n += 1;
                    self.pos += 1;
                }
                _ if n == 0 => return Ok(false),
                _ => {
                    return Err(format!(
                        "`{}` where a base64 digit is expected",
                        (c as char).escape_default()
                    ))
                }
            }
        }
        let v = (q[0] << 18) | (q[1] << 12) | (q[2] << 6) | q[3];
        let bytes = [(v >> 16) as u8, (v >> 8) as u8, v as u8];
        self.pending.extend_from_slice(&bytes[..3 - pad]);
        Ok(true)
    }

    /// The next `n` decoded bytes.
    ///
    /// # Errors
    /// When the text ends first (checked before anything is allocated: a count larger than
    /// the text can hold is refused at once), or holds a character that is no base64 digit.
    pub(super) fn take(&mut self, n: usize) -> Result<Vec<u8>, String> {
        let left = (self.text.len() - self.pos) / 4 * 3 + 3 + self.pending.len();
        if n > left {
            return Err(format!(
                "{n} bytes declared, but the base64 text holds at most {left}"
            ));
        }
        let mut out = Vec::with_capacity(n);
        while out.len() < n {
            if self.pending.is_empty() && !self.quantum()? {
                return Err(format!("base64 data ends after {} of {n} bytes", out.len()));
            }
            let k = (n - out.len()).min(self.pending.len());
            out.extend(self.pending.drain(..k));
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_stream_or_two_padded_decode_alike() {
        // "abcd" + "ef": together "YWJjZGVm", apart "YWJjZA==" "ZWY="
        for text in [&b"YWJjZGVm"[..], b"YWJjZA== ZWY=", b" YWJj\nZGVm "] {
            let mut b = Base64::new(text);
            assert_eq!(b.take(4).unwrap(), b"abcd");
            assert_eq!(b.take(2).unwrap(), b"ef");
            assert!(b.take(1).is_err());
        }
        assert!(Base64::new(b"YW*j").take(3).is_err());
        assert!(Base64::new(b"YWJ").take(2).is_err());
        assert!(Base64::new(b"YWJj").take(usize::MAX).is_err());
    }
}
