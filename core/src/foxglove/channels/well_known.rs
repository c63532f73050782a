//! Foxglove's well-known message types, in their JSON encoding: the
//! 3D panel draws a channel whose schema name is `foxglove.FrameTransform`
//! or `foxglove.SceneUpdate`, and the Log panel `foxglove.Log`, when the
//! message has the fields of Foxglove's schema (foxglove/schemas,
//! `schemas/jsonschema/*.json`). Field names, nesting and the integer
//! enums follow those schemas; only the types Tandem sends are here, and
//! every array a consumer iterates is always written (empty when unused).

use serde::Serialize;

use crate::protocol::schemars::{self, JsonSchema};

/// A time: seconds and nanoseconds since the Unix epoch (`timestamp`), or
/// a duration (`lifetime`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, JsonSchema)]
#[schemars(crate = "schemars")]
pub struct Time {
    /// Whole seconds.
    pub sec: u32,
    /// Nanoseconds within the second.
    pub nsec: u32,
}

impl Time {
    /// The time of `ns` nanoseconds.
    #[must_use]
    pub fn from_ns(ns: u64) -> Self {
        Self {
            sec: u32::try_from(ns / 1_000_000_000).unwrap_or(u32::MAX),
            nsec: (ns % 1_000_000_000) as u32,
        }
    }
}

/// A vector (m).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, JsonSchema)]
#[schemars(crate = "schemars")]
pub struct Vector3 {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
}

/// A rotation as a unit quaternion.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, JsonSchema)]
#[schemars(crate = "schemars")]
pub struct Quaternion {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
    /// w.
    pub w: f64,
}

impl Quaternion {
    /// A turn of `theta` (rad) about z.
    #[must_use]
    pub fn yaw(theta: f64) -> Self {
        let (s, c) = (theta / 2.0).sin_cos();
        Self {
            x: 0.0,
            y: 0.0,
            z: s,
            w: c,
        }
    }
}

/// A position and orientation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, JsonSchema)]
#[schemars(crate = "schemars")]
pub struct Pose {
    /// Position (m).
    pub position: Vector3,
    /// Orientation.
    pub orientation: Quaternion,
}

impl Pose {
    /// At `(x, y, z)`, turned `theta` about z.
    #[must_use]
    pub fn at(x: f64, y: f64, z: f64, theta: f64) -> Self {
        Self {
            position: Vector3 { x, y, z },
            orientation: Quaternion::yaw(theta),
        }
    }
}

/// A colour, components in 0..=1.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, JsonSchema)]
#[schemars(crate = "schemars")]
pub struct Color {
    /// Red.
    pub r: f64,
    /// Green.
    pub g: f64,
    /// Blue.
    pub b: f64,
    /// Alpha.
    pub a: f64,
}

/// `foxglove.FrameTransform`: where `child_frame_id` is in `parent_frame_id`.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
#[schemars(crate = "schemars")]
pub struct FrameTransform {
    /// Time of the transform.
    pub timestamp: Time,
    /// The parent frame.
    pub parent_frame_id: &'static str,
    /// The child frame.
    pub child_frame_id: &'static str,
    /// The child's origin in the parent (m).
    pub translation: Vector3,
    /// The child's orientation in the parent.
    pub rotation: Quaternion,
}

/// An arrow along its pose's +x.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, JsonSchema)]
#[schemars(crate = "schemars")]
pub struct ArrowPrimitive {
    /// Tail and direction.
    pub pose: Pose,
    /// Shaft length (m).
    pub shaft_length: f64,
    /// Shaft diameter (m).
    pub shaft_diameter: f64,
    /// Head length (m).
    pub head_length: f64,
    /// Head diameter (m).
    pub head_diameter: f64,
    /// Colour.
    pub color: Color,
}

/// A box (`cubes`) or an ellipsoid (`spheres`) centred on its pose.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, JsonSchema)]
#[schemars(crate = "schemars")]
pub struct SizedPrimitive {
    /// Centre and orientation.
    pub pose: Pose,
    /// Extent along x, y, z (m).
    pub size: Vector3,
    /// Colour.
    pub color: Color,
}

/// A point (m).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, JsonSchema)]
#[schemars(crate = "schemars")]
pub struct Point3 {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
}

/// A line strip (`type` 0), loop (1) or list of segments (2).
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
#[schemars(crate = "schemars")]
pub struct LinePrimitive {
    /// 0 strip, 1 loop, 2 list.
    #[serde(rename = "type")]
    pub kind: u8,
    /// Origin of the points.
    pub pose: Pose,
    /// Width (m, or pixels when `scale_invariant`).
    pub thickness: f64,
    /// Width in pixels.
    pub scale_invariant: bool,
    /// The points.
    pub points: Vec<Point3>,
    /// Colour of every point (when `colors` is empty).
    pub color: Color,
    /// Per-point colours (empty: `color`).
    pub colors: Vec<Color>,
    /// Point indices (empty: in order).
    pub indices: Vec<u32>,
}

/// A label.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
#[schemars(crate = "schemars")]
pub struct TextPrimitive {
    /// Where.
    pub pose: Pose,
    /// Always faces the camera.
    pub billboard: bool,
    /// Size (m, or pixels when `scale_invariant`).
    pub font_size: f64,
    /// Size in pixels.
    pub scale_invariant: bool,
    /// Colour.
    pub color: Color,
    /// The text.
    pub text: String,
}

/// A cylinder or cone centred on its pose (none sent).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, JsonSchema)]
#[schemars(crate = "schemars")]
pub struct CylinderPrimitive {
    /// Centre and orientation.
    pub pose: Pose,
    /// Extent along x, y, z (m).
    pub size: Vector3,
    /// Bottom diameter as a share of `size`.
    pub bottom_scale: f64,
    /// Top diameter as a share of `size`.
    pub top_scale: f64,
    /// Colour.
    pub color: Color,
}

/// Triangles (none sent).
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
#[schemars(crate = "schemars")]
pub struct TriangleListPrimitive {
    /// Origin of the points.
    pub pose: Pose,
    /// Vertices, three a triangle.
    pub points: Vec<Point3>,
    /// Colour (when `colors` is empty).
    pub color: Color,
    /// Per-vertex colours.
    pub colors: Vec<Color>,
    /// Vertex indices (empty: in order).
    pub indices: Vec<u32>,
}

/// A mesh by URL or inline data (none sent).
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
#[schemars(crate = "schemars")]
pub struct ModelPrimitive {
    /// Where.
    pub pose: Pose,
    /// Scale along x, y, z.
    pub scale: Vector3,
    /// Colour (with `override_color`).
    pub color: Color,
    /// Draw in `color` instead of the mesh's own.
    pub override_color: bool,
    /// Where the mesh is.
    pub url: String,
    /// Its media type.
    pub media_type: String,
    /// The mesh itself, base64.
    pub data: String,
}

/// A key and a value.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
#[schemars(crate = "schemars")]
pub struct KeyValuePair {
    /// Key.
    pub key: &'static str,
    /// Value.
    pub value: String,
}

/// One thing in the scene, drawn in `frame_id`; an entity replaces the
/// last one of its `id`.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
#[schemars(crate = "schemars")]
pub struct SceneEntity {
    /// Time of the entity.
    pub timestamp: Time,
    /// The frame its primitives are in.
    pub frame_id: &'static str,
    /// Its id (replaces the entity of the same id).
    pub id: &'static str,
    /// How long it lives (zero: until replaced).
    pub lifetime: Time,
    /// Moves with its frame after `timestamp`.
    pub frame_locked: bool,
    /// Free-form facts shown on hover.
    pub metadata: Vec<KeyValuePair>,
    /// Arrows.
    pub arrows: Vec<ArrowPrimitive>,
    /// Boxes.
    pub cubes: Vec<SizedPrimitive>,
    /// Ellipsoids.
    pub spheres: Vec<SizedPrimitive>,
    /// Cylinders (none sent).
    pub cylinders: Vec<CylinderPrimitive>,
    /// Lines.
    pub lines: Vec<LinePrimitive>,
    /// Triangle lists (none sent).
    pub triangles: Vec<TriangleListPrimitive>,
    /// Labels.
    pub texts: Vec<TextPrimitive>,
    /// Meshes (none sent).
    pub models: Vec<ModelPrimitive>,
}

/// A removal (none sent; the list is always empty).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, JsonSchema)]
#[schemars(crate = "schemars")]
pub struct SceneEntityDeletion {
    /// Time of the deletion.
    pub timestamp: Time,
    /// 0 the entity `id`, 1 every entity.
    #[serde(rename = "type")]
    pub kind: u8,
    /// The entity.
    pub id: &'static str,
}

/// `foxglove.SceneUpdate`.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
#[schemars(crate = "schemars")]
pub struct SceneUpdate {
    /// Removals, before the entities.
    pub deletions: Vec<SceneEntityDeletion>,
    /// New and replaced entities.
    pub entities: Vec<SceneEntity>,
}

/// `foxglove.Log`: levels 1 debug, 2 info, 3 warning, 4 error, 5 fatal.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
#[schemars(crate = "schemars")]
pub struct Log {
    /// Time of the line.
    pub timestamp: Time,
    /// Level (1 debug … 5 fatal).
    pub level: u8,
    /// The line.
    pub message: String,
    /// Who wrote it (the event's kind).
    pub name: String,
    /// Source file (empty).
    pub file: &'static str,
    /// Source line (0).
    pub line: u32,
}
