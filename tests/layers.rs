//! The library's modules form a directed acyclic graph, and the Vulkan layer knows nothing
//! of ambient occlusion: read from the `crate::` and `super::` paths of every source file
//! (comments left out), so that a new import that closes a cycle fails here.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Every `.rs` file under `dir`, recursively.
fn sources(dir: &Path) -> Vec<PathBuf> {
    let mut files = Vec::new();
    let mut pending = vec![dir.to_path_buf()];
    while let Some(dir) = pending.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                pending.push(path);
            } else if path.extension().is_some_and(|e| e == "rs") {
                files.push(path);
            }
        }
    }
    files.sort();
    files
}

/// The source without its comments (line comments, doc comments and block comments), so
/// that a doc link is not taken for an import. String literals are kept: none of the
/// library's holds `crate::`.
fn code(source: &str) -> String {
    let mut out = String::new();
    let mut rest = source;
    while !rest.is_empty() {
        if let Some(after) = rest.strip_prefix("//") {
            rest = after.find('\n').map_or("", |i| &after[i..]);
        } else if let Some(after) = rest.strip_prefix("/*") {
            rest = after.find("*/").map_or("", |i| &after[i + 2..]);
        } else {
            let c = rest.chars().next().unwrap();
            out.push(c);
            rest = &rest[c.len_utf8()..];
        }
    }
    out
}

/// The first path segments after each `prefix` in `code`: `crate::a::b` gives `a`, and
/// `crate::{a::b, c}` gives `a` and `c`.
fn segments_after(code: &str, prefix: &str) -> BTreeSet<String> {
    let ident = |s: &str| -> String {
        s.chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect()
    };
    let mut found = BTreeSet::new();
    for (i, _) in code.match_indices(prefix) {
        let before = code[..i].chars().next_back();
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == ':') {
            continue;
        }
        let rest = &code[i + prefix.len()..];
        if let Some(group) = rest.strip_prefix('{') {
            // Top-level names of the group: after `{` and after each `,` at depth 0.
            let mut depth = 0;
            let mut start = true;
            for (j, c) in group.char_indices() {
                match c {
                    '{' => depth += 1,
                    '}' if depth == 0 => break,
                    '}' => depth -= 1,
                    ',' if depth == 0 => start = true,
                    c if c.is_whitespace() => {}
                    _ if start && depth == 0 => {
                        start = false;
                        found.insert(ident(&group[j..]));
                    }
                    _ => {}
                }
            }
        } else {
            found.insert(ident(rest));
        }
    }
    found.retain(|s| !s.is_empty());
    found
}

/// The module a file under `root` belongs to: its first path component, without `.rs`.
/// `None` for the root file itself (`lib.rs` or `mod.rs`).
fn module_of(root: &Path, file: &Path) -> Option<String> {
    let relative = file.strip_prefix(root).unwrap();
    let first = relative.components().next()?.as_os_str().to_str()?;
    let name = first.strip_suffix(".rs").unwrap_or(first);
    (name != "lib" && name != "mod").then(|| name.to_string())
}

/// Edges between the modules directly under `root`. `prefixes` are the paths that name a
/// sibling from inside one (`crate::` for the crate root; `crate::vk::` and `super::` for
/// the Vulkan layer, where `super::` means the layer only in files directly under it).
fn graph(root: &Path, prefixes: &[&str]) -> BTreeMap<String, BTreeSet<String>> {
    let files = sources(root);
    let modules: BTreeSet<String> = files.iter().filter_map(|f| module_of(root, f)).collect();
    let mut edges: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for file in &files {
        let Some(from) = module_of(root, file) else {
            continue;
        };
        let source = code(&std::fs::read_to_string(file).unwrap());
        let directly_under = file.parent() == Some(root);
        let targets = edges.entry(from.clone()).or_default();
        for prefix in prefixes {
            if *prefix == "super::" && !directly_under {
                continue;
            }
            for to in segments_after(&source, prefix) {
                if to != from && modules.contains(&to) {
                    targets.insert(to);
                }
            }
        }
    }
    edges
}

/// The strongly connected components of more than one module (Tarjan's algorithm,
/// iteratively): every import cycle, as the modules it knots.
fn cycles(edges: &BTreeMap<String, BTreeSet<String>>) -> Vec<Vec<String>> {
    let nodes: Vec<&String> = edges.keys().collect();
    let index_of = |n: &str| nodes.iter().position(|m| *m == n);
    let mut index = vec![usize::MAX; nodes.len()];
    let mut low = vec![0; nodes.len()];
    let mut on_stack = vec![false; nodes.len()];
    let mut stack = Vec::new();
    let mut next = 0;
    let mut found = Vec::new();
    for root in 0..nodes.len() {
        if index[root] != usize::MAX {
            continue;
        }
        // (node, its successors, the next successor to visit)
        let mut work: Vec<(usize, Vec<usize>, usize)> = Vec::new();
        let successors = |n: usize| -> Vec<usize> {
            edges[nodes[n]].iter().filter_map(|m| index_of(m)).collect()
        };
        index[root] = next;
        low[root] = next;
        next += 1;
        stack.push(root);
        on_stack[root] = true;
        work.push((root, successors(root), 0));
        while let Some((node, succ, at)) = work.last_mut() {
            let node = *node;
            if let Some(&to) = succ.get(*at) {
                *at += 1;
                if index[to] == usize::MAX {
                    index[to] = next;
                    low[to] = next;
                    next += 1;
                    stack.push(to);
                    on_stack[to] = true;
                    work.push((to, successors(to), 0));
                } else if on_stack[to] {
                    low[node] = low[node].min(index[to]);
                }
                continue;
            }
            work.pop();
            if let Some((parent, _, _)) = work.last() {
                low[*parent] = low[*parent].min(low[node]);
            }
            if low[node] == index[node] {
                let mut component = Vec::new();
                loop {
                    let member = stack.pop().unwrap();
                    on_stack[member] = false;
                    component.push(nodes[member].clone());
                    if member == node {
                        break;
                    }
                }
                if component.len() > 1 {
                    component.sort();
                    found.push(component);
                }
            }
        }
    }
    found
}

fn src() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

#[test]
fn the_library_modules_form_no_import_cycle() {
    let edges = graph(&src(), &["crate::"]);
    assert!(edges.len() > 10, "found only {:?}", edges.keys());
    assert_eq!(
        cycles(&edges),
        Vec::<Vec<String>>::new(),
        "edges: {edges:#?}"
    );
}

#[test]
fn the_vulkan_layer_modules_form_no_import_cycle() {
    let edges = graph(&src().join("vk"), &["crate::vk::", "super::"]);
    assert!(edges.contains_key("barrier") && edges.contains_key("timer"));
    assert_eq!(
        cycles(&edges),
        Vec::<Vec<String>>::new(),
        "edges: {edges:#?}"
    );
}

#[test]
fn the_vulkan_layer_names_nothing_of_the_library_but_its_errors() {
    for file in sources(&src().join("vk")) {
        let named = segments_after(&code(&std::fs::read_to_string(&file).unwrap()), "crate::");
        let foreign: Vec<_> = named
            .iter()
            .filter(|m| *m != "vk" && *m != "error")
            .collect();
        assert!(foreign.is_empty(), "{file:?} names crate::{foreign:?}");
    }
}

#[test]
fn the_checks_see_a_cycle_and_a_grouped_import() {
    let code = code("use crate::{a::X, b::{Y, Z}};\n// crate::c\nlet v = crate::d::f();");
    let names = segments_after(&code, "crate::");
    assert_eq!(names, ["a", "b", "d"].map(String::from).into());
    let edges: BTreeMap<String, BTreeSet<String>> = [
        ("a", vec!["b"]),
        ("b", vec!["c"]),
        ("c", vec!["a"]),
        ("d", vec!["a"]),
    ]
    .into_iter()
    .map(|(n, to)| (n.into(), to.into_iter().map(String::from).collect()))
    .collect();
    assert_eq!(cycles(&edges), vec![vec!["a", "b", "c"]]);
}
