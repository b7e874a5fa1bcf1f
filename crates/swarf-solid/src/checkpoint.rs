//! Checkpoints: the complete state of a run as one binary file, written atomically
//! (write, fsync, rename) and read back so that a resumed run continues bit for bit.
//!
//! The format is a magic word, a version, and then values in a fixed order, each array
//! preceded by its length; every number is stored as its little-endian bits. The last
//! eight bytes are a checksum (FNV-1a, [`fingerprint`]) of everything before them: a file
//! with any one byte changed, torn or truncated is refused before a value is read.

use nalgebra::Vector2;
use swarf_material::Deviator;

/// The first bytes of a checkpoint file.
pub const MAGIC: &[u8; 8] = b"SWARFCK\0";
/// The format version written and accepted. It changes with the layout and with the
/// scheme whose state it holds (12: the strain rate with weights m_j/ρ_i and the Kirchhoff
/// stress rate; 13: where the last conduction evaluation used FMFS), so that a run is
/// never continued by equations other than its own.
pub const VERSION: u64 = 13;

/// A checkpoint that cannot be used.
#[derive(Debug, thiserror::Error)]
#[error("{file}: not a usable checkpoint: {reason}")]
pub struct CheckpointError {
    /// The file.
    pub file: String,
    /// What is wrong with it.
    pub reason: String,
}

/// Builds a checkpoint in memory.
#[derive(Default)]
pub struct Writer(Vec<u8>);

impl Writer {
    /// A buffer that starts with the magic word and version.
    pub fn new() -> Self {
        let mut w = Self(MAGIC.to_vec());
        w.u64(VERSION);
        w
    }
    /// The finished checkpoint: the bytes so far and their checksum.
    pub fn into_bytes(mut self) -> Vec<u8> {
        let sum = fingerprint(&self.0);
        self.u64(sum);
        self.0
    }
    /// One integer.
    pub fn u64(&mut self, v: u64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    /// One number.
    pub fn f64(&mut self, v: f64) {
        self.u64(v.to_bits());
    }
    /// A string.
    pub fn str(&mut self, s: &str) {
        self.u64(s.len() as u64);
        self.0.extend_from_slice(s.as_bytes());
    }
    /// A slice of per-particle values, preceded by its length.
    pub fn slice<T: Stored>(&mut self, v: &[T]) {
        self.u64(v.len() as u64);
        v.iter().for_each(|x| x.put(self));
    }
}

/// A per-particle value a checkpoint stores as its bits.
pub trait Stored: Sized {
    /// Appends the value.
    fn put(&self, w: &mut Writer);
    /// Reads the value back.
    fn get(r: &mut Reader) -> Result<Self, CheckpointError>;
}

impl Stored for f64 {
    fn put(&self, w: &mut Writer) {
        w.f64(*self);
    }
    fn get(r: &mut Reader) -> Result<Self, CheckpointError> {
        r.f64()
    }
}

impl Stored for Vector2<f64> {
    fn put(&self, w: &mut Writer) {
        w.f64(self.x);
        w.f64(self.y);
    }
    fn get(r: &mut Reader) -> Result<Self, CheckpointError> {
        Ok(Vector2::new(r.f64()?, r.f64()?))
    }
}

impl Stored for Deviator {
    fn put(&self, w: &mut Writer) {
        [self.xx, self.yy, self.zz, self.xy].into_iter().for_each(|x| w.f64(x));
    }
    fn get(r: &mut Reader) -> Result<Self, CheckpointError> {
        Ok(Deviator { xx: r.f64()?, yy: r.f64()?, zz: r.f64()?, xy: r.f64()? })
    }
}

impl Stored for u64 {
    fn put(&self, w: &mut Writer) {
        w.u64(*self);
    }
    fn get(r: &mut Reader) -> Result<Self, CheckpointError> {
        r.u64()
    }
}

impl Stored for u32 {
    fn put(&self, w: &mut Writer) {
        w.u64(u64::from(*self));
    }
    fn get(r: &mut Reader) -> Result<Self, CheckpointError> {
        let v = r.u64()?;
        u32::try_from(v).map_err(|_| r.error(&format!("{v} is not a 32-bit value")))
    }
}

impl Stored for i32 {
    fn put(&self, w: &mut Writer) {
        // Two's complement in the low 32 bits.
        w.u64(u64::from(*self as u32));
    }
    fn get(r: &mut Reader) -> Result<Self, CheckpointError> {
        let v = r.u64()?;
        u32::try_from(v).map(|u| u as i32).map_err(|_| r.error(&format!("{v} is not a 32-bit value")))
    }
}

impl Stored for u16 {
    fn put(&self, w: &mut Writer) {
        w.u64(u64::from(*self));
    }
    fn get(r: &mut Reader) -> Result<Self, CheckpointError> {
        let v = r.u64()?;
        u16::try_from(v).map_err(|_| r.error(&format!("{v} is not a 16-bit value")))
    }
}

impl Stored for u8 {
    fn put(&self, w: &mut Writer) {
        w.u64(u64::from(*self));
    }
    fn get(r: &mut Reader) -> Result<Self, CheckpointError> {
        let v = r.u64()?;
        u8::try_from(v).map_err(|_| r.error(&format!("{v} is not an 8-bit value")))
    }
}

impl Stored for bool {
    fn put(&self, w: &mut Writer) {
        w.u64(u64::from(*self));
    }
    fn get(r: &mut Reader) -> Result<Self, CheckpointError> {
        match r.u64()? {
            0 => Ok(false),
            1 => Ok(true),
            v => Err(r.error(&format!("{v} is not a flag"))),
        }
    }
}

impl<T: Stored, const N: usize> Stored for [T; N] {
    fn put(&self, w: &mut Writer) {
        self.iter().for_each(|x| x.put(w));
    }
    fn get(r: &mut Reader) -> Result<Self, CheckpointError> {
        let mut out = Vec::with_capacity(N);
        for _ in 0..N {
            out.push(T::get(r)?);
        }
        out.try_into().map_err(|_| r.error("array of the wrong length"))
    }
}

/// A field of a driver's or solver's state between steps, stored whole.
pub trait Field {
    /// Appends the field.
    fn save(&self, w: &mut Writer);
    /// Reads the field back in place; a vector keeps its length, which the case implies.
    /// `what` names it in errors.
    fn load(&mut self, r: &mut Reader, what: &str) -> Result<(), CheckpointError>;
}

impl<T: Stored> Field for T {
    fn save(&self, w: &mut Writer) {
        self.put(w);
    }
    fn load(&mut self, r: &mut Reader, _what: &str) -> Result<(), CheckpointError> {
        *self = T::get(r)?;
        Ok(())
    }
}

impl<T: Stored> Field for Vec<T> {
    fn save(&self, w: &mut Writer) {
        w.slice(self);
    }
    fn load(&mut self, r: &mut Reader, what: &str) -> Result<(), CheckpointError> {
        r.slice_into(self, what)
    }
}

/// Declares a struct whose every field a checkpoint stores, in declaration order, through
/// [`Field`]: `save_fields` and `load_fields` are generated from the declaration, so that
/// no field can be left out of the checkpoint.
#[macro_export]
macro_rules! checkpointed_struct {
    (
        $(#[$meta:meta])*
        $vis:vis struct $name:ident {
            $( $(#[$doc:meta])* $fvis:vis $field:ident : $ty:ty ),* $(,)?
        }
    ) => {
        $(#[$meta])*
        $vis struct $name {
            $( $(#[$doc])* $fvis $field: $ty, )*
        }

        impl $name {
            /// Appends every field, in declaration order.
            #[allow(dead_code)]
            $vis fn save_fields(&self, w: &mut $crate::checkpoint::Writer) {
                $( $crate::checkpoint::Field::save(&self.$field, w); )*
            }
            /// Reads every field back, in declaration order.
            #[allow(dead_code)]
            $vis fn load_fields(
                &mut self,
                r: &mut $crate::checkpoint::Reader,
            ) -> Result<(), $crate::checkpoint::CheckpointError> {
                $( $crate::checkpoint::Field::load(&mut self.$field, r, stringify!($field))?; )*
                Ok(())
            }
        }
    };
}

/// Reads a checkpoint back, in the order it was written.
pub struct Reader<'a> {
    buf: &'a [u8],
    pos: usize,
    file: String,
}

impl<'a> Reader<'a> {
    /// Checks the magic word, the checksum and the version of `buf`, read from `file`.
    pub fn new(file: &str, buf: &'a [u8]) -> Result<Self, CheckpointError> {
        let mut r = Self { buf, pos: 0, file: file.into() };
        if buf.len() < 16 || &buf[..8] != MAGIC {
            return Err(r.error("it does not start with the swarf checkpoint magic"));
        }
        if buf.len() < 24 {
            return Err(r.error("it ends early (truncated)"));
        }
        let (body, sum) = buf.split_at(buf.len() - 8);
        if fingerprint(body) != u64::from_le_bytes(sum.try_into().expect("8 bytes")) {
            return Err(r.error("its checksum does not match its content (damaged, torn or truncated)"));
        }
        r.buf = body;
        r.pos = 8;
        let v = r.u64()?;
        if v != VERSION {
            return Err(r.error(&format!("format version {v}, this swarf reads {VERSION}")));
        }
        Ok(r)
    }
    /// An error about this file.
    pub fn error(&self, reason: &str) -> CheckpointError {
        CheckpointError { file: self.file.clone(), reason: reason.into() }
    }
    fn take(&mut self, n: usize) -> Result<&'a [u8], CheckpointError> {
        let end = self.pos.checked_add(n).filter(|&e| e <= self.buf.len());
        let end = end.ok_or_else(|| self.error("it ends early (truncated)"))?;
        let s = &self.buf[self.pos..end];
        self.pos = end;
        Ok(s)
    }
    /// One integer.
    pub fn u64(&mut self) -> Result<u64, CheckpointError> {
        Ok(u64::from_le_bytes(self.take(8)?.try_into().expect("8 bytes")))
    }
    /// One number.
    pub fn f64(&mut self) -> Result<f64, CheckpointError> {
        Ok(f64::from_bits(self.u64()?))
    }
    /// A string.
    pub fn str(&mut self) -> Result<String, CheckpointError> {
        let n = self.u64()? as usize;
        String::from_utf8(self.take(n)?.to_vec()).map_err(|_| self.error("a string is not UTF-8"))
    }
    /// The length of the next slice, checked against `expected`.
    fn len(&mut self, expected: Option<usize>, what: &str) -> Result<usize, CheckpointError> {
        let n = self.u64()? as usize;
        match expected {
            Some(e) if e != n => Err(self.error(&format!("{what}: {n} entries where this case has {e}"))),
            _ if n > self.buf.len() => Err(self.error(&format!("{what}: impossible length {n}"))),
            _ => Ok(n),
        }
    }
    /// Values into `out`, which has the length the case implies; `what` names them in
    /// errors.
    pub fn slice_into<T: Stored>(&mut self, out: &mut [T], what: &str) -> Result<(), CheckpointError> {
        self.len(Some(out.len()), what)?;
        for v in out.iter_mut() {
            *v = T::get(self)?;
        }
        Ok(())
    }
    /// Fails unless everything was read.
    pub fn finish(&self) -> Result<(), CheckpointError> {
        if self.pos == self.buf.len() { Ok(()) } else { Err(self.error("trailing bytes after the state")) }
    }
}

/// FNV-1a of `bytes`: ties a checkpoint to the case it was made for.
pub fn fingerprint(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325_u64, |h, &b| (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_truncation() {
        let mut w = Writer::new();
        w.f64(-0.0);
        w.slice(&[1.5, f64::MIN_POSITIVE]);
        w.slice(&[Vector2::new(1.0, -2.0)]);
        w.str("ok");
        let bytes = w.into_bytes();
        let mut r = Reader::new("c", &bytes).unwrap();
        assert_eq!(r.f64().unwrap().to_bits(), (-0.0f64).to_bits());
        let mut a = [0.0; 2];
        r.slice_into(&mut a, "a").unwrap();
        assert_eq!(a, [1.5, f64::MIN_POSITIVE]);
        let mut v = [Vector2::zeros()];
        r.slice_into(&mut v, "v").unwrap();
        assert_eq!(v[0], Vector2::new(1.0, -2.0));
        assert_eq!(r.str().unwrap(), "ok");
        r.finish().unwrap();
        for cut in [0, 7, 16, bytes.len() - 1] {
            let res = Reader::new("c", &bytes[..cut]).and_then(|mut r| {
                r.f64()?;
                r.slice_into(&mut [0.0; 2], "a")?;
                Ok(())
            });
            if cut < bytes.len() - 20 {
                assert!(res.is_err(), "cut at {cut}");
            }
        }
        let mut r = Reader::new("c", &bytes).unwrap();
        r.f64().unwrap();
        let mut wrong = [0.0; 3];
        assert!(r.slice_into(&mut wrong, "a").unwrap_err().to_string().contains("2 entries"));
    }

    #[test]
    fn any_changed_byte_is_refused() {
        let mut w = Writer::new();
        w.slice(&[1.5, -2.25, 1e300]);
        w.str("state");
        let bytes = w.into_bytes();
        assert!(Reader::new("c", &bytes).is_ok());
        for k in 0..bytes.len() {
            for flip in [0x01u8, 0x80, 0xff] {
                let mut b = bytes.clone();
                b[k] ^= flip;
                let err = Reader::new("c", &b).err().unwrap_or_else(|| panic!("byte {k} ^ {flip:#x} accepted"));
                assert!(err.to_string().starts_with("c: not a usable checkpoint"), "{err}");
            }
        }
        for cut in 0..bytes.len() {
            assert!(Reader::new("c", &bytes[..cut]).is_err(), "cut at {cut} accepted");
        }
    }
}
