//! A results document must not carry a number that is not one: JSON has no NaN or infinity
//! (serde writes `null`, which the document's schema does not allow where it promises a
//! number). [`non_finite`] walks a typed outcome's serialisation and names the first
//! non-finite number it meets, so that inputs whose answer the model cannot hold are refused
//! as a solver failure naming that number instead of answering nonsense.

use std::fmt;

use serde::ser::{self, Serialize, Serializer};

/// The JSON pointer of the first non-finite number in `value`'s serialisation, if any.
pub fn non_finite<T: Serialize + ?Sized>(value: &T) -> Option<String> {
    let mut finder = Finder { path: Vec::new() };
    match value.serialize(&mut finder) {
        Err(Found::At(path)) => Some(path),
        _ => None,
    }
}

struct Finder {
    path: Vec<String>,
}

#[derive(Debug)]
enum Found {
    At(String),
    Other,
}

impl fmt::Display for Found {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        match self {
            Self::At(p) => write!(f, "non-finite number at {p}"),
            Self::Other => f.write_str("serialisation failed"),
        }
    }
}

impl std::error::Error for Found {}

impl ser::Error for Found {
    fn custom<T: fmt::Display>(_: T) -> Self {
        Self::Other
    }
}

impl Finder {
    fn number(&self, v: f64) -> Result<(), Found> {
        if v.is_finite() {
            Ok(())
        } else {
            Err(Found::At(format!("/{}", self.path.join("/"))))
        }
    }

    fn within<T: Serialize + ?Sized>(&mut self, key: String, value: &T) -> Result<(), Found> {
        self.path.push(key);
        value.serialize(&mut *self)?;
        self.path.pop();
        Ok(())
    }
}

/// The compound parts of a serialisation: elements by index, members by name.
struct Compound<'a> {
    finder: &'a mut Finder,
    index: usize,
}

impl Compound<'_> {
    fn element<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), Found> {
        self.index += 1;
        self.finder.within((self.index - 1).to_string(), value)
    }
}

macro_rules! ok {
    ($($name:ident($($t:ty),*)),*) => {
        $(fn $name(self, $(_: $t),*) -> Result<(), Found> { Ok(()) })*
    };
}

impl<'a> Serializer for &'a mut Finder {
    type Ok = ();
    type Error = Found;
    type SerializeSeq = Compound<'a>;
    type SerializeTuple = Compound<'a>;
    type SerializeTupleStruct = Compound<'a>;
    type SerializeTupleVariant = Compound<'a>;
    type SerializeMap = Compound<'a>;
    type SerializeStruct = Compound<'a>;
    type SerializeStructVariant = Compound<'a>;

    ok!(
        serialize_bool(bool),
        serialize_i8(i8),
        serialize_i16(i16),
        serialize_i32(i32),
        serialize_i64(i64),
        serialize_i128(i128),
        serialize_u8(u8),
        serialize_u16(u16),
        serialize_u32(u32),
        serialize_u64(u64),
        serialize_u128(u128),
        serialize_char(char),
        serialize_str(&str),
        serialize_bytes(&[u8]),
        serialize_none(),
        serialize_unit(),
        serialize_unit_struct(&'static str),
        serialize_unit_variant(&'static str, u32, &'static str)
    );

    fn serialize_f32(self, v: f32) -> Result<(), Found> {
        self.number(f64::from(v))
    }
    fn serialize_f64(self, v: f64) -> Result<(), Found> {
        self.number(v)
    }
    fn serialize_some<T: Serialize + ?Sized>(self, value: &T) -> Result<(), Found> {
        value.serialize(self)
    }
    fn serialize_newtype_struct<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        value: &T,
    ) -> Result<(), Found> {
        value.serialize(self)
    }
    fn serialize_newtype_variant<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
        value: &T,
    ) -> Result<(), Found> {
        self.within(variant.to_string(), value)
    }
    fn serialize_seq(self, _: Option<usize>) -> Result<Compound<'a>, Found> {
        Ok(Compound {
            finder: self,
            index: 0,
        })
    }
    fn serialize_tuple(self, len: usize) -> Result<Compound<'a>, Found> {
        self.serialize_seq(Some(len))
    }
    fn serialize_tuple_struct(self, _: &'static str, len: usize) -> Result<Compound<'a>, Found> {
        self.serialize_seq(Some(len))
    }
    fn serialize_tuple_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        len: usize,
    ) -> Result<Compound<'a>, Found> {
        self.serialize_seq(Some(len))
    }
    fn serialize_map(self, len: Option<usize>) -> Result<Compound<'a>, Found> {
        self.serialize_seq(len)
    }
    fn serialize_struct(self, _: &'static str, len: usize) -> Result<Compound<'a>, Found> {
        self.serialize_seq(Some(len))
    }
    fn serialize_struct_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        len: usize,
    ) -> Result<Compound<'a>, Found> {
        self.serialize_seq(Some(len))
    }
}

/// The sequence-like compounds: each element is the next index.
macro_rules! elements {
    ($($trait:ident :: $method:ident),+) => {$(
        impl ser::$trait for Compound<'_> {
            type Ok = ();
            type Error = Found;
            fn $method<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), Found> {
                self.element(value)
            }
            fn end(self) -> Result<(), Found> {
                Ok(())
            }
        }
    )+};
}
elements!(
    SerializeSeq::serialize_element,
    SerializeTuple::serialize_element,
    SerializeTupleStruct::serialize_field,
    SerializeTupleVariant::serialize_field
);

impl ser::SerializeMap for Compound<'_> {
    type Ok = ();
    type Error = Found;
    fn serialize_key<T: Serialize + ?Sized>(&mut self, key: &T) -> Result<(), Found> {
        // The key names the next value's place.
        self.index = 0;
        let name = serde_json::to_value(key)
            .ok()
            .and_then(|k| k.as_str().map(str::to_string))
            .unwrap_or_default();
        self.finder.path.push(name);
        Ok(())
    }
    fn serialize_value<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), Found> {
        value.serialize(&mut *self.finder)?;
        self.finder.path.pop();
        Ok(())
    }
    fn end(self) -> Result<(), Found> {
        Ok(())
    }
}

/// The struct-like compounds: each field is a named place.
macro_rules! fields {
    ($($trait:ident),+) => {$(
        impl ser::$trait for Compound<'_> {
            type Ok = ();
            type Error = Found;
            fn serialize_field<T: Serialize + ?Sized>(
                &mut self,
                key: &'static str,
                value: &T,
            ) -> Result<(), Found> {
                self.finder.within(key.to_string(), value)
            }
            fn end(self) -> Result<(), Found> {
                Ok(())
            }
        }
    )+};
}
fields!(SerializeStruct, SerializeStructVariant);

#[cfg(test)]
mod tests {
    use super::non_finite;

    #[derive(serde::Serialize)]
    struct Outcome {
        mean_m: f64,
        levels: Vec<f64>,
        inner: Option<Inner>,
    }

    #[derive(serde::Serialize)]
    struct Inner {
        #[serde(flatten)]
        flat: Flat,
    }

    #[derive(serde::Serialize)]
    struct Flat {
        std_m: f64,
    }

    #[test]
    fn the_first_non_finite_number_is_named_by_pointer() {
        let ok = Outcome {
            mean_m: 1.0,
            levels: vec![1.0, 2.0],
            inner: Some(Inner {
                flat: Flat { std_m: 2.0 },
            }),
        };
        assert_eq!(non_finite(&ok), None);
        let nan = Outcome {
            levels: vec![1.0, f64::NAN],
            ..ok
        };
        assert_eq!(non_finite(&nan).as_deref(), Some("/levels/1"));
        let inf = Outcome {
            mean_m: 0.0,
            levels: vec![],
            inner: Some(Inner {
                flat: Flat {
                    std_m: f64::INFINITY,
                },
            }),
        };
        assert_eq!(non_finite(&inf).as_deref(), Some("/inner/std_m"));
    }
}
