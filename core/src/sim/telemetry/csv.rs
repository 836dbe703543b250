//! CSV rows formatted as csv's serializer writes them, byte for byte.

use super::sample::Row;
use super::{BATCH, COLUMNS};

/// Rows as the CSV recording writes them, header first: byte for byte what recording the
/// same run to a CSV file gives.
pub fn write_csv(rows: &[Row], out: &mut dyn std::io::Write) -> std::io::Result<()> {
    let mut header = COLUMNS.join(",");
    header.push('\n');
    out.write_all(header.as_bytes())?;
    let mut text = RowFormatter::default();
    let mut buf = Vec::with_capacity(BATCH * 400);
    for chunk in rows.chunks(BATCH) {
        buf.clear();
        for r in chunk {
            text.row(r, &mut buf);
        }
        out.write_all(&buf)?;
    }
    Ok(())
}

/// Formats rows as csv's serializer writes an all-float record, remembering each column's
/// last value and text: a value unchanged from the row before (a held command, a supply at
/// rest, an axis not moved) is copied rather than formatted again.
pub struct RowFormatter {
    columns: [Column; 33],
    /// The row being put together: each column's whole text buffer is copied in (a fixed-size
    /// copy) and the end moved on by its length.
    line: [u8; LINE],
}

/// A column's last value (its bits) and its text.
#[derive(Clone, Copy)]
struct Column {
    bits: u64,
    len: u8,
    text: [u8; TEXT],
}

/// The longest text of an f64 in ryu's form (`-2.2250738585072014e-308`).
const TEXT: usize = 24;
/// Room for a row: every column's longest text and its separator.
const LINE: usize = 33 * (TEXT + 1);

impl Default for RowFormatter {
    fn default() -> Self {
        // No text yet (every value's has at least one character).
        let empty = Column { bits: 0, len: 0, text: [0; TEXT] };
        Self { columns: [empty; 33], line: [0; LINE] }
    }
}

impl RowFormatter {
    /// One CSV row of `values` appended to `out`.
    pub fn row(&mut self, values: &Row, out: &mut Vec<u8>) {
        let mut b = zmij::Buffer::new();
        let mut end = 0;
        for (v, c) in values.iter().zip(&mut self.columns) {
            if v.to_bits() != c.bits || c.len == 0 {
                c.len = shortest(&mut b, *v, &mut c.text);
                c.bits = v.to_bits();
            }
            self.line[end..end + TEXT].copy_from_slice(&c.text);
            end += usize::from(c.len);
            self.line[end] = b',';
            end += 1;
        }
        self.line[end - 1] = b'\n';
        out.extend_from_slice(&self.line[..end]);
    }
}

/// `v` into `text` in ryu's shortest round-trip form (csv's), and its length: zmij finds
/// the same digits faster and differs only in writing a positive exponent `e+16` where ryu
/// writes `e16` (only numbers from 1e16 up have one; NaN and inf have no '+').
#[inline]
fn shortest(b: &mut zmij::Buffer, v: f64, text: &mut [u8; TEXT]) -> u8 {
    let s = b.format(v).as_bytes();
    let plus = if v.abs() >= 1e16 { s.iter().position(|c| *c == b'+') } else { None };
    let len = match plus {
        None => {
            text[..s.len()].copy_from_slice(s);
            s.len()
        }
        Some(i) => {
            text[..i].copy_from_slice(&s[..i]);
            text[i..s.len() - 1].copy_from_slice(&s[i + 1..]);
            s.len() - 1
        }
    };
    len as u8
}
