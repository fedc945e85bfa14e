//! Body-region and contact-type names.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use crate::IsoError;

/// The twelve body regions of ISO/TS 15066:2016 Table A.2.
///
/// The serde, [`Display`](fmt::Display) and [`FromStr`] forms are the
/// kebab-case names, for example `skull-and-forehead`; parsing is exact.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum BodyRegion {
    /// Skull and forehead (head; transient contact not permissible).
    SkullAndForehead,
    /// Face (head; transient contact not permissible).
    Face,
    /// Neck.
    Neck,
    /// Back and shoulders.
    BackAndShoulders,
    /// Chest.
    Chest,
    /// Abdomen.
    Abdomen,
    /// Pelvis.
    Pelvis,
    /// Upper arm and elbow joint.
    UpperArmAndElbow,
    /// Lower arm and wrist joint.
    LowerArmAndWrist,
    /// Hand and fingers.
    HandAndFingers,
    /// Thigh and knee.
    ThighAndKnee,
    /// Lower leg.
    LowerLeg,
}

impl BodyRegion {
    /// All twelve regions, in the row order of Table A.2.
    pub const ALL: [BodyRegion; 12] = [
        BodyRegion::SkullAndForehead,
        BodyRegion::Face,
        BodyRegion::Neck,
        BodyRegion::BackAndShoulders,
        BodyRegion::Chest,
        BodyRegion::Abdomen,
        BodyRegion::Pelvis,
        BodyRegion::UpperArmAndElbow,
        BodyRegion::LowerArmAndWrist,
        BodyRegion::HandAndFingers,
        BodyRegion::ThighAndKnee,
        BodyRegion::LowerLeg,
    ];

    /// The kebab-case name, for example `"upper-arm-and-elbow"`.
    pub const fn as_str(self) -> &'static str {
        match self {
            BodyRegion::SkullAndForehead => "skull-and-forehead",
            BodyRegion::Face => "face",
            BodyRegion::Neck => "neck",
            BodyRegion::BackAndShoulders => "back-and-shoulders",
            BodyRegion::Chest => "chest",
            BodyRegion::Abdomen => "abdomen",
            BodyRegion::Pelvis => "pelvis",
            BodyRegion::UpperArmAndElbow => "upper-arm-and-elbow",
            BodyRegion::LowerArmAndWrist => "lower-arm-and-wrist",
            BodyRegion::HandAndFingers => "hand-and-fingers",
            BodyRegion::ThighAndKnee => "thigh-and-knee",
            BodyRegion::LowerLeg => "lower-leg",
        }
    }

    /// Position in [`BodyRegion::ALL`].
    pub(crate) const fn index(self) -> usize {
        self as usize
    }
}

impl fmt::Display for BodyRegion {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl FromStr for BodyRegion {
    type Err = IsoError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        BodyRegion::ALL
            .into_iter()
            .find(|r| r.as_str() == s)
            .ok_or_else(|| IsoError::UnknownBodyRegion {
                name: s.to_owned(),
                allowed: BodyRegion::ALL.map(BodyRegion::as_str).join(", "),
            })
    }
}

/// Kind of contact, ISO/TS 15066:2016 clause 5.5.5 / Annex A.
///
/// The serde, [`Display`](fmt::Display) and [`FromStr`] forms are
/// `quasi-static` and `transient`; parsing is exact.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ContactType {
    /// The body part is clamped or pinched; Table A.2 limits apply as given.
    QuasiStatic,
    /// Short free-space impact; limits are twice the quasi-static values,
    /// and not permissible at all for the head.
    Transient,
}

impl ContactType {
    /// Both contact types.
    pub const ALL: [ContactType; 2] = [ContactType::QuasiStatic, ContactType::Transient];

    /// The kebab-case name, `"quasi-static"` or `"transient"`.
    pub const fn as_str(self) -> &'static str {
        match self {
            ContactType::QuasiStatic => "quasi-static",
            ContactType::Transient => "transient",
        }
    }
}

impl fmt::Display for ContactType {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl FromStr for ContactType {
    type Err = IsoError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        ContactType::ALL
            .into_iter()
            .find(|c| c.as_str() == s)
            .ok_or_else(|| IsoError::UnknownContactType { name: s.to_owned() })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn body_region_names_round_trip_and_match_serde() {
        for region in BodyRegion::ALL {
            let name = region.to_string();
            assert_eq!(name.parse::<BodyRegion>().unwrap(), region);
            let json = serde_json::to_string(&region).unwrap();
            assert_eq!(json, format!("\"{name}\""));
            assert_eq!(serde_json::from_str::<BodyRegion>(&json).unwrap(), region);
        }
    }

    #[test]
    fn body_region_index_matches_all() {
        for (i, region) in BodyRegion::ALL.into_iter().enumerate() {
            assert_eq!(region.index(), i);
        }
    }

    #[test]
    fn body_region_parse_is_exact_and_lists_allowed_names() {
        for bad in ["Face", "skull", "upper_arm_and_elbow", " chest", ""] {
            let err = bad.parse::<BodyRegion>().unwrap_err();
            let msg = err.to_string();
            assert!(msg.contains(&format!("`{bad}`")), "{msg}");
            for region in BodyRegion::ALL {
                assert!(msg.contains(region.as_str()), "{msg} lacks {region}");
            }
        }
    }

    #[test]
    fn contact_type_names_round_trip_and_match_serde() {
        assert_eq!(ContactType::QuasiStatic.to_string(), "quasi-static");
        assert_eq!(ContactType::Transient.to_string(), "transient");
        for contact in ContactType::ALL {
            let name = contact.to_string();
            assert_eq!(name.parse::<ContactType>().unwrap(), contact);
            let json = serde_json::to_string(&contact).unwrap();
            assert_eq!(json, format!("\"{name}\""));
            assert_eq!(serde_json::from_str::<ContactType>(&json).unwrap(), contact);
        }
        let msg = "quasistatic"
            .parse::<ContactType>()
            .unwrap_err()
            .to_string();
        assert!(msg.contains("`quasistatic`") && msg.contains("quasi-static, transient"));
    }
}
