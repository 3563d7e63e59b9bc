//! Reading an `.osm.pbf` file (the `osmpbf` crate) into raw buildings and streets.
//!
//! Implementation details:
//! 1. One pass over the file keeps every node's position and every way's node list
//!    and tags, and the relations tagged `type=multipolygon` with a `building` tag.
//! 2. A building is a closed way tagged `building` (any value but `no`), or such a
//!    multipolygon relation: its `outer` (or untagged) and `inner` member ways are
//!    joined into rings ([`super::join_rings`]). `building:part` ways are not read
//!    (they split a building already counted into parts).
//! 3. A street is a way tagged `highway` with a walkable value
//!    ([`super::is_walkable`]).

use super::error::{OsmError, OsmId};
use super::raw::{RawBuilding, RawFile, RawRing, RawStreet, Tags};
use osmpbf::{Element, ElementReader, RelMemberType};
use std::collections::HashMap;
use std::path::Path;

/// A building multipolygon: its id, tags, and member ways with their `inner` flags.
type Relation = (i64, Tags, Vec<(i64, bool)>);

struct Way {
    refs: Vec<i64>,
    tags: Tags,
}

/// Reads the buildings and streets of `path`, with the problems found on the way
/// (a way's missing node, a ring that does not close), each naming its element.
pub(crate) fn read(path: &Path) -> Result<RawFile, OsmError> {
    let file_err = |reason: String| OsmError::File { path: path.display().to_string(), reason };
    let reader = ElementReader::from_path(path).map_err(|e| file_err(e.to_string()))?;
    let mut nodes: HashMap<i64, [f64; 2]> = HashMap::new();
    let mut ways: HashMap<i64, Way> = HashMap::new();
    // (id, tags, member ways with their `inner` flags)
    let mut relations: Vec<Relation> = Vec::new();
    let tags_of = |it: &mut dyn Iterator<Item = (&str, &str)>| -> Tags {
        it.map(|(k, v)| (k.to_string(), v.to_string())).collect()
    };
    reader
        .for_each(|el| match el {
            Element::Node(n) => {
                nodes.insert(n.id(), [n.lon(), n.lat()]);
            }
            Element::DenseNode(n) => {
                nodes.insert(n.id(), [n.lon(), n.lat()]);
            }
            Element::Way(w) => {
                let tags = tags_of(&mut w.tags());
                ways.insert(w.id(), Way { refs: w.refs().collect(), tags });
            }
            Element::Relation(r) => {
                let tags = tags_of(&mut r.tags());
                if tags.get("type").map(String::as_str) == Some("multipolygon") && super::is_building(&tags) {
                    let members = r
                        .members()
                        .filter(|m| m.member_type == RelMemberType::Way)
                        .map(|m| (m.member_id, m.role().map(|r| r == "inner").unwrap_or(false)))
                        .collect();
                    relations.push((r.id(), tags, members));
                }
            }
        })
        .map_err(|e| file_err(e.to_string()))?;
    let mut problems = Vec::new();
    let locate = |element: &OsmId, refs: &[i64]| -> Result<Vec<[f64; 2]>, OsmError> {
        refs.iter()
            .map(|r| nodes.get(r).copied().ok_or(OsmError::MissingNode { element: element.clone(), node: *r }))
            .collect()
    };
    let mut buildings = Vec::new();
    let mut streets = Vec::new();
    let mut ids: Vec<&i64> = ways.keys().collect();
    ids.sort();
    for &id in ids {
        let w = &ways[&id];
        let element = OsmId::Way(id);
        let is_building = super::is_building(&w.tags);
        let is_street = super::is_walkable(&w.tags);
        if !is_building && !is_street {
            continue;
        }
        if is_building {
            let points = match locate(&element, &w.refs) {
                Ok(p) => p,
                Err(e) => {
                    problems.push(e);
                    continue;
                }
            };
            if w.refs.len() < 2 || w.refs.first() != w.refs.last() {
                problems.push(OsmError::UnclosedRing { element });
                continue;
            }
            let mut ring = points;
            ring.pop();
            buildings.push(RawBuilding {
                id: element,
                rings: vec![RawRing { inner: false, lonlat: ring }],
                tags: w.tags.clone(),
            });
        } else {
            // A street leaving the extract loses its nodes outside it: a NaN position
            // splits the polyline there (the clipping drops it).
            let lonlat = w.refs.iter().map(|r| nodes.get(r).copied().unwrap_or([f64::NAN; 2])).collect();
            streets.push(RawStreet { id: element, lonlat });
        }
    }
    relations.sort_by_key(|r| r.0);
    for (id, tags, members) in relations {
        let element = OsmId::Relation(id);
        let mut rings = Vec::new();
        let mut failed = None;
        for inner in [false, true] {
            let mut member_ways = Vec::new();
            for &(m, _) in members.iter().filter(|(_, i)| *i == inner) {
                match ways.get(&m) {
                    Some(w) => member_ways.push(w.refs.clone()),
                    // A member outside the extract: the relation cannot be built.
                    None => failed = Some(OsmError::UnclosedRing { element: element.clone() }),
                }
            }
            match super::join_rings(&member_ways) {
                Some(joined) => {
                    for refs in joined {
                        match locate(&element, &refs) {
                            Ok(lonlat) => rings.push(RawRing { inner, lonlat }),
                            Err(e) => failed = Some(e),
                        }
                    }
                }
                None => failed = Some(OsmError::UnclosedRing { element: element.clone() }),
            }
        }
        match failed {
            Some(e) => problems.push(e),
            None => buildings.push(RawBuilding { id: element, rings, tags }),
        }
    }
    Ok(RawFile { buildings, streets, problems })
}
