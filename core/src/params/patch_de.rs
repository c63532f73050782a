//! `Deserialize` for [`ParamsPatch`]: what serde's derive would generate for
//! a struct with `deny_unknown_fields` whose every field is `default` and
//! has a `deserialize_with`, written once for the whole table. It is
//! written out because each field's `null` rule must name its field, and a
//! derive's `deserialize_with` is a per-field string no table can spell;
//! here the field name reaches the value through a seed ([`Slot`]).
//!
//! The rules, as with the derive: a key left out is `None`; a number's
//! `null` is NaN, refused by validation naming the field
//! ([`super::FINITE_RULE`]); a choice's `null` is a serde error naming the
//! field ([`ChoiceValue::NULL_RULE`]); an unknown key is serde's
//! `unknown field` error listing [`PARAM_NAMES`]; a key given twice is
//! `duplicate field`. Keys are matched as serde's derive matches them
//! (strings, bytes, or the field index).

use std::fmt;
use std::marker::PhantomData;

use serde::Deserialize;
use serde::de::{self, DeserializeSeed, Deserializer, MapAccess, SeqAccess, Unexpected, Visitor};

use super::{ChoiceValue, PARAM_NAMES, ParamsPatch};

/// How a patch reads one field's value, given the field's name.
pub(super) trait PatchValue: Sized {
    /// Reads the value of the field `name` from `d`.
    fn read<'de, D: Deserializer<'de>>(name: &'static str, d: D) -> Result<Self, D::Error>;
}

impl PatchValue for f64 {
    /// A number is itself and `null` is NaN: a browser's
    /// `JSON.stringify(NaN)` is `null`, and validation refuses it by name.
    fn read<'de, D: Deserializer<'de>>(_name: &'static str, d: D) -> Result<Self, D::Error> {
        Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
    }
}

impl<T: ChoiceValue + for<'a> Deserialize<'a>> PatchValue for T {
    fn read<'de, D: Deserializer<'de>>(name: &'static str, d: D) -> Result<Self, D::Error> {
        Option::<T>::deserialize(d)?
            .ok_or_else(|| de::Error::custom(format_args!("`{name}`: {}", T::NULL_RULE)))
    }
}

/// The seed that reads the value of one field, knowing its name.
pub(super) struct Slot<T> {
    name: &'static str,
    value: PhantomData<T>,
}

impl<T> Slot<T> {
    /// The seed of the field `name`.
    pub(super) const fn new(name: &'static str) -> Self {
        Self {
            name,
            value: PhantomData,
        }
    }
}

impl<'de, T: PatchValue> DeserializeSeed<'de> for Slot<T> {
    type Value = T;

    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<T, D::Error> {
        T::read(self.name, d)
    }
}

/// A key of a patch: one of [`PARAM_NAMES`].
struct Key;

impl<'de> DeserializeSeed<'de> for Key {
    type Value = &'static str;

    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<&'static str, D::Error> {
        d.deserialize_identifier(self)
    }
}

/// What a field index must be, in serde's derive's words.
struct IndexRange;

impl de::Expected for IndexRange {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "field index 0 <= i < {}", PARAM_NAMES.len())
    }
}

impl Visitor<'_> for Key {
    type Value = &'static str;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("field identifier")
    }

    fn visit_u64<E: de::Error>(self, value: u64) -> Result<&'static str, E> {
        usize::try_from(value)
            .ok()
            .and_then(|i| PARAM_NAMES.get(i).copied())
            .ok_or_else(|| E::invalid_value(Unexpected::Unsigned(value), &IndexRange))
    }

    fn visit_str<E: de::Error>(self, value: &str) -> Result<&'static str, E> {
        PARAM_NAMES
            .iter()
            .find(|n| **n == value)
            .copied()
            .ok_or_else(|| E::unknown_field(value, &PARAM_NAMES))
    }

    fn visit_bytes<E: de::Error>(self, value: &[u8]) -> Result<&'static str, E> {
        PARAM_NAMES
            .iter()
            .find(|n| n.as_bytes() == value)
            .copied()
            .ok_or_else(|| E::unknown_field(&String::from_utf8_lossy(value), &PARAM_NAMES))
    }
}

/// The visitor of a whole patch: a map (the usual JSON object) or a
/// sequence in table order, as serde's derive accepts both.
struct PatchVisitor;

impl<'de> Visitor<'de> for PatchVisitor {
    type Value = ParamsPatch;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("struct ParamsPatch")
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<ParamsPatch, A::Error> {
        ParamsPatch::read_seq(&mut seq)
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<ParamsPatch, A::Error> {
        let mut patch = ParamsPatch::default();
        while let Some(name) = map.next_key_seed(Key)? {
            patch.read_value(name, &mut map)?;
        }
        Ok(patch)
    }
}

impl<'de> Deserialize<'de> for ParamsPatch {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_struct("ParamsPatch", &PARAM_NAMES, PatchVisitor)
    }
}
