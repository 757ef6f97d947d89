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
    let mut parent: Vec<usize> = (0..n).collect();
    fn find(p: &mut [usize], mut x: usize) -> usize {
        while p[x] != x {
            p[x] = p[p[x]];
            x = p[x];
        }
        x
    }
    for (i, j) in edges {
        let (a, b) = (find(&mut parent, i), find(&mut parent, j));
        if a != b {
            parent[a] = b;
        }
    }
    let roots: Vec<usize> = (0..n).map(|i| find(&mut parent, i)).collect();
    let mut by_time: Vec<usize> = (0..n).collect();
    by_time.sort_by(|&a, &b| order[a].total_cmp(&order[b]).then(a.cmp(&b)));
    let mut id_of_root = std::collections::HashMap::new();
    for &i in &by_time {
        let next = id_of_root.len();
        id_of_root.entry(roots[i]).or_insert(next);
    }
    roots.iter().map(|r| id_of_root[r]).collect()
}
