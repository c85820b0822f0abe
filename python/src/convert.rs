//! Rust values as Python objects, straight through serde: what `json.loads` would give
//! for the JSON text `serde_json` writes of the same value (same keys in the same
//! order, ints as int, floats as float, non-finite floats as None, enums as serde
//! names them), with no text in between.

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use pyo3::IntoPyObjectExt;
use serde::ser::{self, Serialize};

/// `value` as Python objects (dicts, lists, str, int, float, bool, None).
pub fn to_py<T: Serialize + ?Sized>(py: Python<'_>, value: &T) -> PyResult<Py<PyAny>> {
    value.serialize(Ser { py }).map_err(|e| e.0)
}

/// A serde error carrying a Python exception.
#[derive(Debug)]
pub struct Error(PyErr);

impl std::fmt::Display for Error {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.0)
    }
}
impl std::error::Error for Error {}
impl ser::Error for Error {
    fn custom<T: std::fmt::Display>(msg: T) -> Self {
        Error(PyValueError::new_err(msg.to_string()))
    }
}
impl From<PyErr> for Error {
    fn from(e: PyErr) -> Self {
        Error(e)
    }
}

type R = Result<Py<PyAny>, Error>;

#[derive(Clone, Copy)]
struct Ser<'py> {
    py: Python<'py>,
}

impl<'py> Ser<'py> {
    fn obj<T: IntoPyObjectExt<'py>>(self, v: T) -> R {
        Ok(v.into_py_any(self.py)?)
    }
    fn none(self) -> R {
        Ok(self.py.None())
    }
    /// `{variant: value}`, as serde_json writes an externally tagged variant.
    fn tagged(self, variant: &str, value: Py<PyAny>) -> R {
        let d = PyDict::new(self.py);
        d.set_item(variant, value)?;
        Ok(d.into_any().unbind())
    }
}

/// Lists: sequences, tuples, tuple structs and tuple variants.
struct Seq<'py> {
    ser: Ser<'py>,
    items: Vec<Py<PyAny>>,
    variant: Option<&'static str>,
}

impl<'py> Seq<'py> {
    fn push<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), Error> {
        self.items.push(v.serialize(self.ser)?);
        Ok(())
    }
    fn done(self) -> R {
        let list = PyList::new(self.ser.py, self.items)?.into_any().unbind();
        match self.variant {
            Some(v) => self.ser.tagged(v, list),
            None => Ok(list),
        }
    }
}

/// The four sequence traits of serde differ only in their method's name.
macro_rules! seq_impl {
    ($($tr:ident :: $m:ident),*) => {$(
        impl ser::$tr for Seq<'_> {
            type Ok = Py<PyAny>;
            type Error = Error;
            fn $m<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), Error> {
                self.push(v)
            }
            fn end(self) -> R {
                self.done()
            }
        }
    )*};
}
seq_impl!(
    SerializeSeq::serialize_element,
    SerializeTuple::serialize_element,
    SerializeTupleStruct::serialize_field,
    SerializeTupleVariant::serialize_field
);

/// Dicts: maps, structs and struct variants.
struct Map<'py> {
    ser: Ser<'py>,
    dict: Bound<'py, PyDict>,
    key: Option<Py<PyAny>>,
    variant: Option<&'static str>,
}

impl Map<'_> {
    fn done(self) -> R {
        let d = self.dict.into_any().unbind();
        match self.variant {
            Some(v) => self.ser.tagged(v, d),
            None => Ok(d),
        }
    }
}

impl ser::SerializeMap for Map<'_> {
    type Ok = Py<PyAny>;
    type Error = Error;
    fn serialize_key<T: Serialize + ?Sized>(&mut self, k: &T) -> Result<(), Error> {
        // JSON object keys are strings: serde_json writes numbers and bools as their text
        let k = k.serialize(self.ser)?;
        let k = k.bind(self.ser.py);
        let k = if k.is_instance_of::<pyo3::types::PyString>() {
            k.clone().unbind()
        } else if k.is_instance_of::<pyo3::types::PyBool>() {
            let b: bool = k.extract()?;
            self.ser.obj(if b { "true" } else { "false" })?
        } else {
            k.str()?.into_any().unbind()
        };
        self.key = Some(k);
        Ok(())
    }
    fn serialize_value<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), Error> {
        let k = self
            .key
            .take()
            .ok_or_else(|| <Error as ser::Error>::custom("a map value without its key"))?;
        self.dict.set_item(k, v.serialize(self.ser)?)?;
        Ok(())
    }
    fn end(self) -> R {
        self.done()
    }
}
/// Structs and struct variants alike: fields by name.
macro_rules! struct_impl {
    ($($tr:ident),*) => {$(
        impl ser::$tr for Map<'_> {
            type Ok = Py<PyAny>;
            type Error = Error;
            fn serialize_field<T: Serialize + ?Sized>(&mut self, k: &'static str, v: &T) -> Result<(), Error> {
                self.dict.set_item(k, v.serialize(self.ser)?)?;
                Ok(())
            }
            fn end(self) -> R {
                self.done()
            }
        }
    )*};
}
struct_impl!(SerializeStruct, SerializeStructVariant);

impl<'py> ser::Serializer for Ser<'py> {
    type Ok = Py<PyAny>;
    type Error = Error;
    type SerializeSeq = Seq<'py>;
    type SerializeTuple = Seq<'py>;
    type SerializeTupleStruct = Seq<'py>;
    type SerializeTupleVariant = Seq<'py>;
    type SerializeMap = Map<'py>;
    type SerializeStruct = Map<'py>;
    type SerializeStructVariant = Map<'py>;

    fn serialize_bool(self, v: bool) -> R {
        self.obj(v)
    }
    fn serialize_i8(self, v: i8) -> R {
        self.obj(v)
    }
    fn serialize_i16(self, v: i16) -> R {
        self.obj(v)
    }
    fn serialize_i32(self, v: i32) -> R {
        self.obj(v)
    }
    fn serialize_i64(self, v: i64) -> R {
        self.obj(v)
    }
    fn serialize_i128(self, v: i128) -> R {
        self.obj(v)
    }
    fn serialize_u8(self, v: u8) -> R {
        self.obj(v)
    }
    fn serialize_u16(self, v: u16) -> R {
        self.obj(v)
    }
    fn serialize_u32(self, v: u32) -> R {
        self.obj(v)
    }
    fn serialize_u64(self, v: u64) -> R {
        self.obj(v)
    }
    fn serialize_u128(self, v: u128) -> R {
        self.obj(v)
    }
    fn serialize_f32(self, v: f32) -> R {
        // serde_json writes an f32 in its own shortest form; json.loads reads that text
        // as the nearest f64
        if v.is_finite() {
            self.obj(v.to_string().parse::<f64>().unwrap_or(f64::from(v)))
        } else {
            self.none()
        }
    }
    fn serialize_f64(self, v: f64) -> R {
        if v.is_finite() {
            self.obj(v)
        } else {
            self.none()
        }
    }
    fn serialize_char(self, v: char) -> R {
        self.obj(v.to_string())
    }
    fn serialize_str(self, v: &str) -> R {
        self.obj(v)
    }
    fn serialize_bytes(self, v: &[u8]) -> R {
        Ok(PyList::new(self.py, v)?.into_any().unbind())
    }
    fn serialize_none(self) -> R {
        self.none()
    }
    fn serialize_some<T: Serialize + ?Sized>(self, v: &T) -> R {
        v.serialize(self)
    }
    fn serialize_unit(self) -> R {
        self.none()
    }
    fn serialize_unit_struct(self, _: &'static str) -> R {
        self.none()
    }
    fn serialize_unit_variant(self, _: &'static str, _: u32, variant: &'static str) -> R {
        self.obj(variant)
    }
    fn serialize_newtype_struct<T: Serialize + ?Sized>(self, _: &'static str, v: &T) -> R {
        v.serialize(self)
    }
    fn serialize_newtype_variant<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
        v: &T,
    ) -> R {
        let inner = v.serialize(self)?;
        self.tagged(variant, inner)
    }
    fn serialize_seq(self, len: Option<usize>) -> Result<Seq<'py>, Error> {
        Ok(Seq {
            ser: self,
            items: Vec::with_capacity(len.unwrap_or(0)),
            variant: None,
        })
    }
    fn serialize_tuple(self, len: usize) -> Result<Seq<'py>, Error> {
        self.serialize_seq(Some(len))
    }
    fn serialize_tuple_struct(self, _: &'static str, len: usize) -> Result<Seq<'py>, Error> {
        self.serialize_seq(Some(len))
    }
    fn serialize_tuple_variant(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
        len: usize,
    ) -> Result<Seq<'py>, Error> {
        let mut s = self.serialize_seq(Some(len))?;
        s.variant = Some(variant);
        Ok(s)
    }
    fn serialize_map(self, _: Option<usize>) -> Result<Map<'py>, Error> {
        Ok(Map {
            ser: self,
            dict: PyDict::new(self.py),
            key: None,
            variant: None,
        })
    }
    fn serialize_struct(self, _: &'static str, len: usize) -> Result<Map<'py>, Error> {
        self.serialize_map(Some(len))
    }
    fn serialize_struct_variant(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
        len: usize,
    ) -> Result<Map<'py>, Error> {
        let mut m = self.serialize_map(Some(len))?;
        m.variant = Some(variant);
        Ok(m)
    }
}
