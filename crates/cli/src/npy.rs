//! Writing NumPy `.npy` files (format 1.0, little-endian float64, C order).

use std::io::Write;
use std::path::Path;

/// Writes a rows × cols matrix given by `at(row, col)` as `<f8` in C order.
pub fn write_f64(
    path: &Path,
    rows: usize,
    cols: usize,
    at: impl Fn(usize, usize) -> f64,
) -> std::io::Result<()> {
    let mut header =
        format!("{{'descr': '<f8', 'fortran_order': False, 'shape': ({rows}, {cols}), }}");
    // Magic (6) + version (2) + length (2) + header + '\n' must be a multiple of 64.
    let unpadded = 10 + header.len() + 1;
    header.push_str(&" ".repeat((64 - unpadded % 64) % 64));
    header.push('\n');
    let mut out = std::io::BufWriter::new(std::fs::File::create(path)?);
    out.write_all(b"\x93NUMPY\x01\x00")?;
    out.write_all(&(header.len() as u16).to_le_bytes())?;
    out.write_all(header.as_bytes())?;
    for r in 0..rows {
        for c in 0..cols {
            out.write_all(&at(r, c).to_le_bytes())?;
        }
    }
    out.flush()
}
