//! Parse, don't validate later: raw JSON → typed inputs, with every error located by JSON
//! pointer into the request body (`/inputs/...`).

use std::fmt;
use std::marker::PhantomData;

use serde::de::{self, DeserializeOwned, MapAccess, Visitor};
use serde::{Deserialize, Deserializer};
use serde_json::Value;

use crate::problem::FieldError;
use crate::processes::process::ProcessError;

/// Escapes one JSON-pointer reference token (RFC 6901).
pub fn escape_token(token: &str) -> String {
    token.replace('~', "~0").replace('/', "~1")
}

/// Deserialises `inputs` into `T`; a type error, unknown or missing field becomes a field error
/// whose pointer names the member itself.
pub fn parse<T: DeserializeOwned>(inputs: &Value) -> Result<T, ProcessError> {
    if !inputs.is_object() {
        return Err(ProcessError::field(
            "/inputs",
            format!("must be a JSON object, got {}", json_kind(inputs)),
        ));
    }
    serde_path_to_error::deserialize::<_, T>(inputs).map_err(|err| {
        let mut pointer = String::from("/inputs");
        for segment in err.path().iter() {
            use serde_path_to_error::Segment;
            let token = match segment {
                Segment::Seq { index } => index.to_string(),
                Segment::Map { key } => key.clone(),
                Segment::Enum { variant } => variant.clone(),
                Segment::Unknown => continue,
            };
            pointer.push('/');
            pointer.push_str(&escape_token(&token));
        }
        let message = err.inner().to_string();
        // serde reports a missing field at the enclosing object: point at the member itself.
        if let Some(rest) = message.strip_prefix("missing field `") {
            if let Some(name) = rest.split('`').next() {
                pointer.push('/');
                pointer.push_str(&escape_token(name));
            }
        }
        ProcessError::field(pointer, message)
    })
}

/// Deserialises a member that is a name or an object: `name` reads the string (its error is
/// the problem's message), `object` wraps what the object deserialises to; `expecting` says
/// what was expected when it is neither.
pub fn name_or_object<'de, D, T, O>(
    deserializer: D,
    expecting: &str,
    name: impl FnOnce(&str) -> Result<T, String>,
    object: impl FnOnce(O) -> T,
) -> Result<T, D::Error>
where
    D: Deserializer<'de>,
    O: Deserialize<'de>,
{
    struct Either<'a, N, B, T, O> {
        expecting: &'a str,
        name: N,
        object: B,
        types: PhantomData<(T, O)>,
    }
    impl<'de, N, B, T, O> Visitor<'de> for Either<'_, N, B, T, O>
    where
        N: FnOnce(&str) -> Result<T, String>,
        B: FnOnce(O) -> T,
        O: Deserialize<'de>,
    {
        type Value = T;
        fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
            f.write_str(self.expecting)
        }
        fn visit_str<E: de::Error>(self, v: &str) -> Result<T, E> {
            (self.name)(v).map_err(E::custom)
        }
        fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<T, A::Error> {
            O::deserialize(de::value::MapAccessDeserializer::new(map)).map(self.object)
        }
    }
    deserializer.deserialize_any(Either {
        expecting,
        name,
        object,
        types: PhantomData,
    })
}

fn json_kind(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

/// Collects field errors so a user learns of every bad input at once.
#[derive(Debug, Default)]
pub struct Checks {
    errors: Vec<FieldError>,
}

impl Checks {
    pub fn new() -> Self {
        Self::default()
    }

    /// Records an error at `pointer`.
    pub fn error(&mut self, pointer: impl Into<String>, message: impl Into<String>) {
        self.errors.push(FieldError::new(pointer, message));
    }

    fn finite(&mut self, pointer: &str, value: f64) -> bool {
        if value.is_finite() {
            true
        } else {
            self.error(pointer, format!("must be a finite number, got {value}"));
            false
        }
    }

    /// value > 0.
    pub fn positive(&mut self, pointer: &str, value: f64) {
        if self.finite(pointer, value) && value <= 0.0 {
            self.error(pointer, format!("must be positive, got {value}"));
        }
    }

    /// value ≥ 0.
    pub fn non_negative(&mut self, pointer: &str, value: f64) {
        if self.finite(pointer, value) && value < 0.0 {
            self.error(pointer, format!("must not be negative, got {value}"));
        }
    }

    /// Any finite value.
    pub fn finite_value(&mut self, pointer: &str, value: f64) {
        self.finite(pointer, value);
    }

    /// lower < value < upper.
    pub fn open_range(&mut self, pointer: &str, value: f64, lower: f64, upper: f64) {
        if self.finite(pointer, value) && !(value > lower && value < upper) {
            self.error(
                pointer,
                format!("must lie strictly between {lower} and {upper}, got {value}"),
            );
        }
    }

    /// lower < value ≤ upper, the upper end being a stated limit.
    pub fn positive_at_most(&mut self, pointer: &str, value: f64, limit: f64) {
        if self.finite(pointer, value) {
            if value <= 0.0 {
                self.error(pointer, format!("must be positive, got {value}"));
            } else if value > limit {
                self.error(pointer, format!("{value} exceeds the limit of {limit}"));
            }
        }
    }

    /// An integer count in [lower, limit].
    pub fn count(&mut self, pointer: &str, value: u64, lower: u64, limit: u64) {
        if value < lower {
            self.error(pointer, format!("must be at least {lower}, got {value}"));
        } else if value > limit {
            self.error(pointer, format!("{value} exceeds the limit of {limit}"));
        }
    }

    /// Records `message` at `{prefix}/{name}` for every member given.
    pub fn refuse(&mut self, prefix: &str, members: &[(&str, bool)], message: &str) {
        for (name, given) in members {
            if *given {
                self.error(format!("{prefix}/{name}"), message);
            }
        }
    }

    pub fn is_empty(&self) -> bool {
        self.errors.is_empty()
    }

    /// Problems recorded so far.
    pub fn len(&self) -> usize {
        self.errors.len()
    }

    /// `Ok` when nothing was recorded.
    pub fn finish(self) -> Result<(), ProcessError> {
        if self.errors.is_empty() {
            Ok(())
        } else {
            Err(ProcessError::InvalidInputs(self.errors))
        }
    }
}
