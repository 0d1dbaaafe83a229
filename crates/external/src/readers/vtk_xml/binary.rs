//! The values of a binary DataArray: inline base64 (the header and the
//! data encoded together or separately), appended raw or base64 from its
//! offset, uncompressed or zlib-compressed in blocks, in the file's byte
//! order and header type; and the `<AppendedData>` bytes split off the XML.

use std::io::Read;
use std::path::Path;

use base64::Engine;

use crate::readers::malformed;
use crate::snapshot::ReadError;

#[derive(Clone, Copy, PartialEq)]
pub(crate) enum Scalar {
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
    pub(crate) fn parse(s: &str) -> Option<Scalar> {
        Some(match s {
            "Int8" | "Char" => Scalar::I8,
            "UInt8" | "UnsignedChar" => Scalar::U8,
            "Int16" | "Short" => Scalar::I16,
            "UInt16" | "UnsignedShort" => Scalar::U16,
            "Int32" | "Int" => Scalar::I32,
            "UInt32" | "UnsignedInt" => Scalar::U32,
            "Int64" | "Long" | "IdType" => Scalar::I64,
            "UInt64" | "UnsignedLong" => Scalar::U64,
            "Float32" | "Float" => Scalar::F32,
            "Float64" | "Double" => Scalar::F64,
            _ => return None,
        })
    }

    pub(crate) fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::I64 | Scalar::U64 | Scalar::F64 => 8,
        }
    }

    /// Decode `bytes` (a whole number of values) in the byte order.
    pub(crate) fn decode(self, bytes: &[u8], big: bool) -> Vec<f64> {
        let sz = self.size();
        bytes
            .chunks_exact(sz)
            .map(|c| {
                let mut b = [0u8; 8];
                b[..sz].copy_from_slice(c);
                if big {
                    b[..sz].reverse();
                }
                match self {
                    Scalar::I8 => b[0] as i8 as f64,
                    Scalar::U8 => b[0] as f64,
                    Scalar::I16 => i16::from_le_bytes([b[0], b[1]]) as f64,
                    Scalar::U16 => u16::from_le_bytes([b[0], b[1]]) as f64,
                    Scalar::I32 => i32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
                    Scalar::U32 => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
                    Scalar::F32 => f32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
                    Scalar::I64 => i64::from_le_bytes(b) as f64,
                    Scalar::U64 => u64::from_le_bytes(b) as f64,
                    Scalar::F64 => f64::from_le_bytes(b),
                }
            })
            .collect()
    }
}

/// What the `<VTKFile>` element says about binary data.
pub(super) struct FileInfo<'a> {
    pub(super) path: &'a Path,
    pub(super) big: bool,
    pub(super) header: Scalar,
    pub(super) zlib: bool,
    /// Appended data: raw bytes (after the `_`) and whether base64.
    pub(super) appended: Option<(&'a [u8], bool)>,
}

fn b64(s: &[u8]) -> Result<Vec<u8>, base64::DecodeError> {
    base64::engine::general_purpose::STANDARD.decode(s)
}

fn b64_len(bytes: usize) -> usize {
    bytes.div_ceil(3) * 4
}

impl FileInfo<'_> {
    fn header_value(&self, b: &[u8]) -> u64 {
        let v = self.header.decode(b, self.big);
        v.first().copied().unwrap_or(0.0) as u64
    }

    /// The raw value bytes of a binary block that starts with its header:
    /// `data` is the decoded bytes (binary inline after base64, or the
    /// appended raw bytes from the array's offset on).
    pub(super) fn unpack(&self, data: &[u8], place: &str) -> Result<(Vec<u8>, usize), ReadError> {
        let hs = self.header.size();
        let short = |what: &str, need: usize, have: usize| {
            malformed(
                self.path,
                place,
                format!("truncated binary block: {what} needs {need} bytes, {have} there"),
            )
        };
        if !self.zlib {
            let head = data
                .get(..hs)
                .ok_or_else(|| short("the byte-count header", hs, data.len()))?;
            let count = self.header_value(head) as usize;
            let body = data
                .get(hs..hs.saturating_add(count))
                .ok_or_else(|| short("the data", count, data.len().saturating_sub(hs)))?;
            return Ok((body.to_vec(), hs + count));
        }
        let head = data
            .get(..hs * 3)
            .ok_or_else(|| short("the compression header", hs * 3, data.len()))?;
        let nb = self.header_value(&head[..hs]) as usize;
        let bs = self.header_value(&head[hs..2 * hs]) as usize;
        let last = self.header_value(&head[2 * hs..3 * hs]) as usize;
        let hlen = hs.saturating_mul(nb.saturating_add(3));
        let sizes = data
            .get(hs * 3..hlen)
            .ok_or_else(|| short("the compressed block sizes", hlen, data.len()))?;
        let mut out = Vec::new();
        let mut at = hlen;
        for k in 0..nb {
            let cs = self.header_value(&sizes[k * hs..(k + 1) * hs]) as usize;
            let block = data
                .get(at..at.saturating_add(cs))
                .ok_or_else(|| short("a compressed block", cs, data.len().saturating_sub(at)))?;
            let want = if k + 1 == nb && last > 0 { last } else { bs };
            let mut dec = Vec::with_capacity(want.min(1 << 26));
            flate2::read::ZlibDecoder::new(block)
                .take(want as u64 + 1)
                .read_to_end(&mut dec)
                .map_err(|e| malformed(self.path, place, format!("zlib block {k}: {e}")))?;
            if dec.len() != want {
                return Err(malformed(
                    self.path,
                    place,
                    format!(
                        "zlib block {k} holds {} bytes, the header says {want}",
                        dec.len()
                    ),
                ));
            }
            out.extend_from_slice(&dec);
            at += cs;
        }
        Ok((out, at))
    }

    /// Decode a base64 block: header and data encoded together, or
    /// separately (as VTK does).
    pub(super) fn unpack_b64(&self, text: &[u8], place: &str) -> Result<Vec<u8>, ReadError> {
        let text: Vec<u8> = text
            .iter()
            .copied()
            .filter(|b| !b.is_ascii_whitespace())
            .collect();
        if let Ok(all) = b64(&text) {
            if let Ok((v, used)) = self.unpack(&all, place) {
                if used == all.len() || !self.zlib {
                    return Ok(v);
                }
            }
        }
        // separately: the header first
        let hs = self.header.size();
        let first = b64_len(hs * if self.zlib { 3 } else { 1 });
        let h1 = text.get(..first).ok_or_else(|| {
            malformed(
                self.path,
                place,
                "truncated binary block: no complete header",
            )
        })?;
        let h1 = b64(h1).map_err(|e| malformed(self.path, place, format!("base64: {e}")))?;
        let hlen = if self.zlib {
            let nb = self.header_value(h1.get(..hs).unwrap_or(&[])) as usize;
            b64_len(hs.saturating_mul(nb.saturating_add(3)))
        } else {
            first
        };
        let head = text.get(..hlen).ok_or_else(|| {
            malformed(self.path, place, "truncated binary block: header cut short")
        })?;
        let mut bytes =
            b64(head).map_err(|e| malformed(self.path, place, format!("base64 header: {e}")))?;
        let rest = b64(&text[hlen..])
            .map_err(|e| malformed(self.path, place, format!("base64 data: {e}")))?;
        bytes.extend_from_slice(&rest);
        self.unpack(&bytes, place).map(|(v, _)| v)
    }
}

impl FileInfo<'_> {
    /// An appended base64 block: the header and the data encoded
    /// separately, the block as long as its header says (the next array's
    /// block follows without a separator).
    pub(super) fn appended_b64(&self, from: &[u8], place: &str) -> Result<Vec<u8>, ReadError> {
        let hs = self.header.size();
        let cut = || {
            malformed(
                self.path,
                place,
                "truncated binary block: appended base64 cut short",
            )
        };
        let dec =
            |s: &[u8]| b64(s).map_err(|e| malformed(self.path, place, format!("base64: {e}")));
        let first = b64_len(hs * if self.zlib { 3 } else { 1 });
        let h1 = dec(from.get(..first).ok_or_else(cut)?)?;
        let (hchars, total) = if self.zlib {
            let nb = self.header_value(h1.get(..hs).unwrap_or(&[])) as usize;
            let hchars = b64_len(hs.saturating_mul(nb.saturating_add(3)));
            let h = dec(from.get(..hchars).ok_or_else(cut)?)?;
            let total: usize = (0..nb)
                .map(|k| {
                    h.get((3 + k) * hs..(4 + k) * hs)
                        .map_or(0, |b| self.header_value(b) as usize)
                })
                .fold(0usize, |a, b| a.saturating_add(b));
            (hchars, total)
        } else {
            (first, self.header_value(&h1) as usize)
        };
        let mut bytes = dec(from.get(..hchars).ok_or_else(cut)?)?;
        let end = hchars.saturating_add(b64_len(total));
        bytes.extend(dec(from.get(hchars..end).ok_or_else(cut)?)?);
        self.unpack(&bytes, place).map(|(v, _)| v)
    }
}

/// Split off `<AppendedData>` raw bytes (not XML) from the document.
pub(super) fn split_appended(bytes: &[u8]) -> (Vec<u8>, Option<(usize, usize, bool)>) {
    let tag = b"<AppendedData";
    let Some(start) = bytes.windows(tag.len()).position(|w| w == tag) else {
        return (bytes.to_vec(), None);
    };
    let Some(gt) = bytes[start..]
        .iter()
        .position(|&b| b == b'>')
        .map(|i| start + i)
    else {
        return (bytes.to_vec(), None);
    };
    let open = String::from_utf8_lossy(&bytes[start..gt]).into_owned();
    let base64 = open.contains("encoding=\"base64\"") || open.contains("encoding='base64'");
    let Some(us) = bytes[gt..].iter().position(|&b| b == b'_').map(|i| gt + i) else {
        return (bytes.to_vec(), None);
    };
    let close = b"</AppendedData>";
    let end = bytes
        .windows(close.len())
        .rposition(|w| w == close)
        .filter(|&e| e > us)
        .unwrap_or(bytes.len());
    let mut doc = bytes[..=gt].to_vec();
    doc.extend_from_slice(b"</AppendedData></VTKFile>");
    (doc, Some((us + 1, end, base64)))
}
