//! The one JSON document on stdout, refused (exit 2, the path of the key) if a number in it is not
//! finite: serde_json would print it as `null`, which a script reads as "no value".
//!
//! Why a serializer that writes nothing, and not a check where the numbers are made: serde_json
//! cannot be asked (its `serialize_f64` sends NaN and ±∞ to the formatter's `write_null`, the call
//! `None` makes, so no `Formatter` tells them apart; `to_value` gives `Null` for both). The core
//! already refuses the non-finite values it can produce (`Error::NotFinite` from the HOSIDF, ψ and
//! the closed-loop prediction; its fuzz test holds every `Ok` finite), but the output also holds
//! numbers the commands derive (Hz, degrees) from a dozen response types, and a check missed in
//! one of them would print `null` silently. One walk at the one writer covers every command by
//! construction. The walker keeps no state: the path is put together as the error unwinds.

use std::fmt;
use std::io::{BufWriter, Write};

use serde::ser::{self, Serialize};

use crate::fail::Fail;

/// Serialise `value` to stdout, newline-terminated, if every number in it is finite.
pub fn write_json<T: Serialize + ?Sized>(value: &T) -> Result<(), Fail> {
    if let Some((path, x)) = first_non_finite(value) {
        return Err(Fail::input(format!(
            "the result is not finite: {path} = {x} (an input drove the computation out of range)"
        )));
    }
    let stdout = std::io::stdout();
    let mut out = BufWriter::with_capacity(1 << 16, stdout.lock());
    let internal = |e: &dyn fmt::Display| Fail::Internal(format!("writing the output: {e}"));
    serde_json::to_writer(&mut out, value).map_err(|e| internal(&e))?;
    out.write_all(b"\n").map_err(|e| internal(&e))?;
    out.flush().map_err(|e| internal(&e))
}

/// The path (`harmonics[1].re[17]`) and value of the first number that is NaN or infinite.
pub fn first_non_finite<T: Serialize + ?Sized>(value: &T) -> Option<(String, f64)> {
    let (x, steps) = value.serialize(Walk).err()?.0?;
    let path: String = steps.iter().rev().map(String::as_str).collect();
    Some((path.trim_start_matches('.').to_string(), x))
}

/// Why the walk stopped: a non-finite number and its path (`.key` and `[index]` steps, innermost
/// first), or `None` for an error of a `Serialize` impl.
#[derive(Debug)]
struct Stop(Option<(f64, Vec<String>)>);

impl fmt::Display for Stop {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{:?}", self.0)
    }
}
impl std::error::Error for Stop {}
impl ser::Error for Stop {
    fn custom<T: fmt::Display>(_: T) -> Self {
        Stop(None)
    }
}

/// Follows the structure and writes nothing.
struct Walk;

/// A sequence, map or struct in progress: the next index, the map key just seen, and the enum
/// variant it is (a step of the path too).
#[derive(Default)]
struct Inner {
    index: usize,
    key: String,
    variant: Option<&'static str>,
}

impl Inner {
    /// Walk `v`, the step `step` below this compound; on an error's way out, note the step.
    fn walk<T: Serialize + ?Sized>(
        &self,
        v: &T,
        step: impl FnOnce() -> String,
    ) -> Result<(), Stop> {
        v.serialize(Walk).map_err(|Stop(e)| {
            Stop(e.map(|(x, mut steps)| {
                steps.push(step());
                steps.extend(self.variant.map(|n| format!(".{n}")));
                (x, steps)
            }))
        })
    }
}

/// Serializer methods that walk nothing (`Ok(())`) or start a compound (`Inner`).
macro_rules! methods {
    ($ty:ty = $ret:expr; $($f:ident($($p:tt: $t:ty),*);)*) => {$(
        fn $f(self, $($p: $t),*) -> Result<$ty, Stop> { Ok($ret) }
    )*};
}

impl ser::Serializer for Walk {
    type Ok = ();
    type Error = Stop;
    type SerializeSeq = Inner;
    type SerializeTuple = Inner;
    type SerializeTupleStruct = Inner;
    type SerializeTupleVariant = Inner;
    type SerializeMap = Inner;
    type SerializeStruct = Inner;
    type SerializeStructVariant = Inner;

    fn serialize_f64(self, x: f64) -> Result<(), Stop> {
        match x.is_finite() {
            true => Ok(()),
            false => Err(Stop(Some((x, Vec::new())))),
        }
    }
    fn serialize_f32(self, x: f32) -> Result<(), Stop> {
        self.serialize_f64(f64::from(x))
    }
    fn serialize_some<T: Serialize + ?Sized>(self, v: &T) -> Result<(), Stop> {
        v.serialize(self)
    }
    fn serialize_newtype_struct<T: Serialize + ?Sized>(self, _: &str, v: &T) -> Result<(), Stop> {
        v.serialize(self)
    }
    fn serialize_newtype_variant<T: Serialize + ?Sized>(
        self,
        _: &str,
        _: u32,
        variant: &'static str,
        v: &T,
    ) -> Result<(), Stop> {
        Inner::default().walk(v, || format!(".{variant}"))
    }
    methods! { () = ();
        serialize_bool(_: bool); serialize_i8(_: i8); serialize_i16(_: i16); serialize_i32(_: i32);
        serialize_i64(_: i64); serialize_u8(_: u8); serialize_u16(_: u16); serialize_u32(_: u32);
        serialize_u64(_: u64); serialize_char(_: char); serialize_str(_: &str);
        serialize_bytes(_: &[u8]); serialize_none(); serialize_unit();
        serialize_unit_struct(_: &'static str);
        serialize_unit_variant(_: &'static str, _: u32, _: &'static str);
    }
    methods! { Inner = Inner::default();
        serialize_seq(_: Option<usize>); serialize_tuple(_: usize); serialize_map(_: Option<usize>);
        serialize_tuple_struct(_: &'static str, _: usize); serialize_struct(_: &'static str, _: usize);
    }
    methods! { Inner = Inner { variant: Some(v), ..Inner::default() };
        serialize_tuple_variant(_: &'static str, _: u32, v: &'static str, _: usize);
        serialize_struct_variant(_: &'static str, _: u32, v: &'static str, _: usize);
    }
}

/// The compounds: element-wise (sequences, tuples) and keyed (structs).
macro_rules! compound {
    ($($tr:ident::$f:ident($($key:ident)?);)*) => {$(
        impl ser::$tr for Inner {
            type Ok = ();
            type Error = Stop;
            fn $f<T: Serialize + ?Sized>(&mut self, $($key: &'static str,)? v: &T) -> Result<(), Stop> {
                compound!(@walk self, v $(, $key)?)
            }
            fn end(self) -> Result<(), Stop> {
                Ok(())
            }
        }
    )*};
    (@walk $s:ident, $v:ident) => {{
        let i = $s.index;
        $s.index += 1;
        $s.walk($v, || format!("[{i}]"))
    }};
    (@walk $s:ident, $v:ident, $key:ident) => { $s.walk($v, || format!(".{}", $key)) };
}

compound! {
    SerializeSeq::serialize_element(); SerializeTuple::serialize_element();
    SerializeTupleStruct::serialize_field(); SerializeTupleVariant::serialize_field();
    SerializeStruct::serialize_field(key); SerializeStructVariant::serialize_field(key);
}

impl ser::SerializeMap for Inner {
    type Ok = ();
    type Error = Stop;
    fn serialize_key<T: Serialize + ?Sized>(&mut self, key: &T) -> Result<(), Stop> {
        // Keys are strings in every output; their JSON text names them.
        let k = serde_json::to_string(key).unwrap_or_default();
        self.key = k.trim_matches('"').to_string();
        Ok(())
    }
    fn serialize_value<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), Stop> {
        self.walk(v, || format!(".{}", self.key))
    }
    fn end(self) -> Result<(), Stop> {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Serialize;

    #[derive(Serialize)]
    struct Inner {
        re: Vec<f64>,
    }

    #[derive(Serialize)]
    struct Outer {
        n: usize,
        gap: Option<f64>,
        harmonics: Vec<Inner>,
    }

    #[test]
    fn the_first_non_finite_number_is_named_by_its_path() {
        let ok = Outer {
            n: 1,
            gap: None,
            harmonics: vec![Inner { re: vec![1.0, 2.0] }],
        };
        assert_eq!(first_non_finite(&ok), None);
        let bad = Outer {
            n: 1,
            gap: Some(0.5),
            harmonics: vec![
                Inner { re: vec![1.0] },
                Inner {
                    re: vec![3.0, f64::NAN, f64::INFINITY],
                },
            ],
        };
        let (path, x) = first_non_finite(&bad).unwrap();
        assert_eq!(path, "harmonics[1].re[1]");
        assert!(x.is_nan());
        let inf = Outer {
            n: 1,
            gap: Some(f64::NEG_INFINITY),
            harmonics: vec![],
        };
        assert_eq!(
            first_non_finite(&inf),
            Some(("gap".to_string(), f64::NEG_INFINITY))
        );
        // Maps (serde_json values, flattened structs) are walked the same way.
        let v = serde_json::json!({"a": {"b": [1.0, 2.0]}});
        assert_eq!(first_non_finite(&v), None);
    }

    #[derive(Serialize)]
    enum Shape {
        Newtype(f64),
        Tuple(f64, f64),
        Struct { x: f64 },
    }

    #[test]
    fn enum_variants_are_keys_of_the_path() {
        let cases = [
            (Shape::Newtype(f64::NAN), "Newtype"),
            (Shape::Tuple(1.0, f64::INFINITY), "Tuple[1]"),
            (Shape::Struct { x: f64::NAN }, "Struct.x"),
        ];
        for (v, want) in cases {
            assert_eq!(
                first_non_finite(&[v]).map(|p| p.0),
                Some(format!("[0].{want}"))
            );
        }
        let m: std::collections::BTreeMap<&str, Vec<f64>> = [("k", vec![0.0, f64::NAN])].into();
        assert_eq!(first_non_finite(&m).map(|p| p.0).as_deref(), Some("k[1]"));
    }
}
