//! `.npy` files written by hand for the tests (the crate reads `.npy`, it does not write it).

/// A `.npy` file (format 1.0) of `descr` (a NumPy type, quoted, or a list of fields) and
/// `shape` (a Python tuple) holding `data`, the header padded to 64 bytes as NumPy pads it.
pub fn npy(descr: &str, fortran: bool, shape: &str, data: &[u8]) -> Vec<u8> {
    let mut h = format!(
        "{{'descr': {descr}, 'fortran_order': {}, 'shape': {shape}, }}",
        if fortran { "True" } else { "False" }
    );
    while (10 + h.len() + 1) % 64 != 0 {
        h.push(' ');
    }
    h.push('\n');
    let mut v = b"\x93NUMPY\x01\x00".to_vec();
    v.extend_from_slice(&(h.len() as u16).to_le_bytes());
    v.extend_from_slice(h.as_bytes());
    v.extend_from_slice(data);
    v
}
