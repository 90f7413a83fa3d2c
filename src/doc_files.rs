//! The repository's documents speak of the repository alone: every file README.md,
//! BENCHMARKS.md and docs/physics.md name exists, and no document (nor any source file) points
//! at notes outside it.
//!
//! Takes the documents at run time from `CARGO_MANIFEST_DIR`; produces a test failure naming
//! the document, its line and the missing path or the forbidden phrase. The published package
//! holds the README but not the files it names (tests, benches, screenshots) nor BENCHMARKS.md
//! and docs/: outside a git checkout (no `.git` beside `Cargo.toml`) the existence test has
//! nothing to check against and says so; inside one, a missing document fails.
//!
//! What counts as a path (strict enough that `benches/gpu.rs` or `examples/demo.rs`, files that
//! do not exist, fail wherever they are written):
//!
//! - in inline code and in markdown link targets: a token of path characters with a `/` whose
//!   first component is an entry of the repository's root, or that ends in `/` or in a known
//!   extension ([`EXTENSIONS`]); a code span that is a single bare file name with a known
//!   extension (`foam.wgsl`) must name a file somewhere in the repository;
//! - in fenced code blocks and in prose: tokens that start with one of the repository's
//!   top-level directories ([`TOP_LEVEL_DIRECTORIES`]);
//! - in the README's layout block (the fenced block under `## Layout`): the entry of each line
//!   (relative to the root, or for an indented line to the directory above it), and in its
//!   description every path as in inline code (relative to the root or to the entry's
//!   directory) and every bare file name (somewhere in the repository).
//!
//! A directory is written with a trailing `/` (`src/sim/`); a glob's last component may hold
//! `*` (`assets/ocean/*.ron`: at least one file matches); `{a,b}` expands; tokens with
//! placeholders (`<…>`, `{f:04}`, `$VAR`, `[…]`, `…`) are not paths. [`NOT_FILES`] lists the
//! few path-like tokens that name something else, each with its reason.

use std::{
    collections::HashSet,
    fs,
    path::{Path, PathBuf},
};

/// The documents whose paths must exist.
const DOCUMENTS: [&str; 3] = ["README.md", "BENCHMARKS.md", "docs/physics.md"];

/// Extensions that make a token a file name.
const EXTENSIONS: [&str; 13] = [
    "rs", "wgsl", "ron", "md", "sh", "png", "jpg", "csv", "svg", "log", "py", "toml", "nix",
];

/// Top-level directories: a token starting with one of these and a `/` is a path wherever it is
/// written.
const TOP_LEVEL_DIRECTORIES: [&str; 9] = [
    "src", "tests", "benches", "examples", "dev", "docs", "assets", "scripts", ".ci",
];

/// Path-like tokens that are not files of the repository, with the reason.
const NOT_FILES: [(&str, &str); 2] = [
    // Written by the GPU bench into its output directory beside its CSV, not kept in the tree.
    ("gpu_bench.md", "an output of `cargo bench --bench gpu`"),
    (
        "gpu_bench_ceilings.csv",
        "an output of `cargo bench --bench gpu`",
    ),
];

/// The repository root (the crate's manifest directory).
fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// Whether this is a git checkout of the repository rather than the unpacked package.
fn in_repository() -> bool {
    root().join(".git").exists()
}

/// Every file name in the repository (not `target/`, not `.git/`, not hidden directories
/// except `.ci`).
fn file_names() -> HashSet<String> {
    fn walk(dir: &Path, names: &mut HashSet<String>) {
        let Ok(entries) = fs::read_dir(dir) else {
            return;
        };
        for entry in entries.flatten() {
            let name = entry.file_name().to_string_lossy().into_owned();
            let path = entry.path();
            if path.is_dir() {
                if name == "target" || (name.starts_with('.') && name != ".ci") {
                    continue;
                }
                walk(&path, names);
            } else {
                names.insert(name);
            }
        }
    }
    let mut names = HashSet::new();
    walk(root(), &mut names);
    names
}

/// Entries of the repository's root (files and directories).
fn root_entries() -> HashSet<String> {
    fs::read_dir(root())
        .map(|entries| {
            entries
                .flatten()
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default()
}

/// `token` without the punctuation prose and markdown put around a path.
fn trim_token(token: &str) -> &str {
    token
        .trim_start_matches(['(', '[', '*', '_', '"', '\'', '`'])
        .trim_end_matches([
            ')', ']', ',', '.', ';', ':', '*', '_', '"', '\'', '`', '!', '?',
        ])
}

/// Whether `token` is made of path characters only (ASCII letters, digits, `_ - . / * { } ,`),
/// with at least one letter or digit.
fn path_characters(token: &str) -> bool {
    token.chars().any(|c| c.is_ascii_alphanumeric())
        && token
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "_-./*{},".contains(c))
}

/// Whether `token` holds a placeholder rather than a name.
fn has_placeholder(token: &str) -> bool {
    token.contains(['<', '>', '$', '[', ']', '…'])
        || (token.contains('{') && !token.contains(','))
        || token.contains("://")
}

/// The extension of the last component, if it is a known one and the stem is not empty.
fn known_extension(token: &str) -> bool {
    let last = token.rsplit('/').next().unwrap_or(token);
    last.rsplit_once('.')
        .is_some_and(|(stem, extension)| !stem.is_empty() && EXTENSIONS.contains(&extension))
}

/// `a{b,c}d` → `abd`, `acd` (one level); anything else → itself.
fn expand_braces(token: &str) -> Vec<String> {
    match (token.find('{'), token.find('}')) {
        (Some(open), Some(close)) if open < close => token[open + 1..close]
            .split(',')
            .map(|alt| format!("{}{alt}{}", &token[..open], &token[close + 1..]))
            .collect(),
        _ => vec![token.to_string()],
    }
}

/// Whether `pattern` (one path component, `*` matching any run of characters) matches `name`.
fn matches(pattern: &str, name: &str) -> bool {
    let parts: Vec<&str> = pattern.split('*').collect();
    if parts.len() == 1 {
        return pattern == name;
    }
    let (first, last) = (parts[0], parts[parts.len() - 1]);
    if !name.starts_with(first) || !name[first.len()..].ends_with(last) {
        return false;
    }
    let mut rest = &name[first.len()..name.len() - last.len()];
    for middle in &parts[1..parts.len() - 1] {
        match rest.find(middle) {
            Some(at) => rest = &rest[at + middle.len()..],
            None => return false,
        }
    }
    true
}

/// Whether `relative` (a path, a directory with a trailing `/`, or a glob in its last component)
/// exists under `base`.
fn exists_under(base: &Path, relative: &str) -> bool {
    expand_braces(relative).iter().all(|path| {
        let directory = path.ends_with('/');
        let path = path.trim_end_matches('/');
        let (parent, last) = path.rsplit_once('/').unwrap_or(("", path));
        if last.contains('*') {
            let Ok(entries) = fs::read_dir(base.join(parent)) else {
                return false;
            };
            return entries
                .flatten()
                .any(|e| matches(last, &e.file_name().to_string_lossy()));
        }
        let full = base.join(path);
        if directory {
            full.is_dir()
        } else {
            full.exists()
        }
    })
}

/// One path a document names, and where.
#[derive(Debug)]
struct Named {
    document: String,
    line: usize,
    token: String,
    /// Directories the token may be relative to, besides the root.
    bases: Vec<PathBuf>,
    /// A bare file name: it must exist somewhere in the repository.
    anywhere: bool,
}

/// Whether a token of inline code or a link target is a path: path characters, a `/` and a
/// first component at the root, a trailing `/` or a known extension.
fn code_path(token: &str, roots: &HashSet<String>) -> bool {
    if !path_characters(token) || has_placeholder(token) || !token.contains('/') {
        return false;
    }
    let first = token.split('/').next().unwrap_or("");
    roots.contains(first) || token.ends_with('/') || known_extension(token)
}

/// Whether a token of prose or of a fenced block is a path: it starts with a top-level
/// directory and a `/`.
fn prose_path(token: &str) -> bool {
    path_characters(token)
        && !has_placeholder(token)
        && TOP_LEVEL_DIRECTORIES
            .iter()
            .any(|d| token.starts_with(&format!("{d}/")))
}

/// A bare file name: no `/`, a known extension.
fn bare_name(token: &str) -> bool {
    path_characters(token)
        && !has_placeholder(token)
        && !token.contains('/')
        && !token.contains('*')
        && known_extension(token)
}

/// The inline code spans of a line (outside fenced blocks) and the rest of it.
fn split_code(line: &str) -> (Vec<&str>, String) {
    let mut spans = Vec::new();
    let mut prose = String::new();
    for (i, part) in line.split('`').enumerate() {
        if i % 2 == 1 {
            spans.push(part);
        } else {
            prose.push_str(part);
            prose.push(' ');
        }
    }
    (spans, prose)
}

/// The targets of markdown links and images in `text`: `](target)`.
fn link_targets(text: &str) -> Vec<&str> {
    let mut targets = Vec::new();
    let mut rest = text;
    while let Some(at) = rest.find("](") {
        let after = &rest[at + 2..];
        let Some(end) = after.find(')') else {
            break;
        };
        targets.push(&after[..end]);
        rest = &after[end..];
    }
    targets
}

/// Where the README's layout block is: the directory of its last unindented directory entry
/// and the directory the current entry's description is relative to.
struct Layout {
    directory: String,
    entry_base: PathBuf,
}

impl Layout {
    /// The paths of one line of the layout block: its entry (unindented, or indented by two
    /// spaces under the directory above it) and the paths of its description (the rest of the
    /// line, or a line indented further).
    fn paths(&mut self, line: &str, roots: &HashSet<String>) -> Vec<(String, Vec<PathBuf>, bool)> {
        let mut out = Vec::new();
        let indent = line.len() - line.trim_start().len();
        let mut words = line.split_whitespace();
        if indent <= 2 && !line.trim().is_empty() {
            let entry = trim_token(words.next().unwrap_or(""));
            let relative = if indent == 0 {
                entry.to_string()
            } else {
                format!("{}{entry}", self.directory)
            };
            if indent == 0 && entry.ends_with('/') {
                self.directory = entry.to_string();
            }
            self.entry_base = if relative.ends_with('/') {
                root().join(&relative)
            } else {
                root().join(Path::new(&relative).parent().unwrap_or(Path::new("")))
            };
            out.push((relative, Vec::new(), false));
        }
        for word in words {
            let token = trim_token(word);
            if code_path(token, roots) {
                out.push((token.to_string(), vec![self.entry_base.clone()], false));
            } else if bare_name(token) {
                out.push((token.to_string(), Vec::new(), true));
            }
        }
        out
    }
}

/// The paths of one line outside fenced blocks: inline code, link targets and prose.
fn prose_line_paths(line: &str, roots: &HashSet<String>) -> Vec<(String, bool)> {
    let mut out = Vec::new();
    let (spans, prose) = split_code(line);
    for span in &spans {
        let words: Vec<&str> = span.split_whitespace().collect();
        for word in &words {
            let token = trim_token(word);
            let token = token.rsplit('=').next().unwrap_or(token);
            if code_path(token, roots) {
                out.push((token.to_string(), false));
            } else if words.len() == 1 && bare_name(token) {
                out.push((token.to_string(), true));
            }
        }
    }
    for target in link_targets(line) {
        let target = target.split('#').next().unwrap_or("");
        if !target.is_empty() && !target.contains("://") && !target.starts_with("mailto:") {
            out.push((target.to_string(), false));
        }
    }
    for word in prose.split_whitespace() {
        let token = trim_token(word);
        if prose_path(token) {
            out.push((token.to_string(), false));
        }
    }
    out
}

/// Every path document `document` (its text) names.
fn named_paths(document: &str, text: &str, roots: &HashSet<String>) -> Vec<Named> {
    let mut out = Vec::new();
    let mut push = |line: usize, token: String, bases: Vec<PathBuf>, anywhere: bool| {
        out.push(Named {
            document: document.to_string(),
            line,
            token,
            bases,
            anywhere,
        });
    };
    // Inside a fenced block: whether it is the layout block.
    let mut fence: Option<bool> = None;
    let mut heading = String::new();
    let mut layout = Layout {
        directory: String::new(),
        entry_base: root().to_path_buf(),
    };
    for (index, line) in text.lines().enumerate() {
        let number = index + 1;
        if line.trim_start().starts_with("```") {
            fence = match fence {
                Some(_) => None,
                None => Some(document == "README.md" && heading == "## Layout"),
            };
            continue;
        }
        match fence {
            Some(true) => {
                for (token, bases, anywhere) in layout.paths(line, roots) {
                    push(number, token, bases, anywhere);
                }
            }
            Some(false) => {
                for word in line.split_whitespace() {
                    let token = trim_token(word);
                    let token = token.rsplit('=').next().unwrap_or(token);
                    if prose_path(token) {
                        push(number, token.to_string(), Vec::new(), false);
                    }
                }
            }
            None => {
                if line.starts_with('#') {
                    heading = line.trim().to_string();
                }
                for (token, anywhere) in prose_line_paths(line, roots) {
                    push(number, token, Vec::new(), anywhere);
                }
            }
        }
    }
    out
}

#[test]
fn documents_name_only_files_that_exist() {
    if !in_repository() {
        eprintln!(
            "{}: not a git checkout (the published package): the files the documents name \
             are not part of it, nothing to check",
            root().display()
        );
        return;
    }
    let roots = root_entries();
    let names = file_names();
    let mut missing = Vec::new();
    let mut checked = 0;
    for document in DOCUMENTS {
        let text = fs::read_to_string(root().join(document))
            .unwrap_or_else(|e| panic!("{document}: {e} (the repository must have it)"));
        for named in named_paths(document, &text, &roots) {
            checked += 1;
            if NOT_FILES.iter().any(|(token, _)| *token == named.token) {
                continue;
            }
            let found = if named.anywhere {
                names.contains(&named.token)
            } else {
                exists_under(root(), &named.token)
                    || named.bases.iter().any(|b| exists_under(b, &named.token))
            };
            if !found {
                missing.push(format!(
                    "{}:{}: `{}`",
                    named.document, named.line, named.token
                ));
            }
        }
    }
    assert!(
        checked > 100,
        "only {checked} paths found: the extraction is broken"
    );
    assert!(
        missing.is_empty(),
        "documents name files that do not exist:\n{}",
        missing.join("\n")
    );
}

/// The phrases no document may contain: pointers at notes outside the repository and at issue
/// numbers (written split so that this file does not contain them).
fn forbidden_everywhere() -> [&'static str; 3] {
    [
        concat!("design ", "§"),
        concat!("design", "-notes"),
        concat!("issue ", "#"),
    ]
}

/// Case-insensitive occurrences of the forbidden phrases in `text`, as `file:line: phrase`;
/// `prose` adds what only the Markdown documents must avoid: "issues #", an issue number
/// `#12`, a "design doc", paths outside the repository and "session" (of the work, not
/// `scripts/session-env.sh`'s login session).
fn forbidden_in(file: &str, text: &str, prose: bool) -> Vec<String> {
    let mut phrases: Vec<String> = forbidden_everywhere().map(String::from).to_vec();
    if prose {
        phrases.extend(
            [
                concat!("issues ", "#"),
                concat!("design ", "doc"),
                concat!("/wo", "rk/"),
                concat!("/tm", "p/"),
                concat!("/var", "/tmp"),
            ]
            .map(String::from),
        );
    }
    let mut found = Vec::new();
    for (index, line) in text.lines().enumerate() {
        let lower = line.to_lowercase();
        for phrase in &phrases {
            if lower.contains(phrase.as_str()) {
                found.push(format!("{file}:{}: {phrase:?}", index + 1));
            }
        }
        if prose {
            let session = concat!("sess", "ion");
            let mut rest = lower.as_str();
            while let Some(at) = rest.find(session) {
                if !rest[at..].starts_with(concat!("sess", "ion-env")) {
                    found.push(format!("{file}:{}: {session:?}", index + 1));
                    break;
                }
                rest = &rest[at + session.len()..];
            }
            let bytes = line.as_bytes();
            for (at, &b) in bytes.iter().enumerate() {
                let starts =
                    at == 0 || (!bytes[at - 1].is_ascii_alphanumeric() && bytes[at - 1] != b'&');
                if b == b'#' && starts && bytes.get(at + 1).is_some_and(u8::is_ascii_digit) {
                    found.push(format!("{file}:{}: an issue number", index + 1));
                    break;
                }
            }
        }
    }
    found
}

/// Every file under `dir`, recursively.
fn files_under(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    if let Ok(entries) = fs::read_dir(dir) {
        for entry in entries.flatten() {
            let path = entry.path();
            if path.is_dir() {
                out.extend(files_under(&path));
            } else {
                out.push(path);
            }
        }
    }
    out.sort();
    out
}

#[test]
fn no_document_points_outside_the_repository() {
    let mut documents: Vec<PathBuf> = ["README.md", "BENCHMARKS.md", "CHANGELOG.md"]
        .iter()
        .map(|d| root().join(d))
        .filter(|p| p.exists() || in_repository())
        .collect();
    documents.extend(files_under(&root().join("docs")));
    let mut found = Vec::new();
    for path in &documents {
        let text = fs::read_to_string(path)
            .unwrap_or_else(|e| panic!("{}: {e} (the repository must have it)", path.display()));
        let name = path
            .strip_prefix(root())
            .unwrap_or(path)
            .display()
            .to_string();
        found.extend(forbidden_in(&name, &text, true));
    }
    let sources = files_under(&root().join("src"));
    assert!(!sources.is_empty(), "no source files under src/");
    for path in &sources {
        // Shaders and Rust alike; binary files (none today) are skipped.
        let Ok(text) = fs::read_to_string(path) else {
            continue;
        };
        let name = path
            .strip_prefix(root())
            .unwrap_or(path)
            .display()
            .to_string();
        found.extend(forbidden_in(&name, &text, false));
    }
    assert!(
        found.is_empty(),
        "documents that point outside the repository:\n{}",
        found.join("\n")
    );
}

#[test]
fn the_extraction_catches_files_that_do_not_exist() {
    let roots: HashSet<String> = ["src", "benches", "examples", "README.md"]
        .map(String::from)
        .into_iter()
        .collect();
    let text = "\
The bench is `benches/gpu.rs`; the demo `examples/demo.rs`; see [physics](docs/physics.md).
Prose names benches/gpu.rs too. A formula `L_c/N` and `render/ocean` are not paths, nor is
`baked/frame_{f:04}.exr`, nor `https://example.org/a.rs`.

```sh
cargo run --example demo  # examples/demo.rs
```
";
    let tokens: Vec<String> = named_paths("BENCHMARKS.md", text, &roots)
        .into_iter()
        .map(|n| n.token)
        .collect();
    for expected in ["benches/gpu.rs", "examples/demo.rs", "docs/physics.md"] {
        assert!(
            tokens.iter().any(|t| t == expected),
            "{expected} not found in {tokens:?}"
        );
    }
    assert_eq!(tokens.iter().filter(|t| *t == "benches/gpu.rs").count(), 2);
    assert_eq!(
        tokens.iter().filter(|t| *t == "examples/demo.rs").count(),
        2
    );
    for not_a_path in ["L_c/N", "render/ocean", "baked/frame_{f:04}.exr"] {
        assert!(
            !tokens.iter().any(|t| t == not_a_path),
            "{not_a_path} taken for a path"
        );
    }
    // The layout block: entries, indented entries under their directory, names in descriptions.
    let layout = "\
## Layout

```
src/sim/             render world: mod.rs, passes.rs (the RenderGraph system)
examples/demo.rs     the demo
benches/gpu/         the GPU bench
  main.rs            the run; see src/fft.rs
```
";
    let named = named_paths("README.md", layout, &roots);
    let find = |token: &str| named.iter().find(|n| n.token == token);
    assert!(find("src/sim/").is_some() && find("examples/demo.rs").is_some());
    assert!(find("passes.rs").is_some_and(|n| n.anywhere), "{named:?}");
    assert!(find("benches/gpu/main.rs").is_some(), "{named:?}");
    assert!(find("src/fft.rs").is_some_and(|n| n.bases == [root().join("benches/gpu/")]));
    assert!(!exists_under(root(), "benches/gpu.rs"));
    assert!(!exists_under(root(), "examples/demo.rs"));
    assert!(exists_under(root(), "src/"));
    assert!(exists_under(root(), "src/*.rs"));
    assert!(!exists_under(root(), "src/*.nothing"));
    assert!(matches("*.ron", "calm.ron") && !matches("*.ron", "calm.rs"));
    assert_eq!(expand_braces("a.{csv,md}"), ["a.csv", "a.md"]);
    // The forbidden phrases are found, the login session's script is not.
    let bad = format!(
        "see the {} 1.2 and {}12",
        concat!("design ", "§"),
        concat!("issue ", "#")
    );
    assert_eq!(forbidden_in("x.md", &bad, true).len(), 3);
    assert!(forbidden_in("x.md", "scripts/session-env.sh sets it", true).is_empty());
    assert_eq!(
        forbidden_in("x.md", concat!("the third sess", "ion"), true).len(),
        1
    );
}
