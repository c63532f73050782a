//! The wire contract, written once: every REST request and
//! reply body, every WebSocket message and the error body, as serde types.
//! The server's handlers build their replies from these types and parse
//! their requests into them; the dashboard sends and reads the same types,
//! and its fake server answers with them, so neither side can send a field
//! the other does not know. The JSON Schemas of the OpenAPI document
//! (`GET /api/openapi.json`) and of the recorder's MCAP channels are
//! generated from the types ([`schema_for`], [`reply_schema_for`]), and
//! [`conformance::check`] holds a JSON value to a schema with
//! `additionalProperties: false` semantics, which is how the tests catch a
//! field added on one side only.
//!
//! One file per area, named after the routes: [`control`], [`params`],
//! [`state`], [`preflight`], [`shadow`], [`sign_check`], [`sim`], [`experiments`], [`recordings`], [`calibration`], [`ws`], [`error`].
//! Types that already lived in the core (the tick record, the parameters,
//! the e-stop press, the run spec…) derive their schemas where they are
//! and are re-exported here. Wire names are the ones docs/server.md
//! documents; changing one is a breaking change of the API.

pub mod calibration;
pub mod conformance;
pub mod control;
pub mod drive;
pub mod error;
pub mod experiments;
pub mod params;
pub mod preflight;
pub mod recordings;
pub mod routes;
pub mod shadow;
pub mod sign_check;
pub mod sim;
pub mod state;
pub mod trial;
pub mod ws;

pub use schemars;
use schemars::generate::{Contract, SchemaSettings};
use schemars::{JsonSchema, SchemaGenerator};
use serde_json::Value;

/// JSON Schema 2020-12 settings for `contract`, definitions kept under
/// `$defs` (a standalone schema) or `definitions_path` (OpenAPI's
/// `#/components/schemas/`).
#[must_use]
pub fn settings(contract: Contract, definitions_path: &str) -> SchemaSettings {
    let definitions_path = definitions_path.to_owned();
    SchemaSettings::draft2020_12().with(|s| {
        s.contract = contract;
        s.definitions_path = definitions_path.into();
    })
}

/// A standalone schema of `T` as a request body (what the reader accepts:
/// fields with defaults are optional).
#[must_use]
pub fn schema_for<T: JsonSchema>() -> Value {
    SchemaGenerator::new(settings(Contract::Deserialize, "/$defs/"))
        .into_root_schema_for::<T>()
        .to_value()
}

/// A standalone schema of `T` as a reply (what the writer sends: every
/// field it always writes is required).
#[must_use]
pub fn reply_schema_for<T: JsonSchema>() -> Value {
    SchemaGenerator::new(settings(Contract::Serialize, "/$defs/"))
        .into_root_schema_for::<T>()
        .to_value()
}

#[cfg(test)]
mod tests;
