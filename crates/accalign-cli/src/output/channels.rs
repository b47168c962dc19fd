//! Schemas and channels of an output MCAP: the tool's own channels (ROS 2 CDR with a `ros2msg`
//! schema, or JSON with a JSON Schema) and the copies of input channels, each added with its
//! schema on its first message (conventions §5).

use std::collections::{BTreeMap, HashMap};
use std::io::{Seek, Write};
use std::sync::Arc;

use mcap::records::Metadata;

use super::write_error;
use crate::error::Result;
use crate::input::LogInfo;
use crate::msg::ros::RosMessage;
use crate::schemas::{self, JsonSchemaDoc};

/// Adds the `ros2msg` schema of `M` and a `cdr` channel on `topic` (with the empty
/// `offered_qos_profiles` that rosbag2 writes); returns the channel id.
pub fn ros_channel<M: RosMessage, W: Write + Seek>(
    mcap: &mut mcap::Writer<W>,
    topic: &str,
) -> Result<u16> {
    let schema = mcap
        .add_schema(M::TYPE_NAME, "ros2msg", M::SCHEMA_TEXT.as_bytes())
        .map_err(write_error)?;
    let meta = BTreeMap::from([("offered_qos_profiles".to_owned(), String::new())]);
    mcap.add_channel(schema, topic, "cdr", &meta)
        .map_err(write_error)
}

/// Adds the JSON Schema `doc` and a `json` channel on `topic`; returns the channel id.
pub fn json_channel<W: Write + Seek>(
    mcap: &mut mcap::Writer<W>,
    doc: JsonSchemaDoc,
    topic: &str,
) -> Result<u16> {
    let schema = mcap
        .add_schema(doc.name, schemas::SCHEMA_ENCODING, doc.text.as_bytes())
        .map_err(write_error)?;
    mcap.add_channel(schema, topic, schemas::MESSAGE_ENCODING, &BTreeMap::new())
        .map_err(write_error)
}

/// Writes a metadata record `name` with `entries`.
pub fn metadata<W: Write + Seek>(
    mcap: &mut mcap::Writer<W>,
    name: &str,
    entries: BTreeMap<String, String>,
) -> Result<()> {
    mcap.write_metadata(&Metadata {
        name: name.to_owned(),
        metadata: entries,
    })
    .map_err(write_error)
}

/// The channels of an input log and their copies in the output, each copy added (with its
/// schema) on the first message copied.
#[derive(Debug, Default)]
pub struct ChannelCopies {
    inputs: HashMap<u16, Arc<mcap::Channel<'static>>>,
    copied: HashMap<u16, u16>,
}

impl ChannelCopies {
    /// The channels of the input `info`, none copied yet.
    pub fn of(info: &LogInfo) -> Self {
        Self {
            inputs: info
                .channels
                .iter()
                .map(|(&id, c)| (id, Arc::clone(&c.mcap)))
                .collect(),
            copied: HashMap::new(),
        }
    }

    /// The output channel copying input channel `input_id`, added on its first message;
    /// `None` for a channel the input does not declare.
    pub fn output_channel<W: Write + Seek>(
        &mut self,
        mcap: &mut mcap::Writer<W>,
        input_id: u16,
    ) -> Result<Option<u16>> {
        if let Some(&id) = self.copied.get(&input_id) {
            return Ok(Some(id));
        }
        let Some(channel) = self.inputs.get(&input_id) else {
            return Ok(None);
        };
        let schema_id = match &channel.schema {
            Some(sc) => mcap
                .add_schema(&sc.name, &sc.encoding, &sc.data)
                .map_err(write_error)?,
            None => 0,
        };
        let id = mcap
            .add_channel(
                schema_id,
                &channel.topic,
                &channel.message_encoding,
                &channel.metadata,
            )
            .map_err(write_error)?;
        self.copied.insert(input_id, id);
        Ok(Some(id))
    }
}
