//! The types of `lcm/foresight.lcm` (package `foresight_lcm`), as lcm-gen's generated
//! code encodes them.
//!
//! The `.lcm` file is their one home: `build.rs` parses it and generates the structs,
//! their fingerprints and their encoders and decoders (the way prost makes the `.proto`
//! file the home of the protobuf types; why a generator of its own: `build.rs`). This module holds
//! what is not per type: the errors, the big-endian primitives and the message framing.
//!
//! The mapping: struct `foo_bar_t` is the Rust struct `FooBar` (`placement_t` is
//! [`Placement`]), member by member in the file's order:
//! - `int8_t`, `int16_t`, `int32_t`, `int64_t`, `byte`, `float`, `double`, `string` and
//!   `boolean` are `i8`, `i16`, `i32`, `i64`, `u8`, `f32`, `f64`, `String` and `bool`; a
//!   member of a struct type is that struct, by value.
//! - `T x[N]` is `[T; N]`; `T x[n]` is `Vec<T>`, and its size member `n` is no field: the
//!   encoder writes the `Vec`'s length in its place. Dimensions nest, outermost first.
//! - `boolean has_p` right before a member `p` (or `p_…`) without dimensions is no field:
//!   that member is an `Option` (`None` is the flag false and a zero value).
//! - `const` members are associated constants.
//!
//! On the wire (lcm-gen's encoding): the type's fingerprint (8 bytes), then each member
//! big-endian; a string as its length plus one (`int32_t`), its bytes and a NUL; a boolean
//! as one byte; an array as its elements; a nested struct as its members, without a
//! fingerprint of its own. The fingerprint is lcm-gen's hash of the member names, types
//! and dimensions, nested types included (`src/types/schema.rs`, computed by `build.rs`).
//! `tests/lcm_gen.rs` checks every type against lcm-gen's Python code.

/// Why a payload is not the expected message.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DecodeError {
    #[error("{ty}: fingerprint {found:#018x} is not {expected:#018x} (another type, or another version of it)")]
    Fingerprint { ty: &'static str, expected: u64, found: u64 },
    #[error("{ty}: truncated at byte {at}")]
    Truncated { ty: &'static str, at: usize },
    #[error("{ty}: field `{field}`: {reason}")]
    Field { ty: &'static str, field: &'static str, reason: String },
    #[error("{ty}: {extra} bytes after the message")]
    Trailing { ty: &'static str, extra: usize },
}

/// A message of `lcm/foresight.lcm`.
pub trait LcmMessage: Sized {
    /// The LCM type's name (`placement_t`).
    const NAME: &'static str;
    /// The fingerprint that leads every encoded message of this type, as lcm-gen computes it.
    const FINGERPRINT: u64;
    /// Fingerprint, then the fields (what lcm-gen's `encode()` writes).
    fn encode(&self) -> Vec<u8>;
    /// Checks the fingerprint, decodes, and refuses trailing bytes.
    fn decode(bytes: &[u8]) -> Result<Self, DecodeError>;
}

/// Big-endian writer.
pub(crate) struct Writer(Vec<u8>);

/// Big-endian reader over one payload of the message type `ty`.
pub(crate) struct Reader<'a> {
    ty: &'static str,
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], DecodeError> {
        let end = self.at.checked_add(n).filter(|&e| e <= self.bytes.len());
        let end = end.ok_or(DecodeError::Truncated { ty: self.ty, at: self.bytes.len() })?;
        let out = &self.bytes[self.at..end];
        self.at = end;
        Ok(out)
    }

    fn array<const N: usize>(&mut self) -> Result<[u8; N], DecodeError> {
        Ok(self.take(N)?.try_into().expect("N bytes"))
    }

    /// The length of a variable-length array, from its size member `field` (refused
    /// when negative, rather than read as a huge count).
    fn count<T: Wire + Into<i64>>(&mut self, field: &'static str) -> Result<usize, DecodeError> {
        let n: i64 = T::get(self, field)?.into();
        usize::try_from(n).map_err(|_| DecodeError::Field { ty: self.ty, field, reason: format!("negative count {n}") })
    }
}

/// The encoding of one member's value (a nested struct's has no fingerprint).
pub(crate) trait Wire: Sized {
    fn put(&self, w: &mut Writer);
    /// `field` names the member in errors.
    fn get(r: &mut Reader<'_>, field: &'static str) -> Result<Self, DecodeError>;
}

macro_rules! numbers {
    ($($t:ty),*) => {$(
        impl Wire for $t {
            fn put(&self, w: &mut Writer) {
                w.0.extend_from_slice(&self.to_be_bytes());
            }
            fn get(r: &mut Reader<'_>, _field: &'static str) -> Result<Self, DecodeError> {
                Ok(<$t>::from_be_bytes(r.array()?))
            }
        }
    )*};
}
numbers!(i8, i16, i32, i64, u8, f32, f64);

impl Wire for bool {
    fn put(&self, w: &mut Writer) {
        w.0.push(u8::from(*self));
    }
    fn get(r: &mut Reader<'_>, _field: &'static str) -> Result<Self, DecodeError> {
        Ok(r.take(1)?[0] != 0)
    }
}

impl Wire for String {
    fn put(&self, w: &mut Writer) {
        (self.len() as i32 + 1).put(w);
        w.0.extend_from_slice(self.as_bytes());
        w.0.push(0);
    }
    fn get(r: &mut Reader<'_>, field: &'static str) -> Result<Self, DecodeError> {
        let len = i32::get(r, field)?;
        let ty = r.ty;
        let bad = |reason: String| DecodeError::Field { ty, field, reason };
        if len < 1 {
            return Err(bad(format!("string length {len} (at least 1: the terminating NUL)")));
        }
        let bytes = r.take(len as usize)?;
        let (text, nul) = bytes.split_at(bytes.len() - 1);
        if nul != [0] {
            return Err(bad("string without its terminating NUL".into()));
        }
        String::from_utf8(text.to_vec()).map_err(|e| bad(format!("not UTF-8: {e}")))
    }
}

impl<T: Wire, const N: usize> Wire for [T; N] {
    fn put(&self, w: &mut Writer) {
        for v in self {
            v.put(w);
        }
    }
    fn get(r: &mut Reader<'_>, field: &'static str) -> Result<Self, DecodeError> {
        let items = (0..N).map(|_| T::get(r, field)).collect::<Result<Vec<T>, _>>()?;
        Ok(items.try_into().unwrap_or_else(|_| unreachable!("N items")))
    }
}

/// A `has_…` flag and the member after it.
impl<T: Wire + Default> Wire for Option<T> {
    fn put(&self, w: &mut Writer) {
        self.is_some().put(w);
        match self {
            Some(v) => v.put(w),
            None => T::default().put(w),
        }
    }
    fn get(r: &mut Reader<'_>, field: &'static str) -> Result<Self, DecodeError> {
        let present = bool::get(r, field)?;
        let value = T::get(r, field)?;
        Ok(present.then_some(value))
    }
}

/// [`LcmMessage::encode`] of every generated type.
fn encode_message<M: LcmMessage + Wire>(m: &M) -> Vec<u8> {
    let mut w = Writer(Vec::with_capacity(64));
    w.0.extend_from_slice(&M::FINGERPRINT.to_be_bytes());
    m.put(&mut w);
    w.0
}

/// [`LcmMessage::decode`] of every generated type.
fn decode_message<M: LcmMessage + Wire>(bytes: &[u8]) -> Result<M, DecodeError> {
    let ty = M::NAME;
    let mut r = Reader { ty, bytes, at: 0 };
    let found = u64::from_be_bytes(r.array()?);
    if found != M::FINGERPRINT {
        return Err(DecodeError::Fingerprint { ty, expected: M::FINGERPRINT, found });
    }
    let out = M::get(&mut r, ty)?;
    match bytes.len() - r.at {
        0 => Ok(out),
        extra => Err(DecodeError::Trailing { ty, extra }),
    }
}

include!(concat!(env!("OUT_DIR"), "/lcm_types.rs"));

/// The parser and fingerprint of `build.rs`, for the tests (which use only part of it).
#[cfg(test)]
#[allow(dead_code)]
mod schema;
#[cfg(test)]
mod tests;
