//! Joining a multipolygon's member ways into closed rings.
//!
//! Implementation details: a ring starts with any unused way and grows by appending
//! an unused way whose first or last node equals the ring's last node (reversed
//! when it is its last), until the ring's last node equals its first. A ring that
//! cannot be closed is an error. The closing node is not repeated in the result.

/// Joins `ways` (node sequences) into closed rings; `None` when some cannot close.
///
/// ```
/// use airis_geom::osm::join_rings;
/// // Two halves of a square, one of them reversed.
/// let rings = join_rings(&[vec![1, 2, 3], vec![1, 4, 3]]).unwrap();
/// assert_eq!(rings, vec![vec![1, 2, 3, 4]]);
/// assert!(join_rings(&[vec![1, 2, 3]]).is_none());
/// ```
pub fn join_rings<T: Copy + PartialEq>(ways: &[Vec<T>]) -> Option<Vec<Vec<T>>> {
    let mut used = vec![false; ways.len()];
    let mut rings = Vec::new();
    while let Some(start) = used.iter().position(|u| !u) {
        used[start] = true;
        let mut ring = ways[start].clone();
        if ring.len() < 2 {
            return None;
        }
        while ring.first() != ring.last() {
            let end = *ring.last()?;
            let next = (0..ways.len()).find(|&k| {
                !used[k] && !ways[k].is_empty() && (ways[k][0] == end || *ways[k].last().unwrap_or(&end) == end)
            })?;
            used[next] = true;
            let w = &ways[next];
            if w[0] == end {
                ring.extend_from_slice(&w[1..]);
            } else {
                ring.extend(w.iter().rev().skip(1));
            }
        }
        ring.pop();
        rings.push(ring);
    }
    Some(rings)
}
