//! The ROS transform tree of a log (`tf2_msgs/msg/TFMessage` on `/tf_static` and `/tf`,
//! conventions §4 "Mounting"): the rotation between two frames, for the IMU's mounting in the
//! body of the attitude source.
//!
//! Each transform gives the pose of `child_frame_id` in `header.frame_id`; only its rotation is
//! kept, `C_child^parent` in the frames' own (FLU, REP-103) axes. A static transform (from
//! `/tf_static`) is kept as first given; a dynamic one only for a child no static one names, as
//! first seen. A quaternion that is not finite or whose norm is off by more than 1 % is
//! rejected and counted; the others are normalised.

use std::collections::{BTreeSet, HashMap};

use nalgebra::{Matrix3, Quaternion, UnitQuaternion};

use super::{Input, LogInfo};
use crate::error::Result;
use crate::msg::RosMessage;
use crate::msg::ros::TfMessage;

/// Longest chain of frames walked from a frame towards the root (a loop stops there).
const MAX_DEPTH: usize = 64;
/// Most frames kept (a larger tree is cut there, counted).
const MAX_FRAMES: usize = 10_000;
/// Most messages of `/tf` read (its rate can be high; static mountings come early).
const MAX_DYNAMIC_MESSAGES: usize = 1000;

/// The schema names of a transform channel.
pub fn is_tf_schema(name: &str) -> bool {
    matches!(name, "tf2_msgs/msg/TFMessage" | "tf2_msgs/TFMessage")
}

/// A frame's parent and the rotation `C_child^parent`.
#[derive(Clone, Debug, PartialEq)]
struct Edge {
    parent: String,
    rotation: Matrix3<f64>,
    is_static: bool,
}

/// The rotations of a transform tree.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TransformTree {
    edges: HashMap<String, Edge>,
    /// Transforms rejected: a non-finite or non-unit quaternion, an empty frame name, a frame
    /// its own parent, or beyond `MAX_FRAMES` (10 000) frames.
    pub rejected: u64,
    /// Messages that did not decode.
    pub undecodable: u64,
}

/// A frame name without ROS 1's leading slash.
fn frame(name: &str) -> &str {
    name.trim_start_matches('/')
}

impl TransformTree {
    /// Adds the transforms of one message.
    pub fn add(&mut self, msg: &TfMessage, is_static: bool) {
        for t in &msg.transforms {
            let (child, parent) = (frame(&t.child_frame_id), frame(&t.header.frame_id));
            let q = t.transform.rotation;
            let q = Quaternion::new(q.w, q.x, q.y, q.z);
            let norm = q.norm();
            let usable = norm.is_finite()
                && (norm - 1.0).abs() <= 0.01
                && !child.is_empty()
                && !parent.is_empty()
                && child != parent;
            let known = self.edges.get(child);
            let replace = match known {
                None => self.edges.len() < MAX_FRAMES,
                Some(e) => is_static && !e.is_static,
            };
            if !usable || (known.is_none() && !replace) {
                self.rejected += 1;
                continue;
            }
            if replace {
                let rotation = *UnitQuaternion::from_quaternion(q)
                    .to_rotation_matrix()
                    .matrix();
                self.edges.insert(
                    child.to_owned(),
                    Edge {
                        parent: parent.to_owned(),
                        rotation,
                        is_static,
                    },
                );
            }
        }
    }

    /// Adds the message `data` (CDR); an undecodable one is counted.
    pub fn add_bytes(&mut self, data: &[u8], is_static: bool) {
        match TfMessage::decode(data) {
            Ok(msg) => self.add(&msg, is_static),
            Err(_) => self.undecodable += 1,
        }
    }

    /// Number of frames with a parent.
    pub fn len(&self) -> usize {
        self.edges.len()
    }

    /// Whether the tree is empty.
    pub fn is_empty(&self) -> bool {
        self.edges.is_empty()
    }

    /// The frames from `name` towards the root with `C_name^frame` of each, stopping at a loop
    /// or after [`MAX_DEPTH`] steps.
    fn ancestors(&self, name: &str) -> Vec<(String, Matrix3<f64>)> {
        let mut out = vec![(name.to_owned(), Matrix3::identity())];
        let mut seen = BTreeSet::from([name.to_owned()]);
        while out.len() <= MAX_DEPTH {
            let Some((last, c)) = out.last() else { break };
            let Some(edge) = self.edges.get(last) else {
                break;
            };
            if !seen.insert(edge.parent.clone()) {
                break;
            }
            let next = edge.rotation * c;
            out.push((edge.parent.clone(), next));
        }
        out
    }

    /// The rotation `C_from^to` and the frames of the chain, or `None` when the tree does not
    /// connect them.
    pub fn rotation(&self, from: &str, to: &str) -> Option<(Matrix3<f64>, Vec<String>)> {
        let (from, to) = (frame(from), frame(to));
        let up = self.ancestors(from);
        let down = self.ancestors(to);
        for (i, (name, c_from)) in up.iter().enumerate() {
            if let Some(j) = down.iter().position(|(n, _)| n == name) {
                let c_to = &down[j].1;
                let mut chain: Vec<String> = up[..=i].iter().map(|(n, _)| n.clone()).collect();
                chain.extend(down[..j].iter().rev().map(|(n, _)| n.clone()));
                return Some((c_to.transpose() * c_from, chain));
            }
        }
        None
    }
}

/// The transform tree of the log's `/tf_static` and `/tf` channels (any topic whose schema is
/// a `TFMessage`; static when the topic ends in `tf_static`), or `None` when it has none.
pub fn read_tree(input: &Input) -> Result<Option<TransformTree>> {
    let channels = tf_channels(input.info());
    if channels.is_empty() {
        return Ok(None);
    }
    let mut tree = TransformTree::default();
    let mut dynamic = 0;
    for item in input.channel_stream(channels.keys().copied().collect())? {
        let msg = item?.message;
        let is_static = channels.get(&msg.channel_id).copied().unwrap_or(false);
        if !is_static {
            dynamic += 1;
            if dynamic > MAX_DYNAMIC_MESSAGES {
                continue;
            }
        }
        tree.add_bytes(&msg.data, is_static);
    }
    Ok(Some(tree))
}

/// The transform channels of a log: id → static.
fn tf_channels(info: &LogInfo) -> HashMap<u16, bool> {
    info.channels
        .values()
        .filter(|c| is_tf_schema(&c.schema_name) && c.message_encoding == "cdr")
        .map(|c| (c.id, c.topic.trim_end_matches('/').ends_with("tf_static")))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::msg::ros::{Header, Quaternion as RosQuaternion, Transform, TransformStamped};

    fn t(parent: &str, child: &str, axis: [f64; 3], deg: f64) -> TransformStamped {
        let q = UnitQuaternion::from_axis_angle(
            &nalgebra::Unit::new_normalize(nalgebra::Vector3::from(axis)),
            deg.to_radians(),
        );
        TransformStamped {
            header: Header {
                frame_id: parent.to_owned(),
                ..Header::default()
            },
            child_frame_id: child.to_owned(),
            transform: Transform {
                rotation: RosQuaternion {
                    x: q.i,
                    y: q.j,
                    z: q.k,
                    w: q.w,
                },
                ..Transform::default()
            },
        }
    }

    #[test]
    fn chains_compose_through_a_common_ancestor() {
        let mut tree = TransformTree::default();
        let msg = TfMessage {
            transforms: vec![
                t("base_link", "imu_mount", [1.0, 0.0, 0.0], 90.0),
                t("/imu_mount", "imu_link", [0.0, 0.0, 1.0], 30.0),
                t("base_link", "gps", [0.0, 1.0, 0.0], 10.0),
            ],
        };
        tree.add(&msg, true);
        let (c, chain) = tree.rotation("imu_link", "base_link").unwrap();
        let want =
            nalgebra::Rotation3::from_axis_angle(&nalgebra::Vector3::x_axis(), 90f64.to_radians())
                * nalgebra::Rotation3::from_axis_angle(
                    &nalgebra::Vector3::z_axis(),
                    30f64.to_radians(),
                );
        assert!((c - want.matrix()).abs().max() < 1e-12);
        assert_eq!(chain, ["imu_link", "imu_mount", "base_link"]);
        // Through the root and back down: C_imu^gps = C_base^gps C_imu^base.
        let (c, chain) = tree.rotation("imu_link", "gps").unwrap();
        let gps =
            nalgebra::Rotation3::from_axis_angle(&nalgebra::Vector3::y_axis(), 10f64.to_radians());
        assert!((c - gps.matrix().transpose() * want.matrix()).abs().max() < 1e-12);
        assert_eq!(chain, ["imu_link", "imu_mount", "base_link", "gps"]);
        assert!(tree.rotation("imu_link", "odom").is_none());
    }

    #[test]
    fn loops_bad_quaternions_and_dynamic_overrides_are_handled() {
        let mut tree = TransformTree::default();
        let mut bad = t("a", "b", [1.0, 0.0, 0.0], 10.0);
        bad.transform.rotation.w = 3.0;
        let mut nan = t("a", "c", [1.0, 0.0, 0.0], 10.0);
        nan.transform.rotation.x = f64::NAN;
        tree.add(
            &TfMessage {
                transforms: vec![
                    t("x", "y", [1.0, 0.0, 0.0], 5.0),
                    t("y", "x", [1.0, 0.0, 0.0], 5.0),
                    bad,
                    nan,
                    t("s", "s", [1.0, 0.0, 0.0], 5.0),
                ],
            },
            false,
        );
        assert_eq!(tree.rejected, 3);
        // A loop x → y → x ends the walk; nothing outside it is reached.
        assert!(tree.rotation("x", "z").is_none());
        assert!(tree.rotation("x", "y").is_some());
        // A static transform replaces a dynamic one, not the other way round.
        tree.add(
            &TfMessage {
                transforms: vec![t("base", "y", [0.0, 0.0, 1.0], 90.0)],
            },
            true,
        );
        tree.add(
            &TfMessage {
                transforms: vec![t("other", "y", [0.0, 0.0, 1.0], 45.0)],
            },
            false,
        );
        let (c, _) = tree.rotation("y", "base").unwrap();
        assert!((c[(1, 0)] - 1.0).abs() < 1e-12);
        tree.add_bytes(&[0, 1, 0, 0, 9], true);
        assert_eq!(tree.undecodable, 1);
    }
}
