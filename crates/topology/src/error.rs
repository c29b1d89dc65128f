//! The ways a set of bodies and joints can fail to form a tree.

use crate::escape;

/// Why a set of bodies and joints is not a rooted tree on one basebody.
///
/// Every variant names the body or joint at fault.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum TopologyError {
    /// No body is marked as the basebody.
    #[error("no basebody: exactly one body must be marked as the basebody")]
    NoBasebody,
    /// More than one body is marked as the basebody.
    #[error(
        "several basebodies ({}): exactly one body is the moving basebody",
        .0.iter().map(|b| escape(b)).collect::<Vec<_>>().join(", ")
    )]
    SeveralBasebodies(Vec<String>),
    /// Two bodies share a name.
    #[error("duplicate body name '{}'", escape(.0))]
    DuplicateBody(String),
    /// Two joints share a name.
    #[error("duplicate joint name '{}'", escape(.0))]
    DuplicateJoint(String),
    /// A joint refers to a body that was not declared.
    #[error("joint '{}' refers to unknown body '{}'", escape(.joint), escape(.body))]
    UnknownBody {
        /// The joint that names the body.
        joint: String,
        /// The name that matches no body.
        body: String,
    },
    /// A joint connects a body to itself.
    #[error("joint '{}' connects body '{}' to itself", escape(.joint), escape(.body))]
    SelfJoint {
        /// The offending joint.
        joint: String,
        /// The body on both ends.
        body: String,
    },
    /// A body is the child of two joints: the joints close a loop.
    #[error(
        "body '{}' has two parents (joints '{}' and '{}'): the joints make a tree, \
         a loop is closed by a [[constraints]] cut",
        escape(.body), escape(.first), escape(.second)
    )]
    TwoParents {
        /// The body with two parent joints.
        body: String,
        /// The first joint naming it as child.
        first: String,
        /// The second joint naming it as child.
        second: String,
    },
    /// The basebody is the child of a joint; it must move freely.
    #[error(
        "basebody '{}' is the child of joint '{}': the basebody has no parent \
         (a loop is closed by a [[constraints]] cut; a basebody held to the ground is `fixed = true`)",
        escape(.body), escape(.joint)
    )]
    BasebodyHasParent {
        /// The basebody.
        body: String,
        /// The joint that names it as child.
        joint: String,
    },
    /// Bodies whose parent chain closes on itself without reaching the basebody.
    #[error(
        "bodies {} form a closed loop of joints that does not reach the basebody",
        .0.iter().map(|b| format!("'{}'", escape(b))).collect::<Vec<_>>().join(", ")
    )]
    Loop(Vec<String>),
    /// A body that no chain of joints connects to the basebody.
    #[error(
        "body '{}' is not connected to the basebody '{}' (no joint names it as child)",
        escape(.body), escape(.basebody)
    )]
    Disconnected {
        /// The unconnected body.
        body: String,
        /// The basebody it should hang from.
        basebody: String,
    },
}
