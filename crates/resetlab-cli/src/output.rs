//! The one JSON document on stdout. Before anything is written the value is walked for numbers
//! that are not finite: serde_json would print them as `null`, which a script would read as "no
//! value". Such a number is bad input that made the computation overflow, and is reported as such,
//! with the path of the first offending key.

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
    let mut w = Walker::default();
    match value.serialize(&mut w) {
        Err(Stop::NonFinite(x)) => Some((w.path(), x)),
        _ => None,
    }
}

/// Every key path of `value`, array indices written `[]` (for the documentation check).
#[cfg(test)]
pub fn key_paths<T: Serialize + ?Sized>(value: &T) -> Vec<String> {
    let mut w = Walker {
        collect: true,
        ..Walker::default()
    };
    let _ = value.serialize(&mut w);
    w.seen.sort();
    w.seen.dedup();
    w.seen
}

#[derive(Debug, Clone)]
enum Seg {
    Key(String),
    Index(usize),
}

/// A serializer that writes nothing: it follows the structure, remembering where it is.
#[derive(Default)]
struct Walker {
    path: Vec<Seg>,
    collect: bool,
    seen: Vec<String>,
}

impl Walker {
    fn path(&self) -> String {
        self.render(true)
    }

    fn render(&self, indices: bool) -> String {
        let mut s = String::new();
        for seg in &self.path {
            match seg {
                Seg::Key(k) => {
                    if !s.is_empty() {
                        s.push('.');
                    }
                    s.push_str(k);
                }
                Seg::Index(i) if indices => s.push_str(&format!("[{i}]")),
                Seg::Index(_) => s.push_str("[]"),
            }
        }
        s
    }

    fn enter_key(&mut self, key: String) {
        self.path.push(Seg::Key(key));
        if self.collect {
            let p = self.render(false);
            self.seen.push(p);
        }
    }
}

#[derive(Debug)]
enum Stop {
    NonFinite(f64),
    Other(String),
}

impl fmt::Display for Stop {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Stop::NonFinite(x) => write!(f, "non-finite number {x}"),
            Stop::Other(m) => f.write_str(m),
        }
    }
}

impl std::error::Error for Stop {}

impl ser::Error for Stop {
    fn custom<T: fmt::Display>(msg: T) -> Self {
        Stop::Other(msg.to_string())
    }
}

/// A sequence or map in progress: its element index, or the key just seen.
struct Compound<'a> {
    w: &'a mut Walker,
    index: usize,
}

impl<'a> Compound<'a> {
    fn element<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), Stop> {
        self.w.path.push(Seg::Index(self.index));
        self.index += 1;
        v.serialize(&mut *self.w)?;
        self.w.path.pop();
        Ok(())
    }

    fn field<T: Serialize + ?Sized>(&mut self, key: String, v: &T) -> Result<(), Stop> {
        self.w.enter_key(key);
        v.serialize(&mut *self.w)?;
        self.w.path.pop();
        Ok(())
    }
}

fn finite(x: f64) -> Result<(), Stop> {
    if x.is_finite() {
        Ok(())
    } else {
        Err(Stop::NonFinite(x))
    }
}

impl<'a> ser::Serializer for &'a mut Walker {
    type Ok = ();
    type Error = Stop;
    type SerializeSeq = Compound<'a>;
    type SerializeTuple = Compound<'a>;
    type SerializeTupleStruct = Compound<'a>;
    type SerializeTupleVariant = Compound<'a>;
    type SerializeMap = Compound<'a>;
    type SerializeStruct = Compound<'a>;
    type SerializeStructVariant = Compound<'a>;

    fn serialize_bool(self, _: bool) -> Result<(), Stop> {
        Ok(())
    }
    fn serialize_i64(self, _: i64) -> Result<(), Stop> {
        Ok(())
    }
    fn serialize_u64(self, _: u64) -> Result<(), Stop> {
        Ok(())
    }
    fn serialize_i8(self, _: i8) -> Result<(), Stop> {
        Ok(())
    }
    fn serialize_i16(self, _: i16) -> Result<(), Stop> {
        Ok(())
    }
    fn serialize_i32(self, _: i32) -> Result<(), Stop> {
        Ok(())
    }
    fn serialize_u8(self, _: u8) -> Result<(), Stop> {
        Ok(())
    }
    fn serialize_u16(self, _: u16) -> Result<(), Stop> {
        Ok(())
    }
    fn serialize_u32(self, _: u32) -> Result<(), Stop> {
        Ok(())
    }
    fn serialize_f32(self, x: f32) -> Result<(), Stop> {
        finite(f64::from(x))
    }
    fn serialize_f64(self, x: f64) -> Result<(), Stop> {
        finite(x)
    }
    fn serialize_char(self, _: char) -> Result<(), Stop> {
        Ok(())
    }
    fn serialize_str(self, _: &str) -> Result<(), Stop> {
        Ok(())
    }
    fn serialize_bytes(self, _: &[u8]) -> Result<(), Stop> {
        Ok(())
    }
    fn serialize_none(self) -> Result<(), Stop> {
        Ok(())
    }
    fn serialize_some<T: Serialize + ?Sized>(self, v: &T) -> Result<(), Stop> {
        v.serialize(self)
    }
    fn serialize_unit(self) -> Result<(), Stop> {
        Ok(())
    }
    fn serialize_unit_struct(self, _: &'static str) -> Result<(), Stop> {
        Ok(())
    }
    fn serialize_unit_variant(self, _: &'static str, _: u32, _: &'static str) -> Result<(), Stop> {
        Ok(())
    }
    fn serialize_newtype_struct<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        v: &T,
    ) -> Result<(), Stop> {
        v.serialize(self)
    }
    fn serialize_newtype_variant<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
        v: &T,
    ) -> Result<(), Stop> {
        Compound { w: self, index: 0 }.field(variant.to_string(), v)
    }
    fn serialize_seq(self, _: Option<usize>) -> Result<Compound<'a>, Stop> {
        Ok(Compound { w: self, index: 0 })
    }
    fn serialize_tuple(self, _: usize) -> Result<Compound<'a>, Stop> {
        Ok(Compound { w: self, index: 0 })
    }
    fn serialize_tuple_struct(self, _: &'static str, _: usize) -> Result<Compound<'a>, Stop> {
        Ok(Compound { w: self, index: 0 })
    }
    fn serialize_tuple_variant(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
        _: usize,
    ) -> Result<Compound<'a>, Stop> {
        self.enter_key(variant.to_string());
        Ok(Compound { w: self, index: 0 })
    }
    fn serialize_map(self, _: Option<usize>) -> Result<Compound<'a>, Stop> {
        Ok(Compound { w: self, index: 0 })
    }
    fn serialize_struct(self, _: &'static str, _: usize) -> Result<Compound<'a>, Stop> {
        Ok(Compound { w: self, index: 0 })
    }
    fn serialize_struct_variant(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
        _: usize,
    ) -> Result<Compound<'a>, Stop> {
        self.enter_key(variant.to_string());
        Ok(Compound { w: self, index: 0 })
    }
}

impl ser::SerializeSeq for Compound<'_> {
    type Ok = ();
    type Error = Stop;
    fn serialize_element<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), Stop> {
        self.element(v)
    }
    fn end(self) -> Result<(), Stop> {
        Ok(())
    }
}

impl ser::SerializeTuple for Compound<'_> {
    type Ok = ();
    type Error = Stop;
    fn serialize_element<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), Stop> {
        self.element(v)
    }
    fn end(self) -> Result<(), Stop> {
        Ok(())
    }
}

impl ser::SerializeTupleStruct for Compound<'_> {
    type Ok = ();
    type Error = Stop;
    fn serialize_field<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), Stop> {
        self.element(v)
    }
    fn end(self) -> Result<(), Stop> {
        Ok(())
    }
}

impl ser::SerializeTupleVariant for Compound<'_> {
    type Ok = ();
    type Error = Stop;
    fn serialize_field<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), Stop> {
        self.element(v)
    }
    fn end(self) -> Result<(), Stop> {
        self.w.path.pop();
        Ok(())
    }
}

impl ser::SerializeMap for Compound<'_> {
    type Ok = ();
    type Error = Stop;
    fn serialize_key<T: Serialize + ?Sized>(&mut self, key: &T) -> Result<(), Stop> {
        // Keys are strings in every output; their JSON text names them.
        let k = serde_json::to_string(key).unwrap_or_default();
        self.w.enter_key(k.trim_matches('"').to_string());
        Ok(())
    }
    fn serialize_value<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), Stop> {
        v.serialize(&mut *self.w)?;
        self.w.path.pop();
        Ok(())
    }
    fn end(self) -> Result<(), Stop> {
        Ok(())
    }
}

impl ser::SerializeStruct for Compound<'_> {
    type Ok = ();
    type Error = Stop;
    fn serialize_field<T: Serialize + ?Sized>(
        &mut self,
        key: &'static str,
        v: &T,
    ) -> Result<(), Stop> {
        self.field(key.to_string(), v)
    }
    fn end(self) -> Result<(), Stop> {
        Ok(())
    }
}

impl ser::SerializeStructVariant for Compound<'_> {
    type Ok = ();
    type Error = Stop;
    fn serialize_field<T: Serialize + ?Sized>(
        &mut self,
        key: &'static str,
        v: &T,
    ) -> Result<(), Stop> {
        self.field(key.to_string(), v)
    }
    fn end(self) -> Result<(), Stop> {
        self.w.path.pop();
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

    #[test]
    fn key_paths_list_every_key_once() {
        let v = Outer {
            n: 1,
            gap: None,
            harmonics: vec![Inner { re: vec![1.0] }, Inner { re: vec![] }],
        };
        assert_eq!(key_paths(&v), ["gap", "harmonics", "harmonics[].re", "n"]);
    }
}
