//! The path matrix π of graph theory (Wittenburg, 1977), the paper's Eq. (8).

use std::fmt;

/// The path matrix π of a rooted tree, Eq. (8) of the paper.
///
/// Square, one row and one column per body in the tree's parents-first order
/// (the basebody first). `π[i][j] = 1` when body `j` lies on the path from the
/// basebody to body `i`, body `i` itself included. Row `i` therefore marks the
/// bodies whose joint motion moves body `i`: the non-zero blocks of row block
/// `i` of the velocity transformation matrix `T`.
///
/// For the paper's vehicle (chassis, front and rear wheel assembly):
///
/// ```text
/// π = [1 0 0]
///     [1 1 0]
///     [1 0 1]
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PathMatrix {
    n: usize,
    entries: Vec<bool>,
}

impl PathMatrix {
    /// Builds π from the parent of each body (`parent[0]` is the basebody's,
    /// `None`), where every parent index is smaller than its child's.
    pub(crate) fn from_parents(parent: &[Option<usize>]) -> Self {
        let n = parent.len();
        let mut entries = vec![false; n * n];
        for i in 0..n {
            let mut j = Some(i);
            while let Some(k) = j {
                entries[i * n + k] = true;
                j = parent[k];
            }
        }
        Self { n, entries }
    }

    /// The number of bodies (rows and columns).
    pub fn len(&self) -> usize {
        self.n
    }

    /// True for the matrix of no bodies (never the case for a [`crate::Topology`]).
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// `π[i][j]`: whether body `j` lies on the path from the basebody to body `i`.
    ///
    /// # Panics
    /// If `i` or `j` is not a body index.
    pub fn get(&self, i: usize, j: usize) -> bool {
        assert!(i < self.n && j < self.n, "path matrix index ({i}, {j}) out of range");
        self.entries[i * self.n + j]
    }

    /// The rows as `0` / `1` integers, as the paper prints them.
    pub fn to_rows(&self) -> Vec<Vec<u8>> {
        (0..self.n).map(|i| (0..self.n).map(|j| u8::from(self.get(i, j))).collect()).collect()
    }
}

impl fmt::Display for PathMatrix {
    /// Writes `[[1,0,0],[1,1,0],[1,0,1]]`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("[")?;
        for i in 0..self.n {
            if i > 0 {
                f.write_str(",")?;
            }
            f.write_str("[")?;
            for j in 0..self.n {
                if j > 0 {
                    f.write_str(",")?;
                }
                f.write_str(if self.get(i, j) { "1" } else { "0" })?;
            }
            f.write_str("]")?;
        }
        f.write_str("]")
    }
}
