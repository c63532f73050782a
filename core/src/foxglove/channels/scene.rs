//! The 3D scene of a Tandem run in Foxglove's well-known types: where the
//! robot is (`/tf`: world → base_link → cup) and what is drawn there
//! (`/scene`: the robot's footprint and body, the object on the robot's x
//! axis with the person's hand at its far end (DESIGN §7), the person's
//! force u_h as an arrow at the hand, the robot's path, the control state
//! as a label). Built from the tick records alone, so the live Foxglove
//! stream and a recording show the same scene.
//!
//! The transforms go out every [`TF_EVERY`]-th tick (50 Hz) and the scene
//! every [`SCENE_EVERY`]-th (10 Hz), chosen by the tick's grid index so
//! every client and the recorder pick the same ticks, and both at an
//! encoder's first tick (a recording opens with its scene). The signal channels
//! stay at the full 500 Hz; the 3D panel draws at display rate, and the
//! entities fixed to `base_link` and `cup` move with every transform.

use std::collections::VecDeque;

use serde::Serialize;

use super::well_known::{
    ArrowPrimitive, Color, FrameTransform, KeyValuePair, LinePrimitive, Point3, Pose, Quaternion,
    SceneEntity, SceneUpdate, SizedPrimitive, TextPrimitive, Time, Vector3,
};
use crate::telemetry::TelemetryRecord;

/// Transforms every this many ticks (50 Hz at 2 ms).
pub const TF_EVERY: u64 = 10;
/// A scene every this many ticks (10 Hz at 2 ms).
pub const SCENE_EVERY: u64 = 50;
/// The path keeps this many points (one a scene: a minute at 10 Hz).
pub const PATH_POINTS: usize = 600;
/// The cup's origin in the robot body frame (m): on the front of the
/// trunk, at its height. Illustrative geometry for the 3D view, not a
/// calibration: the controller works in {B} and never uses it.
pub const CUP_IN_BODY: [f64; 3] = [0.32, 0.0, 0.30];
/// The arrow's length per newton of the person's force (m/N).
pub const ARROW_M_PER_N: f64 = 0.02;
/// The arrow's longest shaft (m): 50 N.
const ARROW_MAX_M: f64 = 1.0;
/// Below this force (N) no arrow is drawn.
const ARROW_MIN_N: f64 = 0.05;

/// The Go1's trunk footprint (m, length × width) and body box.
const FOOTPRINT: [f64; 2] = [0.645, 0.28];
const BODY: [f64; 3] = [0.38, 0.22, 0.12];

/// What the scene is built around.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SceneGeometry {
    /// Cup to the person's hand along the object (m, DESIGN §7 `lever_m`).
    pub lever_m: f64,
}

impl Default for SceneGeometry {
    fn default() -> Self {
        Self { lever_m: 0.6 }
    }
}

/// Which scene messages a tick has (see [`SceneEncoder::step`]).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Due {
    /// `/tf`: both transforms, in `transforms`.
    pub tf: bool,
    /// `/scene`, in `scene`.
    pub scene: bool,
}

/// The JSON of a tick's scene messages (buffers cleared by the caller).
#[derive(Debug, Default)]
pub struct SceneMessages {
    /// world → base_link, base_link → cup.
    pub transforms: [Vec<u8>; 2],
    /// The scene update.
    pub scene: Vec<u8>,
}

/// Builds the scene from consecutive records; keeps the path.
#[derive(Debug, Clone)]
pub struct SceneEncoder {
    geometry: SceneGeometry,
    path: VecDeque<Point3>,
    /// No record seen yet: the first one gets the transforms and a scene
    /// whatever its index, so a recording (or a short trial) opens with
    /// its scene.
    fresh: bool,
}

fn rgba(r: f64, g: f64, b: f64, a: f64) -> Color {
    Color { r, g, b, a }
}

fn json<T: Serialize>(out: &mut Vec<u8>, value: &T) {
    // Plain structs of numbers and strings: serialising cannot fail.
    let _ = serde_json::to_writer(out, value);
}

impl SceneEncoder {
    /// An encoder with an empty path.
    #[must_use]
    pub fn new(geometry: SceneGeometry) -> Self {
        Self {
            geometry,
            path: VecDeque::with_capacity(PATH_POINTS),
            fresh: true,
        }
    }

    /// The messages due at `r` (stamped `stamp_ns`, Unix ns), written
    /// into `out`.
    pub fn step(&mut self, r: &TelemetryRecord, stamp_ns: u64, out: &mut SceneMessages) -> Due {
        let first = std::mem::take(&mut self.fresh);
        let due = Due {
            tf: first || r.seq.is_multiple_of(TF_EVERY),
            scene: first || r.seq.is_multiple_of(SCENE_EVERY),
        };
        let stamp = Time::from_ns(stamp_ns);
        if due.tf {
            let [x, y, theta] = r.robot_pose;
            json(
                &mut out.transforms[0],
                &FrameTransform {
                    timestamp: stamp,
                    parent_frame_id: "world",
                    child_frame_id: "base_link",
                    translation: Vector3 { x, y, z: 0.0 },
                    rotation: Quaternion::yaw(theta),
                },
            );
            let [cx, cy, cz] = CUP_IN_BODY;
            json(
                &mut out.transforms[1],
                &FrameTransform {
                    timestamp: stamp,
                    parent_frame_id: "base_link",
                    child_frame_id: "cup",
                    translation: Vector3 {
                        x: cx,
                        y: cy,
                        z: cz,
                    },
                    rotation: Quaternion::yaw(0.0),
                },
            );
        }
        if due.scene {
            if self.path.len() == PATH_POINTS {
                self.path.pop_front();
            }
            self.path.push_back(Point3 {
                x: r.robot_pose[0],
                y: r.robot_pose[1],
                z: 0.01,
            });
            json(&mut out.scene, &self.update(r, stamp));
        }
        due
    }

    fn update(&self, r: &TelemetryRecord, stamp: Time) -> SceneUpdate {
        let entity = |frame_id, id| SceneEntity {
            timestamp: stamp,
            frame_id,
            id,
            lifetime: Time::default(),
            frame_locked: true,
            metadata: Vec::new(),
            arrows: Vec::new(),
            cubes: Vec::new(),
            spheres: Vec::new(),
            cylinders: Vec::new(),
            lines: Vec::new(),
            triangles: Vec::new(),
            texts: Vec::new(),
            models: Vec::new(),
        };
        let lever = self.geometry.lever_m;
        let mut robot = entity("base_link", "robot");
        robot.cubes.push(SizedPrimitive {
            pose: Pose::at(0.0, 0.0, 0.005, 0.0),
            size: Vector3 {
                x: FOOTPRINT[0],
                y: FOOTPRINT[1],
                z: 0.01,
            },
            color: rgba(0.5, 0.5, 0.55, 0.5),
        });
        robot.cubes.push(SizedPrimitive {
            pose: Pose::at(0.0, 0.0, CUP_IN_BODY[2], 0.0),
            size: Vector3 {
                x: BODY[0],
                y: BODY[1],
                z: BODY[2],
            },
            color: rgba(0.2, 0.2, 0.25, 0.9),
        });
        robot.texts.push(TextPrimitive {
            pose: Pose::at(0.0, 0.0, CUP_IN_BODY[2] + 0.25, 0.0),
            billboard: true,
            font_size: 14.0,
            scale_invariant: true,
            color: rgba(1.0, 1.0, 1.0, 1.0),
            text: format!("{} · ζ {:.2}", r.control.as_str(), r.zeta),
        });
        robot.metadata.push(KeyValuePair {
            key: "f_m (N)",
            value: format!("{:.2}", r.f_m),
        });
        let mut object = entity("cup", "object");
        let wood = if r.detached {
            rgba(0.9, 0.2, 0.2, 0.9)
        } else {
            rgba(0.75, 0.55, 0.3, 0.95)
        };
        object.cubes.push(SizedPrimitive {
            pose: Pose::at(lever / 2.0, 0.0, 0.0, 0.0),
            size: Vector3 {
                x: lever,
                y: 0.04,
                z: 0.04,
            },
            color: wood,
        });
        let mut hand = entity("cup", "hand");
        hand.spheres.push(SizedPrimitive {
            pose: Pose::at(lever, 0.0, 0.0, 0.0),
            size: Vector3 {
                x: 0.09,
                y: 0.09,
                z: 0.09,
            },
            color: rgba(0.95, 0.75, 0.6, 1.0),
        });
        let mut force = entity("cup", "force");
        let [fx, fy, _] = r.u_h;
        let magnitude = fx.hypot(fy);
        if magnitude.is_finite() && magnitude >= ARROW_MIN_N {
            let length = (magnitude * ARROW_M_PER_N).min(ARROW_MAX_M);
            force.arrows.push(ArrowPrimitive {
                pose: Pose::at(lever, 0.0, 0.0, fy.atan2(fx)),
                shaft_length: length * 0.8,
                shaft_diameter: 0.015,
                head_length: length * 0.2,
                head_diameter: 0.04,
                color: rgba(0.1, 0.6, 1.0, 1.0),
            });
        }
        force.metadata.push(KeyValuePair {
            key: "u_h (N, N, N m)",
            value: format!("{:.2}, {:.2}, {:.2}", r.u_h[0], r.u_h[1], r.u_h[2]),
        });
        let mut path = entity("world", "path");
        path.frame_locked = false;
        path.lines.push(LinePrimitive {
            kind: 0,
            pose: Pose::at(0.0, 0.0, 0.0, 0.0),
            thickness: 2.0,
            scale_invariant: true,
            points: self.path.iter().copied().collect(),
            color: rgba(0.3, 0.9, 0.4, 1.0),
            colors: Vec::new(),
            indices: Vec::new(),
        });
        SceneUpdate {
            deletions: Vec::new(),
            entities: vec![robot, object, hand, force, path],
        }
    }
}
