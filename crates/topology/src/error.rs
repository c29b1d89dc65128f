//! The ways a set of bodies and joints can fail to form a tree.

/// Why a set of bodies and joints is not a rooted tree on one basebody.
///
/// Every variant names the body or joint at fault.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum TopologyError {
    /// No body is marked as the basebody.
    #[error("no basebody: exactly one body must be marked as the basebody")]
    NoBasebody,
    /// More than one body is marked as the basebody.
    #[error("several basebodies ({}): exactly one body is the moving basebody", .0.join(", "))]
    SeveralBasebodies(Vec<String>),
    /// Two bodies share a name.
    #[error("duplicate body name '{0}'")]
    DuplicateBody(String),
    /// Two joints share a name.
    #[error("duplicate joint name '{0}'")]
    DuplicateJoint(String),
    /// A joint refers to a body that was not declared.
    #[error("joint '{joint}' refers to unknown body '{body}'")]
    UnknownBody {
        /// The joint that names the body.
        joint: String,
        /// The name that matches no body.
        body: String,
    },
    /// A joint connects a body to itself.
    #[error("joint '{joint}' connects body '{body}' to itself")]
    SelfJoint {
        /// The offending joint.
        joint: String,
        /// The body on both ends.
        body: String,
    },
    /// A body is the child of two joints: the joints close a loop.
    #[error(
        "body '{body}' has two parents (joints '{first}' and '{second}'): \
         closed kinematic loops are not supported"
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
        "basebody '{body}' is the child of joint '{joint}': the basebody has no parent \
         (closed kinematic loops are not supported)"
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
        .0.iter().map(|b| format!("'{b}'")).collect::<Vec<_>>().join(", ")
    )]
    Loop(Vec<String>),
    /// A body that no chain of joints connects to the basebody.
    #[error(
        "body '{body}' is not connected to the basebody '{basebody}' (no joint names it as child)"
    )]
    Disconnected {
        /// The unconnected body.
        body: String,
        /// The basebody it should hang from.
        basebody: String,
    },
}
