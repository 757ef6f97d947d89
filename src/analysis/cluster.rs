//! SPEC §2.5: labels. All hand segments (left and right together, thanks to the mirrored
//! frames) are compared with each other, and all foot segments; segments closer than the
//! threshold are linked (nearest-neighbour, single-linkage clustering) and each connected
//! group is a label. Labels are numbered by first appearance in time, so the same capture
//! always gets the same names.

/// Cluster ids per item and, per cluster, its medoid (the member with the smallest summed
/// distance to the others) — the "centre" each segment's distance is reported against.
#[derive(Debug, Clone, PartialEq)]
pub struct Clusters {
    pub label: Vec<usize>,
    pub medoid: Vec<usize>,
}

/// Single-linkage clusters of a distance matrix under `threshold`. `order` gives each
/// item's time, to number clusters by first appearance.
pub fn single_linkage(d: &[Vec<f64>], threshold: f64, order: &[f64]) -> Clusters {
    let n = d.len();
    let edges = d.iter().enumerate().flat_map(|(i, row)| {
        row.iter()
            .enumerate()
            .skip(i + 1)
            .filter(move |(_, &dij)| dij < threshold)
            .map(move |(j, _)| (i, j))
    });
    let label = components(n, edges, order);
    let k = label.iter().max().map_or(0, |m| m + 1);
    let medoid = (0..k)
        .map(|c| {
            let members: Vec<usize> = (0..n).filter(|&i| label[i] == c).collect();
            *members
                .iter()
                .min_by(|&&a, &&b| {
                    let sa: f64 = members.iter().map(|&m| d[a][m]).sum();
                    let sb: f64 = members.iter().map(|&m| d[b][m]).sum();
                    sa.total_cmp(&sb).then(a.cmp(&b))
                })
                .expect("clusters are not empty")
        })
        .collect();
    Clusters { label, medoid }
}

/// The connected components of `edges` over `n` items, numbered by the earliest `order`
/// among their members (ties by index), so the same capture always gets the same names.
pub fn components(
    n: usize,
    edges: impl IntoIterator<Item = (usize, usize)>,
    order: &[f64],
) -> Vec<usize> {
    let mut forest = Forest::new(n);
    for (i, j) in edges {
        forest.join(i, j);
    }
    let roots: Vec<usize> = (0..n).map(|i| forest.root(i)).collect();
    let mut by_time: Vec<usize> = (0..n).collect();
    by_time.sort_by(|&a, &b| order[a].total_cmp(&order[b]).then(a.cmp(&b)));
    let mut id_of_root = std::collections::HashMap::new();
    for &i in &by_time {
        let next = id_of_root.len();
        id_of_root.entry(roots[i]).or_insert(next);
    }
    roots.iter().map(|r| id_of_root[r]).collect()
}

/// Union–find without path compression, so that finding a root needs no `&mut` and the
/// candidates of a segment can be checked in parallel (union by size keeps trees shallow).
pub(crate) struct Forest {
    parent: Vec<usize>,
    size: Vec<usize>,
}

impl Forest {
    pub(crate) fn new(n: usize) -> Forest {
        Forest {
            parent: (0..n).collect(),
            size: vec![1; n],
        }
    }

    pub(crate) fn root(&self, mut x: usize) -> usize {
        while self.parent[x] != x {
            x = self.parent[x];
        }
        x
    }

    pub(crate) fn join(&mut self, a: usize, b: usize) {
        let (mut a, mut b) = (self.root(a), self.root(b));
        if a == b {
            return;
        }
        if self.size[a] < self.size[b] {
            std::mem::swap(&mut a, &mut b);
        }
        self.parent[b] = a;
        self.size[a] += self.size[b];
    }
}
