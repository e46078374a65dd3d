//! The robot configuration beside the URDF (`robot.toml`): which chains are the arms and hands, the
//! tracked frames, the hand length, the wrist-to-canonical-hand rotation, couplings not in the URDF,
//! pairs never to check, the home pose and the default placement of the demonstrator.

use super::error::RobotError;
use serde::Deserialize;

/// The whole configuration file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotConfig {
    /// Human-readable name of the robot.
    pub name: String,
    /// The link every pose is expressed in (must be attached to the root by fixed joints only).
    pub base_link: String,
    /// Wrist-link origin to the virtual hand tip (m), paper Eq. (4), wrist translation.
    pub hand_length: f64,
    /// Pointing axis of the hand in the wrist-link frame.
    pub hand_axis: [f64; 3],
    /// R_c with R_wristlink = R_canonical_hand * R_c, `[w, x, y, z]`.
    pub hand_frame_offset: [f64; 4],
    /// Link pairs never checked for collision (besides adjacent links).
    #[serde(default)]
    pub never_collide: Vec<[String; 2]>,
    /// `[link, subtree root]`: the link is never checked against any link of that subtree.
    #[serde(default)]
    pub never_collide_subtree: Vec<[String; 2]>,
    /// Default demonstrator torso frame in the base frame.
    pub placement: PlacementConfig,
    /// The two arms.
    pub arms: Sides<ArmConfig>,
    /// The two hands.
    pub hands: Sides<HandConfig>,
}

/// A value for each side.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sides<T> {
    pub left: T,
    pub right: T,
}

/// A rigid placement `[x, y, z]` + `[w, x, y, z]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlacementConfig {
    pub translation: [f64; 3],
    pub rotation: [f64; 4],
}

/// One arm.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmConfig {
    /// The 7 actuated joints, in chain order from the body.
    pub joints: Vec<String>,
    /// Link whose origin is the shoulder reference point (fixed in the base frame).
    pub shoulder_link: String,
    /// Link whose origin is the tracked elbow point.
    pub elbow_link: String,
    /// Link whose origin and orientation are the tracked wrist.
    pub wrist_link: String,
    /// Home pose of the 7 joints.
    pub home: Vec<f64>,
}

/// One hand.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HandConfig {
    /// The 6 actuated joints: little, ring, middle, index, thumb bend, thumb rotation.
    pub joints: Vec<String>,
    /// The open hand.
    pub neutral: Vec<f64>,
    /// The closed hand (fist).
    pub closed: Vec<f64>,
    /// Couplings not declared as URDF `<mimic>`.
    #[serde(default)]
    pub couplings: Vec<CouplingConfig>,
}

/// `joint = multiplier * follows + offset`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CouplingConfig {
    pub joint: String,
    pub follows: String,
    pub multiplier: f64,
    #[serde(default)]
    pub offset: f64,
}

impl RobotConfig {
    /// Parse and check the shapes of the values (names are checked against the URDF later).
    pub fn from_toml(s: &str) -> Result<RobotConfig, RobotError> {
        let c: RobotConfig = toml::from_str(s).map_err(|e| RobotError::Config(e.to_string()))?;
        let fin = |field: &str, xs: &[f64]| -> Result<(), RobotError> {
            if xs.iter().all(|x| x.is_finite()) {
                Ok(())
            } else {
                Err(RobotError::field(field, "must be finite numbers"))
            }
        };
        if !(c.hand_length > 0.0 && c.hand_length.is_finite()) {
            return Err(RobotError::field(
                "hand_length",
                format!("must be positive, is {}", c.hand_length),
            ));
        }
        fin("hand_axis", &c.hand_axis)?;
        if nalgebra::Vector3::from(c.hand_axis).norm() < 1e-9 {
            return Err(RobotError::field("hand_axis", "is zero"));
        }
        fin("hand_frame_offset", &c.hand_frame_offset)?;
        if nalgebra::Vector4::from(c.hand_frame_offset).norm() < 1e-9 {
            return Err(RobotError::field(
                "hand_frame_offset",
                "is a zero quaternion",
            ));
        }
        fin("placement.translation", &c.placement.translation)?;
        fin("placement.rotation", &c.placement.rotation)?;
        if nalgebra::Vector4::from(c.placement.rotation).norm() < 1e-9 {
            return Err(RobotError::field(
                "placement.rotation",
                "is a zero quaternion",
            ));
        }
        for (side, arm) in [("left", &c.arms.left), ("right", &c.arms.right)] {
            if arm.joints.len() != 7 {
                return Err(RobotError::field(
                    format!("arms.{side}.joints"),
                    format!("must list 7 joints, lists {}", arm.joints.len()),
                ));
            }
            if arm.home.len() != 7 {
                return Err(RobotError::field(
                    format!("arms.{side}.home"),
                    "must have 7 values",
                ));
            }
            fin(&format!("arms.{side}.home"), &arm.home)?;
        }
        for (side, hand) in [("left", &c.hands.left), ("right", &c.hands.right)] {
            if hand.joints.len() != 6 {
                return Err(RobotError::field(
                    format!("hands.{side}.joints"),
                    format!("must list 6 joints (little, ring, middle, index, thumb bend, thumb rotation), lists {}", hand.joints.len()),
                ));
            }
            for (name, v) in [("neutral", &hand.neutral), ("closed", &hand.closed)] {
                if v.len() != 6 {
                    return Err(RobotError::field(
                        format!("hands.{side}.{name}"),
                        "must have 6 values",
                    ));
                }
                fin(&format!("hands.{side}.{name}"), v)?;
            }
            for (i, cp) in hand.couplings.iter().enumerate() {
                fin(
                    &format!("hands.{side}.couplings[{i}]"),
                    &[cp.multiplier, cp.offset],
                )?;
            }
        }
        Ok(c)
    }
}
