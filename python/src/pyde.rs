//! Python values read through serde with JSON's rules, so a dict handed to
//! `tandem.sim` or `tandem.Controller` is read by the very serde types
//! (`RunSpec`, `ParamsPatch`) that read `--params P.json` and the REST
//! bodies, and is refused with the same words.
//!
//! Why not `pythonize`: it reads a bool field by truthiness (`"no"` would
//! be `true`) and a float field through `float()`, where JSON refuses both;
//! here `None` is `null`, `bool` a boolean, `int` an integer, `float` a
//! number and `str` a string, exactly. What JSON cannot say is kept:
//! `float("nan")` reaches validation as NaN, which names the field
//! (`ParamsPatch` reads `null` as NaN for the same reason), instead of
//! vanishing on the way through a JSON text.

use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use serde::de::{self, DeserializeSeed, Deserializer, IntoDeserializer, MapAccess, SeqAccess};
use thiserror::Error;

/// Why a Python value did not read as the type asked for. The message is
/// serde's own (`invalid type: string "x", expected f64`, `unknown field
/// ...`), as serde_json words it.
#[derive(Debug, Error)]
#[error("{0}")]
pub struct DeError(pub String);

impl de::Error for DeError {
    fn custom<T: std::fmt::Display>(msg: T) -> Self {
        Self(msg.to_string())
    }
}

impl From<PyErr> for DeError {
    fn from(e: PyErr) -> Self {
        Self(e.to_string())
    }
}

/// A deserializer over one Python object.
#[derive(Debug, Clone, Copy)]
pub struct PyDe<'a, 'py> {
    obj: &'a Bound<'py, PyAny>,
}

impl<'a, 'py> PyDe<'a, 'py> {
    /// Reads `obj`.
    pub fn new(obj: &'a Bound<'py, PyAny>) -> Self {
        Self { obj }
    }
}

/// Reads `obj` as a `T`; on failure the path of the offending value
/// (`params.k1`, `scenario_overrides`) and serde's words.
pub fn from_py<T: de::DeserializeOwned>(
    obj: &Bound<'_, PyAny>,
) -> Result<T, serde_path_to_error::Error<DeError>> {
    serde_path_to_error::deserialize(PyDe::new(obj))
}

fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type()
        .name()
        .map_or_else(|_| "object".to_owned(), |n| n.to_string())
}

impl<'de> Deserializer<'de> for PyDe<'_, '_> {
    type Error = DeError;

    fn deserialize_any<V: de::Visitor<'de>>(self, visitor: V) -> Result<V::Value, DeError> {
        let obj = self.obj;
        // bool before int: Python's bool is an int.
        if obj.is_none() {
            visitor.visit_unit()
        } else if let Ok(b) = obj.cast::<PyBool>() {
            visitor.visit_bool(b.is_true())
        } else if obj.is_instance_of::<PyInt>() {
            integer(obj, visitor)
        } else if let Ok(f) = obj.cast::<PyFloat>() {
            // numpy.float64 is a float subclass: read here too.
            visitor.visit_f64(f.value())
        } else if let Ok(s) = obj.cast::<PyString>() {
            visitor.visit_str(&s.to_cow()?)
        } else if let Ok(d) = obj.cast::<PyDict>() {
            let items: Vec<(Bound<'_, PyAny>, Bound<'_, PyAny>)> = d.iter().collect();
            visitor.visit_map(DictAccess { items, next: 0 })
        } else if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
            let items: Vec<Bound<'_, PyAny>> = obj.try_iter()?.collect::<PyResult<_>>()?;
            visitor.visit_seq(ListAccess { items, next: 0 })
        } else if obj.hasattr("__index__")? {
            // numpy's integers (not int subclasses) count as integers.
            integer(obj, visitor)
        } else if obj.hasattr("__float__")? {
            // numpy.float32 and the like: a number.
            visitor.visit_f64(obj.extract::<f64>()?)
        } else {
            Err(DeError(format!(
                "invalid type: Python {}, expected a JSON value (None, bool, int, float, str, list or dict)",
                type_name(obj)
            )))
        }
    }

    fn deserialize_option<V: de::Visitor<'de>>(self, visitor: V) -> Result<V::Value, DeError> {
        if self.obj.is_none() {
            visitor.visit_none()
        } else {
            visitor.visit_some(self)
        }
    }

    fn deserialize_enum<V: de::Visitor<'de>>(
        self,
        _name: &'static str,
        _variants: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, DeError> {
        // The wire's unit variants are strings (`"arc"`, `"low"`), as in
        // serde_json; anything else is refused by the visitor's words.
        // A one-key dict is an externally tagged variant with data
        // (`{"uniform": {"lo": 1, "hi": 2}}`, a population's draws), as
        // serde_json reads it.
        if let Ok(d) = self.obj.cast::<PyDict>()
            && d.len() == 1
        {
            let items: Vec<(Bound<'_, PyAny>, Bound<'_, PyAny>)> = d.iter().collect();
            return visitor.visit_enum(serde::de::value::MapAccessDeserializer::new(DictAccess {
                items,
                next: 0,
            }));
        }
        match self.obj.cast::<PyString>() {
            Ok(s) => {
                let text = s.to_cow()?.into_owned();
                visitor.visit_enum(text.into_deserializer())
            }
            Err(_) => self.deserialize_any(visitor),
        }
    }

    serde::forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string
        bytes byte_buf unit unit_struct newtype_struct seq tuple
        tuple_struct map struct identifier ignored_any
    }
}

fn integer<'de, V: de::Visitor<'de>>(
    obj: &Bound<'_, PyAny>,
    visitor: V,
) -> Result<V::Value, DeError> {
    if let Ok(x) = obj.extract::<i64>() {
        visitor.visit_i64(x)
    } else if let Ok(x) = obj.extract::<u64>() {
        visitor.visit_u64(x)
    } else {
        // JSON readers take a huge integer as a float; so does serde_json.
        visitor.visit_f64(obj.extract::<f64>()?)
    }
}

struct DictAccess<'py> {
    items: Vec<(Bound<'py, PyAny>, Bound<'py, PyAny>)>,
    next: usize,
}

impl<'de> MapAccess<'de> for DictAccess<'_> {
    type Error = DeError;

    fn next_key_seed<K: DeserializeSeed<'de>>(
        &mut self,
        seed: K,
    ) -> Result<Option<K::Value>, DeError> {
        let Some((key, _)) = self.items.get(self.next) else {
            return Ok(None);
        };
        let key = key.cast::<PyString>().map_err(|_| {
            DeError(format!(
                "invalid key: Python {} {}, keys must be strings",
                type_name(key),
                key.repr().map_or_else(|_| String::new(), |r| r.to_string())
            ))
        })?;
        let text = key.to_cow()?.into_owned();
        seed.deserialize(text.into_deserializer()).map(Some)
    }

    fn next_value_seed<V: DeserializeSeed<'de>>(&mut self, seed: V) -> Result<V::Value, DeError> {
        let (_, value) = &self.items[self.next];
        self.next += 1;
        seed.deserialize(PyDe::new(value))
    }

    fn size_hint(&self) -> Option<usize> {
        Some(self.items.len() - self.next)
    }
}

struct ListAccess<'py> {
    items: Vec<Bound<'py, PyAny>>,
    next: usize,
}

impl<'de> SeqAccess<'de> for ListAccess<'_> {
    type Error = DeError;

    fn next_element_seed<T: DeserializeSeed<'de>>(
        &mut self,
        seed: T,
    ) -> Result<Option<T::Value>, DeError> {
        let Some(item) = self.items.get(self.next) else {
            return Ok(None);
        };
        self.next += 1;
        seed.deserialize(PyDe::new(item)).map(Some)
    }

    fn size_hint(&self) -> Option<usize> {
        Some(self.items.len() - self.next)
    }
}

/// A Python `TypeError` for a value that is not a dict where one is needed.
pub fn not_a_dict(what: &str, obj: &Bound<'_, PyAny>) -> PyErr {
    PyTypeError::new_err(format!("{what} must be a dict, not {}", type_name(obj)))
}
