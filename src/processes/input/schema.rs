//! Self-contained JSON Schemas from utoipa's `ToSchema`: the root schema plus its dependencies
//! under `$defs`, with `#/components/schemas/` references rewritten to `#/$defs/`.

use serde_json::{Map, Value};
use utoipa::openapi::schema::{ObjectBuilder, OneOfBuilder, Type};
use utoipa::openapi::{Ref, RefOr, Schema};
use utoipa::ToSchema;

/// The schema of a member that is one of `names` (described by `description`) or an object of
/// the named schema `reference`.
pub fn name_or_object_schema(
    names: &[&'static str],
    description: &str,
    reference: &str,
) -> RefOr<Schema> {
    let named = ObjectBuilder::new()
        .schema_type(Type::String)
        .enum_values(Some(names.iter().copied()))
        .description(Some(description));
    OneOfBuilder::new()
        .item(named)
        .item(Ref::from_schema_name(reference))
        .into()
}

/// The JSON Schema of `T` with every referenced type under `$defs`.
pub fn json_schema<T: ToSchema>() -> Value {
    let mut deps: Vec<(String, RefOr<Schema>)> = Vec::new();
    T::schemas(&mut deps);
    let mut root = serde_json::to_value(T::schema()).unwrap_or(Value::Null);
    let mut defs = Map::new();
    for (name, schema) in deps {
        let mut schema = serde_json::to_value(schema).unwrap_or(Value::Null);
        refine(&name, &mut schema);
        defs.insert(name, schema);
    }
    if let Value::Object(map) = &mut root {
        if !defs.is_empty() {
            map.insert("$defs".into(), Value::Object(defs));
        }
        map.insert(
            "$schema".into(),
            Value::String("https://json-schema.org/draft/2020-12/schema".into()),
        );
    }
    rewrite_refs(&mut root);
    merge_all_of(&mut root);
    root
}

/// What a type's derived schema cannot say: a structure is exactly one of a tower, an SDOF, a
/// monopile or an ElastoDyn tower.
pub fn refine(name: &str, schema: &mut Value) {
    if name == "StructureInput" {
        let one_of: Vec<Value> = ["tower", "sdof", "monopile", "elastodyn"]
            .iter()
            .map(|member| serde_json::json!({ "required": [member] }))
            .collect();
        schema["oneOf"] = Value::Array(one_of);
    }
}

/// A root `allOf` of objects (a results document that flattens its study's outcome) merged
/// into one object schema, so that the root lists its properties.
fn merge_all_of(root: &mut Value) {
    let Some(Value::Array(parts)) = root.as_object_mut().and_then(|m| m.remove("allOf")) else {
        return;
    };
    let defs = root["$defs"].as_object().cloned().unwrap_or_default();
    let mut properties = Map::new();
    let mut required: Vec<Value> = Vec::new();
    for part in parts {
        let part = match part["$ref"]
            .as_str()
            .and_then(|r| r.strip_prefix("#/$defs/"))
        {
            Some(name) => defs.get(name).cloned().unwrap_or(Value::Null),
            None => part,
        };
        if let Some(p) = part["properties"].as_object() {
            properties.extend(p.clone());
        }
        if let Some(r) = part["required"].as_array() {
            required.extend(r.iter().cloned());
        }
    }
    if let Value::Object(map) = root {
        map.insert("type".into(), Value::String("object".into()));
        map.insert("properties".into(), Value::Object(properties));
        map.insert("required".into(), Value::Array(required));
    }
}

fn rewrite_refs(value: &mut Value) {
    match value {
        Value::Object(map) => {
            if let Some(Value::String(r)) = map.get_mut("$ref") {
                if let Some(name) = r.strip_prefix("#/components/schemas/") {
                    *r = format!("#/$defs/{name}");
                }
            }
            map.values_mut().for_each(rewrite_refs);
        }
        Value::Array(items) => items.iter_mut().for_each(rewrite_refs),
        _ => {}
    }
}

/// A copy of `schema` with every `#/$defs/` reference replaced by its definition, so that a
/// part of the schema (one input) stands alone. The input types are not recursive; a depth
/// guard keeps a future recursive one from looping.
pub fn inline_refs(schema: &Value, defs: &Map<String, Value>) -> Value {
    fn walk(v: &Value, defs: &Map<String, Value>, depth: usize) -> Value {
        if depth > 32 {
            return v.clone();
        }
        match v {
            Value::Object(map) => {
                if let Some(Value::String(r)) = map.get("$ref") {
                    if let Some(def) = r.strip_prefix("#/$defs/").and_then(|n| defs.get(n)) {
                        return walk(def, defs, depth + 1);
                    }
                }
                Value::Object(
                    map.iter()
                        .filter(|(k, _)| k.as_str() != "$defs")
                        .map(|(k, x)| (k.clone(), walk(x, defs, depth + 1)))
                        .collect(),
                )
            }
            Value::Array(items) => {
                Value::Array(items.iter().map(|x| walk(x, defs, depth + 1)).collect())
            }
            other => other.clone(),
        }
    }
    walk(schema, defs, 0)
}
