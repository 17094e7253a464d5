//! A little-endian binary writer and reader for checkpoints: integers, `f64` and `f32` by their bits
//! (so a restored value is the same to the last bit), strings and arrays with a length prefix.

/// Why a checkpoint's bytes could not be read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct DecodeError(pub String);

/// Appends values to a byte buffer.
#[derive(Debug, Default)]
pub struct Encoder {
    pub bytes: Vec<u8>,
}

impl Encoder {
    pub fn u8(&mut self, v: u8) {
        self.bytes.push(v);
    }
    pub fn u32(&mut self, v: u32) {
        self.bytes.extend_from_slice(&v.to_le_bytes());
    }
    pub fn u64(&mut self, v: u64) {
        self.bytes.extend_from_slice(&v.to_le_bytes());
    }
    pub fn usize(&mut self, v: usize) {
        self.u64(v as u64);
    }
    pub fn i32(&mut self, v: i32) {
        self.bytes.extend_from_slice(&v.to_le_bytes());
    }
    pub fn f64(&mut self, v: f64) {
        self.u64(v.to_bits());
    }
    pub fn str(&mut self, s: &str) {
        self.usize(s.len());
        self.bytes.extend_from_slice(s.as_bytes());
    }
    pub fn f64s(&mut self, v: &[f64]) {
        self.usize(v.len());
        for &x in v {
            self.f64(x);
        }
    }
    pub fn f32s(&mut self, v: &[f32]) {
        self.usize(v.len());
        for &x in v {
            self.u32(x.to_bits());
        }
    }
    pub fn u32s(&mut self, v: &[u32]) {
        self.usize(v.len());
        for &x in v {
            self.u32(x);
        }
    }
    pub fn usizes(&mut self, v: &[usize]) {
        self.usize(v.len());
        for &x in v {
            self.usize(x);
        }
    }
    pub fn i32s(&mut self, v: &[i32]) {
        self.usize(v.len());
        for &x in v {
            self.i32(x);
        }
    }
    pub fn bytes_of(&mut self, v: &[u8]) {
        self.usize(v.len());
        self.bytes.extend_from_slice(v);
    }
    /// Vectors of D components, flattened.
    pub fn vectors<const D: usize>(&mut self, v: &[[f64; D]]) {
        self.usize(v.len());
        for x in v {
            for &c in x {
                self.f64(c);
            }
        }
    }
}

/// Reads values back in the order they were written.
#[derive(Debug)]
pub struct Decoder<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Decoder<'a> {
    pub fn new(bytes: &'a [u8]) -> Self {
        Self { bytes, at: 0 }
    }

    fn take(&mut self, n: usize) -> Result<&'a [u8], DecodeError> {
        let end = self
            .at
            .checked_add(n)
            .filter(|&e| e <= self.bytes.len())
            .ok_or_else(|| {
                DecodeError(format!(
                    "truncated: {n} bytes wanted at offset {} of {}",
                    self.at,
                    self.bytes.len()
                ))
            })?;
        let s = &self.bytes[self.at..end];
        self.at = end;
        Ok(s)
    }

    /// A length prefix, checked against what is left (`size` bytes per element).
    fn len(&mut self, size: usize) -> Result<usize, DecodeError> {
        let n = self.usize()?;
        if n.saturating_mul(size) > self.bytes.len() - self.at {
            return Err(DecodeError(format!(
                "length {n} at offset {} exceeds the data",
                self.at
            )));
        }
        Ok(n)
    }

    pub fn done(&self) -> bool {
        self.at == self.bytes.len()
    }
    pub fn u8(&mut self) -> Result<u8, DecodeError> {
        Ok(self.take(1)?[0])
    }
    pub fn u32(&mut self) -> Result<u32, DecodeError> {
        Ok(u32::from_le_bytes(
            self.take(4)?.try_into().expect("4 bytes"),
        ))
    }
    pub fn u64(&mut self) -> Result<u64, DecodeError> {
        Ok(u64::from_le_bytes(
            self.take(8)?.try_into().expect("8 bytes"),
        ))
    }
    pub fn usize(&mut self) -> Result<usize, DecodeError> {
        usize::try_from(self.u64()?).map_err(|e| DecodeError(e.to_string()))
    }
    pub fn i32(&mut self) -> Result<i32, DecodeError> {
        Ok(i32::from_le_bytes(
            self.take(4)?.try_into().expect("4 bytes"),
        ))
    }
    pub fn f64(&mut self) -> Result<f64, DecodeError> {
        Ok(f64::from_bits(self.u64()?))
    }
    pub fn str(&mut self) -> Result<String, DecodeError> {
        let n = self.len(1)?;
        String::from_utf8(self.take(n)?.to_vec()).map_err(|e| DecodeError(e.to_string()))
    }
    pub fn f64s(&mut self) -> Result<Vec<f64>, DecodeError> {
        let n = self.len(8)?;
        (0..n).map(|_| self.f64()).collect()
    }
    pub fn f32s(&mut self) -> Result<Vec<f32>, DecodeError> {
        let n = self.len(4)?;
        (0..n).map(|_| Ok(f32::from_bits(self.u32()?))).collect()
    }
    pub fn u32s(&mut self) -> Result<Vec<u32>, DecodeError> {
        let n = self.len(4)?;
        (0..n).map(|_| self.u32()).collect()
    }
    pub fn usizes(&mut self) -> Result<Vec<usize>, DecodeError> {
        let n = self.len(8)?;
        (0..n).map(|_| self.usize()).collect()
    }
    pub fn i32s(&mut self) -> Result<Vec<i32>, DecodeError> {
        let n = self.len(4)?;
        (0..n).map(|_| self.i32()).collect()
    }
    pub fn bytes_of(&mut self) -> Result<Vec<u8>, DecodeError> {
        let n = self.len(1)?;
        Ok(self.take(n)?.to_vec())
    }
    pub fn vectors<const D: usize>(&mut self) -> Result<Vec<[f64; D]>, DecodeError> {
        let n = self.len(8 * D)?;
        (0..n)
            .map(|_| {
                let mut v = [0.0; D];
                for c in v.iter_mut() {
                    *c = self.f64()?;
                }
                Ok(v)
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_come_back_bit_for_bit() {
        let mut e = Encoder::default();
        e.u8(7);
        e.f64(-0.0);
        e.f64(f64::NAN);
        e.str("still-water");
        e.vectors(&[[1.0, f64::MIN_POSITIVE], [3.0, 1e300]]);
        e.u32s(&[1, u32::MAX]);
        let mut d = Decoder::new(&e.bytes);
        assert_eq!(d.u8().unwrap(), 7);
        assert_eq!(d.f64().unwrap().to_bits(), (-0.0f64).to_bits());
        assert!(d.f64().unwrap().is_nan());
        assert_eq!(d.str().unwrap(), "still-water");
        assert_eq!(
            d.vectors::<2>().unwrap(),
            vec![[1.0, f64::MIN_POSITIVE], [3.0, 1e300]]
        );
        assert_eq!(d.u32s().unwrap(), vec![1, u32::MAX]);
        assert!(d.done());
        // truncated data is an error, not a panic
        let mut d = Decoder::new(&e.bytes[..5]);
        d.u8().unwrap();
        assert!(d.f64().is_err());
        // a huge length prefix is refused before allocating
        let mut e = Encoder::default();
        e.u64(u64::MAX / 2);
        assert!(Decoder::new(&e.bytes).f64s().is_err());
    }
}
