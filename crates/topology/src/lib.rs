//! Bodies and joints of a multibody system as a rooted tree on a moving
//! basebody: the topological analysis of the paper's section 2.3 (1) and of
//! its Figs. 4 and 7.
//!
//! A [`Topology`] is built once from named bodies and joints with a
//! [`TopologyBuilder`], which rejects every set that is not a tree hanging
//! from exactly one basebody ([`TopologyError`] names the body or joint at
//! fault). The result numbers the bodies in a parents-first order (the
//! basebody is body 0, every parent precedes its children, and the declared
//! order is kept wherever it already is parents-first), knows the trees
//! hanging off the basebody and gives the path matrix π of Eq. (8).
//!
//! ```
//! use vehsim_topology::Topology;
//!
//! // The paper's vehicle: a chassis carrying two wheel assemblies.
//! let topology = Topology::builder()
//!     .basebody("chassis")
//!     .body("front_wheel")
//!     .body("rear_wheel")
//!     .joint("front_strut", "chassis", "front_wheel")
//!     .joint("rear_strut", "chassis", "rear_wheel")
//!     .build()?;
//!
//! assert_eq!(topology.len(), 3);
//! assert_eq!(topology.parent(2), Some(0));
//! assert_eq!(topology.trees().len(), 2);
//! assert_eq!(topology.path_matrix().to_string(), "[[1,0,0],[1,1,0],[1,0,1]]");
//! # Ok::<(), vehsim_topology::TopologyError>(())
//! ```

mod error;
mod path_matrix;

pub use error::TopologyError;
pub use path_matrix::PathMatrix;

use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap};

/// Index of a body in a [`Topology`]'s parents-first order (the basebody is 0).
pub type BodyIndex = usize;

/// A validated rooted tree of bodies on one moving basebody.
///
/// Bodies are numbered in a parents-first order: the basebody is body 0 and
/// `parent(i) < i` for every other body. Each non-basebody body `i` is the
/// child of exactly one joint, written *joint `i`* (the paper's convention of
/// Fig. 4: joint `i` carries link `i`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Topology {
    body_names: Vec<String>,
    joint_names: Vec<String>,
    parent: Vec<Option<BodyIndex>>,
    children: Vec<Vec<BodyIndex>>,
    declared_body: Vec<usize>,
    declared_joint: Vec<Option<usize>>,
    tree: Vec<Option<usize>>,
    trees: Vec<Vec<BodyIndex>>,
    depth: Vec<usize>,
}

impl Topology {
    /// Starts describing a tree.
    pub fn builder() -> TopologyBuilder {
        TopologyBuilder::default()
    }

    /// The number of bodies, the basebody included.
    pub fn len(&self) -> usize {
        self.body_names.len()
    }

    /// Always false: a topology has at least its basebody.
    pub fn is_empty(&self) -> bool {
        self.body_names.is_empty()
    }

    /// The basebody's index, always 0.
    pub const fn basebody(&self) -> BodyIndex {
        0
    }

    /// The name of body `i`.
    pub fn body_name(&self, i: BodyIndex) -> &str {
        &self.body_names[i]
    }

    /// The name of joint `i`, the joint whose child is body `i`
    /// (`None` for the basebody).
    pub fn joint_name(&self, i: BodyIndex) -> Option<&str> {
        (i > 0).then(|| self.joint_names[i].as_str())
    }

    /// The index of the body called `name`.
    pub fn body_index(&self, name: &str) -> Option<BodyIndex> {
        self.body_names.iter().position(|n| n == name)
    }

    /// The index of the body carried by the joint called `name`.
    pub fn joint_index(&self, name: &str) -> Option<BodyIndex> {
        (1..self.len()).find(|&i| self.joint_names[i] == name)
    }

    /// The parent of body `i` (`None` for the basebody).
    pub fn parent(&self, i: BodyIndex) -> Option<BodyIndex> {
        self.parent[i]
    }

    /// The parent of every body, in body order (`parents()[0]` is `None`).
    pub fn parents(&self) -> &[Option<BodyIndex>] {
        &self.parent
    }

    /// The children of body `i`, in body order.
    pub fn children(&self, i: BodyIndex) -> &[BodyIndex] {
        &self.children[i]
    }

    /// The number of joints between body `i` and the basebody.
    pub fn depth(&self, i: BodyIndex) -> usize {
        self.depth[i]
    }

    /// The position body `i` had in the declaration passed to the builder.
    pub fn declared_body_index(&self, i: BodyIndex) -> usize {
        self.declared_body[i]
    }

    /// The position joint `i` had in the declaration (`None` for the basebody).
    pub fn declared_joint_index(&self, i: BodyIndex) -> Option<usize> {
        self.declared_joint[i]
    }

    /// The trees hanging off the basebody (the paper's Fig. 7): one per child
    /// of the basebody, each listing its bodies in body order, root first.
    pub fn trees(&self) -> &[Vec<BodyIndex>] {
        &self.trees
    }

    /// Which tree body `i` belongs to (`None` for the basebody).
    pub fn tree_of(&self, i: BodyIndex) -> Option<usize> {
        self.tree[i]
    }

    /// Whether body `j` lies on the path from the basebody to body `i`
    /// (`i` itself included): the entry `π[i][j]` of the path matrix.
    pub fn on_path(&self, i: BodyIndex, j: BodyIndex) -> bool {
        let mut k = Some(i);
        while let Some(b) = k {
            if b == j {
                return true;
            }
            if b < j {
                return false; // parents precede children: j cannot be further up
            }
            k = self.parent[b];
        }
        false
    }

    /// The bodies from `i` up to the basebody: `i`, its parent, ..., 0.
    pub fn path_to_basebody(&self, i: BodyIndex) -> impl Iterator<Item = BodyIndex> + '_ {
        std::iter::successors(Some(i), move |&b| self.parent[b])
    }

    /// The path matrix π of Eq. (8).
    pub fn path_matrix(&self) -> PathMatrix {
        PathMatrix::from_parents(&self.parent)
    }
}

/// Collects named bodies and joints, then checks that they form a tree.
///
/// Names are checked when [`build`](Self::build) runs, so the builder never
/// fails half-way.
#[derive(Debug, Clone, Default)]
pub struct TopologyBuilder {
    bodies: Vec<(String, bool)>,
    joints: Vec<(String, String, String)>,
}

impl TopologyBuilder {
    /// Declares the moving basebody (exactly one per topology).
    pub fn basebody(mut self, name: impl Into<String>) -> Self {
        self.bodies.push((name.into(), true));
        self
    }

    /// Declares a body that hangs from the basebody through joints.
    pub fn body(mut self, name: impl Into<String>) -> Self {
        self.bodies.push((name.into(), false));
        self
    }

    /// Declares a joint; `child` moves relative to `parent`.
    pub fn joint(
        mut self,
        name: impl Into<String>,
        parent: impl Into<String>,
        child: impl Into<String>,
    ) -> Self {
        self.joints.push((name.into(), parent.into(), child.into()));
        self
    }

    /// Checks the declaration and numbers the bodies parents-first.
    ///
    /// # Errors
    /// A [`TopologyError`] naming the first body or joint at fault.
    pub fn build(self) -> Result<Topology, TopologyError> {
        let n = self.bodies.len();
        let mut by_name: HashMap<&str, usize> = HashMap::with_capacity(n);
        for (k, (name, _)) in self.bodies.iter().enumerate() {
            if by_name.insert(name.as_str(), k).is_some() {
                return Err(TopologyError::DuplicateBody(name.clone()));
            }
        }
        let bases: Vec<usize> = (0..n).filter(|&k| self.bodies[k].1).collect();
        let base = match bases.as_slice() {
            [] => return Err(TopologyError::NoBasebody),
            [b] => *b,
            many => {
                return Err(TopologyError::SeveralBasebodies(
                    many.iter().map(|&k| self.bodies[k].0.clone()).collect(),
                ));
            }
        };

        // Parent of each declared body, and the declared joint that makes it so.
        let mut parent: Vec<Option<(usize, usize)>> = vec![None; n];
        let mut joint_names: HashMap<&str, ()> = HashMap::with_capacity(self.joints.len());
        for (j, (name, p, c)) in self.joints.iter().enumerate() {
            if joint_names.insert(name.as_str(), ()).is_some() {
                return Err(TopologyError::DuplicateJoint(name.clone()));
            }
            let lookup = |body: &String| {
                by_name.get(body.as_str()).copied().ok_or_else(|| TopologyError::UnknownBody {
                    joint: name.clone(),
                    body: body.clone(),
                })
            };
            let (pi, ci) = (lookup(p)?, lookup(c)?);
            if pi == ci {
                return Err(TopologyError::SelfJoint { joint: name.clone(), body: c.clone() });
            }
            if ci == base {
                return Err(TopologyError::BasebodyHasParent {
                    body: c.clone(),
                    joint: name.clone(),
                });
            }
            if let Some((_, first)) = parent[ci] {
                return Err(TopologyError::TwoParents {
                    body: c.clone(),
                    first: self.joints[first].0.clone(),
                    second: name.clone(),
                });
            }
            parent[ci] = Some((pi, j));
        }

        // Every body but the basebody now has at most one parent. Walk up from
        // each: either the basebody is reached, or a parentless body (not
        // connected), or the walk closes on itself (a loop off the basebody).
        // A walk stops at a body an earlier walk found connected, so every
        // body is walked once: O(n) for any tree (a chain of 20 000 took
        // minutes when every walk went to the basebody).
        #[derive(Clone, Copy, PartialEq)]
        enum Walk {
            Unknown,
            OnPath,
            Connected,
        }
        let mut walk = vec![Walk::Unknown; n];
        walk[base] = Walk::Connected;
        let mut path = Vec::new();
        for start in 0..n {
            path.clear();
            let mut k = start;
            while walk[k] != Walk::Connected {
                walk[k] = Walk::OnPath;
                path.push(k);
                match parent[k] {
                    None => {
                        return Err(TopologyError::Disconnected {
                            body: self.bodies[start].0.clone(),
                            basebody: self.bodies[base].0.clone(),
                        });
                    }
                    Some((p, _)) if walk[p] == Walk::OnPath => {
                        let pos = path.iter().position(|&s| s == p).expect("on the path");
                        let mut names: Vec<String> =
                            path[pos..].iter().map(|&s| self.bodies[s].0.clone()).collect();
                        names.sort();
                        return Err(TopologyError::Loop(names));
                    }
                    Some((p, _)) => k = p,
                }
            }
            for &b in &path {
                walk[b] = Walk::Connected;
            }
        }

        // Parents-first order, stable in the declaration order (Kahn's algorithm
        // with the smallest declared index first).
        let mut kids: Vec<Vec<usize>> = vec![Vec::new(); n];
        for (c, p) in parent.iter().enumerate() {
            if let Some((p, _)) = p {
                kids[*p].push(c);
            }
        }
        let mut order = Vec::with_capacity(n);
        let mut ready = BinaryHeap::from([Reverse(base)]);
        while let Some(Reverse(k)) = ready.pop() {
            order.push(k);
            ready.extend(kids[k].iter().map(|&c| Reverse(c)));
        }
        let mut new_index = vec![0; n];
        for (i, &k) in order.iter().enumerate() {
            new_index[k] = i;
        }

        let mut topo = Topology {
            body_names: order.iter().map(|&k| self.bodies[k].0.clone()).collect(),
            joint_names: order
                .iter()
                .map(|&k| parent[k].map_or_else(String::new, |(_, j)| self.joints[j].0.clone()))
                .collect(),
            parent: order.iter().map(|&k| parent[k].map(|(p, _)| new_index[p])).collect(),
            children: vec![Vec::new(); n],
            declared_body: order.clone(),
            declared_joint: order.iter().map(|&k| parent[k].map(|(_, j)| j)).collect(),
            tree: vec![None; n],
            trees: Vec::new(),
            depth: vec![0; n],
        };
        for i in 1..n {
            let p = topo.parent[i].expect("every non-basebody body has a parent");
            topo.children[p].push(i);
            topo.depth[i] = topo.depth[p] + 1;
            topo.tree[i] = if p == 0 {
                topo.trees.push(vec![i]);
                Some(topo.trees.len() - 1)
            } else {
                let t = topo.tree[p].expect("a parent other than the basebody is in a tree");
                topo.trees[t].push(i);
                Some(t)
            };
        }
        Ok(topo)
    }
}

#[cfg(test)]
mod tests;

/// A name as messages echo it ([`vehsim_text::escape`], re-exported here
/// where the names are defined).
pub use vehsim_text::escape;
