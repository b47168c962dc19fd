//! Which channel serves which role (conventions §4): picked by schema when unambiguous, or named
//! with `--imu-topic`, `--fix-topic`, `--velocity-topic`, `--attitude-topic`.
//!
//! Rules: the IMU is needed — none, or two of equal standing, is exit 3. The other roles are
//! optional: among candidates the kind with the best [`MessageKind::priority`] wins (a
//! navigation solution before raw sources); a tie leaves the role empty with a warning that
//! names the candidates and the flag. The IMU's own channel is not taken as attitude reference
//! (its orientation, if any, already travels in the IMU samples).

use std::collections::BTreeSet;

use serde::Serialize;

use super::info::{ChannelInfo, LogInfo};
use crate::error::{Error, Result};
use crate::msg::{MessageKind, Role, RoleSet};

/// Topics named on the command line, one per role.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct RoleOverrides {
    /// `--imu-topic`.
    pub imu_topic: Option<String>,
    /// `--fix-topic`.
    pub fix_topic: Option<String>,
    /// `--velocity-topic`.
    pub velocity_topic: Option<String>,
    /// `--attitude-topic`.
    pub attitude_topic: Option<String>,
}

/// The topic flag's value that leaves an optional role without a channel (`--attitude-topic
/// none`).
pub const NO_CHANNEL: &str = "none";

impl RoleOverrides {
    /// The topic named for `role`.
    pub fn topic(&self, role: Role) -> Option<&str> {
        match role {
            Role::Imu => self.imu_topic.as_deref(),
            Role::Position => self.fix_topic.as_deref(),
            Role::Velocity => self.velocity_topic.as_deref(),
            Role::Attitude => self.attitude_topic.as_deref(),
        }
    }
}

/// How a role's channel was chosen.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ChoiceSource {
    /// Named by its topic flag.
    Flag,
    /// Detected by schema.
    Detected,
}

/// The channel chosen for a role.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RoleChoice {
    /// The role.
    pub role: Role,
    /// MCAP channel id.
    pub channel_id: u16,
    /// Topic.
    pub topic: String,
    /// Message type.
    pub kind: MessageKind,
    /// Flag or detection.
    pub source: ChoiceSource,
}

/// The channels of every role.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Roles {
    /// The IMU to compensate (always present).
    pub imu: RoleChoice,
    /// Position source.
    pub position: Option<RoleChoice>,
    /// Velocity source.
    pub velocity: Option<RoleChoice>,
    /// Reference attitude source.
    pub attitude: Option<RoleChoice>,
    /// Notes on roles left empty because of ties.
    pub warnings: Vec<String>,
}

enum Pick {
    Chosen(RoleChoice),
    Nothing,
    Tie(Vec<String>),
}

fn accepted_schemas(role: Role) -> String {
    let names: Vec<&str> = MessageKind::ALL
        .into_iter()
        .filter(|k| k.roles().contains(role))
        .map(MessageKind::schema_name)
        .collect();
    names.join(", ")
}

fn serving(channel: &ChannelInfo, role: Role) -> Option<MessageKind> {
    channel
        .kind
        .as_ref()
        .ok()
        .copied()
        .filter(|k| k.roles().contains(role))
}

fn choice(
    role: Role,
    channel: &ChannelInfo,
    kind: MessageKind,
    source: ChoiceSource,
) -> RoleChoice {
    RoleChoice {
        role,
        channel_id: channel.id,
        topic: channel.topic.clone(),
        kind,
        source,
    }
}

fn quoted(topics: &[String]) -> String {
    let q: Vec<String> = topics.iter().map(|t| format!("'{t}'")).collect();
    q.join(", ")
}

fn pick_by_flag(info: &LogInfo, role: Role, topic: &str) -> Result<RoleChoice> {
    let on_topic: Vec<&ChannelInfo> = info.channels_on(topic).collect();
    if on_topic.is_empty() {
        return Err(Error::channel(format!(
            "{}: {} '{topic}': no such topic (topics: {})",
            info.path.display(),
            role.flag(),
            info.topic_list()
        )));
    }
    let usable: Vec<(&ChannelInfo, MessageKind)> = on_topic
        .iter()
        .filter_map(|c| serving(c, role).map(|k| (*c, k)))
        .collect();
    match usable.as_slice() {
        [(c, k)] => Ok(choice(role, c, *k, ChoiceSource::Flag)),
        [] => {
            let why = match &on_topic[0].kind {
                Err(reason) => reason.clone(),
                Ok(kind) => format!("schema '{kind}' cannot serve as {role}"),
            };
            Err(Error::channel(format!(
                "{}: channel {}: {why} (accepted for {role}: {})",
                info.path.display(),
                on_topic[0].label(),
                accepted_schemas(role)
            )))
        }
        _ => Err(Error::channel(format!(
            "{}: {} '{topic}': {} channels on that topic can serve as {role}",
            info.path.display(),
            role.flag(),
            usable.len()
        ))),
    }
}

fn pick_detected(info: &LogInfo, role: Role, exclude: Option<u16>) -> Pick {
    let candidates: Vec<(&ChannelInfo, MessageKind)> = info
        .channels
        .values()
        .filter(|c| Some(c.id) != exclude)
        .filter_map(|c| serving(c, role).map(|k| (c, k)))
        .collect();
    let Some(best) = candidates.iter().map(|(_, k)| k.priority(role)).min() else {
        return Pick::Nothing;
    };
    let top: Vec<&(&ChannelInfo, MessageKind)> = candidates
        .iter()
        .filter(|(_, k)| k.priority(role) == best)
        .collect();
    match top.as_slice() {
        [(c, k)] => Pick::Chosen(choice(role, c, *k, ChoiceSource::Detected)),
        _ => Pick::Tie(top.iter().map(|(c, _)| c.topic.clone()).collect()),
    }
}

fn pick(info: &LogInfo, role: Role, flag: Option<&str>, exclude: Option<u16>) -> Result<Pick> {
    match flag {
        Some(topic) => pick_by_flag(info, role, topic).map(Pick::Chosen),
        None => Ok(pick_detected(info, role, exclude)),
    }
}

fn undecodable_imu_hint(info: &LogInfo) -> String {
    let hints: Vec<String> = info
        .channels
        .values()
        .filter_map(|c| match &c.kind {
            Err(reason) if c.schema_name.ends_with("Imu") => {
                Some(format!("{}: {reason}", c.label()))
            }
            _ => None,
        })
        .collect();
    if hints.is_empty() {
        String::new()
    } else {
        format!("; not decodable: {}", hints.join("; "))
    }
}

impl Roles {
    /// Picks the channel of every role (errors are exit 3 and name the candidates).
    pub fn detect(info: &LogInfo, overrides: &RoleOverrides) -> Result<Roles> {
        let imu = match pick(info, Role::Imu, overrides.topic(Role::Imu), None)? {
            Pick::Chosen(c) => c,
            Pick::Nothing => {
                return Err(Error::channel(format!(
                    "{}: no IMU channel (accepted: {}){}; topics: {}",
                    info.path.display(),
                    accepted_schemas(Role::Imu),
                    undecodable_imu_hint(info),
                    info.topic_list()
                )));
            }
            Pick::Tie(topics) => {
                return Err(Error::channel(format!(
                    "{}: {} IMU channels ({}): choose one with --imu-topic",
                    info.path.display(),
                    topics.len(),
                    quoted(&topics)
                )));
            }
        };
        let mut warnings = Vec::new();
        let mut optional = |role: Role, exclude: Option<u16>| -> Result<Option<RoleChoice>> {
            if overrides.topic(role) == Some(NO_CHANNEL) {
                return Ok(None);
            }
            Ok(match pick(info, role, overrides.topic(role), exclude)? {
                Pick::Chosen(c) => Some(c),
                Pick::Nothing => None,
                Pick::Tie(topics) => {
                    warnings.push(format!(
                        "{} candidate {role} channels ({}): none used; choose one with {}",
                        topics.len(),
                        quoted(&topics),
                        role.flag()
                    ));
                    None
                }
            })
        };
        let position = optional(Role::Position, None)?;
        let velocity = optional(Role::Velocity, None)?;
        let attitude = optional(Role::Attitude, Some(imu.channel_id))?;
        Ok(Roles {
            imu,
            position,
            velocity,
            attitude,
            warnings,
        })
    }

    /// The channel of `role`, if any.
    pub fn get(&self, role: Role) -> Option<&RoleChoice> {
        match role {
            Role::Imu => Some(&self.imu),
            Role::Position => self.position.as_ref(),
            Role::Velocity => self.velocity.as_ref(),
            Role::Attitude => self.attitude.as_ref(),
        }
    }

    /// Every chosen role, in [`Role::ALL`] order.
    pub fn iter(&self) -> impl Iterator<Item = &RoleChoice> {
        Role::ALL.into_iter().filter_map(|r| self.get(r))
    }

    /// The roles a channel serves.
    pub fn roles_of(&self, channel_id: u16) -> RoleSet {
        self.iter()
            .filter(|c| c.channel_id == channel_id)
            .map(|c| c.role)
            .collect()
    }

    /// Ids of the channels that serve a role.
    pub fn channel_ids(&self) -> BTreeSet<u16> {
        self.iter().map(|c| c.channel_id).collect()
    }
}
