//! The map cannot drift (issue 17, after rust-analyzer's `tidy`): ARCHITECTURE.md's crate
//! dependencies are the `egolab-*` dependencies of every `Cargo.toml`; its module
//! dependencies of `sim` and `study` are the `crate::` paths their modules name; no crate's
//! modules name each other in a cycle; and every source file is named in its crate's section
//! of the code map (a `mod.rs` by its folder; a crate's `lib.rs` is always there).

use crate::support::root;
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

type Graph = BTreeMap<String, BTreeSet<String>>;

/// The `egolab-*` dependencies of a `Cargo.toml` (its `[dependencies]` and target-specific
/// dependency tables; not dev-dependencies).
fn cargo_deps(manifest: &str) -> BTreeSet<String> {
    let mut deps = BTreeSet::new();
    let mut in_deps = false;
    for line in manifest.lines().map(str::trim) {
        if line.starts_with('[') {
            in_deps = line == "[dependencies]"
                || (line.starts_with("[target.") && line.ends_with(".dependencies]"));
        } else if in_deps && let Some(name) = line.strip_prefix("egolab-") {
            let name = name.split(|c: char| !c.is_ascii_alphanumeric()).next().unwrap_or("");
            deps.insert(name.to_owned());
        }
    }
    deps
}

/// Every crate of the workspace (the root package is `cli`) and what it depends on.
fn workspace() -> Graph {
    let mut graph = Graph::new();
    let read = |p: &Path| std::fs::read_to_string(p).unwrap();
    graph.insert("cli".to_owned(), cargo_deps(&read(&root().join("Cargo.toml"))));
    for entry in std::fs::read_dir(root().join("crates")).unwrap() {
        let dir = entry.unwrap().path();
        let manifest = dir.join("Cargo.toml");
        if manifest.is_file() {
            let name = dir.file_name().unwrap().to_string_lossy().into_owned();
            graph.insert(name, cargo_deps(&read(&manifest)));
        }
    }
    graph
}

/// The map's dependency list: lines `- \`NAME\` uses \`A\`, \`B\`` (or `uses nothing`)
/// under `### Crate dependencies`.
fn map_deps(map: &str) -> Graph {
    map_list(map, "### Crate dependencies")
}

/// A list of lines `- \`NAME\` uses \`A\`, \`B\`` (or `uses nothing`) under `heading`.
fn map_list(map: &str, heading: &str) -> Graph {
    let section = map.split(heading).nth(1).unwrap_or("");
    let mut graph = Graph::new();
    for line in section.lines().take_while(|l| !l.starts_with("##")) {
        let Some(rest) = line.strip_prefix("- `") else { continue };
        let Some((name, uses)) = rest.split_once("` uses ") else { continue };
        let deps = uses
            .split(',')
            .map(|d| d.trim().trim_matches('`').trim_end_matches('.').to_owned())
            .filter(|d| !d.is_empty() && d != "nothing")
            .collect();
        graph.insert(name.to_owned(), deps);
    }
    graph
}

/// What differs between the map's graph and the real one, a line each.
fn arrow_problems(map: &Graph, real: &Graph) -> Vec<String> {
    let mut out = Vec::new();
    for (name, deps) in real {
        match map.get(name) {
            None => out.push(format!("crate {name} is not in the map's dependency list")),
            Some(drawn) => {
                for d in deps.difference(drawn) {
                    out.push(format!("{name} uses {d}, which the map does not draw"));
                }
                for d in drawn.difference(deps) {
                    out.push(format!("the map draws {name} using {d}, which it does not"));
                }
            }
        }
    }
    for name in map.keys().filter(|n| !real.contains_key(*n)) {
        out.push(format!("the map lists crate {name}, which does not exist"));
    }
    out
}

/// The modules of the crate whose sources are in `src` (each file or folder directly in it;
/// the crate root aside) and the others each names by a `crate::` path outside comments.
fn module_graph(src: &Path) -> Graph {
    let mut texts: BTreeMap<String, String> = BTreeMap::new();
    for entry in std::fs::read_dir(src).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_stem().unwrap().to_string_lossy().into_owned();
        if path.is_dir() {
            if name == "benches" || name == "tests" || !path.join("mod.rs").is_file() {
                continue;
            }
            let mut files = Vec::new();
            sources(&path, &path, &mut files);
            let text: String =
                files.iter().map(|f| std::fs::read_to_string(path.join(f)).unwrap()).collect();
            texts.insert(name, text);
        } else if path.extension().is_some_and(|e| e == "rs") && name != "lib" && name != "main" {
            texts.insert(name, std::fs::read_to_string(&path).unwrap());
        }
    }
    let modules: BTreeSet<String> = texts.keys().cloned().collect();
    texts
        .iter()
        .map(|(name, text)| {
            let named = crate_paths(text)
                .into_iter()
                .filter(|m| m != name && modules.contains(m))
                .collect();
            (name.clone(), named)
        })
        .collect()
}

/// The first segments of the `crate::` paths in `text` outside `//` comments (`crate::a::X`,
/// `crate::{a, b::Y}`, a `use` group over several lines too).
fn crate_paths(text: &str) -> BTreeSet<String> {
    let code: String =
        text.lines().map(|l| l.split("//").next().unwrap_or("")).collect::<Vec<_>>().join("\n");
    let ident = |s: &str| -> String {
        s.trim_start().chars().take_while(|c| c.is_ascii_alphanumeric() || *c == '_').collect()
    };
    let mut out = BTreeSet::new();
    for (idx, _) in code.match_indices("crate::") {
        let rest = &code[idx + "crate::".len()..];
        let Some(group) = rest.strip_prefix('{') else {
            out.insert(ident(rest));
            continue;
        };
        // The group's items at depth 0, each named by its first segment.
        let (mut depth, mut start) = (0, 0);
        for (i, c) in group.char_indices() {
            match c {
                '{' => depth += 1,
                '}' if depth == 0 => {
                    out.insert(ident(&group[start..i]));
                    break;
                }
                '}' => depth -= 1,
                ',' if depth == 0 => {
                    out.insert(ident(&group[start..i]));
                    start = i + 1;
                }
                _ => {}
            }
        }
    }
    out.remove("");
    out
}

/// A cycle in `graph`, as `a -> b -> a`, if it has one.
fn cycle(graph: &Graph) -> Option<String> {
    fn visit(
        graph: &Graph,
        node: &str,
        path: &mut Vec<String>,
        done: &mut BTreeSet<String>,
    ) -> Option<String> {
        if let Some(at) = path.iter().position(|n| n == node) {
            let mut looped = path[at..].to_vec();
            looped.push(node.to_owned());
            return Some(looped.join(" -> "));
        }
        if done.contains(node) {
            return None;
        }
        path.push(node.to_owned());
        for next in graph.get(node).into_iter().flatten() {
            if let Some(found) = visit(graph, next, path, done) {
                return Some(found);
            }
        }
        path.pop();
        done.insert(node.to_owned());
        None
    }
    let mut done = BTreeSet::new();
    graph.keys().find_map(|node| visit(graph, node, &mut Vec::new(), &mut done))
}

/// Every crate's source folder, by the name the map uses.
fn crate_sources() -> Vec<(String, std::path::PathBuf)> {
    let mut out = vec![("cli".to_owned(), root().join("crates/cli"))];
    for entry in std::fs::read_dir(root().join("crates")).unwrap() {
        let dir = entry.unwrap().path();
        if dir.join("src").is_dir() {
            out.push((dir.file_name().unwrap().to_string_lossy().into_owned(), dir.join("src")));
        }
    }
    out.sort();
    out
}

/// The map's section for a folder: from its `### \`FOLDER\`` (or `FOLDER/`) heading to the
/// next heading.
fn section<'a>(map: &'a str, folder: &str) -> &'a str {
    let heading = format!("### `{folder}");
    map.split_once(&heading).map_or("", |(_, rest)| rest.split("\n##").next().unwrap_or(""))
}

/// Every `.rs` file below `dir`, as paths relative to it.
fn sources(dir: &Path, under: &Path, out: &mut Vec<String>) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    for entry in entries {
        let path = entry.unwrap().path();
        if path.is_dir() {
            sources(&path, under, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path.strip_prefix(under).unwrap().to_string_lossy().into_owned());
        }
    }
}

/// Source files whose name is not in their folder's section of the map.
fn unmapped(map: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut folders: Vec<(String, std::path::PathBuf)> =
        vec![("tests".into(), root().join("tests")), ("fuzz".into(), root().join("fuzz"))];
    for entry in std::fs::read_dir(root().join("crates")).unwrap() {
        let dir = entry.unwrap().path();
        let name = dir.file_name().unwrap().to_string_lossy().into_owned();
        folders.push((format!("crates/{name}"), dir));
    }
    for (folder, dir) in folders {
        let text = section(map, &folder);
        let mut files = Vec::new();
        sources(&dir, &dir, &mut files);
        for file in files {
            let path = Path::new(&file);
            let name = path.file_name().unwrap().to_string_lossy().into_owned();
            // A crate root is always there; a `mod.rs` is named by its folder.
            let wanted = match name.as_str() {
                "lib.rs" => continue,
                "mod.rs" => match path.parent().and_then(Path::file_name) {
                    Some(dir) => format!("{}/", dir.to_string_lossy()),
                    None => continue,
                },
                _ => name,
            };
            if !text.contains(&wanted) {
                out.push(format!("{folder}/{file} is not named in the map's section for {folder}"));
            }
        }
    }
    out
}

#[test]
fn the_maps_arrows_are_the_real_dependencies_and_every_source_file_is_mapped() {
    let map = std::fs::read_to_string(root().join("ARCHITECTURE.md")).unwrap();
    let mut problems = arrow_problems(&map_deps(&map), &workspace());
    problems.extend(unmapped(&map));
    assert!(problems.is_empty(), "ARCHITECTURE.md has drifted:\n{}", problems.join("\n"));
}

/// No crate's modules name each other in a cycle, and the map's module arrows of `sim` and
/// `study` (`### Module dependencies`, lines `- \`CRATE::MODULE\` uses ...`) are the real ones.
#[test]
fn no_module_cycle_and_the_maps_module_arrows_of_sim_and_study_are_the_real_ones() {
    let map = std::fs::read_to_string(root().join("ARCHITECTURE.md")).unwrap();
    let drawn = map_list(&map, "### Module dependencies");
    let mut problems = Vec::new();
    for (name, src) in crate_sources() {
        let graph = module_graph(&src);
        if let Some(found) = cycle(&graph) {
            problems.push(format!("crate {name} has a module cycle: {found}"));
        }
        if name == "sim" || name == "study" {
            let prefix = format!("{name}::");
            let map: Graph = drawn
                .iter()
                .filter_map(|(m, deps)| Some((m.strip_prefix(&prefix)?.to_owned(), deps.clone())))
                .collect();
            problems
                .extend(arrow_problems(&map, &graph).into_iter().map(|p| format!("{name}: {p}")));
        }
    }
    assert!(problems.is_empty(), "ARCHITECTURE.md has drifted:\n{}", problems.join("\n"));
}

/// The test of the test for modules: paths are read from `use` lists and expressions, not
/// from comments; a cycle is found and named.
#[test]
fn module_paths_and_cycles_are_found() {
    let text =
        "use crate::a::X;\nuse crate::{b, c::{D, E}};\n// crate::comment\nlet x = crate::d::f();\n";
    let found: Vec<String> = crate_paths(text).into_iter().collect();
    assert_eq!(found, ["a", "b", "c", "d"]);
    let graph = |edges: &[(&str, &[&str])]| -> Graph {
        edges
            .iter()
            .map(|(n, d)| (n.to_string(), d.iter().map(|s| s.to_string()).collect()))
            .collect()
    };
    assert_eq!(cycle(&graph(&[("a", &["b"]), ("b", &[])])), None);
    assert_eq!(
        cycle(&graph(&[("a", &["b"]), ("b", &["c"]), ("c", &["a"])])).as_deref(),
        Some("a -> b -> c -> a")
    );
}

/// The test of the test: a wrong arrow, a missing one and an unknown crate are each found.
#[test]
fn a_wrong_arrow_in_the_map_is_found() {
    let real: Graph = [("geom", vec![]), ("metrics", vec!["geom"])]
        .into_iter()
        .map(|(n, d)| (n.to_owned(), d.into_iter().map(str::to_owned).collect()))
        .collect();
    let right = "### Crate dependencies\n- `geom` uses nothing\n- `metrics` uses `geom`\n";
    assert!(arrow_problems(&map_deps(right), &real).is_empty());
    let wrong = "### Crate dependencies\n- `geom` uses `scenario`\n- `metrics` uses nothing\n- `extra` uses nothing\n## Next\n";
    assert_eq!(
        arrow_problems(&map_deps(wrong), &real),
        [
            "the map draws geom using scenario, which it does not",
            "metrics uses geom, which the map does not draw",
            "the map lists crate extra, which does not exist",
        ]
    );
    assert!(
        cargo_deps(
            "[dependencies]\negolab-geom.workspace = true\n[dev-dependencies]\negolab-sim.workspace = true\n"
        ) == BTreeSet::from(["geom".to_owned()])
    );
}
