//! Why a model description is not a valid model.

use vehsim_topology::{TopologyError, escape};

/// A mistake in a model description. Each message is one line that names
/// the body, joint, element or field at fault and what is expected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelError {
    /// The text is not valid TOML, or does not have the model's shape
    /// (an unknown key, a missing field, a wrong type).
    #[error("line {line}, column {column}: {message}")]
    Syntax {
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What the parser says.
        message: String,
    },
    /// A number or vector out of range.
    #[error("{location}: {field} must be {expected}, got {value}")]
    Field {
        /// Which body, joint, element or table (e.g. `body 'front_wheel'`),
        /// names escaped ([`vehsim_topology::escape`]).
        location: String,
        /// The field name, as in the file.
        field: String,
        /// What is allowed.
        expected: String,
        /// What was given.
        value: String,
    },
    /// The bodies and joints do not form a tree on one basebody.
    #[error(transparent)]
    Topology(#[from] TopologyError),
    /// The joint geometry is unusable (names the joint).
    #[error(transparent)]
    Kinematics(#[from] vehsim_kinematics::KinematicsError),
    /// A spring or damper names a joint that does not exist.
    #[error("{element}: there is no joint named '{}'", escape(.joint))]
    UnknownJoint {
        /// The element (e.g. `spring 'front_spring'`, its name escaped).
        element: String,
        /// The name that matches no joint.
        joint: String,
    },
    /// A tire names a body that does not exist.
    #[error("{element}: there is no body named '{}'", escape(.body))]
    UnknownBody {
        /// The element (e.g. `tire 'front_tire'`, its name escaped).
        element: String,
        /// The name that matches no body.
        body: String,
    },
    /// A joint that cannot be built as described.
    #[error("joint '{}': {problem}", escape(.joint))]
    Joint {
        /// The joint.
        joint: String,
        /// What is wrong.
        problem: String,
    },
    /// A cut constraint, the initial state or the loops' assembly is wrong.
    #[error("{element}: {problem}")]
    Loop {
        /// What is wrong (`constraint 'E23'`, `initial`, ...).
        element: String,
        /// Why.
        problem: String,
    },
    /// A generalized coordinate name that cannot be used.
    #[error("coordinate '{}': {problem}", escape(.name))]
    Coordinate {
        /// The name.
        name: String,
        /// What is wrong.
        problem: String,
    },
    /// Two force elements of one kind share a name (a name picks one
    /// element: in parameter paths, in output columns).
    #[error("duplicate {kind} name '{}'", escape(.name))]
    DuplicateElement {
        /// `tire`, `spring` or `damper`.
        kind: &'static str,
        /// The name given twice.
        name: String,
    },
    /// The road profile is unusable.
    #[error("road: {0}")]
    Road(String),
}

impl ModelError {
    /// A [`ModelError::Field`] for `value`.
    pub(crate) fn field(
        location: impl Into<String>,
        field: impl Into<String>,
        expected: impl Into<String>,
        value: impl Shown,
    ) -> Self {
        Self::Field {
            location: location.into(),
            field: field.into(),
            expected: expected.into(),
            value: value.shown(),
        }
    }

    /// A [`ModelError::Syntax`] from a TOML error, located in `text`.
    pub(crate) fn syntax(text: &str, error: &toml::de::Error) -> Self {
        let mut offset = error.span().map_or(0, |s| s.start).min(text.len());
        while !text.is_char_boundary(offset) {
            offset -= 1; // a span inside a multi-byte character
        }
        let before = &text[..offset];
        let line = before.matches('\n').count() + 1;
        let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
        let message = escape(error.message().replace('\n', " ").trim()).into_owned();
        Self::Syntax { line, column, message }
    }
}

/// A value as a [`ModelError::Field`] message shows it: numbers as a person
/// reads them ([`vehsim_text::number`]: `1e-300`, not 302 characters),
/// text as it is.
pub(crate) trait Shown {
    fn shown(self) -> String;
}

impl Shown for f64 {
    fn shown(self) -> String {
        vehsim_text::number(self)
    }
}

impl Shown for &f64 {
    fn shown(self) -> String {
        vehsim_text::number(*self)
    }
}

impl Shown for String {
    fn shown(self) -> String {
        self
    }
}

impl Shown for &str {
    fn shown(self) -> String {
        self.to_owned()
    }
}

impl Shown for &String {
    fn shown(self) -> String {
        self.clone()
    }
}

impl Shown for usize {
    fn shown(self) -> String {
        self.to_string()
    }
}
