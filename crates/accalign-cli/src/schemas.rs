//! The project's JSON Schema documents (`/schemas/*.json` in the repository), embedded so that
//! every MCAP the tool writes can carry the schema of each JSON channel (conventions §4, §5).
//!
//! In an MCAP file a JSON channel has `message_encoding = "json"` and a schema record with
//! `encoding = "jsonschema"`, `name` = the schema's title and `data` = the document below.

/// A JSON Schema document and the schema name it is registered under.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct JsonSchemaDoc {
    /// Schema name (the document's `title`), e.g. `accalign.Imu`.
    pub name: &'static str,
    /// The JSON Schema text (draft 2020-12).
    pub text: &'static str,
}

/// MCAP schema encoding of a JSON Schema document.
pub const SCHEMA_ENCODING: &str = "jsonschema";
/// MCAP message encoding of a JSON channel.
pub const MESSAGE_ENCODING: &str = "json";

/// Input: one IMU sample, mirroring `sensor_msgs/msg/Imu`.
pub const ACCALIGN_IMU: JsonSchemaDoc = JsonSchemaDoc {
    name: "accalign.Imu",
    text: include_str!("../../../schemas/accalign.Imu.json"),
};
/// Input: a navigation state (position, optional NED velocity, acceleration and attitude).
pub const ACCALIGN_NAV_STATE: JsonSchemaDoc = JsonSchemaDoc {
    name: "accalign.NavState",
    text: include_str!("../../../schemas/accalign.NavState.json"),
};
/// Input: Foxglove's GNSS fix.
pub const FOXGLOVE_LOCATION_FIX: JsonSchemaDoc = JsonSchemaDoc {
    name: "foxglove.LocationFix",
    text: include_str!("../../../schemas/foxglove.LocationFix.json"),
};
/// Output of `replay`: the D terms of one sample.
pub const ACCALIGN_D_TERMS: JsonSchemaDoc = JsonSchemaDoc {
    name: "accalign.DTerms",
    text: include_str!("../../../schemas/accalign.DTerms.json"),
};
/// Output of `replay`: the apparent vertical and Γ.
pub const ACCALIGN_VERTICAL: JsonSchemaDoc = JsonSchemaDoc {
    name: "accalign.Vertical",
    text: include_str!("../../../schemas/accalign.Vertical.json"),
};
/// Output of `replay`: the running alignment estimate.
pub const ACCALIGN_ALIGNMENT: JsonSchemaDoc = JsonSchemaDoc {
    name: "accalign.Alignment",
    text: include_str!("../../../schemas/accalign.Alignment.json"),
};
/// Input of `gravity`: one reading of a scalar gravimeter.
pub const ACCALIGN_GRAVIMETER: JsonSchemaDoc = JsonSchemaDoc {
    name: "accalign.Gravimeter",
    text: include_str!("../../../schemas/accalign.Gravimeter.json"),
};

/// Every embedded schema.
pub const ALL: [JsonSchemaDoc; 7] = [
    ACCALIGN_IMU,
    ACCALIGN_GRAVIMETER,
    ACCALIGN_NAV_STATE,
    FOXGLOVE_LOCATION_FIX,
    ACCALIGN_D_TERMS,
    ACCALIGN_VERTICAL,
    ACCALIGN_ALIGNMENT,
];

/// The embedded schema called `name`, if any.
pub fn by_name(name: &str) -> Option<JsonSchemaDoc> {
    ALL.into_iter().find(|s| s.name == name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_schema_is_json_with_matching_title() {
        for doc in ALL {
            let v: serde_json::Value = serde_json::from_str(doc.text).unwrap_or_default();
            assert_eq!(v["title"], doc.name, "{}", doc.name);
        }
    }
}
