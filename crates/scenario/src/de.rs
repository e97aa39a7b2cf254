//! A serde deserializer over the spanned TOML document that knows where it is.
//!
//! It does three things the `toml` crate's own deserializer cannot do together: every error
//! comes out with the byte span and field path of the innermost value it concerns (serde's
//! "unknown field", "missing field" and "invalid type" included); every `f64` the types ask for
//! may be written as a sweep (`{ min = 10, max = 14 }` or `[10, 12, 14]`), drawn as [`Draw`]
//! says; and it needs no buffering, so the sweep rule reaches every field. Types it reads must
//! therefore avoid serde's buffered forms (internally tagged or untagged enums, `flatten`):
//! enums here are externally tagged, which in TOML reads `behaviour.follow = { ... }`.

use crate::draw::Draw;
use serde::de::value::StrDeserializer;
use serde::de::{self, DeserializeSeed, IntoDeserializer, Visitor};
use std::fmt;
use std::ops::Range;
use toml::Spanned;
use toml::de::{DeString, DeTable, DeValue};

/// A problem found while deserializing, with the span and path of the innermost value it
/// concerns (filled in on the way out).
#[derive(Debug)]
pub(crate) struct DeError {
    pub message: String,
    pub span: Option<Range<usize>>,
    pub path: String,
}

impl fmt::Display for DeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for DeError {}

impl de::Error for DeError {
    fn custom<T: fmt::Display>(msg: T) -> Self {
        DeError { message: msg.to_string(), span: None, path: String::new() }
    }
}

impl DeError {
    /// Attach `span` and `path` unless an inner value already did.
    fn at(mut self, span: &Range<usize>, path: &str) -> DeError {
        if self.span.is_none() {
            self.span = Some(span.clone());
            self.path = path.to_owned();
        }
        self
    }
}

/// Deserialize the whole document as `T`, sweeps drawn by `draw`.
pub(crate) fn from_document<'de, T: de::Deserialize<'de>>(
    doc: Spanned<DeTable<'_>>,
    draw: Draw,
) -> Result<T, DeError> {
    let span = doc.span();
    let root = Spanned::new(span, DeValue::Table(doc.into_inner()));
    T::deserialize(ValueDe { value: &root, path: String::new(), draw })
}

fn child_key(path: &str, key: &str) -> String {
    if path.is_empty() { key.to_owned() } else { format!("{path}.{key}") }
}

struct ValueDe<'a, 'i> {
    value: &'a Spanned<DeValue<'i>>,
    path: String,
    draw: Draw,
}

impl ValueDe<'_, '_> {
    fn error(&self, message: impl Into<String>) -> DeError {
        DeError { message: message.into(), span: Some(self.value.span()), path: self.path.clone() }
    }

    /// A plain number (integer or float), finite.
    fn number(&self, value: &Spanned<DeValue<'_>>, path: &str) -> Result<f64, DeError> {
        let located =
            |message: String| DeError { message, span: Some(value.span()), path: path.to_owned() };
        let number = match value.get_ref() {
            DeValue::Integer(int) => i64::from_str_radix(int.as_str(), int.radix())
                .map(|i| i as f64)
                .map_err(|_| located("integer out of range".to_owned()))?,
            DeValue::Float(float) => float
                .as_str()
                .parse::<f64>()
                .map_err(|_| located(format!("invalid float {}", float.as_str())))?,
            other => {
                return Err(located(format!(
                    "invalid type: {}, expected a number, a range {{ min, max }} or a list of \
                     numbers",
                    other.type_str()
                )));
            }
        };
        if number.is_finite() {
            Ok(number)
        } else {
            Err(located(format!("{number} is not a finite number")))
        }
    }

    /// A number, or a sweep drawn for this field.
    fn sweep(&self) -> Result<f64, DeError> {
        match self.value.get_ref() {
            DeValue::Table(table) => {
                let (mut min, mut max) = (None, None);
                for (key, value) in table {
                    let path = child_key(&self.path, key.get_ref());
                    match key.get_ref().as_ref() {
                        "min" => min = Some(self.number(value, &path)?),
                        "max" => max = Some(self.number(value, &path)?),
                        other => {
                            return Err(DeError {
                                message: format!(
                                    "unknown field `{other}` in a range, expected `min` and `max`"
                                ),
                                span: Some(key.span()),
                                path,
                            });
                        }
                    }
                }
                match (min, max) {
                    (Some(min), Some(max)) if min <= max => {
                        Ok(self.draw.range(&self.path, min, max))
                    }
                    (Some(min), Some(max)) => {
                        Err(self.error(format!("range min {min} exceeds its max {max}")))
                    }
                    _ => Err(self.error("a range needs both `min` and `max`")),
                }
            }
            DeValue::Array(items) => {
                let values = items
                    .iter()
                    .enumerate()
                    .map(|(idx, item)| self.number(item, &format!("{}[{idx}]", self.path)))
                    .collect::<Result<Vec<f64>, DeError>>()?;
                if values.is_empty() {
                    Err(self.error("an empty list of choices"))
                } else {
                    Ok(self.draw.choice(&self.path, &values))
                }
            }
            _ => self.number(self.value, &self.path),
        }
    }
}

impl<'de> de::Deserializer<'de> for ValueDe<'_, '_> {
    type Error = DeError;

    fn deserialize_any<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, DeError> {
        let span = self.value.span();
        let res = match self.value.get_ref() {
            DeValue::String(s) => visitor.visit_str(s),
            DeValue::Integer(int) => match i64::from_str_radix(int.as_str(), int.radix()) {
                Ok(i) => visitor.visit_i64(i),
                Err(_) => Err(self.error("integer out of range")),
            },
            DeValue::Float(_) => visitor.visit_f64(self.number(self.value, &self.path)?),
            DeValue::Boolean(b) => visitor.visit_bool(*b),
            DeValue::Datetime(_) => Err(self.error("a date-time, which no field takes")),
            DeValue::Array(items) => visitor.visit_seq(ArrayAccess {
                items: items.iter().enumerate(),
                path: &self.path,
                draw: self.draw,
            }),
            DeValue::Table(table) => {
                visitor.visit_map(TableAccess::new(table, &self.path, self.draw))
            }
        };
        res.map_err(|err| err.at(&span, &self.path))
    }

    fn deserialize_f64<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, DeError> {
        let span = self.value.span();
        visitor.visit_f64(self.sweep()?).map_err(|err: DeError| err.at(&span, &self.path))
    }

    fn deserialize_f32<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, DeError> {
        self.deserialize_f64(visitor)
    }

    fn deserialize_option<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, DeError> {
        // TOML has no null: a field that is present has a value.
        visitor.visit_some(self)
    }

    fn deserialize_newtype_struct<V: Visitor<'de>>(
        self,
        _name: &'static str,
        visitor: V,
    ) -> Result<V::Value, DeError> {
        visitor.visit_newtype_struct(self)
    }

    fn deserialize_enum<V: Visitor<'de>>(
        self,
        _name: &'static str,
        _variants: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, DeError> {
        let span = self.value.span();
        let res = match self.value.get_ref() {
            DeValue::String(s) => {
                let unit: StrDeserializer<'_, DeError> = s.as_ref().into_deserializer();
                visitor.visit_enum(unit)
            }
            DeValue::Table(table) if table.len() == 1 => {
                let (key, value) = table.iter().next().expect("one entry");
                visitor.visit_enum(VariantAccess { key, value, path: &self.path, draw: self.draw })
            }
            DeValue::Table(table) => Err(self.error(format!(
                "expected exactly one kind (a table with one key), found {} keys",
                table.len()
            ))),
            other => Err(self.error(format!(
                "invalid type: {}, expected a kind name or a table with one key",
                other.type_str()
            ))),
        };
        res.map_err(|err| err.at(&span, &self.path))
    }

    fn deserialize_ignored_any<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, DeError> {
        visitor.visit_unit()
    }

    serde::forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 char str string
        bytes byte_buf unit unit_struct seq tuple tuple_struct map struct identifier
    }
}

type Entry<'a, 'i> = (&'a Spanned<DeString<'i>>, &'a Spanned<DeValue<'i>>);

struct TableAccess<'a, 'i> {
    entries: std::vec::IntoIter<Entry<'a, 'i>>,
    pending: Option<Entry<'a, 'i>>,
    path: &'a str,
    draw: Draw,
}

impl<'a, 'i> TableAccess<'a, 'i> {
    fn new(table: &'a DeTable<'i>, path: &'a str, draw: Draw) -> Self {
        // Document order, so the first problem reported is the first in the file.
        let mut entries: Vec<Entry<'a, 'i>> = table.iter().collect();
        entries.sort_by_key(|(key, _)| key.span().start);
        TableAccess { entries: entries.into_iter(), pending: None, path, draw }
    }
}

impl<'de> de::MapAccess<'de> for TableAccess<'_, '_> {
    type Error = DeError;

    fn next_key_seed<K: DeserializeSeed<'de>>(
        &mut self,
        seed: K,
    ) -> Result<Option<K::Value>, DeError> {
        let Some((key, value)) = self.entries.next() else { return Ok(None) };
        self.pending = Some((key, value));
        let name: StrDeserializer<'_, DeError> = key.get_ref().as_ref().into_deserializer();
        seed.deserialize(name)
            .map(Some)
            .map_err(|err| err.at(&key.span(), &child_key(self.path, key.get_ref())))
    }

    fn next_value_seed<V: DeserializeSeed<'de>>(&mut self, seed: V) -> Result<V::Value, DeError> {
        let (key, value) = self.pending.take().expect("serde asks for a value after its key");
        let path = child_key(self.path, key.get_ref());
        seed.deserialize(ValueDe { value, path: path.clone(), draw: self.draw })
            .map_err(|err| err.at(&value.span(), &path))
    }
}

struct ArrayAccess<'a, 'i, I: Iterator<Item = (usize, &'a Spanned<DeValue<'i>>)>>
where
    'i: 'a,
{
    items: I,
    path: &'a str,
    draw: Draw,
}

impl<'de, 'a, 'i: 'a, I> de::SeqAccess<'de> for ArrayAccess<'a, 'i, I>
where
    I: Iterator<Item = (usize, &'a Spanned<DeValue<'i>>)>,
{
    type Error = DeError;

    fn next_element_seed<T: DeserializeSeed<'de>>(
        &mut self,
        seed: T,
    ) -> Result<Option<T::Value>, DeError> {
        let Some((idx, value)) = self.items.next() else { return Ok(None) };
        let path = format!("{}[{idx}]", self.path);
        seed.deserialize(ValueDe { value, path: path.clone(), draw: self.draw })
            .map(Some)
            .map_err(|err| err.at(&value.span(), &path))
    }
}

struct VariantAccess<'a, 'i> {
    key: &'a Spanned<DeString<'i>>,
    value: &'a Spanned<DeValue<'i>>,
    path: &'a str,
    draw: Draw,
}

impl<'de, 'a, 'i> de::EnumAccess<'de> for VariantAccess<'a, 'i> {
    type Error = DeError;
    type Variant = ValueDe<'a, 'i>;

    fn variant_seed<S: DeserializeSeed<'de>>(
        self,
        seed: S,
    ) -> Result<(S::Value, Self::Variant), DeError> {
        let path = child_key(self.path, self.key.get_ref());
        let name: StrDeserializer<'_, DeError> = self.key.get_ref().as_ref().into_deserializer();
        let variant = seed.deserialize(name).map_err(|err| err.at(&self.key.span(), &path))?;
        Ok((variant, ValueDe { value: self.value, path, draw: self.draw }))
    }
}

impl<'de> de::VariantAccess<'de> for ValueDe<'_, '_> {
    type Error = DeError;

    fn unit_variant(self) -> Result<(), DeError> {
        Err(self.error("this kind takes no value: write it as a string"))
    }

    fn newtype_variant_seed<T: DeserializeSeed<'de>>(self, seed: T) -> Result<T::Value, DeError> {
        seed.deserialize(self)
    }

    fn tuple_variant<V: Visitor<'de>>(self, _len: usize, visitor: V) -> Result<V::Value, DeError> {
        de::Deserializer::deserialize_any(self, visitor)
    }

    fn struct_variant<V: Visitor<'de>>(
        self,
        _fields: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, DeError> {
        de::Deserializer::deserialize_any(self, visitor)
    }
}
