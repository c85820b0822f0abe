//! Fixed undirected communication graphs Nᶜ over robot indices (0-based here,
//! 1-based in files and reports), stored as compressed adjacency (CSR).
//!
//! Covered: building graphs (edge lists, ring, chain, complete), neighbours, connected
//! components, and the dense L + B of the estimator's analysis (docs/model.md,
//! "Estimator of the virtual target ω*"). Not covered: which robots are alive (callers
//! pass it) and the sensing neighbourhoods of DGVF, which are found by ω, not by graph.

/// An undirected simple graph on `n` vertices.
#[derive(Clone, Debug, PartialEq)]
pub struct Graph {
    offsets: Vec<usize>,
    targets: Vec<usize>,
}

impl Graph {
    /// Build from an edge list (0-based, duplicates merged, no self-loops expected).
    pub fn from_edges(n: usize, edges: &[(usize, usize)]) -> Graph {
        let mut adj = vec![Vec::new(); n];
        for &(a, b) in edges {
            if a != b {
                adj[a].push(b);
                adj[b].push(a);
            }
        }
        let mut offsets = Vec::with_capacity(n + 1);
        let mut targets = Vec::new();
        offsets.push(0);
        for mut row in adj {
            row.sort_unstable();
            row.dedup();
            targets.extend(row);
            offsets.push(targets.len());
        }
        Graph { offsets, targets }
    }

    /// 1 – 2 – … – n – 1.
    pub fn ring(n: usize) -> Graph {
        let edges: Vec<_> = match n {
            0 | 1 => vec![],
            2 => vec![(0, 1)],
            _ => (0..n).map(|i| (i, (i + 1) % n)).collect(),
        };
        Graph::from_edges(n, &edges)
    }

    /// 1 – 2 – … – n.
    pub fn chain(n: usize) -> Graph {
        let edges: Vec<_> = (1..n).map(|i| (i - 1, i)).collect();
        Graph::from_edges(n, &edges)
    }

    /// Every pair.
    pub fn complete(n: usize) -> Graph {
        let mut edges = Vec::with_capacity(n * n.saturating_sub(1) / 2);
        for i in 0..n {
            for j in i + 1..n {
                edges.push((i, j));
            }
        }
        Graph::from_edges(n, &edges)
    }

    /// Number of vertices.
    pub fn len(&self) -> usize {
        self.offsets.len() - 1
    }

    /// Whether the graph has no vertex.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Neighbours of vertex i, ascending.
    #[inline]
    pub fn neighbours(&self, i: usize) -> &[usize] {
        &self.targets[self.offsets[i]..self.offsets[i + 1]]
    }

    /// Connected components among the vertices where `keep` is true, each ascending,
    /// ordered by their smallest vertex.
    pub fn components(&self, keep: &[bool]) -> Vec<Vec<usize>> {
        let n = self.len();
        let mut seen = vec![false; n];
        let mut out = Vec::new();
        for s in 0..n {
            if seen[s] || !keep[s] {
                continue;
            }
            let mut comp = vec![s];
            seen[s] = true;
            let mut k = 0;
            while k < comp.len() {
                let v = comp[k];
                k += 1;
                for &u in self.neighbours(v) {
                    if keep[u] && !seen[u] {
                        seen[u] = true;
                        comp.push(u);
                    }
                }
            }
            comp.sort_unstable();
            out.push(comp);
        }
        out
    }

    /// Dense L + B over all vertices (B = diag(b)).
    pub fn laplacian_plus(&self, b: &[bool]) -> nalgebra::DMatrix<f64> {
        let n = self.len();
        let mut m = nalgebra::DMatrix::zeros(n, n);
        for i in 0..n {
            for &j in self.neighbours(i) {
                m[(i, i)] += 1.0;
                m[(i, j)] -= 1.0;
            }
            if b[i] {
                m[(i, i)] += 1.0;
            }
        }
        m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ring_chain_complete_degrees() {
        let r = Graph::ring(5);
        assert!((0..5).all(|i| r.neighbours(i).len() == 2));
        let c = Graph::chain(5);
        assert_eq!(c.neighbours(0), &[1]);
        assert_eq!(c.neighbours(2), &[1, 3]);
        let k = Graph::complete(4);
        assert!((0..4).all(|i| k.neighbours(i).len() == 3));
    }

    #[test]
    fn components_respect_removed_vertices() {
        let c = Graph::chain(6);
        let keep = [true, false, true, true, false, true];
        assert_eq!(c.components(&keep), vec![vec![0], vec![2, 3], vec![5]]);
    }
}
