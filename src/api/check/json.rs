//! JSON text into request types, every error with the pointer of its field: a 400 for text that
//! is not JSON, a 422 for JSON of the wrong shape, with a `null` or with a key given twice.

use std::borrow::Cow;
use std::collections::HashSet;
use std::fmt;

use axum::http::StatusCode;
use serde::de::{self, DeserializeOwned, DeserializeSeed, IgnoredAny, MapAccess, SeqAccess, Visitor};
use serde_json::Value;

use crate::api::error::{FieldProblem, Pointer, Problem};

/// Parses a JSON body: 400 when it is not JSON, 422 (with the field's pointer) when it is JSON of
/// the wrong shape, holds a `null` or gives a key twice in one object. On the way to success one
/// plain parse and one walk for nulls and repeated keys; only a failed parse checks the syntax
/// alone, to tell the two apart (so a truncated body is always a 400), then walks, and pays for a
/// second pass that tracks the path to the offending field.
pub fn parse<T: DeserializeOwned>(bytes: &[u8]) -> Result<T, Problem> {
    let plain = match serde_json::from_slice(bytes) {
        Ok(value) => return refuse_null_and_repeated_keys(bytes).map(|()| value),
        Err(error) => error,
    };
    serde_json::from_slice::<IgnoredAny>(bytes)
        .map_err(|error| Problem::new(StatusCode::BAD_REQUEST, format!("the body is not valid JSON: {error}")))?;
    refuse_null_and_repeated_keys(bytes)?;
    let problem = match serde_path_to_error::deserialize::<_, T>(&mut serde_json::Deserializer::from_slice(bytes)) {
        Err(error) => FieldProblem::new(pointer(error.path()), error.into_inner().to_string()),
        // The tracked pass fails where the plain one did; were it not to, the plain error stands.
        Ok(_) => FieldProblem::new(Pointer::root(), plain.to_string()),
    };
    Err(Problem::invalid(vec![problem]))
}

/// A 422 at the first `null` of a well-formed JSON body (no field takes it: a field left out takes
/// its default), or at the second of two members of one object with the same key (JSON parsers
/// differ on which one wins, so neither does). Every object of the body is held to it, in the
/// key-discriminated forms and in a batch's items too.
fn refuse_null_and_repeated_keys(bytes: &[u8]) -> Result<(), Problem> {
    let mut walk = Walk::default();
    let walked = DeserializeSeed::deserialize(&mut walk, &mut serde_json::Deserializer::from_slice(bytes));
    match (walked, walk.found) {
        (Err(_), Some((pointer, detail))) => Err(Problem::invalid(vec![FieldProblem::new(pointer, detail)])),
        // Well-formed JSON (the caller checked) walks to its end when it has neither.
        _ => Ok(()),
    }
}

/// A walk over a JSON value that stops at its first `null` or repeated key, keeping the path to
/// where it is (the pointer is only written out for what it found). Its keys borrow the body
/// where they have no escape.
#[derive(Default)]
struct Walk<'de> {
    path: Vec<Segment<'de>>,
    found: Option<(Pointer, String)>,
}

/// One step of a path into a JSON value.
enum Segment<'de> {
    Key(Cow<'de, str>),
    Index(usize),
}

impl Walk<'_> {
    /// Stops the walk at the current path with `detail`.
    fn stop<E: de::Error>(&mut self, detail: &str) -> E {
        let pointer = self.path.iter().fold(Pointer::root(), |pointer, segment| match segment {
            Segment::Key(key) => pointer.field(key),
            Segment::Index(index) => pointer.index(*index),
        });
        self.found = Some((pointer, detail.to_owned()));
        E::custom("stopped")
    }
}

impl<'de> DeserializeSeed<'de> for &mut Walk<'de> {
    type Value = ();

    fn deserialize<D: serde::Deserializer<'de>>(self, deserializer: D) -> Result<(), D::Error> {
        deserializer.deserialize_any(self)
    }
}

/// Keys seen in one object: a short list, then a set once the object is large, so that a body of
/// one huge object costs no more than its length.
#[derive(Default)]
struct Keys<'de> {
    list: Vec<Cow<'de, str>>,
    set: HashSet<Cow<'de, str>>,
}

impl<'de> Keys<'de> {
    /// Keys an object may have before they are kept in a set.
    const LISTED: usize = 16;

    /// Whether `key` is new.
    fn insert(&mut self, key: Cow<'de, str>) -> bool {
        if self.set.is_empty() && self.list.len() < Self::LISTED {
            if self.list.contains(&key) {
                return false;
            }
            self.list.push(key);
            return true;
        }
        self.set.extend(self.list.drain(..));
        self.set.insert(key)
    }
}

impl<'de> Visitor<'de> for &mut Walk<'de> {
    type Value = ();

    fn expecting(&self, formatter: &mut fmt::Formatter) -> fmt::Result {
        formatter.write_str("any JSON value")
    }

    fn visit_unit<E: de::Error>(self) -> Result<(), E> {
        Err(self.stop("null is not a value here: leave the field out to take its default"))
    }

    fn visit_bool<E>(self, _: bool) -> Result<(), E> {
        Ok(())
    }

    fn visit_i64<E>(self, _: i64) -> Result<(), E> {
        Ok(())
    }

    fn visit_u64<E>(self, _: u64) -> Result<(), E> {
        Ok(())
    }

    fn visit_f64<E>(self, _: f64) -> Result<(), E> {
        Ok(())
    }

    fn visit_str<E>(self, _: &str) -> Result<(), E> {
        Ok(())
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<(), A::Error> {
        for index in 0.. {
            self.path.push(Segment::Index(index));
            let more = seq.next_element_seed(&mut *self)?.is_some();
            self.path.pop();
            if !more {
                break;
            }
        }
        Ok(())
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<(), A::Error> {
        let mut keys = Keys::default();
        while let Some(key) = map.next_key_seed(Key)? {
            let new = keys.insert(key.clone());
            self.path.push(Segment::Key(key));
            if !new {
                return Err(self.stop("this key is given twice in its object: give it once"));
            }
            map.next_value_seed(&mut *self)?;
            self.path.pop();
        }
        Ok(())
    }
}

/// An object's key, borrowed from the body where it has no escape.
struct Key;

impl<'de> DeserializeSeed<'de> for Key {
    type Value = Cow<'de, str>;

    fn deserialize<D: serde::Deserializer<'de>>(self, deserializer: D) -> Result<Cow<'de, str>, D::Error> {
        deserializer.deserialize_str(self)
    }
}

impl<'de> Visitor<'de> for Key {
    type Value = Cow<'de, str>;

    fn expecting(&self, formatter: &mut fmt::Formatter) -> fmt::Result {
        formatter.write_str("a key")
    }

    fn visit_borrowed_str<E>(self, key: &'de str) -> Result<Cow<'de, str>, E> {
        Ok(Cow::Borrowed(key))
    }

    fn visit_str<E>(self, key: &str) -> Result<Cow<'de, str>, E> {
        Ok(Cow::Owned(key.to_owned()))
    }
}

/// Deserializes a JSON value (without copying it): 422 with the pointer of the offending field.
pub fn from_value<T: DeserializeOwned>(value: &Value) -> Result<T, Problem> {
    serde_path_to_error::deserialize(value).map_err(|error| {
        let pointer = pointer(error.path());
        Problem::invalid(vec![FieldProblem::new(pointer, error.into_inner().to_string())])
    })
}

/// The JSON pointer (RFC 6901) of a serde path.
fn pointer(path: &serde_path_to_error::Path) -> Pointer {
    use serde_path_to_error::Segment;
    path.iter().fold(Pointer::root(), |pointer, segment| match segment {
        Segment::Seq { index } => pointer.index(*index),
        Segment::Map { key } => pointer.field(key),
        Segment::Enum { variant } => pointer.field(variant),
        Segment::Unknown => pointer,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_null_anywhere_is_refused_at_its_pointer() {
        let refused =
            |body: &str| parse::<Value>(body.as_bytes()).unwrap_err().document().errors[0].pointer.as_str().to_owned();
        assert_eq!(refused(r#"{"a": {"b": [1, null]}}"#), "/a/b/1");
        assert_eq!(refused("null"), "");
        assert!(parse::<Value>(br#"{"a": "null", "b": "x\"null"}"#).is_ok());
        assert!(parse::<Value>(br#"{"nullable": 1}"#).is_ok());
    }

    #[test]
    fn a_key_given_twice_is_refused_at_its_pointer_wherever_it_is() {
        let refused = |body: &str| {
            let document = parse::<Value>(body.as_bytes()).unwrap_err().document();
            assert_eq!(document.status, 422);
            assert!(document.errors[0].detail.contains("given twice"), "{:?}", document.errors);
            document.errors[0].pointer.as_str().to_owned()
        };
        assert_eq!(refused(r#"{"velocity": {"east_mps": 50, "east_mps": 0}}"#), "/velocity/east_mps");
        assert_eq!(refused(r#"{"items": [{"a": 1}, {"request": {"b": 1, "c": 2, "b": 3}}]}"#), "/items/1/request/b");
        assert_eq!(refused(r#"{"a~b/c": 1, "a~b/c": 2}"#), "/a~0b~1c");
        // A key escaped differently is the same key.
        assert_eq!(refused(r#"{"mass_kg": 1, "mass\u005fkg": 2}"#), "/mass_kg");
        // In a large object too.
        let members: Vec<String> = (0..100).map(|i| format!("\"k{i}\": {i}")).chain(["\"k7\": 0".into()]).collect();
        assert_eq!(refused(&format!("{{{}}}", members.join(", "))), "/k7");
        // The same key in two objects is no repetition.
        assert!(parse::<Value>(br#"{"a": {"x": 1}, "b": {"x": 1}, "x": [{"x": 1}, {"x": 2}]}"#).is_ok());
    }

    #[test]
    fn one_rule_whatever_the_type_the_field_wanted() {
        // A typed request with a repeated key is refused by the same rule, not by its own parser.
        let document =
            parse::<std::collections::HashMap<String, f64>>(br#"{"a": 1, "a": "x"}"#).unwrap_err().document();
        assert_eq!((document.errors[0].pointer.as_str(), document.errors[0].detail.contains("twice")), ("/a", true));
    }

    #[test]
    fn pointers_escape_their_segments() {
        let result: Result<std::collections::HashMap<String, Vec<f64>>, _> = parse(br#"{"a/b": [1, "x"]}"#);
        let document = result.unwrap_err().document();
        assert_eq!(document.errors[0].pointer.as_str(), "/a~1b/1");
    }
}
